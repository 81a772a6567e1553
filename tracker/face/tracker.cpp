// The per-frame pipeline (tracker.h): landmarks -> identity fit on the first face -> deformation
// transfer -> per-frame solve -> FaceState.
#include "persona/tracker/tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "persona/core/blendshapes.h"
#include "persona/core/log.h"

namespace persona::face {

Result<PhonemeTargets> PhonemeTargets::create(const Alignment& alignment, const animation::PhonemeMap& map,
                                              double audio_duration_s,
                                              std::span<const animation::ArticulationScale> scales) {
  if (!std::isfinite(audio_duration_s) || audio_duration_s < 0.0)
    return Error{ErrorCode::invalid_argument, "the audio's duration must be finite and non-negative", "PhonemeTargets"};
  // Cut at the audio's end as the animation stage cuts it, so that the line's end comes to rest there.
  auto coarticulator = animation::Coarticulator::create(
      alignment, {}, scales, audio_duration_s > 0.0 ? audio_duration_s : std::numeric_limits<double>::infinity());
  if (!coarticulator) return coarticulator.error();
  return PhonemeTargets(std::move(*coarticulator), map, audio_duration_s);
}

std::optional<PhonemeTarget> PhonemeTargets::at(double time_s) const {
  if (time_s > duration_s_) return std::nullopt;
  const animation::PhoneWeights p = coarticulator_.weights(time_s);
  return PhonemeTarget{animation::phoneme_target(map_, p).head(46), p.closure, p.rest};
}

Result<Tracker> Tracker::create(const FaceModel& model, std::unique_ptr<LandmarkDetector> detector, int width,
                                int height, const TrackerConfig& config) {
  if (width <= 0 || height <= 0) return Error{ErrorCode::invalid_argument, "the frame size must be positive", "Tracker"};
  const PinholeCamera camera = PinholeCamera::for_frame(width, height, config.horizontal_fov_deg);
  Tracker tracker(model, std::move(detector), width, height, camera, config);
  if (tracker.audio_mode()) {
    // No identity to fit: the generic face, facing the camera.
    auto solver = FrameSolver::create(model, UserFace{model.neutral, model.units}, camera, config.solver);
    if (!solver) return solver.error();
    tracker.solver_.emplace(std::move(*solver));
    tracker.state_ = tracker.solver_->start_state(RigidPose{});
  }
  return tracker;
}

Result<void> Tracker::start_from_neutral(std::span<const VideoFrame> frames, std::span<const FrameLandmarks> landmarks) {
  std::vector<Landmarks68> points;
  for (const FrameLandmarks& l : landmarks) points.push_back(l.points);
  auto fit = fit_identity(*model_, std::span<const Landmarks68>(points), camera_, config_.identity);
  if (!fit) return fit.error();
  // A face that is not neutral is fitted all the same (its expression goes into the identity, and every
  // later frame is read relative to it), so the user is told. The fitted identity cannot say it (it has
  // absorbed the expression); the generic face's expression on the same landmarks does.
  auto generic = FrameSolver::create(*model_, UserFace{model_->neutral, model_->units}, camera_, config_.solver);
  if (!generic) return generic.error();
  NeutralCheck check;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    auto shown = generic->solve(&points[i], nullptr, generic->start_state(fit->poses[i]));
    if (!shown) return shown.error();
    // Only units an identity cannot pass for: a narrow or full mouth reads as pucker or funnel on the
    // generic face, a high brow as raised (GRID's speakers show pucker 0.34-0.38 on their neutral first
    // frames), but no face is born with its jaw open, smiling or with its eyes shut.
    for (Unit u : {Unit::jawOpen, Unit::mouthSmile_L, Unit::mouthSmile_R, Unit::eyeBlink_L, Unit::eyeBlink_R}) {
      const double b = shown->coefficients[Eigen::Index(u)];
      if (b > check.largest) {
        check.largest = b;
        check.unit = std::string(name(u));
        check.time_s = frames[i].time_s;
      }
    }
  }
  check.neutral = check.largest <= config_.neutral_tolerance;
  if (!check.neutral)
    log::warn("track: the face at {:.3f} s, taken as neutral for the identity fit, shows {} {:.2f}: later "
              "frames are read relative to it (start the video on a neutral face, or name neutral frames)",
              check.time_s, check.unit, check.largest);
  neutral_check_ = check;
  auto transfer = DeformationTransfer::create(*model_, fit->neutral);
  if (!transfer) return transfer.error();
  auto units = transfer->transfer_units();
  if (!units) return units.error();
  auto solver = FrameSolver::create(*model_, UserFace{fit->neutral, std::move(*units)}, camera_, config_.solver);
  if (!solver) return solver.error();
  solver_.emplace(std::move(*solver));
  state_ = solver_->start_state(fit->pose);
  if (config_.eyes_from_pupils) {
    auto open = locate_pupils(frames.front(), landmarks.front(), config_.pupils);
    if (!open) return open.error();
    open_eyes_ = *open;
  }
  log::info("track: identity fitted on {} frame(s) from {:.3f} s ({:.2f} px rms)", frames.size(),
            frames.front().time_s, fit->rms_px);
  return {};
}

Result<void> Tracker::fit_neutral(std::span<const VideoFrame> frames) {
  if (!detector_) return Error{ErrorCode::invalid_argument, "audio mode fits no face", "Tracker"};
  if (solver_) return Error{ErrorCode::invalid_argument, "the face is already fitted", "Tracker"};
  if (frames.empty()) return Error{ErrorCode::invalid_argument, "no neutral frames", "Tracker"};
  std::vector<FrameLandmarks> found;
  for (const VideoFrame& f : frames) {
    if (f.width != width_ || f.height != height_)
      return Error{ErrorCode::invalid_argument, "a neutral frame of another size than the track's", "Tracker"};
    auto landmarks = detector_->process(f);
    if (!landmarks) return landmarks.error();
    if (!landmarks->has_face())
      return Error{ErrorCode::invalid_data, "no face in the neutral frame at " + std::to_string(f.time_s) + " s",
                   "Tracker"};
    found.push_back(std::move(*landmarks));
  }
  detector_->reset();  // the track acquires its own first frame
  return start_from_neutral(frames, found);
}

// The eye-look units move only the eyeballs, which are not in the face model, so the solve cannot see
// gaze; the pupils can. The eye corners the gaze is measured from are the solved face's, projected (they
// sit closer to the truth than the detector's: tracker/face/README.md).
Result<FramePupils> Tracker::apply_eyes(const VideoFrame& frame, const FrameLandmarks& landmarks) {
  auto pupils = locate_pupils(frame, landmarks, config_.pupils);
  if (!pupils) return pupils.error();
  auto corners = solver_->project_landmarks(state_);
  if (!corners) return corners.error();
  auto gaze = estimate_gaze(*corners, *pupils, state_.pose, gaze_ ? &*gaze_ : nullptr, config_.gaze);
  if (!gaze) return gaze.error();
  if (auto set = set_gaze_units(*gaze, state_.coefficients); !set) return set.error();
  gaze_ = *gaze;
  if (open_eyes_) {
    for (auto [side, unit] : {std::pair{EyeSide::left, Unit::eyeBlink_L}, std::pair{EyeSide::right, Unit::eyeBlink_R}}) {
      double& blink = state_.coefficients[Eigen::Index(unit)];
      blink = std::max(blink, double(eye_blink((*pupils)[side], (*open_eyes_)[side], config_.pupils)));
    }
  }
  return *pupils;
}

Result<TrackedFrame> Tracker::track(const VideoFrame& frame, const PhonemeTarget* phoneme_target) {
  if (frame.width != width_ || frame.height != height_)
    return Error{ErrorCode::invalid_argument,
                 "a " + std::to_string(frame.width) + "x" + std::to_string(frame.height) + " frame in a " +
                     std::to_string(width_) + "x" + std::to_string(height_) + " track",
                 "Tracker"};
  TrackedFrame out;
  out.time_s = frame.time_s;
  if (detector_) {
    auto landmarks = detector_->process(frame);
    if (!landmarks) return landmarks.error();
    out.landmarks = std::move(*landmarks);
  }
  out.landmarks.time_s = frame.time_s;
  const bool has_face = out.landmarks.has_face();
  // The first frame with a face is taken as neutral: the user's identity and blendshapes.
  if (has_face && !solver_)
    if (auto started = start_from_neutral(std::span<const VideoFrame>(&frame, 1),
                                          std::span<const FrameLandmarks>(&out.landmarks, 1));
        !started)
      return started.error();
  // Without a face (or in audio mode) the speech alone moves the face; with neither the state is held.
  if (solver_ && (has_face || phoneme_target)) {
    // The line's final rest weighs like a closure only where the speech alone moves the face (the
    // animation stage's rule); with a face, what the mouth does after a line is the video's to say.
    const double closure =
        !phoneme_target ? 0.0 : has_face ? phoneme_target->closure : std::max(phoneme_target->closure, phoneme_target->rest);
    auto solved = solver_->solve(has_face ? &out.landmarks.points : nullptr,
                                 phoneme_target ? &phoneme_target->units : nullptr, state_, closure);
    if (!solved) return solved.error();
    state_ = std::move(*solved);
    if (has_face && config_.eyes_from_pupils) {
      auto pupils = apply_eyes(frame, out.landmarks);
      if (!pupils) return pupils.error();
      out.pupils = *pupils;
    }
    out.used_phonemes = phoneme_target != nullptr;
  }
  if (solver_) {
    out.face = to_face_state(state_, frame.time_s, frames_);
    out.solved = state_;
  }
  ++frames_;
  return out;
}

}  // namespace persona::face
