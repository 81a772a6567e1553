// persona align: timed words and phones from speech, as JSON.
#include <chrono>
#include <fstream>
#include <optional>

#include <nlohmann/json.hpp>

#include "command.h"
#include "speech_support.h"
#include "persona/tracker/animation_io.h"
#include "persona/core/log.h"
#include "persona/tracker/audio.h"
#include "persona/tracker/speech.h"

namespace persona::cli {
namespace {

struct AlignOptions {
  std::string audio, text_file, mode, out, model_dir, speaker;
  // Given even empty: `--text ""` (a dialogue table's empty line) is a script with no words, an
  // error, not a request for recognition.
  std::optional<std::string> text;
  unsigned threads = 0;
};

int run_align(const AlignOptions& o) {
  if (o.text && !o.text_file.empty()) {
    log::error("give either --text or --text-file, not both");
    return kUsage;
  }
  auto script = read_script(o.text, o.text_file);
  if (!script) {
    log::error("{}", script.error().describe());
    return exit_code_for(script.error());
  }
  const bool have_text = script->has_value();
  std::string mode = o.mode.empty() ? (have_text ? "transcript" : "recognize") : o.mode;
  if (mode == "transcript" && !have_text) {
    log::error("--mode transcript needs --text or --text-file");
    return kUsage;
  }
  if (mode != "transcript" && have_text) log::warn("--mode {} ignores the script", mode);

  const auto t0 = std::chrono::steady_clock::now();
  auto clip = load_audio(o.audio);
  if (!clip) {
    log::error("{}", clip.error().describe());
    return exit_code_for(clip.error());
  }
  log::info("{}: {:.2f} s, {} Hz, {} channel(s)", o.audio, clip->source_duration, clip->source_rate, clip->source_channels);
  SpeechConfig cfg;
  cfg.threads = o.threads;
  if (!o.model_dir.empty()) cfg.model_dir = o.model_dir;
  auto engine = SpeechEngine::create(cfg);
  if (!engine) {
    log::error("{}", engine.error().describe());
    return exit_code_for(engine.error());
  }
  if (!o.speaker.empty()) {
    auto profile = load_speaker_profile(o.speaker);
    Result<void> set = profile ? engine->set_speaker(*profile) : Result<void>(profile.error());
    if (!set) {
      Error e = set.error();
      if (e.where.empty()) e.where = o.speaker;
      log::error("{}", e.describe());
      return exit_code_for(e);
    }
  }
  if (mode == "recognize") {
    if (auto ready = engine->prepare_recognition(); !ready) {
      log::error("{}", ready.error().describe());
      return exit_code_for(ready.error());
    }
  }
  const auto t1 = std::chrono::steady_clock::now();
  Result<Alignment> result = Error{ErrorCode::internal, "no mode", {}};
  AlignReport report;
  if (mode == "transcript") result = engine->align_transcript(*clip, **script, &report);
  else if (mode == "recognize") result = engine->recognize(*clip);
  else result = engine->decode_phones(*clip);
  if (!result) {
    log::error("{}", result.error().describe());
    return exit_code_for(result.error());
  }
  const auto t2 = std::chrono::steady_clock::now();
  const double decode_s = std::chrono::duration<double>(t2 - t1).count();
  log::info("{}: {} words, {} phones; decoding took {:.2f} s ({:.3f} x real time), start-up {:.2f} s{}", mode,
            result->words.size(), result->phones.size(), decode_s, decode_s / std::max(1e-9, clip->duration()),
            std::chrono::duration<double>(t1 - t0).count(),
            mode == "transcript" ? fmt::format(", route {}", report.route) : std::string());

  nlohmann::json j = animation::alignment_to_json(*result);
  if (mode == "transcript") {
    j["report"] = {{"route", report.route}, {"script_mismatch", report.script_mismatch},
                   {"used_recognition", report.used_recognition}, {"lts_words", report.lts_words},
                   {"score_gap_per_frame", report.score_gap_per_frame}, {"unaligned_speech", report.unaligned_speech},
                   {"words_found", report.words_found}, {"adapted_to_line", report.adapted_to_line},
                   {"warnings", report.warnings}};
  }
  std::ofstream out(o.out);
  if (!out) {
    log::error("{}: cannot write the output", o.out);
    return kFailed;
  }
  out << j.dump(1) << '\n';
  if (!out) {
    log::error("{}: writing failed", o.out);
    return kFailed;
  }
  return kOk;
}

}  // namespace

PERSONA_COMMAND(
    "align", "Timed words and phones (CMU, seconds) from speech audio, optionally with its known script",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<AlignOptions>();
      sub.add_option("--audio", o->audio, "speech audio: WAV, FLAC, Ogg (any rate, channels)")->required();
      sub.add_option("--text", o->text, "the script spoken in the audio");
      sub.add_option("--text-file", o->text_file, "a file holding the script (UTF-8)");
      sub.add_option("--mode", o->mode, "recognize, transcript or phones (default: transcript with a script, else recognize)")
          ->check(CLI::IsMember({"recognize", "transcript", "phones"}));
      sub.add_option("--out", o->out, "output JSON: {\"words\": [...], \"phones\": [...]}")->required();
      sub.add_option("--threads", o->threads, "decoding threads (0: one per core)")->capture_default_str();
      sub.add_option("--model-dir", o->model_dir, "PocketSphinx en-us model folder (default: the packaged one)");
      sub.add_option("--speaker", o->speaker, "speaker profile from `persona speaker` (adapts recognition)");
      return [o] { return run_align(*o); };
    });

}  // namespace persona::cli
