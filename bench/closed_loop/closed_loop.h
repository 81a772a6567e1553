#pragma once
// The paper's Table 2 with exact ground truth: the reference head, given a known identity (not the
// model's mean) and known coefficient sequences (the audio path's output for a flite utterance from
// its exact phones, each phone's mouth opening scaled by 0.6-1.4 as a speaker's stress does, plus
// brow, blink, gaze and smile motion of their own and head rotation), is rendered by the engine and
// tracked back from its frames (the real dlib model) and its synthesised speech in the audio, video
// and joint modes, video and joint as `persona track` tracks (face::Tracker, eyes from the pupils
// included); audio mode is the user's face moved by the phoneme term alone. Errors are per-vertex distances in millimetres between the tracked and the true
// skin in the model frame (pose removed), over the face region and per region.
#include <cstdint>
#include <string>

#include "persona/core/error.h"
#include "persona/tracker/face.h"
#include "persona/tracker/frame_solver.h"

namespace persona::bench {

struct ClosedLoopConfig {
  std::string text = "The birch canoe slid on the smooth planks. Glue the sheet to the dark blue background.";
  std::string voice = "slt";
  double fps = 30.0;
  int width = 640, height = 480;
  std::uint32_t seed = 1;
  double identity_sigmas = 1.0;  // the true identity: each coefficient drawn at this many standard deviations
  bool outside_span = false;     // add a smooth random displacement the identity basis cannot express
  double max_yaw_deg = 30.0, max_pitch_deg = 15.0;
  int max_frames = 0;  // 0: the whole utterance
  // The tracker's weights (paper: 15 and 10) and the landmark error E_landmark is counted in, a share of
  // the eye-corner distance (face.h), for the identity fit and the per-frame solve; 0: the detector's.
  double phoneme_weight = 15.0, smooth_weight = 10.0, sparsity_weight = face::FrameSolverConfig{}.sparsity_weight;
  double landmark_error = 0.0;
  // Landmarks from a perfect detector (the true vertices projected) instead of dlib's: what the
  // solver achieves when the detector is not the limit.
  bool exact_landmarks = false;
};

// The perfect detector's landmark error: its points are exact, but the tracker's own landmark vertices
// (the jaw line chosen from its current pose and shape) differ by a pixel or so at 640x480, 1% of the
// eye-corner distance. dlib's is face::kDlibLandmarkError.
inline constexpr double kExactLandmarkError = 0.01;

struct RegionErrors {
  double face = 0, mouth = 0, eyes = 0, brows = 0;  // mean mm
};

struct ClosedLoopResult {
  int frames = 0;
  int frames_with_face = 0;
  double landmark_error = 0;  // the one the tracker used
  double identity_mm = 0;  // the fitted neutral against the true one, face region
  RegionErrors audio, video, joint;
  double jitter_mm = 0;        // video-only track: mean |second difference| of the face vertices
  double truth_jitter_mm = 0;  // the same of the truth (the motion itself)
  double seconds = 0;          // wall time of the whole run
};

// Errors: a missing model or device (not_found / device), or a stage that fails on the generated data.
Result<ClosedLoopResult> run_closed_loop(const ClosedLoopConfig& config);

// {"audio_mm", "video_mm", "joint_mm", "mouth_mm": {...}, "eyes_mm", "brows_mm", "jitter_mm", ...}
std::string to_json(const ClosedLoopResult& result, const ClosedLoopConfig& config);

}  // namespace persona::bench
