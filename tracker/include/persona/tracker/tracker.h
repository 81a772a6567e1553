#pragma once
// The tracker's per-frame pipeline as one object, for the CLI and for a runtime that embeds persona:
// frames (and, optionally, the phoneme target at each frame's time) in, a FaceState per frame out.
// Video and joint modes: landmarks on every frame; the first frame with a face is taken as neutral
// (the identity fit, then deformation transfer of the 46 units onto it); from there on the per-frame
// solve, warm-started from the previous frame. Audio mode (no detector): the generic face facing the
// camera, moved by the phoneme target alone.
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include <Eigen/Core>

#include "persona/assets/face_model.h"
#include "persona/core/error.h"
#include "persona/core/face_state.h"
#include "persona/tracker/animation.h"
#include "persona/tracker/eyes.h"
#include "persona/tracker/face.h"
#include "persona/tracker/frame_solver.h"
#include "persona/tracker/gaze.h"
#include "persona/tracker/landmarks.h"
#include "persona/tracker/phoneme_map.h"
#include "persona/tracker/phoneme_target.h"
#include "persona/tracker/phones.h"
#include "persona/tracker/video.h"

namespace persona::face {

// The phoneme term at any time, from the speech's timed phones. Past the end of the audio there is
// none: what the face did there is unknown (it is not silence), so those frames are solved from the
// video alone.
class PhonemeTargets {
 public:
  // `scales`: the voice's energy per phone (animation::measure_voice_energy), or none.
  // Errors: those of animation::Coarticulator::create (unknown phones, bad times, scales);
  // invalid_argument for a negative or non-finite duration.
  static Result<PhonemeTargets> create(const Alignment& alignment, const animation::PhonemeMap& map,
                                       double audio_duration_s,
                                       std::span<const animation::ArticulationScale> scales = {});
  // The term at `time_s`, or nothing when it is past the end of the audio.
  std::optional<PhonemeTarget> at(double time_s) const;
  double audio_duration_s() const { return duration_s_; }

 private:
  PhonemeTargets(animation::Coarticulator coarticulator, const animation::PhonemeMap& map, double duration_s)
      : coarticulator_(std::move(coarticulator)), map_(map), duration_s_(duration_s) {}
  animation::Coarticulator coarticulator_;
  animation::PhonemeMap map_;
  double duration_s_ = 0.0;
};

struct TrackerConfig {
  IdentityFitConfig identity;  // the neutral frame's fit
  FrameSolverConfig solver;    // the energy's weights and the solve's iterations
  // Both take the detector's landmark error (face.h); a detector other than dlib's says its own.
  void set_landmark_error(double share) { identity.landmark_error = solver.landmark_error = share; }
  double horizontal_fov_deg = PinholeCamera::kDefaultHorizontalFovDeg;
  // A first face showing one of those expressions above this is not neutral (warned).
  double neutral_tolerance = 0.3;
  // Video and joint modes: gaze and blinks from the pupils (eyes.h, gaze.h), which the 68 landmarks
  // cannot give: the eight eye-look units are set from the pupils after each solve, each eyeBlink is
  // the larger of the solve's and the pupils' (against the neutral frame's eyes).
  bool eyes_from_pupils = true;
  PupilConfig pupils;
  GazeConfig gaze;
};

// How far the first face is from neutral: the largest of the expressions no identity can pass for (jaw
// open, smile, eyes shut) in the generic face's video-mode solve on its landmarks, and the unit's name.
struct NeutralCheck {
  double largest = 0.0;
  std::string unit;
  double time_s = 0.0;  // the frame that showed it
  bool neutral = true;
};

struct TrackedFrame {
  double time_s = 0.0;
  FrameLandmarks landmarks;  // mode none without a face (always in audio mode)
  // Absent until the first frame with a face (video and joint modes); then held through frames
  // without one (moved by the phoneme target where there is one).
  std::optional<FaceState> face;
  std::optional<FrameState> solved;  // the solver's state behind `face`
  std::optional<FramePupils> pupils; // where the pupils were looked for (a face, eyes_from_pupils)
  bool used_phonemes = false;        // the phoneme term was part of this frame's solve
};

class Tracker {
 public:
  // `detector` null: audio mode. The frames are width x height (the camera's principal point and focal
  // length follow from it). `model` must outlive the tracker. invalid_argument for a size of zero.
  static Result<Tracker> create(const FaceModel& model, std::unique_ptr<LandmarkDetector> detector, int width,
                                int height, const TrackerConfig& config = {});

  // One frame, in order. `phoneme_target` (PhonemeTargets::at the frame's time) absent: the frame is
  // solved from its landmarks alone. Errors: invalid_argument for a frame of another size; those of the
  // detector, the identity fit, the transfer and the solve.
  Result<TrackedFrame> track(const VideoFrame& frame, const PhonemeTarget* phoneme_target);

  // The user's face from chosen neutral frames (one, or several views: face::fit_identity on all of
  // them) instead of the first frame with a face; call it before the first track(). Errors:
  // invalid_argument (audio mode, already fitted, no frames, another size), invalid_data for a frame
  // without a face, and those of the fit.
  Result<void> fit_neutral(std::span<const VideoFrame> frames);

  const PinholeCamera& camera() const { return camera_; }
  // The solver of the user's face (null until the first face in video and joint modes).
  const FrameSolver* solver() const { return solver_ ? &*solver_ : nullptr; }
  bool audio_mode() const { return !detector_; }
  // The check of the frame the identity was fitted on (absent until then, and in audio mode).
  const std::optional<NeutralCheck>& neutral_check() const { return neutral_check_; }
  std::uint64_t frames_tracked() const { return frames_; }

 private:
  Tracker(const FaceModel& model, std::unique_ptr<LandmarkDetector> detector, int width, int height,
          const PinholeCamera& camera, const TrackerConfig& config)
      : model_(&model), detector_(std::move(detector)), width_(width), height_(height), camera_(camera),
        config_(config) {}
  Result<void> start_from_neutral(std::span<const VideoFrame> frames, std::span<const FrameLandmarks> landmarks);
  Result<FramePupils> apply_eyes(const VideoFrame& frame, const FrameLandmarks& landmarks);

  const FaceModel* model_;
  std::unique_ptr<LandmarkDetector> detector_;
  int width_ = 0, height_ = 0;
  PinholeCamera camera_;
  TrackerConfig config_;
  std::optional<FrameSolver> solver_;
  std::optional<NeutralCheck> neutral_check_;
  std::optional<FramePupils> open_eyes_;  // the neutral frame's pupils: what an open eye looks like
  std::optional<Gaze> gaze_;              // the last frame's
  FrameState state_;
  std::uint64_t frames_ = 0;
};

}  // namespace persona::face
