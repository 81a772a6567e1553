// persona_speech_eval: the speech stage on synthetic speech with exact truth. flite speaks each
// sentence with each voice (clean, and with white noise at --snr dB); every speech mode aligns it; the
// report gives phone error rate, the share of phone boundaries within 20 ms, mean boundary error and
// the real-time factor per mode and condition. Results: docs/speech_eval.md.
// GCC 12 at -O2 reports a false null dereference inside CLI11's inlined string split.
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <time.h>

#include "persona/tracker/synth.h"
#include "persona/tracker/phone_scoring.h"
#include "persona/core/log.h"
#include "persona/tracker/animation_io.h"
#include "persona/tracker/audio.h"

#include "persona/tracker/speech.h"

using namespace persona;
using namespace persona::synth;
using namespace persona::scoring;

namespace {

struct Tally {
  PhoneScore score;
  double audio_s = 0.0;
  double compute_s = 0.0;  // wall clock
  double cpu_s = 0.0;      // process CPU time (the machine may be shared; decoding uses one thread)
  std::size_t utterances = 0;
  std::size_t failures = 0;
};

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// The truth's phones spread evenly over its speech interval: what an aligner that knows the phones but
// not the timing would get. A floor for the boundary share.
std::vector<TimedPhone> uniform_baseline(const std::vector<TimedPhone>& truth) {
  const auto speech = speech_phones(truth);
  if (speech.empty()) return {};
  const double a = speech.front().start, b = speech.back().end;
  const double step = (b - a) / static_cast<double>(speech.size());
  std::vector<TimedPhone> out;
  for (std::size_t i = 0; i < speech.size(); ++i)
    out.push_back({speech[i].phone, a + step * static_cast<double>(i), a + step * static_cast<double>(i + 1)});
  return out;
}

bool write_truth(const std::string& path, const SynthUtterance& u) {
  Alignment truth;
  truth.phones = u.phones;
  nlohmann::json j = animation::alignment_to_json(truth);
  j["text"] = u.text;
  j["voice"] = u.voice;
  std::ofstream out(path);
  out << j.dump(1) << '\n';
  return static_cast<bool>(out);
}

// The script-mismatch test of transcript mode: how often it flags the right script (a false alarm)
// and how often it catches a wrong one.
struct MismatchTally {
  std::size_t utterances = 0;
  std::size_t own_flagged = 0;          // the utterance's own script
  std::size_t other_caught = 0;         // another sentence's script
  std::size_t one_word_caught = 0;      // the own script with its longest word replaced
};

// `text` with its longest word replaced by the longest word of `other` that differs from it.
std::string change_one_word(const std::string& text, const std::string& other) {
  auto words = [](const std::string& t) {
    std::vector<std::string> w;
    std::istringstream in(t);
    for (std::string x; in >> x;) w.push_back(x);
    return w;
  };
  auto a = words(text), b = words(other);
  if (a.empty() || b.empty()) return text;
  auto longest = [](const std::vector<std::string>& v, const std::string& not_this) {
    std::size_t best = v.size();
    for (std::size_t i = 0; i < v.size(); ++i)
      if (v[i] != not_this && (best == v.size() || v[i].size() > v[best].size())) best = i;
    return best;
  };
  const std::size_t i = longest(a, "");
  const std::size_t j = longest(b, a[i]);
  if (j == b.size()) return text;
  a[i] = b[j];
  std::string out;
  for (const auto& w : a) out += (out.empty() ? "" : " ") + w;
  return out;
}

std::string row(const std::string& mode, const std::string& cond, const Tally& t) {
  char buf[400];
  const double rtf = t.audio_s > 0 ? t.compute_s / t.audio_s : 0.0;
  const double cpu_rtf = t.audio_s > 0 ? t.cpu_s / t.audio_s : 0.0;
  std::snprintf(buf, sizeof buf, "| %s | %s | %zu | %zu | %.1f%% | %.1f%% | %.1f ms | %.3f | %.3f | %zu |", mode.c_str(),
                cond.c_str(), t.utterances, t.score.ref_phones, 100.0 * t.score.per(), 100.0 * t.score.boundary_share(),
                1000.0 * t.score.mean_abs_error(), rtf, cpu_rtf, t.failures);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"persona_speech_eval: phone error rate and boundary accuracy of the speech modes on flite speech"};
  std::string sentences_path = PERSONA_EVAL_SENTENCES;
  std::size_t count = 0;
  std::size_t first = 0;
  std::string voices = "slt,kal16";
  std::string modes = "transcript,recognize,phones";
  std::string conditions = "clean,noisy";
  double snr_db = 20.0;
  std::string dump_dir;
  std::string report_path;
  double tolerance_ms = 20.0;
  std::string level = "info";
  bool flite_variants = false;
  std::size_t speaker_lines = 0;
  std::string speaker_lines_path = PERSONA_EVAL_SPEAKER_LINES;
  app.add_option("--sentences", sentences_path, "sentence list, one per line")->capture_default_str();
  app.add_option("--first", first, "skip the sentences before this index (to split a run)");
  app.add_option("--count", count, "use N sentences from --first on (0: all)");
  app.add_option("--voices", voices, "flite voices: slt, kal16, awb, rms (16 kHz), kal (8 kHz: narrowband)")->capture_default_str();
  app.add_option("--modes", modes, "transcript, recognize, phones, mismatch (the script test: own, another and a one-word-changed script), and the references oracle, uniform")->capture_default_str();
  app.add_option("--conditions", conditions, "clean, noisy")->capture_default_str();
  app.add_option("--snr", snr_db, "noise level of the noisy condition, dB")->capture_default_str();
  app.add_option("--tolerance-ms", tolerance_ms, "boundary tolerance")->capture_default_str();
  app.add_option("--dump", dump_dir, "also write each utterance as WAV + truth alignment JSON here");
  app.add_option("--report", report_path, "write the markdown table here too");
  app.add_option("--log-level", level, "trace, debug, info, warn, error or off")->capture_default_str();
  app.add_flag("--flite-variants", flite_variants,
               "transcript mode also offers flite's lexicon entries as variants (flite's lexicon spoke this speech)");
  app.add_option("--speaker-lines", speaker_lines,
                 "learn a speaker profile per voice from this many held-out scripted lines first (0: speaker-independent)");
  app.add_option("--speaker-lines-file", speaker_lines_path, "the held-out lines")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  LogLevel l;
  if (!parse_log_level(level, l)) {
    log::error("unknown --log-level '{}'", level);
    return 2;
  }
  set_log_level(l);

  auto sentences = read_sentences(sentences_path);
  if (!sentences) {
    log::error("{}", sentences.error().describe());
    return 3;
  }
  sentences->erase(sentences->begin(), sentences->begin() + static_cast<std::ptrdiff_t>(std::min(first, sentences->size())));
  if (count > 0 && count < sentences->size()) sentences->resize(count);
  const auto voice_list = split_list(voices);
  const auto mode_list = split_list(modes);
  const auto cond_list = split_list(conditions);
  if (!dump_dir.empty()) std::filesystem::create_directories(dump_dir);

  SpeechConfig sc;
  sc.threads = 1;  // the real-time factor is per core
  sc.flite_variants = flite_variants;
  auto engine = SpeechEngine::create(sc);
  if (!engine) {
    log::error("{}", engine.error().describe());
    return 3;
  }

  std::map<std::pair<std::string, std::string>, Tally> tallies;
  std::map<std::string, MismatchTally> mismatch;
  std::map<std::tuple<std::string, std::string, std::string>, Tally> per_voice;
  const std::size_t total = voice_list.size() * sentences->size();
  Progress progress("speech eval", total);
  std::size_t done = 0;
  for (const auto& voice : voice_list) {
    if (speaker_lines > 0) {
      auto lines = read_sentences(speaker_lines_path);
      if (!lines) {
        log::error("{}", lines.error().describe());
        return 3;
      }
      if (lines->size() > speaker_lines) lines->resize(speaker_lines);
      std::vector<AudioClip> clips;
      for (const auto& line : *lines) {
        auto u = synthesize(line, voice, 16000);
        auto c = u ? convert_audio(u->samples, u->sample_rate, 1) : Result<AudioClip>(u.error());
        if (!c) {
          log::error("{}", c.error().describe());
          return 1;
        }
        clips.push_back(std::move(c.value()));
      }
      const double c0 = cpu_seconds();
      auto profile = engine->learn_speaker(clips, *lines);
      if (!profile || !engine->set_speaker(*profile)) {
        log::error("cannot learn the speaker {}: {}", voice, profile ? "set_speaker failed" : profile.error().describe());
        return 1;
      }
      log::info("{}: speaker profile from {} lines, {:.1f} s of speech, in {:.1f} s CPU", voice, profile->lines,
                profile->frames * 0.01, cpu_seconds() - c0);
    }
    for (std::size_t si = 0; si < sentences->size(); ++si) {
      auto clean = synthesize((*sentences)[si], voice, 16000);
      if (!clean) {
        log::error("{}", clean.error().describe());
        return 1;
      }
      for (const auto& cond : cond_list) {
        SynthUtterance u = clean.value();
        if (cond == "noisy") {
          add_noise(u, snr_db, static_cast<std::uint32_t>((first + si) * 7919 + std::hash<std::string>{}(voice) % 1000));
        } else if (cond != "clean") {
          log::error("unknown condition '{}'", cond);
          return 2;
        }
        if (!dump_dir.empty()) {
          const std::string stem = dump_dir + "/" + voice + "_" + cond + "_" + std::to_string(first + si);
          if (!save_wav(stem + ".wav", u.samples, u.sample_rate) || !write_truth(stem + ".json", u)) log::warn("cannot write {}", stem);
        }
        for (const auto& mode : mode_list) {
          std::vector<TimedPhone> hyp;
          bool ok = true;
          const auto t0 = std::chrono::steady_clock::now();
          const double c0 = cpu_seconds();
          if (mode == "oracle") {
            hyp = u.phones;
          } else if (mode == "uniform") {
            hyp = uniform_baseline(u.phones);
          } else {
            auto converted = convert_audio(u.samples, u.sample_rate, 1);
            if (!converted) {
              log::error("{}", converted.error().describe());
              return 1;
            }
            const AudioClip& clip = *converted;
            Result<Alignment> r = Error{ErrorCode::invalid_argument, "unknown mode", mode};
            if (mode == "mismatch") {
              const std::string& other = (*sentences)[(si + 1) % sentences->size()];
              AlignReport own, wrong, changed;
              r = engine->align_transcript(clip, u.text, &own);
              if (r && sentences->size() > 1) r = engine->align_transcript(clip, other, &wrong);
              if (r && sentences->size() > 1) r = engine->align_transcript(clip, change_one_word(u.text, other), &changed);
              if (r) {
                MismatchTally& m = mismatch[cond];
                ++m.utterances;
                m.own_flagged += own.script_mismatch;
                m.other_caught += wrong.script_mismatch;
                m.one_word_caught += changed.script_mismatch;
                if (own.script_mismatch) log::info("own script flagged ({}): '{}'", voice, u.text);
                if (!wrong.script_mismatch) log::info("wrong script not caught ({}): '{}' for '{}'", voice, other, u.text);
              }
              continue;
            }
            if (mode == "transcript") r = engine->align_transcript(clip, u.text);
            else if (mode == "recognize") r = engine->recognize(clip);
            else if (mode == "phones") r = engine->decode_phones(clip);
            if (r) {
              hyp = r->phones;
            } else {
              ok = false;
              log::warn("{} on '{}' ({}): {}", mode, u.text, voice, r.error().describe());
            }
          }
          const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          const double dc = cpu_seconds() - c0;
          const PhoneScore s = score_phones(u.phones, hyp, tolerance_ms / 1000.0);
          for (Tally* t : {&tallies[{mode, cond}], &per_voice[{mode, cond, voice}]}) {
            t->score += s;
            t->audio_s += u.duration();
            t->compute_s += dt;
            t->cpu_s += dc;
            ++t->utterances;
            if (!ok) ++t->failures;
          }
        }
      }
      progress.step(++done);
    }
  }

  std::ostringstream md;
  if (!mismatch.empty()) {
    md << "| script test | condition | utterances | own script flagged (false alarm) | another sentence's script "
          "caught | one word changed caught |\n|---|---|---|---|---|---|\n";
    for (const auto& [cond, m] : mismatch) {
      const double n = static_cast<double>(std::max<std::size_t>(1, m.utterances));
      char buf[300];
      std::snprintf(buf, sizeof buf, "| mismatch | %s | %zu | %zu (%.1f%%) | %zu (%.1f%%) | %zu (%.1f%%) |\n", cond.c_str(),
                    m.utterances, m.own_flagged, 100.0 * double(m.own_flagged) / n, m.other_caught,
                    100.0 * double(m.other_caught) / n, m.one_word_caught, 100.0 * double(m.one_word_caught) / n);
      md << buf;
    }
    md << "\n";
  }
  md << "| mode | condition | utterances | ref phones | PER | boundaries within " << tolerance_ms
     << " ms | mean boundary error | x real time (wall) | x real time (CPU) | failures |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& mode : mode_list)
    for (const auto& cond : cond_list)
      if (mode != "mismatch") md << row(mode, cond, tallies[{mode, cond}]) << "\n";
  md << "\nPer voice:\n\n| mode | condition/voice | utterances | ref phones | PER | boundaries within " << tolerance_ms
     << " ms | mean boundary error | x real time (wall) | x real time (CPU) | failures |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& mode : mode_list)
    for (const auto& cond : cond_list)
      for (const auto& voice : voice_list)
        if (mode != "mismatch") md << row(mode, cond + "/" + voice, per_voice[{mode, cond, voice}]) << "\n";
  std::fputs(md.str().c_str(), stdout);
  if (!report_path.empty()) {
    std::ofstream out(report_path);
    out << md.str();
  }
  return 0;
}
