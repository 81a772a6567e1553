// persona_stream_eval: what streaming (AudioStream, 10 ms pushes) costs against the offline path on
// the same speech, for docs/speech.md "Streaming". flite speech of the evaluation sentences (exact
// phone truth) and, given --speech-dev DIR, real speech with transcripts (the offline alignment is
// the reference there). Per mode (script / free phones) and look-ahead: phone error rate and
// boundaries within 20 ms (streaming and offline), the per-frame coefficient difference to offline
// animate() on the offline phones (mean and max over frames of the largest channel difference;
// voice energy off in both, and against animate_speech with it on), the same against animate() on the
// stream's own final phones (what the look-ahead alone costs), CPU x real time on one core.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "persona/core/log.h"
#include "persona/tracker/animation.h"
#include "persona/tracker/audio.h"
#include "persona/tracker/phone_scoring.h"
#include "persona/tracker/speech.h"
#include "persona/tracker/streaming.h"
#include "persona/tracker/synth.h"

namespace fs = std::filesystem;
using namespace persona;

namespace {

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

struct Clip {
  std::string name, script;
  AudioClip audio;                  // 16 kHz mono
  std::vector<TimedPhone> truth;    // empty: none (real speech)
};

struct Tally {
  scoring::PhoneScore stream, offline;  // against the truth, or stream against offline
  double frame_diff_sum = 0, frame_diff_max = 0;
  double energy_diff_sum = 0;
  double own_diff_sum = 0, own_diff_max = 0;  // against animate() on the stream's own final phones
  std::size_t frames = 0;
  double stream_cpu = 0, offline_cpu = 0, audio_s = 0;
};

// Per frame, the largest channel difference; summed and maxed into the tally.
void compare_frames(const std::vector<FaceState>& a, const std::vector<FaceState>& b, double& sum, double* max,
                    std::size_t* count) {
  const std::size_t n = std::min(a.size(), b.size());
  for (std::size_t k = 0; k < n; ++k) {
    double d = std::abs(a[k].tongue_out - b[k].tongue_out);
    for (std::size_t u = 0; u < kNumUnits; ++u) d = std::max(d, double(std::abs(a[k].units[u] - b[k].units[u])));
    sum += d;
    if (max) *max = std::max(*max, d);
  }
  if (count) *count += n;
}

Result<void> run(const std::vector<Clip>& clips, SpeechEngine& engine, const animation::PhonemeMap& map, bool script,
                 double lookahead, double chunk_s, Tally& t) {
  for (const Clip& c : clips) {
    const double t0 = thread_cpu_s();
    auto offline = script ? engine.align_transcript(c.audio, c.script) : engine.decode_phones(c.audio);
    if (!offline) return offline.error();
    t.offline_cpu += thread_cpu_s() - t0;
    animation::AnimationConfig plain;
    plain.voice_energy = false;
    auto offline_frames = animation::animate(*offline, map, plain, c.audio.duration());
    if (!offline_frames) return offline_frames.error();
    auto energy_frames = animation::animate_speech(*offline, map, animation::AnimationConfig{}, c.audio.samples, kSpeechRate);
    if (!energy_frames) return energy_frames.error();

    StreamingConfig config;
    config.lookahead_s = lookahead;
    if (script) config.script = c.script;
    auto stream = AudioStream::create(engine, map, config);
    if (!stream) return stream.error();
    std::vector<FaceState> frames;
    const auto chunk = static_cast<std::size_t>(std::lround(chunk_s * kSpeechRate));
    const double t1 = thread_cpu_s();
    for (std::size_t b = 0; b < c.audio.samples.size(); b += chunk) {
      const std::size_t e = std::min(c.audio.samples.size(), b + chunk);
      if (auto r = stream->push(std::span<const float>(c.audio.samples).subspan(b, e - b), kSpeechRate, 1); !r)
        return r.error();
      auto f = stream->take_frames();
      frames.insert(frames.end(), f.begin(), f.end());
    }
    if (auto r = stream->finish(); !r) return r.error();
    t.stream_cpu += thread_cpu_s() - t1;
    auto f = stream->take_frames();
    frames.insert(frames.end(), f.begin(), f.end());
    const Alignment heard = stream->alignment();
    t.audio_s += c.audio.duration();
    if (!c.truth.empty()) {
      t.stream += scoring::score_phones(c.truth, heard.phones);
      t.offline += scoring::score_phones(c.truth, offline->phones);
    } else {
      t.stream += scoring::score_phones(offline->phones, heard.phones);
    }
    compare_frames(frames, *offline_frames, t.frame_diff_sum, &t.frame_diff_max, &t.frames);
    compare_frames(frames, *energy_frames, t.energy_diff_sum, nullptr, nullptr);
    // What the look-ahead alone costs: the same phones, known in full.
    auto own_frames = animation::animate(heard, map, plain, c.audio.duration());
    if (!own_frames) return own_frames.error();
    compare_frames(frames, *own_frames, t.own_diff_sum, &t.own_diff_max, nullptr);
  }
  return {};
}

std::vector<Clip> speech_dev(const fs::path& dir, std::size_t count) {
  std::vector<Clip> out;
  std::ifstream in(dir / "transcripts.tsv");
  std::string line;
  while (std::getline(in, line) && (count == 0 || out.size() < count)) {
    const auto tab = line.find('\t');
    if (tab == std::string::npos || line.compare(0, 3, "id\t") == 0) continue;
    const fs::path wav = dir / "wav16k" / (line.substr(0, tab) + ".wav");
    if (!fs::exists(wav)) continue;
    auto clip = load_audio(wav);
    if (!clip) {
      std::cerr << clip.error().describe() << "\n";
      continue;
    }
    out.push_back({line.substr(0, tab), line.substr(tab + 1), std::move(*clip), {}});
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Streaming vs offline: phone errors, boundaries, frames and CPU (docs/speech.md \"Streaming\")"};
  std::string sentences_path = PERSONA_EVAL_SENTENCES, map_path = PERSONA_PHONEME_MAP, dev_dir;
  std::size_t count = 0, dev_count = 0;
  std::vector<double> lookaheads = {0.15, 0.30};
  double chunk_s = 0.010;
  app.add_option("--sentences", sentences_path, "flite sentences, one per line")->capture_default_str();
  app.add_option("--count", count, "the first N sentences (0: all)");
  app.add_option("--speech-dev", dev_dir, "a folder of real speech (transcripts.tsv, wav16k/)");
  app.add_option("--dev-count", dev_count, "the first N files of it (0: all)");
  app.add_option("--lookahead", lookaheads, "look-aheads in seconds")->capture_default_str();
  app.add_option("--chunk", chunk_s, "seconds of audio per push")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  set_log_level(LogLevel::error);

  auto map = animation::load_phoneme_map(map_path);
  SpeechConfig speech_config;
  speech_config.threads = 1;  // the offline path on one core too
  auto engine = SpeechEngine::create(speech_config);
  auto sentences = synth::read_sentences(sentences_path);
  for (const Error* e : {map ? nullptr : &map.error(), engine ? nullptr : &engine.error(),
                         sentences ? nullptr : &sentences.error()})
    if (e) {
      std::cerr << e->describe() << "\n";
      return 1;
    }
  if (count > 0 && count < sentences->size()) sentences->resize(count);
  std::map<std::string, std::vector<Clip>> sets;
  for (const std::string& text : *sentences) {
    auto u = synth::synthesize(text, "slt", kSpeechRate);
    if (!u) {
      std::cerr << u.error().describe() << "\n";
      return 1;
    }
    AudioClip clip;
    clip.samples = std::move(u->samples);
    sets["flite slt"].push_back({text, text, std::move(clip), std::move(u->phones)});
  }
  if (!dev_dir.empty()) sets["speech-dev"] = speech_dev(dev_dir, dev_count);

  std::cout << "| speech | mode | look-ahead | PER stream | PER offline | within 20 ms stream | within 20 ms offline "
               "| frame diff mean / max | vs energy on (mean) | vs own phones mean / max | CPU x RT stream | CPU x RT offline |\n"
               "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& [name, clips] : sets) {
    for (bool script : {true, false}) {
      for (double lookahead : lookaheads) {
        Tally t;
        if (auto r = run(clips, *engine, *map, script, lookahead, chunk_s, t); !r) {
          std::cerr << r.error().describe() << "\n";
          return 1;
        }
        const bool truth = !clips.empty() && !clips.front().truth.empty();
        auto pct = [](double v) { return fmt::format("{:.1f}%", 100 * v); };
        std::cout << fmt::format("| {} ({} clips, {:.0f} s) | {} | {:.2f} s | {} | {} | {} | {} | {:.3f} / {:.3f} | {:.3f} | "
                                 "{:.3f} / {:.3f} | {:.3f} | {:.3f} |\n",
                                 name, clips.size(), t.audio_s, script ? "script" : "phones", lookahead,
                                 pct(t.stream.per()) + (truth ? "" : " (of offline)"),
                                 truth ? pct(t.offline.per()) : "-",
                                 pct(t.stream.boundary_share()) + (truth ? "" : " (of offline)"),
                                 truth ? pct(t.offline.boundary_share()) : "-",
                                 t.frames ? t.frame_diff_sum / double(t.frames) : 0.0, t.frame_diff_max,
                                 t.frames ? t.energy_diff_sum / double(t.frames) : 0.0,
                                 t.frames ? t.own_diff_sum / double(t.frames) : 0.0, t.own_diff_max, t.stream_cpu / t.audio_s,
                                 t.offline_cpu / t.audio_s);
        std::cout.flush();
      }
    }
  }
  return 0;
}
