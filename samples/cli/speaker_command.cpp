// persona speaker: a speaker profile (adapted acoustic model) from a speaker's lines with known scripts,
// for `persona align --speaker` and `persona animate --speaker`.
#include <filesystem>
#include <fstream>

#include "command.h"
#include "persona/core/log.h"
#include "persona/tracker/audio.h"
#include "persona/tracker/speech.h"

namespace persona::cli {
namespace {

struct SpeakerOptions {
  std::string lines, out, model_dir;
  unsigned threads = 0;
};

int run_speaker(const SpeakerOptions& o) {
  std::ifstream in(o.lines);
  if (!in) {
    log::error("{}: cannot open the list of lines", o.lines);
    return kMissingFile;
  }
  const std::filesystem::path base = std::filesystem::path(o.lines).parent_path();
  std::vector<AudioClip> clips;
  std::vector<std::string> scripts;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const auto tab = line.find('\t');
    if (tab == std::string::npos || tab == 0 || tab + 1 == line.size()) {
      log::error("{}:{}: expected \"audio file<TAB>script\"", o.lines, n);
      return kFailed;
    }
    std::filesystem::path audio = line.substr(0, tab);
    if (audio.is_relative()) audio = base / audio;
    auto clip = load_audio(audio);
    if (!clip) {
      log::error("{}:{}: {}", o.lines, n, clip.error().describe());
      return exit_code_for(clip.error());
    }
    clips.push_back(std::move(clip.value()));
    scripts.push_back(line.substr(tab + 1));
  }
  if (clips.empty()) {
    log::error("{}: no lines", o.lines);
    return kFailed;
  }
  SpeechConfig cfg;
  cfg.threads = o.threads;
  if (!o.model_dir.empty()) cfg.model_dir = o.model_dir;
  auto engine = SpeechEngine::create(cfg);
  if (!engine) {
    log::error("{}", engine.error().describe());
    return exit_code_for(engine.error());
  }
  auto profile = engine->learn_speaker(clips, scripts);
  if (!profile) {
    log::error("{}", profile.error().describe());
    return exit_code_for(profile.error());
  }
  if (auto w = save_speaker_profile(*profile, o.out); !w) {
    log::error("{}", w.error().describe());
    return kFailed;
  }
  log::info("speaker: {} of {} lines used ({:.1f} s of speech) -> {}", profile->lines, clips.size(), profile->frames * 0.01, o.out);
  return kOk;
}

}  // namespace

PERSONA_COMMAND(
    "speaker", "A speaker profile (adapted acoustic model) from a speaker's lines and their scripts",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<SpeakerOptions>();
      sub.add_option("--lines", o->lines, "list of lines: \"audio file<TAB>script\" per line (paths relative to the list)")
          ->required();
      sub.add_option("--out", o->out, "output profile JSON, for align/animate --speaker")->required();
      sub.add_option("--threads", o->threads, "decoding threads (0: one per core)")->capture_default_str();
      sub.add_option("--model-dir", o->model_dir, "PocketSphinx en-us model folder (default: the packaged one)");
      return [o] { return run_speaker(*o); };
    });

}  // namespace persona::cli
