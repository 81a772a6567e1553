#pragma once
// Shared by `persona animate` and `persona track`: the timed phones of speech audio.
#include <string>

#include "persona/core/error.h"
#include "persona/tracker/audio.h"
#include "persona/tracker/phones.h"

namespace persona::cli {

struct SpeechRequest {
  std::string audio;      // speech audio (WAV, FLAC, Ogg, ...)
  std::string text;       // the script, or empty
  std::string text_file;  // ... read from a file
  std::string mode;       // transcript (default with a script), recognize (default without), phones
  std::string speaker;    // speaker profile, or empty
  // --text or --text-file was given: an empty script then is an error (a dialogue table's empty
  // line), not a request for recognition.
  bool script_given = false;
};

// Aligns the script to loaded audio (falling back to recognition when they do not match, with a warning
// from `command`), or recognises. request.audio is not read: the clip may be a video's own audio track.
Result<Alignment> align_speech(const SpeechRequest& request, const AudioClip& clip, const std::string& command);

}  // namespace persona::cli
