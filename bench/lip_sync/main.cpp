// persona_lip_sync_eval: the audio path's articulation on the reference head. flite speaks each
// sentence with each voice; its exact phone times go through the animation stage at each frame rate;
// every frame is deformed on the CPU and measured (lip_sync.h). Prints markdown tables: bilabial
// closure and labiodental contact per voice and frame rate, mouth width of rounded and spread phones,
// the mouth at rest in pauses, and the mean peak opening of every vowel. Results: docs/lip_sync.md.
// GCC 12 at -O2 reports a false null dereference inside CLI11's inlined string split.
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "lip_sync.h"
#include "persona/core/log.h"
#include "persona/tracker/animation.h"
#include "persona/tracker/synth.h"

using namespace persona;

namespace {

template <typename T>
std::vector<T> split_list(const std::string& s) {
  std::vector<T> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) {
      std::stringstream is(item);
      T v{};
      is >> v;
      out.push_back(v);
    }
  return out;
}

struct Condition {
  std::string voice;
  double fps = 30;
  bench::LipSyncTally tally;
  std::map<std::string, std::pair<double, int>> vowel_level;  // dB against the line's median syllable
  std::vector<double> stage_s_per_s, energy_s_per_s;  // seconds per second of audio, per utterance
};

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
  return v[v.size() / 2];
}

std::string report(const std::vector<Condition>& conditions) {
  std::string s;
  char line[512];
  s += "| voice | fps | P B M | closed (gap <= 1 mm) | of those >= 40 ms | worst gap mm | F V | lip to teeth <= 2 mm "
       "| worst mm | line ends closed | mean line-end gap mm |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Condition& c : conditions) {
    const auto& t = c.tally;
    std::snprintf(line, sizeof line, "| %s | %.0f | %d | %.1f%% | %.1f%% | %.2f | %d | %.1f%% | %.2f | %d / %d | %.2f |\n",
                  c.voice.c_str(), c.fps, t.bilabials, 100 * t.closure_rate(),
                  t.bilabials_40ms ? 100.0 * t.bilabials_40ms_closed / t.bilabials_40ms : 0.0, t.worst_bilabial_gap,
                  t.labiodentals, 100 * t.labiodental_rate(), t.worst_labiodental, t.pauses_closed, t.pauses,
                  t.pauses ? t.pause_gap_sum / t.pauses : 0.0);
    s += line;
  }
  s += "\nWorst bilabial per condition:\n\n";
  for (const Condition& c : conditions) s += "- " + c.voice + " " + std::to_string(int(c.fps)) + " fps: " + c.tally.worst_bilabial + "\n";
  s += "\nWorst rest (line end or long pause) per condition:\n\n";
  for (const Condition& c : conditions) s += "- " + c.voice + " " + std::to_string(int(c.fps)) + " fps: " + c.tally.worst_pause + "\n";
  s += "\nMouth width mm (rounded: narrowest frame of the phone; spread: widest):\n\n| voice | fps |";
  const char* widths[] = {"OW", "UW", "W", "IY", "EH"};
  for (const char* w : widths) s += std::string(" ") + w + " |";
  s += "\n|---|---|---|---|---|---|---|\n";
  for (const Condition& c : conditions) {
    std::snprintf(line, sizeof line, "| %s | %.0f |", c.voice.c_str(), c.fps);
    s += line;
    for (const char* w : widths) {
      auto it = c.tally.width.find(w);
      std::snprintf(line, sizeof line, " %.1f |", it == c.tally.width.end() ? 0.0 : bench::LipSyncTally::mean(it->second));
      s += line;
    }
    s += "\n";
  }
  s += "\nMean peak inner-lip opening per vowel, mm (phones counted):\n\n| vowel |";
  for (const Condition& c : conditions) s += " " + c.voice + " " + std::to_string(int(c.fps)) + " |";
  s += "\n|---|";
  for (std::size_t i = 0; i < conditions.size(); ++i) s += "---|";
  s += "\n";
  for (const auto& [vowel, unused] : conditions.front().tally.vowel_opening) {
    s += "| " + vowel + " |";
    for (const Condition& c : conditions) {
      auto it = c.tally.vowel_opening.find(vowel);
      if (it == c.tally.vowel_opening.end()) {
        s += " - |";
        continue;
      }
      std::snprintf(line, sizeof line, " %.1f (%d) |", bench::LipSyncTally::mean(it->second), it->second.second);
      s += line;
    }
    s += "\n";
  }
  s += "\nTime per second of audio, median over the utterances (one thread): the whole stage "
       "(animate_speech, with its energy) and the voice's energy alone:\n\n";
  for (const Condition& c : conditions) {
    std::snprintf(line, sizeof line, "- %s %.0f fps: stage %.2f ms, energy %.2f ms\n", c.voice.c_str(), c.fps,
                  1000 * median(c.stage_s_per_s), 1000 * median(c.energy_s_per_s));
    s += line;
  }
  s += "\nMean level of each vowel against its line's median syllable, dB:\n\n| vowel |";
  for (const Condition& c : conditions) s += " " + c.voice + " " + std::to_string(int(c.fps)) + " |";
  s += "\n|---|";
  for (std::size_t i = 0; i < conditions.size(); ++i) s += "---|";
  s += "\n";
  for (const auto& [vowel, unused] : conditions.front().vowel_level) {
    s += "| " + vowel + " |";
    for (const Condition& c : conditions) {
      auto it = c.vowel_level.find(vowel);
      std::snprintf(line, sizeof line, " %+.1f |", it == c.vowel_level.end() ? 0.0 : bench::LipSyncTally::mean(it->second));
      s += line;
    }
    s += "\n";
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"persona_lip_sync_eval: bilabial closure, labiodental contact, rounding and openings on the reference head"};
  std::string sentences_path = PERSONA_EVAL_SENTENCES;
  std::string avatar = PERSONA_REFERENCE_HEAD;
  std::string phoneme_map = PERSONA_PHONEME_MAP;
  std::string voices = "slt,kal16";
  std::string fps_list = "30,60";
  std::size_t count = 0;
  std::string report_path;
  bool no_energy = false;
  animation::AnimationConfig stage;
  app.add_option("--sentences", sentences_path, "sentence list, one per line")->capture_default_str();
  app.add_option("--count", count, "use the first N sentences (0: all)");
  app.add_option("--voices", voices, "flite voices")->capture_default_str();
  app.add_option("--fps", fps_list, "output frame rates")->capture_default_str();
  app.add_option("--avatar", avatar, "the head to measure on (landmark annotation, jaw joint, teeth)")->capture_default_str();
  app.add_option("--phoneme-map", phoneme_map, "the matrix M")->capture_default_str();
  app.add_option("--closure-weight", stage.closure_weight, "the animation stage's closure weight (1: none)")
      ->capture_default_str();
  app.add_flag("--no-voice-energy", no_energy, "every phone of a kind opens the same (the stage without JALI's energy)");
  app.add_option("--report", report_path, "write the markdown tables here too");
  CLI11_PARSE(app, argc, argv);
  stage.voice_energy = !no_energy;

  auto sentences = synth::read_sentences(sentences_path);
  auto gauge = bench::MouthGauge::load(avatar);
  auto map = animation::load_phoneme_map(phoneme_map);
  for (const Error* e : {sentences ? nullptr : &sentences.error(), gauge ? nullptr : &gauge.error(),
                         map ? nullptr : &map.error()})
    if (e) {
      log::error("{}", e->describe());
      return 3;
    }
  if (count > 0 && count < sentences->size()) sentences->resize(count);

  std::vector<Condition> conditions;
  for (const auto& v : split_list<std::string>(voices))
    for (double fps : split_list<double>(fps_list)) conditions.push_back({v, fps, {}, {}, {}, {}});
  for (const std::string& text : *sentences) {
    std::map<std::string, synth::SynthUtterance> spoken;  // each voice says the line once for every rate
    for (Condition& c : conditions) {
      auto it = spoken.find(c.voice);
      if (it == spoken.end()) {
        auto u = synth::synthesize(text, c.voice);
        if (!u) {
          log::error("{}", u.error().describe());
          return 1;
        }
        it = spoken.emplace(c.voice, std::move(*u)).first;
      }
      const synth::SynthUtterance& u = it->second;
      Alignment a;
      a.phones = u.phones;
      animation::AnimationConfig cfg = stage;
      cfg.fps = c.fps;
      // animate_speech's two steps, timed apart; the energy is measured either way for the level table.
      const auto t0 = std::chrono::steady_clock::now();
      auto energy = animation::measure_voice_energy(u.samples, u.sample_rate, a, cfg.energy);
      if (!energy) {
        log::error("{}", energy.error().describe());
        return 1;
      }
      const auto t1 = std::chrono::steady_clock::now();
      auto frames = animation::animate(a, *map, cfg, u.duration(),
                                       cfg.voice_energy ? std::span<const animation::ArticulationScale>(energy->phones)
                                                        : std::span<const animation::ArticulationScale>());
      const auto t2 = std::chrono::steady_clock::now();
      c.stage_s_per_s.push_back(std::chrono::duration<double>(t2 - t0).count() / u.duration());
      c.energy_s_per_s.push_back(std::chrono::duration<double>(t1 - t0).count() / u.duration());
      for (const auto& syl : energy->syllables) {
        auto& [sum, n] = c.vowel_level[a.phones[syl.phone].phone];
        sum += syl.level_db - energy->line_db;
        ++n;
      }
      if (!frames) {
        log::error("{}", frames.error().describe());
        return 1;
      }
      std::vector<bench::Mouth> mouths;
      mouths.reserve(frames->size());
      for (const FaceState& f : *frames) mouths.push_back(gauge->measure(f));
      bench::score_utterance(u.phones, mouths, c.fps, text, c.tally);
    }
  }
  const std::string s = report(conditions);
  std::fputs(s.c_str(), stdout);
  if (!report_path.empty()) std::ofstream(report_path) << s;
  return 0;
}
