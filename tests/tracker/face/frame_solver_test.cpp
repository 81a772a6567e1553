// The per-frame solve (paper section 4.3) on synthetic frames: the generic face with known coefficients
// in a known pose, its landmarks projected with the contour update for that view. Video mode recovers
// the expression; a sequence is followed frame to frame; audio mode is the weighted mix in the box; in
// joint mode the phoneme term decides what the landmarks cannot see.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <numbers>
#include <random>

#include "persona/core/blendshapes.h"
#include "persona/tracker/frame_solver.h"
#include "generated_model.h"

namespace persona::face {
namespace {

Eigen::Index unit(std::string_view name) {
  const auto names = unit_names();
  const auto it = std::find(names.begin(), names.end(), name);
  EXPECT_NE(it, names.end()) << name;
  return Eigen::Index(it - names.begin());
}

const PinholeCamera kCamera = PinholeCamera::for_frame(640, 480);

FrameSolverConfig synthetic() {
  FrameSolverConfig c;
  c.landmark_error = kSyntheticLandmarkError;
  return c;
}

FrameSolver make_solver(const FrameSolverConfig& config = synthetic()) {
  auto s = FrameSolver::create(model(), UserFace{model().neutral, model().units}, kCamera, config);
  EXPECT_TRUE(s.ok()) << s.error().describe();
  return std::move(s.value());
}

Landmarks68 landmarks_of(const Eigen::VectorXd& b, const RigidPose& pose) {
  const Eigen::VectorXf shape = model().neutral + model().units * b.cast<float>();
  return project_vertices(shape, landmark_vertices_for_pose(model(), shape, pose, kCamera), pose, kCamera);
}

// Mean vertex distance over the face region (the vertices some unit moves), millimetres, in the model frame.
double face_error_mm(const Eigen::VectorXd& b, const Eigen::VectorXd& truth) {
  const Eigen::VectorXf d = model().units * (b - truth).cast<float>();
  double sum = 0;
  int n = 0;
  for (Eigen::Index v = 0; v < d.size() / 3; ++v) {
    if (model().units.middleRows(3 * v, 3).cwiseAbs().maxCoeff() == 0.0f) continue;
    sum += double(d.segment<3>(3 * v).norm());
    ++n;
  }
  return 1000.0 * sum / n;
}

double rotation_error_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180.0 / std::numbers::pi;
}

Eigen::VectorXd expression(double t) {
  Eigen::VectorXd b = Eigen::VectorXd::Zero(46);
  b[unit("jawOpen")] = 0.35 + 0.3 * std::sin(t);
  b[unit("mouthSmile_L")] = b[unit("mouthSmile_R")] = 0.4 + 0.3 * std::cos(0.7 * t);
  b[unit("browInnerUp")] = 0.5 + 0.4 * std::sin(1.3 * t);
  b[unit("eyeBlink_L")] = b[unit("eyeBlink_R")] = 0.3 + 0.3 * std::cos(2.1 * t);
  return b;
}

// One frame, video mode, from a neutral start 10 degrees off in yaw. Measured: 0.12 mm over the face
// region, rotation 0.05 degrees, the driven units within 0.097 (landmarks cannot tell some units
// apart: the shape is what they fix), 24 rounds. Bounds: 0.3 mm, 0.5 degrees, 0.15.
TEST(FrameSolver, VideoModeRecoversTheExpression) {
  const RigidPose truth_pose = RigidPose::from_angles(20, 10, 0, Eigen::Vector3d(0.01, -0.01, 0.55));
  const Eigen::VectorXd truth = expression(0.8);
  const Landmarks68 lm = landmarks_of(truth, truth_pose);
  const FrameSolver solver = make_solver();
  const FrameState start = solver.start_state(RigidPose::from_angles(10, 5, 0, Eigen::Vector3d(0, 0, 0.6)));
  auto s = solver.solve(&lm, nullptr, start);
  ASSERT_TRUE(s.ok()) << s.error().describe();
  const double mm = face_error_mm(s->coefficients, truth), rot = rotation_error_deg(s->pose.rotation, truth_pose.rotation);
  double worst = 0;
  for (const char* name : {"jawOpen", "mouthSmile_L", "mouthSmile_R", "browInnerUp", "eyeBlink_L", "eyeBlink_R"}) {
    std::printf("%s %.3f (truth %.3f)  ", name, s->coefficients[unit(name)], truth[unit(name)]);
    worst = std::max(worst, std::abs(s->coefficients[unit(name)] - truth[unit(name)]));
  }
  std::printf("\nvideo mode: face error %.3f mm, rotation error %.3f deg, %.3f px rms, worst driven unit off by %.3f; "
              "%d rounds\n", mm, rot, s->rms_px, worst, s->rounds);
  EXPECT_LT(mm, 0.3);
  EXPECT_LT(rot, 0.5);
  EXPECT_LT(worst, 0.15);
}

// 25 frames of changing expression and a turning head, each solved from the last (the paper's warm
// start and smooth term). Measured: mean face error 0.049 mm, worst 0.23 mm, 17 rounds a frame
// (8.6-10 ms on two busy cores). Bounds: mean 0.15 mm, worst 0.5 mm.
TEST(FrameSolver, FollowsASequence) {
  const FrameSolver solver = make_solver();
  FrameState state = solver.start_state(RigidPose::from_angles(0, 0, 0, Eigen::Vector3d(0, 0, 0.55)));
  double sum = 0, worst = 0, ms_sum = 0;
  int rounds = 0;
  const int frames = 25;
  for (int i = 0; i < frames; ++i) {
    const double t = 0.25 * i;
    const RigidPose pose = RigidPose::from_angles(20 * std::sin(0.5 * t), 8 * std::sin(0.3 * t), 0,
                                                  Eigen::Vector3d(0.01 * std::sin(t), 0.0, 0.55));
    const Eigen::VectorXd truth = expression(t);
    const Landmarks68 lm = landmarks_of(truth, pose);
    const auto t0 = std::chrono::steady_clock::now();
    auto s = solver.solve(&lm, nullptr, state);
    ms_sum += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_TRUE(s.ok()) << s.error().describe();
    state = *s;
    rounds += state.rounds;
    const double mm = face_error_mm(state.coefficients, truth);
    sum += mm;
    worst = std::max(worst, mm);
  }
  std::printf("sequence of %d frames: face error mean %.3f mm, worst %.3f mm; %.1f rounds and %.2f ms per frame\n",
              frames, sum / frames, worst, double(rounds) / frames, ms_sum / frames);
  EXPECT_LT(sum / frames, 0.15);
  EXPECT_LT(worst, 0.5);
}

// Without landmarks: per coefficient the minimiser of w_p (b - t)^2 + w_s (b - b_prev)^2 in [0, 1].
TEST(FrameSolver, AudioModeMixesTargetAndPrevious) {
  const FrameSolver solver = make_solver();
  FrameState previous = solver.start_state(RigidPose{});
  previous.coefficients.setConstant(0.2);
  Eigen::VectorXd target = Eigen::VectorXd::Constant(46, 0.7);
  target[0] = 1.9;  // out of the box: clamped
  auto s = solver.solve(nullptr, &target, previous);
  ASSERT_TRUE(s.ok()) << s.error().describe();
  EXPECT_NEAR(s->coefficients[1], (15 * 0.7 + 10 * 0.2) / 25, 1e-12);
  EXPECT_EQ(s->coefficients[0], 1.0);
  EXPECT_TRUE(s->pose.rotation.isApprox(previous.pose.rotation));
}

// A closure phone weighs the phoneme term closure_weight (10) times more, as in animate(): at closure 1
// the mix is (150 t + 10 b_prev) / 160.
TEST(FrameSolver, AudioModeReachesAClosure) {
  const FrameSolver solver = make_solver();
  FrameState previous = solver.start_state(RigidPose{});
  previous.coefficients.setConstant(0.2);
  const Eigen::VectorXd target = Eigen::VectorXd::Constant(46, 0.7);
  auto s = solver.solve(nullptr, &target, previous, 1.0);
  ASSERT_TRUE(s.ok()) << s.error().describe();
  EXPECT_NEAR(s->coefficients[1], (150 * 0.7 + 10 * 0.2) / 160, 1e-12);
  EXPECT_EQ(solver.solve(nullptr, &target, previous, 1.5).error().code, ErrorCode::invalid_argument);
  FrameSolverConfig weak;
  weak.closure_weight = 0.5;
  EXPECT_EQ(FrameSolver::create(model(), UserFace{model().neutral, model().units}, kCamera, weak).error().code,
            ErrorCode::invalid_argument);
}

// Joint mode: what the landmarks see follows them; what they cannot see (gaze moves only the eyeballs,
// which are not in the model) comes from the phoneme term and the previous frame. Measured: eyeIn_L
// 0.480 (15 * 0.8 / 25); jawOpen 0.428 with the audio saying 0.739 (video alone 0.418, truth 0.439).
TEST(FrameSolver, JointModeFillsWhatTheLandmarksCannotSee) {
  const RigidPose pose = RigidPose::from_angles(5, 0, 0, Eigen::Vector3d(0, 0, 0.55));
  const Eigen::VectorXd truth = expression(0.3);
  const Landmarks68 lm = landmarks_of(truth, pose);
  Eigen::VectorXd target = truth;
  target[unit("eyeIn_L")] = 0.8;
  target[unit("jawOpen")] = std::min(1.0, truth[unit("jawOpen")] + 0.3);  // the audio disagrees about the jaw
  const FrameSolver solver = make_solver();
  const FrameState start = solver.start_state(pose);
  auto joint = solver.solve(&lm, &target, start);
  auto video = solver.solve(&lm, nullptr, start);
  ASSERT_TRUE(joint.ok() && video.ok());
  std::printf("joint: eyeIn_L %.3f (video %.3f, audio 0.8), jawOpen %.3f (video %.3f, truth %.3f, audio %.3f)\n",
              joint->coefficients[unit("eyeIn_L")], video->coefficients[unit("eyeIn_L")],
              joint->coefficients[unit("jawOpen")], video->coefficients[unit("jawOpen")], truth[unit("jawOpen")],
              target[unit("jawOpen")]);
  EXPECT_NEAR(joint->coefficients[unit("eyeIn_L")], 15.0 * 0.8 / 25.0, 1e-6);
  EXPECT_NEAR(video->coefficients[unit("eyeIn_L")], 0.0, 1e-6);
  EXPECT_NEAR(joint->coefficients[unit("jawOpen")], truth[unit("jawOpen")], 0.05);  // landmarks outweigh it
  EXPECT_GE(joint->coefficients[unit("jawOpen")], video->coefficients[unit("jawOpen")] - 1e-9);
}

// E_landmark counts in the detector's expected error, a share of the face's size in the image, so the
// same face seen twice as large (twice the focal length, on a frame twice the size) with its landmark
// noise twice as large gives the same solve: the paper's weights do not depend on the resolution.
TEST(FrameSolver, TheWeightsDoNotDependOnTheFaceSize) {
  const RigidPose pose = RigidPose::from_angles(10, 5, 0, Eigen::Vector3d(0, 0, 0.55));
  const Eigen::VectorXd truth = expression(0.4);
  Landmarks68 small = landmarks_of(truth, pose);
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 1.5f);
  for (glm::vec2& p : small) p += glm::vec2(noise(rng), noise(rng));
  Landmarks68 large = small;
  for (glm::vec2& p : large) p *= 2.0f;
  PinholeCamera large_camera = kCamera;
  large_camera.focal_px *= 2;
  large_camera.cx *= 2;
  large_camera.cy *= 2;
  FrameSolverConfig config;  // dlib's landmark error: the phoneme and smooth terms count
  auto small_solver = FrameSolver::create(model(), UserFace{model().neutral, model().units}, kCamera, config);
  auto large_solver = FrameSolver::create(model(), UserFace{model().neutral, model().units}, large_camera, config);
  ASSERT_TRUE(small_solver.ok() && large_solver.ok());
  Eigen::VectorXd target = truth;
  target[unit("jawOpen")] += 0.3;
  auto a = small_solver->solve(&small, &target, small_solver->start_state(pose));
  auto b = large_solver->solve(&large, &target, large_solver->start_state(pose));
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_LT((a->coefficients - b->coefficients).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT(rotation_error_deg(a->pose.rotation, b->pose.rotation), 1e-4);
  EXPECT_NEAR(2.0 * a->rms_px, b->rms_px, 1e-6 * b->rms_px);
  // And the phoneme term does pull: the jaw lies between what the landmarks and the audio say.
  auto video = small_solver->solve(&small, nullptr, small_solver->start_state(pose));
  ASSERT_TRUE(video.ok());
  EXPECT_GT(a->coefficients[unit("jawOpen")], video->coefficients[unit("jawOpen")] + 0.01);
}

// FaceState's camera frame (x right, y up, z toward the viewer): facing the camera is the identity, a
// turn to the subject's left is a positive rotation about y, the head in front of the camera is at -z.
TEST(FrameSolver, FaceStateFrame) {
  FrameState state;
  state.pose = RigidPose::from_angles(0, 0, 0, Eigen::Vector3d(0.01, 0.02, 0.5));
  state.coefficients[3] = 0.25;
  FaceState f = to_face_state(state, 1.5, 7);
  EXPECT_EQ(f.time_s, 1.5);
  EXPECT_EQ(f.frame, 7u);
  EXPECT_EQ(f.units[3], 0.25f);
  EXPECT_TRUE(f.has_pose);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(f.pose.rotation[std::size_t(i)], 0.0f, 1e-6f);
  EXPECT_NEAR(f.pose.rotation[3], 1.0f, 1e-6f);
  EXPECT_NEAR(f.pose.translation[0], 0.01f, 1e-6f);
  EXPECT_NEAR(f.pose.translation[1], -0.02f, 1e-6f);
  EXPECT_NEAR(f.pose.translation[2], -0.5f, 1e-6f);
  state.pose = RigidPose::from_angles(30, 0, 0, Eigen::Vector3d(0, 0, 0.5));
  f = to_face_state(state, 0, 0);
  const float s = f.pose.rotation[3] < 0 ? -1.0f : 1.0f;  // q and -q are the same rotation
  EXPECT_NEAR(s * f.pose.rotation[1], float(std::sin(15.0 * std::numbers::pi / 180.0)), 1e-6f);
  EXPECT_NEAR(s * f.pose.rotation[3], float(std::cos(15.0 * std::numbers::pi / 180.0)), 1e-6f);
}

TEST(FrameSolver, BadInputIsAnError) {
  EXPECT_EQ(FrameSolver::create(model(), UserFace{Eigen::VectorXf::Zero(3), model().units}, kCamera).error().code,
            ErrorCode::invalid_argument);
  PinholeCamera no_focal = kCamera;
  no_focal.focal_px = 0;
  EXPECT_EQ(FrameSolver::create(model(), UserFace{model().neutral, model().units}, no_focal).error().code,
            ErrorCode::invalid_argument);
  FrameSolverConfig no_error;
  no_error.landmark_error = 0;
  EXPECT_EQ(FrameSolver::create(model(), UserFace{model().neutral, model().units}, kCamera, no_error).error().code,
            ErrorCode::invalid_argument);
  FrameSolverConfig negative_prior;
  negative_prior.sparsity_weight = -1;
  EXPECT_EQ(FrameSolver::create(model(), UserFace{model().neutral, model().units}, kCamera, negative_prior).error().code,
            ErrorCode::invalid_argument);
  const FrameSolver solver = make_solver();
  const FrameState start = solver.start_state(RigidPose{});
  EXPECT_EQ(solver.solve(nullptr, nullptr, start).error().code, ErrorCode::invalid_argument);
  Eigen::VectorXd short_target = Eigen::VectorXd::Zero(5);
  EXPECT_EQ(solver.solve(nullptr, &short_target, start).error().code, ErrorCode::invalid_argument);
  Landmarks68 nan{};
  nan[0].x = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(solver.solve(&nan, nullptr, start).error().code, ErrorCode::invalid_argument);
}

}  // namespace
}  // namespace persona::face
