#pragma once
// Shared by `persona align`, `animate` and `track`: the script given, and the timed phones of speech audio.
#include <optional>
#include <string>

#include "persona/core/error.h"
#include "persona/tracker/audio.h"
#include "persona/tracker/phones.h"

namespace persona::cli {

struct SpeechRequest {
  std::string audio;      // speech audio (WAV, FLAC, Ogg, ...)
  std::optional<std::string> text;  // the script given with --text (even empty), or none
  std::string text_file;  // ... read from a file
  std::string mode;       // transcript (default with a script), recognize (default without), phones
  std::string speaker;    // speaker profile, or empty
};

// The script given with --text or --text-file; nullopt where neither was. An empty one (a dialogue
// table's empty line) is a script all the same, which alignment refuses, not a request for
// recognition.
Result<std::optional<std::string>> read_script(const std::optional<std::string>& text, const std::string& text_file);

// Aligns the script to loaded audio (falling back to recognition when they do not match, with a warning
// from `command`), or recognises. request.audio is not read: the clip may be a video's own audio track.
Result<Alignment> align_speech(const SpeechRequest& request, const AudioClip& clip, const std::string& command);

}  // namespace persona::cli
