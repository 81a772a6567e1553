#pragma once
// The audio path's mouth against real talking faces: a face video with its own audio track and its
// script (the GRID clips of ../shared/data/grid-dev). Per video frame, the real inner-lip opening (dlib's
// 68 points: 62-66 over the outer eye corners 36-45), the avatar's opening from the audio and script
// (the same ratio on the reference head deformed as the engine deforms it), and what cheap lip flap
// uses, the audio's loudness. Results: docs/lip_sync.md.
#include <filesystem>
#include <string>
#include <vector>

#include "lip_sync.h"
#include "persona/core/error.h"
#include "persona/tracker/animation.h"
#include "persona/tracker/landmarks.h"
#include "persona/tracker/speech.h"

namespace persona::bench {

struct RealClip {
  double fps = 25.0;
  std::vector<double> times;        // each video frame's
  std::vector<double> real;         // dlib's opening; NaN in a frame without a face
  std::vector<double> loudness;     // RMS of the audio in the frame's interval, centred on its time
  std::vector<double> phones_only;  // the avatar's opening, the voice's energy off
  std::vector<double> energy;       // ... and on
  Alignment alignment;
};

struct RealClipSetup {
  SpeechEngine* speech = nullptr;
  LandmarkDetector* detector = nullptr;
  const MouthGauge* gauge = nullptr;
  const animation::PhonemeMap* map = nullptr;
  animation::AnimationConfig animation;  // its fps is replaced by the video's
  animation::VoiceEnergyConfig energy;
};

// Errors: the video or its audio does not open or decode, the script does not align.
Result<RealClip> measure_real_clip(const std::filesystem::path& video, const std::string& script,
                                   const RealClipSetup& setup);

// Pearson's r at lag 0 over the frames where both are finite (0 with fewer than 3 such frames or no variance).
double pearson(const std::vector<double>& a, const std::vector<double>& b);

// (id, script) per line of a GRID-style transcripts.tsv (`id<TAB>script`); the video is `<dir>/<id>.mpg`.
Result<std::vector<std::pair<std::string, std::string>>> read_clip_list(const std::filesystem::path& tsv);

}  // namespace persona::bench
