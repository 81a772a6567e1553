// The video path end to end on engine renders (lavapipe, validation on): the reference head driven with
// known unit coefficients (through units_to_arkit, which makes the avatar show exactly B0 + sum b_i B_i)
// and turned by the camera; dlib landmarks on every frame; the identity fit on the first (neutral)
// frame, deformation transfer onto it, and the per-frame solve in video mode. Judged by the expression
// the solve recovers: the per-vertex difference of its displacement field from the truth's, in mm over
// the face region, against the error of showing no expression at all. The dlib model and a Vulkan
// device are required: their absence fails.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <cmath>
#include <cstdio>
#include <numbers>

#include <nlohmann/json.hpp>

#include "persona/core/blendshapes.h"
#include "persona/engine/engine.h"
#include "persona/engine/gltf_loader.h"
#include "persona/engine/retarget.h"
#include "persona/tracker/animation.h"
#include "persona/tracker/audio.h"
#include "persona/tracker/frame_solver.h"
#include "persona/tracker/landmarks.h"
#include "persona/tracker/phoneme_map.h"
#include "persona/tracker/synth.h"
#include "persona/tracker/tracker.h"
#include "persona/core/log.h"
#include "support/reference_head_scene.h"
#include "support/test_env.h"

namespace persona::face {
namespace {

// The face model beside the rendered head (tests/support/reference_head_scene.h).
struct Scene {
  FaceModel model;
  std::string error;
};

Scene& scene() {
  static Scene s = [] {
    Scene x;
    auto m = load_face_model(std::string(PERSONA_ASSETS_BUILD_DIR) + "/face_model.bin");
    if (!m) {
      x.error = m.error().describe();
      return x;
    }
    x.model = std::move(*m);
    x.error = test::reference_head_scene().error;
    return x;
  }();
  return s;
}

// A render of the head showing `b`, seen from (yaw, pitch), as a host frame; the camera it used.
VideoFrame render(const Eigen::VectorXd& b, float yaw, float pitch, double time_s, PinholeCamera& camera) {
  std::array<float, kNumUnits> units{};
  for (std::size_t i = 0; i < kNumUnits; ++i) units[i] = float(b[Eigen::Index(i)]);
  const std::array<float, kNumArkit> arkit = units_to_arkit(units);
  std::map<std::string, float> weights;
  for (std::size_t i = 0; i < kNumArkit; ++i) weights[std::string(arkit_names()[i])] = arkit[i];
  AvatarPose pose;
  const RenderedImage image = test::render_reference_head(pose, weights, yaw, pitch);
  if (image.rgba8.empty()) return {};
  // The render's own intrinsics: a symmetric frustum, so the focal length is P[1][1] * h / 2.
  camera.focal_px = std::abs(double(image.projection[1][1])) * 0.5 * double(image.height);
  camera.cx = 0.5 * double(image.width);
  camera.cy = 0.5 * double(image.height);
  auto frame = frame_from_host({image.rgba8.data(), image.rgba8.size(), int(image.width), int(image.height), 0,
                                PixelFormat::rgba8}, time_s);
  EXPECT_TRUE(frame.ok());
  return frame.ok() ? std::move(*frame) : VideoFrame{};
}

Eigen::Index unit(std::string_view name) {
  const auto names = unit_names();
  return Eigen::Index(std::find(names.begin(), names.end(), name) - names.begin());
}

// Mean per-vertex distance between two displacement fields over the face region, millimetres.
double field_error_mm(const FaceModel& model, const Eigen::VectorXf& a, const Eigen::VectorXf& b) {
  double sum = 0;
  int n = 0;
  for (Eigen::Index v = 0; v < a.size() / 3; ++v) {
    if (model.units.middleRows(3 * v, 3).cwiseAbs().maxCoeff() == 0.0f) continue;
    sum += double((a.segment<3>(3 * v) - b.segment<3>(3 * v)).norm());
    ++n;
  }
  return 1000.0 * sum / n;
}

// Measured (landmark error face::kDlibLandmarkError): the identity fit leaves 2.8 px rms on the neutral
// render (its neutral 0.37 mm from the rendered mean head); over the 20 frames the recovered expression
// is 2.49 mm off on average (worst 5.0), against 3.44 mm for showing no expression: the landmark
// residual stays at 3-4.8 px, about dlib's own error on these renders, and jawOpen comes out at half its
// value (0.29 for 0.60). It is the landmarks, not the solve: video alone is weak here, which is what
// the joint mode is for. (With E_landmark in pixels^2 the mean was 3.36 mm.) Bounds: every frame has a
// face; mean error at most 2.86 mm (measured plus 15%) and no worse than showing no expression.
TEST(ClosedLoopVideo, RecoversTheExpressionFromRenders) {
  Scene& s = scene();
  ASSERT_TRUE(s.error.empty()) << s.error;
  ASSERT_TRUE(test::installed(PERSONA_DLIB_LANDMARK_MODEL, "libdlib-data"));
  auto detector = make_dlib_landmark_detector();
  ASSERT_TRUE(detector.ok()) << detector.error().describe();

  // Frame 0: neutral, nearly frontal: the identity fit.
  PinholeCamera camera;
  const VideoFrame first = render(Eigen::VectorXd::Zero(46), 5, 0, 0.0, camera);
  auto lm0 = (*detector)->process(first);
  ASSERT_TRUE(lm0.ok() && lm0->has_face());
  auto fit = fit_identity(s.model, lm0->points, camera);
  ASSERT_TRUE(fit.ok()) << fit.error().describe();
  auto transfer = DeformationTransfer::create(s.model, fit->neutral);
  ASSERT_TRUE(transfer.ok()) << transfer.error().describe();
  auto units = transfer->transfer_units();
  ASSERT_TRUE(units.ok()) << units.error().describe();
  auto solver = FrameSolver::create(s.model, UserFace{fit->neutral, *units}, camera);
  ASSERT_TRUE(solver.ok()) << solver.error().describe();
  FrameState state = solver->start_state(fit->pose);
  std::printf("identity fit on the neutral render: %.2f px rms; the fitted neutral %.2f mm from the rendered (mean) "
              "head\n", fit->rms_px, field_error_mm(s.model, fit->neutral, s.model.neutral));

  const int frames = 20;
  double sum = 0, sum_none = 0, worst = 0;
  const double two_pi = 2.0 * std::numbers::pi;
  for (int i = 1; i <= frames; ++i) {
    Eigen::VectorXd truth = Eigen::VectorXd::Zero(46);
    truth[unit("jawOpen")] = 0.3 * (1.0 - std::cos(two_pi * i / 10.0));
    truth[unit("mouthSmile_L")] = truth[unit("mouthSmile_R")] = 0.35 * (1.0 - std::cos(two_pi * i / 14.0));
    truth[unit("browInnerUp")] = 0.4 * (1.0 - std::cos(two_pi * i / 8.0));
    truth[unit("lipsPucker")] = i > 12 ? 0.6 : 0.0;
    const float yaw = float(15.0 * std::sin(two_pi * i / 20.0)), pitch = float(6.0 * std::sin(two_pi * i / 13.0));
    const VideoFrame frame = render(truth, yaw, pitch, i / 25.0, camera);
    auto lm = (*detector)->process(frame);
    ASSERT_TRUE(lm.ok() && lm->has_face()) << "frame " << i;
    auto solved = solver->solve(&lm->points, nullptr, state);
    ASSERT_TRUE(solved.ok()) << solved.error().describe();
    state = *solved;
    const Eigen::VectorXf recovered = *units * state.coefficients.cast<float>();
    const Eigen::VectorXf shown = s.model.units * truth.cast<float>();
    const double e = field_error_mm(s.model, recovered, shown);
    const double none = field_error_mm(s.model, Eigen::VectorXf::Zero(shown.size()), shown);
    sum += e;
    sum_none += none;
    worst = std::max(worst, e);
    std::printf("frame %2d yaw %5.1f pitch %5.1f: expression error %.3f mm (no expression: %.3f mm), jawOpen %.2f "
                "(truth %.2f), %.2f px rms, %d rounds\n", i, double(yaw), double(pitch), e, none,
                state.coefficients[unit("jawOpen")], truth[unit("jawOpen")], state.rms_px, state.rounds);
  }
  std::printf("video mode on %d renders: expression error mean %.3f mm, worst %.3f mm (no expression: %.3f mm)\n",
              frames, sum / frames, worst, sum_none / frames);
  EXPECT_LT(sum / frames, 2.86);
  EXPECT_LT(sum, sum_none);
}

// The audio path's coefficients plus brow, blink and smile motion the speech does not explain.
Eigen::VectorXd with_independent_motion(const Eigen::VectorXd& from_audio, double t) {
  const double two_pi = 2.0 * std::numbers::pi;
  Eigen::VectorXd truth = from_audio;
  truth[unit("browInnerUp")] += 0.5 * (1.0 - std::cos(two_pi * t / 1.2));
  truth[unit("browOuterUp_L")] += 0.3 * (1.0 - std::cos(two_pi * t / 0.8));
  truth[unit("browOuterUp_R")] += 0.3 * (1.0 - std::cos(two_pi * t / 0.8));
  truth[unit("mouthSmile_L")] += 0.35 * (1.0 - std::cos(two_pi * t / 1.6));
  truth[unit("mouthSmile_R")] += 0.35 * (1.0 - std::cos(two_pi * t / 1.6));
  if (std::fmod(t, 0.9) < 0.12) truth[unit("eyeBlink_L")] = truth[unit("eyeBlink_R")] = 1.0;
  return truth.cwiseMax(0.0).cwiseMin(1.0);
}

// The paper's comparison in miniature: the head driven by the audio path's coefficients for a flite
// utterance plus independent brow, blink and smile motion (so that the audio alone cannot be exact),
// turned by the camera; audio-only (the audio path's output), video-only and joint (landmarks plus the
// phoneme term M p^t at each frame's time) judged by the expression error. Measured over 43 frames:
// audio 0.53 mm, video 2.06 mm, joint 1.22 mm (0.59 of video's); jawOpen off by 0.110 (video) and
// 0.076 (joint). Audio wins here because the truth is mostly its own output, and video is weak on
// these renders (ClosedLoopVideo). Bounds: every frame has a face; each mean within 15% of its
// measured figure; joint at most 0.8 of video (issue 9's goal). Video with the sparsity prior
// (FrameSolverConfig::sparsity_weight 3, off by default) measured 1.44 mm, 0.70 of video without it:
// bound 0.8.
TEST(ClosedLoopJoint, AudioVideoAndJointOnAFliteUtterance) {
  Scene& s = scene();
  ASSERT_TRUE(s.error.empty()) << s.error;
  ASSERT_TRUE(test::installed(PERSONA_DLIB_LANDMARK_MODEL, "libdlib-data"));
  auto detector = make_dlib_landmark_detector();
  ASSERT_TRUE(detector.ok()) << detector.error().describe();
  auto utterance = synth::synthesize("Bob made a map of the moon.", "slt");
  ASSERT_TRUE(utterance.ok()) << utterance.error().describe();
  Alignment alignment;
  alignment.phones = utterance->phones;
  auto map = animation::load_phoneme_map(std::string(PERSONA_ASSETS_DIR) + "/phoneme_map/phone_to_units.json");
  ASSERT_TRUE(map.ok()) << map.error().describe();
  animation::AnimationConfig config;
  config.fps = 25.0;
  auto audio = animation::animate(alignment, *map, config, utterance->duration());
  ASSERT_TRUE(audio.ok()) << audio.error().describe();
  auto coarticulator = animation::Coarticulator::create(alignment, config.coarticulation);
  ASSERT_TRUE(coarticulator.ok());

  PinholeCamera camera;
  const VideoFrame neutral = render(Eigen::VectorXd::Zero(46), 0, 0, -0.04, camera);
  auto lm0 = (*detector)->process(neutral);
  ASSERT_TRUE(lm0.ok() && lm0->has_face());
  auto fit = fit_identity(s.model, lm0->points, camera);
  ASSERT_TRUE(fit.ok()) << fit.error().describe();
  auto transfer = DeformationTransfer::create(s.model, fit->neutral);
  ASSERT_TRUE(transfer.ok());
  auto units = transfer->transfer_units();
  ASSERT_TRUE(units.ok());
  auto solver = FrameSolver::create(s.model, UserFace{fit->neutral, *units}, camera);
  FrameSolverConfig sparse;
  sparse.sparsity_weight = 3.0;
  auto with_prior = FrameSolver::create(s.model, UserFace{fit->neutral, *units}, camera, sparse);
  ASSERT_TRUE(solver.ok() && with_prior.ok());
  FrameState video_state = solver->start_state(fit->pose), joint_state = video_state, prior_state = video_state;

  const double two_pi = 2.0 * std::numbers::pi;
  double sum_audio = 0, sum_video = 0, sum_joint = 0, sum_prior = 0, sum_jaw_video = 0, sum_jaw_joint = 0;
  const std::size_t frames = audio->size();
  for (std::size_t i = 0; i < frames; ++i) {
    const double t = (*audio)[i].time_s;
    Eigen::VectorXd from_audio(46), truth(46);
    for (Eigen::Index u = 0; u < 46; ++u) from_audio[u] = (*audio)[i].units[std::size_t(u)];
    truth = with_independent_motion(from_audio, t);
    const float yaw = float(12.0 * std::sin(two_pi * t / 1.5)), pitch = float(5.0 * std::sin(two_pi * t / 1.1));
    const VideoFrame frame = render(truth, yaw, pitch, t, camera);
    auto lm = (*detector)->process(frame);
    ASSERT_TRUE(lm.ok() && lm->has_face()) << "frame " << i;
    const Eigen::VectorXd target = animation::phoneme_target(*map, coarticulator->weights(t)).head(46);
    auto video = solver->solve(&lm->points, nullptr, video_state);
    auto joint = solver->solve(&lm->points, &target, joint_state);
    auto prior = with_prior->solve(&lm->points, nullptr, prior_state);
    ASSERT_TRUE(video.ok() && joint.ok() && prior.ok());
    video_state = *video;
    joint_state = *joint;
    prior_state = *prior;
    const Eigen::VectorXf shown = s.model.units * truth.cast<float>();
    const double e_audio = field_error_mm(s.model, s.model.units * from_audio.cast<float>(), shown);
    const double e_video = field_error_mm(s.model, *units * video_state.coefficients.cast<float>(), shown);
    const double e_joint = field_error_mm(s.model, *units * joint_state.coefficients.cast<float>(), shown);
    sum_audio += e_audio;
    sum_video += e_video;
    sum_joint += e_joint;
    sum_prior += field_error_mm(s.model, *units * prior_state.coefficients.cast<float>(), shown);
    sum_jaw_video += std::abs(video_state.coefficients[unit("jawOpen")] - truth[unit("jawOpen")]);
    sum_jaw_joint += std::abs(joint_state.coefficients[unit("jawOpen")] - truth[unit("jawOpen")]);
  }
  const double n = double(frames);
  std::printf("\"%s\", %zu frames: expression error audio %.3f mm, video %.3f mm, joint %.3f mm; jawOpen off by "
              "%.3f (video), %.3f (joint); video with the sparsity prior %.3f mm\n", utterance->text.c_str(), frames,
              sum_audio / n, sum_video / n, sum_joint / n, sum_jaw_video / n, sum_jaw_joint / n, sum_prior / n);
  // Deterministic here (seeded speech, lavapipe): 15% above each measured mean.
  EXPECT_LT(sum_audio / n, 0.61);
  EXPECT_LT(sum_video / n, 2.37);
  EXPECT_LT(sum_joint / n, 1.40);
  EXPECT_LE(sum_joint, 0.8 * sum_video);
  EXPECT_LE(sum_prior, 0.8 * sum_video);
}

// A tracker with dlib's detector for frames rendered with `camera` (its field of view from the render's).
Result<Tracker> tracker_for(const VideoFrame& frame, const PinholeCamera& camera, TrackerConfig config = {}) {
  auto detector = make_dlib_landmark_detector();
  if (!detector) return detector.error();
  config.horizontal_fov_deg = 2.0 * std::atan(0.5 * frame.width / camera.focal_px) * 180.0 / std::numbers::pi;
  return Tracker::create(scene().model, std::move(*detector), frame.width, frame.height, config);
}

// The first face is taken as neutral. A first face that shows an expression is fitted all the same
// (the identity absorbs it), with a warning naming the unit the generic face needs most. Measured:
// neutral render: largest coefficient lipsLowerDown 0.109; jaw open 0.7 with a smile of 0.5: jawOpen 0.393
// (dlib reads the rendered jaw at about half).
// Bounds: the tolerance (0.3) lies between them.
TEST(Tracker, ANonNeutralFirstFaceIsFittedWithAWarning) {
  Scene& s = scene();
  ASSERT_TRUE(s.error.empty()) << s.error;
  ASSERT_TRUE(test::installed(PERSONA_DLIB_LANDMARK_MODEL, "libdlib-data"));
  auto first_face = [&](const Eigen::VectorXd& b, int& warnings) -> std::optional<NeutralCheck> {
    PinholeCamera camera;
    const VideoFrame frame = render(b, 8, 3, 0.0, camera);
    auto tracker = tracker_for(frame, camera);
    EXPECT_TRUE(tracker.ok()) << tracker.error().describe();
    if (!tracker) return std::nullopt;
    warnings = 0;
    set_log_sink([&](LogLevel level, std::string_view msg) {
      if (level == LogLevel::warn && msg.find("taken as neutral") != std::string_view::npos) ++warnings;
    });
    auto tracked = tracker->track(frame, nullptr);
    set_log_sink(nullptr);
    EXPECT_TRUE(tracked.ok()) << tracked.error().describe();
    EXPECT_TRUE(tracked.ok() && tracked->face.has_value()) << "the fit converges and the frame is solved";
    return tracker->neutral_check();
  };
  int warnings = 0;
  const auto neutral = first_face(Eigen::VectorXd::Zero(46), warnings);
  ASSERT_TRUE(neutral.has_value());
  std::printf("neutral first face: largest generic coefficient %s %.3f\n", neutral->unit.c_str(), neutral->largest);
  EXPECT_TRUE(neutral->neutral);
  EXPECT_EQ(warnings, 0);
  Eigen::VectorXd open = Eigen::VectorXd::Zero(46);
  open[unit("jawOpen")] = 0.7;
  open[unit("mouthSmile_L")] = open[unit("mouthSmile_R")] = 0.5;
  const auto expressive = first_face(open, warnings);
  ASSERT_TRUE(expressive.has_value());
  std::printf("open-mouthed first face: largest generic coefficient %s %.3f\n", expressive->unit.c_str(),
              expressive->largest);
  EXPECT_FALSE(expressive->neutral);
  EXPECT_EQ(warnings, 1);
}

// A video that starts on an expression: taken as neutral, the first frame's open jaw goes into the
// identity and later frames are read relative to it; named neutral frames (fit_neutral, here a neutral
// frame further on and a turned one) give the expression back. Measured: the first frame as neutral
// warns (jawOpen 0.48) and reads the later open jaw as 0.13; the named frames pass the check (0.09) and
// read it as 0.39 (dlib reads the rendered jaw at about 0.7 of its value). Bounds: the
// default warns and the named fit does not; the named fit reads the jaw at least 0.15 higher.
TEST(Tracker, NamedNeutralFramesBeatAnExpressiveStart) {
  Scene& s = scene();
  ASSERT_TRUE(s.error.empty()) << s.error;
  ASSERT_TRUE(test::installed(PERSONA_DLIB_LANDMARK_MODEL, "libdlib-data"));
  PinholeCamera camera;
  Eigen::VectorXd open = Eigen::VectorXd::Zero(46);
  open[unit("jawOpen")] = 0.6;
  const VideoFrame first = render(open, 4, 0, 0.0, camera);
  const std::array<VideoFrame, 2> neutral = {render(Eigen::VectorXd::Zero(46), 4, 0, 1.0, camera),
                                             render(Eigen::VectorXd::Zero(46), -12, 5, 1.5, camera)};
  const VideoFrame later = render(open, 6, 2, 2.0, camera);
  double jaw[2] = {0, 0};
  for (int named = 0; named < 2; ++named) {
    auto tracker = tracker_for(first, camera);
    ASSERT_TRUE(tracker.ok()) << tracker.error().describe();
    if (named) {
      auto fitted = tracker->fit_neutral(neutral);
      ASSERT_TRUE(fitted.ok()) << fitted.error().describe();
    }
    ASSERT_TRUE(tracker->track(first, nullptr).ok());
    auto tracked = tracker->track(later, nullptr);
    ASSERT_TRUE(tracked.ok() && tracked->face.has_value());
    jaw[named] = tracked->face->unit(Unit::jawOpen);
    ASSERT_TRUE(tracker->neutral_check().has_value());
    EXPECT_EQ(tracker->neutral_check()->neutral, named == 1);
    std::printf("%s: neutral check %s %.2f; jawOpen %.2f on the open frame (shown 0.6)\n",
                named ? "named neutral frames" : "first frame as neutral", tracker->neutral_check()->unit.c_str(),
                tracker->neutral_check()->largest, jaw[named]);
  }
  EXPECT_GT(jaw[1], jaw[0] + 0.15);
  auto audio_only = Tracker::create(s.model, nullptr, first.width, first.height);
  ASSERT_TRUE(audio_only.ok());
  EXPECT_EQ(audio_only->fit_neutral(neutral).error().code, ErrorCode::invalid_argument);
  auto dark = tracker_for(first, camera);
  ASSERT_TRUE(dark.ok());
  VideoFrame black = neutral[0];
  std::fill(black.rgb.begin(), black.rgb.end(), std::uint8_t(0));
  EXPECT_EQ(dark->fit_neutral(std::span<const VideoFrame>(&black, 1)).error().code, ErrorCode::invalid_data);
}

// Very dark frames (a light switched off, a lens covered): the tracker says whether it still finds the
// face, and a frame without one holds the last state rather than failing. A neutral lit frame starts the
// track; then a frame with the jaw open (0.5) at full brightness, 1/8, 1/32 of it and black. Measured:
// lit jawOpen 0.29; 1/8 tracked (confidence 0.98), jawOpen 0.35 (the smooth term still catching up on
// the repeated frame); 1/32 and black have no face and hold the state. Bounds: black has no face; a
// frame with a face has a confidence; at 1/8 the jaw within 0.1 of the lit reading; a frame without a
// face keeps the previous frame's coefficients exactly.
TEST(Tracker, VeryDarkFramesHoldTheFaceOrSayThereIsNone) {
  Scene& s = scene();
  ASSERT_TRUE(s.error.empty()) << s.error;
  ASSERT_TRUE(test::installed(PERSONA_DLIB_LANDMARK_MODEL, "libdlib-data"));
  PinholeCamera camera;
  const VideoFrame neutral = render(Eigen::VectorXd::Zero(46), 5, 0, 0.0, camera);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(46);
  b[unit("jawOpen")] = 0.5;
  const VideoFrame lit = render(b, 5, 0, 0.04, camera);
  auto tracker = tracker_for(lit, camera);
  ASSERT_TRUE(tracker.ok()) << tracker.error().describe();
  ASSERT_TRUE(tracker->track(neutral, nullptr).ok());
  double lit_jaw = 0;
  Eigen::VectorXd previous;
  int step = 2;
  for (int divisor : {1, 8, 32, 0}) {
    VideoFrame dark = lit;
    dark.time_s = 0.04 * step++;
    for (std::uint8_t& v : dark.rgb) v = divisor ? std::uint8_t(v / divisor) : 0;
    auto tracked = tracker->track(dark, nullptr);
    ASSERT_TRUE(tracked.ok()) << tracked.error().describe();
    ASSERT_TRUE(tracked->face.has_value()) << "the state is held";
    const double jaw = tracked->face->unit(Unit::jawOpen);
    std::printf("brightness %s: %s, confidence %.2f, jawOpen %.2f (shown 0.5)\n",
                divisor ? ("1/" + std::to_string(divisor)).c_str() : "0", to_string(tracked->landmarks.mode),
                tracked->landmarks.confidence, jaw);
    if (divisor == 1) lit_jaw = jaw;
    if (divisor == 8) {
      EXPECT_TRUE(tracked->landmarks.has_face());
      EXPECT_NEAR(jaw, lit_jaw, 0.1);
    }
    if (divisor == 0) {
      EXPECT_FALSE(tracked->landmarks.has_face()) << "a black frame has no face";
      EXPECT_EQ(tracked->landmarks.confidence, 0.0f);
    }
    if (tracked->landmarks.has_face()) {
      EXPECT_GT(tracked->landmarks.confidence, 0.0f);
    } else {
      ASSERT_TRUE(tracked->solved.has_value());
      EXPECT_EQ(tracked->solved->coefficients, previous) << "the state is held";
    }
    previous = tracked->solved->coefficients;
  }
}

// The tracker's eyes come from the pupils: a gaze to the subject's left and a blink, neither of which the
// 68 landmarks show (the eye-look units move only the eyeballs; dlib hardly closes its lid points).
// Measured: eyeOut_L 0.51, eyeIn_R 0.45 (the other directions 0.00), eyeBlink 1.00 on both eyes; without
// the pupils no gaze and eyeBlink 0.00. Bounds: the gaze reads the right way round on both eyes (out on
// the left eye, in on the right) by more than 0.2 and the other direction stays under 0.1; the blink
// above 0.8, and without the pupils under 0.2.
TEST(Tracker, GazeAndBlinksFromThePupils) {
  Scene& s = scene();
  ASSERT_TRUE(s.error.empty()) << s.error;
  ASSERT_TRUE(test::installed(PERSONA_DLIB_LANDMARK_MODEL, "libdlib-data"));
  PinholeCamera camera;
  const VideoFrame neutral = render(Eigen::VectorXd::Zero(46), 5, 0, 0.0, camera);
  Eigen::VectorXd look = Eigen::VectorXd::Zero(46);
  look[unit("eyeOut_L")] = look[unit("eyeIn_R")] = 0.6;
  const VideoFrame looking = render(look, 5, 0, 0.04, camera);
  Eigen::VectorXd shut = Eigen::VectorXd::Zero(46);
  shut[unit("eyeBlink_L")] = shut[unit("eyeBlink_R")] = 1.0;
  const VideoFrame blinking = render(shut, 5, 0, 0.08, camera);
  for (bool pupils : {true, false}) {
    TrackerConfig config;
    config.eyes_from_pupils = pupils;
    auto tracker = tracker_for(neutral, camera, config);
    ASSERT_TRUE(tracker.ok()) << tracker.error().describe();
    ASSERT_TRUE(tracker->track(neutral, nullptr).ok());
    auto seen = tracker->track(looking, nullptr);
    ASSERT_TRUE(seen.ok() && seen->face.has_value());
    auto closed = tracker->track(blinking, nullptr);
    ASSERT_TRUE(closed.ok() && closed->face.has_value());
    const FaceState& g = *seen->face;
    const FaceState& b = *closed->face;
    std::printf("%s pupils: eyeOut_L %.2f eyeIn_L %.2f eyeIn_R %.2f eyeOut_R %.2f (shown 0.6 out L, in R); "
                "eyeBlink %.2f %.2f (shown 1)\n", pupils ? "with" : "without", g.unit(Unit::eyeOut_L),
                g.unit(Unit::eyeIn_L), g.unit(Unit::eyeIn_R), g.unit(Unit::eyeOut_R), b.unit(Unit::eyeBlink_L),
                b.unit(Unit::eyeBlink_R));
    if (pupils) {
      EXPECT_TRUE(seen->pupils.has_value());
      EXPECT_GT(g.unit(Unit::eyeOut_L), 0.2f);
      EXPECT_GT(g.unit(Unit::eyeIn_R), 0.2f);
      EXPECT_LT(g.unit(Unit::eyeIn_L), 0.1f);
      EXPECT_LT(g.unit(Unit::eyeOut_R), 0.1f);
      EXPECT_GT(std::min(b.unit(Unit::eyeBlink_L), b.unit(Unit::eyeBlink_R)), 0.8f);
    } else {
      EXPECT_FALSE(seen->pupils.has_value());
      EXPECT_LT(std::max(b.unit(Unit::eyeBlink_L), b.unit(Unit::eyeBlink_R)), 0.2f);
    }
  }
}

// `persona track` on a folder of renders: a neutral start, then the jaw opening. Every frame has a face,
// its landmarks, pose and 46 coefficients, at its time; the jaw coefficient follows the jaw. Measured:
// jawOpen 0 on the neutral frames, then 0.07-0.49 for 0.2-0.7 shown (about 0.7 of it less 0.07: the
// under-estimate of the end-to-end test). Bounds: below 0.05 on the first frame, and rising by more than
// 0.15 from the fourth frame to the last.
TEST(TrackCli, TracksAFolderOfRenders) {
  Scene& s = scene();
  ASSERT_TRUE(s.error.empty()) << s.error;
  ASSERT_FALSE(std::string(PERSONA_CLI).empty()) << "the persona tool is not built";
  const test::TempDir tmp;
  const std::filesystem::path dir = tmp.path();
  std::filesystem::create_directories(dir / "frames");
  const int frames = 10;
  std::vector<double> jaw(frames);
  for (int i = 0; i < frames; ++i) {
    jaw[std::size_t(i)] = i < 3 ? 0.0 : 0.1 * (i - 2);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(46);
    b[unit("jawOpen")] = jaw[std::size_t(i)];
    PinholeCamera camera;
    const VideoFrame f = render(b, 0, 0, 0.0, camera);
    RenderedImage image;
    image.width = std::uint32_t(f.width);
    image.height = std::uint32_t(f.height);
    image.rgba8.resize(std::size_t(f.width) * std::size_t(f.height) * 4, 255);
    for (std::size_t p = 0; p < std::size_t(f.width) * std::size_t(f.height); ++p)
      for (std::size_t c = 0; c < 3; ++c) image.rgba8[4 * p + c] = f.rgb[3 * p + c];
    char name[32];
    std::snprintf(name, sizeof name, "frame_%03d.png", i);
    ASSERT_TRUE(write_png((dir / "frames" / name).string(), image).ok());
  }
  // The renders' camera: 30 degrees vertical at 4:3 is 39.2 degrees horizontal.
  const std::string json = (dir / "track.json").string();
  const std::string cmd = std::string("\"") + PERSONA_CLI + "\" --log-level warn track --video \"" +
                          (dir / "frames").string() + "\" --fps 25 --fov 39.2 --out \"" + json + "\"";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(json);
  ASSERT_TRUE(in.good());
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j.at("frames").size(), std::size_t(frames));
  EXPECT_EQ(j.at("mode"), "video");
  std::vector<double> solved;
  for (int i = 0; i < frames; ++i) {
    const auto& f = j["frames"][std::size_t(i)];
    EXPECT_NEAR(f.at("t").get<double>(), i / 25.0, 1e-9);
    EXPECT_GT(f.at("confidence").get<double>(), 0.5);
    EXPECT_EQ(f.at("landmarks").size(), 68u);
    EXPECT_EQ(f.at("coefficients").size(), 46u);
    EXPECT_EQ(f.at("rotation").size(), 4u);
    EXPECT_EQ(f.at("arkit").size(), kNumArkit);
    solved.push_back(f["coefficients"][std::size_t(unit("jawOpen"))].get<double>());
    std::printf("frame %d: jawOpen %.3f (shown %.2f), arkit jawOpen %.3f\n", i, solved.back(), jaw[std::size_t(i)],
                f["arkit"]["jawOpen"].get<double>());
  }
  EXPECT_LT(solved[0], 0.05);
  EXPECT_GT(solved[frames - 1], solved[3] + 0.15);

  // Named neutral frames (the first two, at 0 and 0.04 s) give the same kind of track; one past the
  // last frame is a usage error naming it.
  const std::string named = (dir / "named.json").string();
  ASSERT_EQ(std::system((cmd.substr(0, cmd.rfind("--out")) + "--neutral-at 0,0.04 --out \"" + named + "\"").c_str()), 0);
  std::ifstream named_in(named);
  const auto nj = nlohmann::json::parse(named_in);
  ASSERT_EQ(nj.at("frames").size(), std::size_t(frames));
  EXPECT_GT(nj["frames"][std::size_t(frames - 1)]["coefficients"][std::size_t(unit("jawOpen"))].get<double>(),
            solved[3] + 0.15);
  const int past = std::system((cmd.substr(0, cmd.rfind("--out")) + "--neutral-at 5 --out \"" + named + "\"").c_str());
  ASSERT_TRUE(WIFEXITED(past));
  EXPECT_EQ(WEXITSTATUS(past), 1);
}

// `persona track` with speech: the renders of ClosedLoopJoint's sequence as a folder of images and the
// utterance as a WAV file, in the three modes. Audio mode gives the audio path's own coefficients (what
// `persona animate` computes on the same speech); joint mode is closer to the shown coefficients than
// video mode. Measured (43 frames, mean over the 46 coefficients): video 0.249, joint 0.110; audio mode
// within 2e-8 of animate. Bounds: audio mode within 1e-5 of animate; joint at most 0.6 of video.
TEST(TrackCli, ModesWithSpeech) {
  Scene& s = scene();
  ASSERT_TRUE(s.error.empty()) << s.error;
  ASSERT_FALSE(std::string(PERSONA_CLI).empty()) << "the persona tool is not built";
  const test::TempDir tmp;
  const std::filesystem::path dir = tmp.path();
  std::filesystem::create_directories(dir / "frames");
  auto utterance = synth::synthesize("Bob made a map of the moon.", "slt");
  ASSERT_TRUE(utterance.ok());
  ASSERT_TRUE(save_wav(dir / "speech.wav", utterance->samples, utterance->sample_rate).ok());
  Alignment alignment;
  alignment.phones = utterance->phones;
  auto map = animation::load_phoneme_map(std::string(PERSONA_ASSETS_DIR) + "/phoneme_map/phone_to_units.json");
  ASSERT_TRUE(map.ok());
  animation::AnimationConfig config;
  config.fps = 25.0;
  auto audio = animation::animate(alignment, *map, config, utterance->duration());
  ASSERT_TRUE(audio.ok());
  std::vector<Eigen::VectorXd> truth;
  for (std::size_t i = 0; i < audio->size(); ++i) {
    Eigen::VectorXd from_audio(46);
    for (Eigen::Index u = 0; u < 46; ++u) from_audio[u] = (*audio)[i].units[std::size_t(u)];
    // The first frame neutral: the identity fit's.
    truth.push_back(i == 0 ? Eigen::VectorXd::Zero(46) : with_independent_motion(from_audio, (*audio)[i].time_s));
    PinholeCamera camera;
    const VideoFrame f = render(truth.back(), 0, 0, 0.0, camera);
    RenderedImage image;
    image.width = std::uint32_t(f.width);
    image.height = std::uint32_t(f.height);
    image.rgba8.resize(std::size_t(f.width) * std::size_t(f.height) * 4, 255);
    for (std::size_t p = 0; p < std::size_t(f.width) * std::size_t(f.height); ++p)
      for (std::size_t c = 0; c < 3; ++c) image.rgba8[4 * p + c] = f.rgb[3 * p + c];
    char name[32];
    std::snprintf(name, sizeof name, "frame_%03zu.png", i);
    ASSERT_TRUE(write_png((dir / "frames" / name).string(), image).ok());
  }
  auto track = [&](const std::string& mode) {
    const std::string json = (dir / (mode + ".json")).string();
    const std::string cmd = std::string("\"") + PERSONA_CLI + "\" --log-level warn track --video \"" +
                            (dir / "frames").string() + "\" --fps 25 --fov 39.2 --audio \"" +
                            (dir / "speech.wav").string() + "\" --text \"Bob made a map of the moon.\" --mode " + mode +
                            " --out \"" + json + "\"";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    std::ifstream in(json);
    return nlohmann::json::parse(in, nullptr, false);
  };
  const auto video = track("video"), joint = track("joint"), audio_mode = track("audio");
  // `persona animate` on the same speech: the same alignment, so the same coefficients as audio mode.
  const std::string animate_json = (dir / "animate.json").string();
  const std::string animate_cmd = std::string("\"") + PERSONA_CLI + "\" --log-level warn animate --audio \"" +
                                  (dir / "speech.wav").string() + "\" --text \"Bob made a map of the moon.\" --fps 25 --out \"" +
                                  animate_json + "\"";
  ASSERT_EQ(std::system(animate_cmd.c_str()), 0) << animate_cmd;
  std::ifstream animate_in(animate_json);
  const auto animated = nlohmann::json::parse(animate_in, nullptr, false);
  ASSERT_FALSE(video.is_discarded() || joint.is_discarded() || audio_mode.is_discarded() || animated.is_discarded());
  ASSERT_EQ(animated.at("frames").size(), audio_mode.at("frames").size());
  ASSERT_EQ(joint.at("frames").size(), truth.size());
  EXPECT_EQ(joint.at("mode"), "joint");
  double video_err = 0, joint_err = 0, audio_diff = 0;
  for (std::size_t i = 1; i < truth.size(); ++i)
    for (Eigen::Index u = 0; u < 46; ++u) {
      video_err += std::abs(video["frames"][i]["coefficients"][std::size_t(u)].get<double>() - truth[i][u]);
      joint_err += std::abs(joint["frames"][i]["coefficients"][std::size_t(u)].get<double>() - truth[i][u]);
      audio_diff = std::max(audio_diff, std::abs(audio_mode["frames"][i]["coefficients"][std::size_t(u)].get<double>() -
                                                 animated["frames"][i]["units"][std::size_t(u)].get<double>()));
    }
  const double n = double(truth.size() - 1) * 46.0;
  std::printf("track with speech, %zu frames: mean coefficient error video %.4f, joint %.4f; audio mode differs from "
              "animate by %.2e at most\n", truth.size(), video_err / n, joint_err / n, audio_diff);
  EXPECT_LT(audio_diff, 1e-5);
  EXPECT_LT(joint_err, 0.6 * video_err);
}

}  // namespace
}  // namespace persona::face
