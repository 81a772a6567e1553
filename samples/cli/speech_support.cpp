// Phones from speech audio through the speech stage (speech_support.h).
#include "speech_support.h"

#include <fstream>
#include <sstream>

#include "persona/core/log.h"
#include "persona/tracker/speech.h"

namespace persona::cli {

Result<std::optional<std::string>> read_script(const std::optional<std::string>& text, const std::string& text_file) {
  if (text_file.empty()) return text;
  std::ifstream in(text_file, std::ios::binary);
  if (!in) return Error{ErrorCode::not_found, "cannot open the script file", text_file};
  std::ostringstream ss;
  ss << in.rdbuf();
  return std::optional<std::string>(ss.str());
}

Result<Alignment> align_speech(const SpeechRequest& o, const AudioClip& clip, const std::string& command) {
  auto script = read_script(o.text, o.text_file);
  if (!script) return script.error();
  std::string mode = o.mode.empty() ? (*script ? "transcript" : "recognize") : o.mode;
  if (mode == "transcript" && !*script)
    return Error{ErrorCode::invalid_argument, "--mode transcript needs --text or --text-file", command};
  auto engine = SpeechEngine::create();
  if (!engine) return engine.error();
  if (!o.speaker.empty()) {
    auto profile = load_speaker_profile(o.speaker);
    if (!profile) return profile.error();
    if (auto set = engine->set_speaker(*profile); !set) return Error{set.error().code, set.error().message, o.speaker};
  }
  if (mode == "transcript") {
    AlignReport report;
    auto a = engine->align_transcript(clip, **script, &report);
    if (a && report.used_recognition) log::warn("{}: the script does not match the audio; used recognition", command);
    return a;
  }
  if (mode == "recognize") return engine->recognize(clip);
  if (mode == "phones") return engine->decode_phones(clip);
  return Error{ErrorCode::invalid_argument, "unknown --mode '" + mode + "' (transcript, recognize, phones)", command};
}

}  // namespace persona::cli
