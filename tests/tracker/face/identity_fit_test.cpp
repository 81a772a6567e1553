// The identity fit (paper section 4.2) on synthetic landmarks: a known identity that is not the model's
// mean, seen in a known pose through a known camera, projected with the contour update for that view.
// The error that matters is the fitted neutral's, per vertex in millimetres over the face region (the
// vertices some expression unit moves), against the truth.
#include <gtest/gtest.h>

#include <cstdio>
#include <ostream>
#include <random>

#include <Eigen/Geometry>

#include "persona/tracker/face.h"
#include "generated_model.h"

namespace persona::face {
namespace {

// The known identity: every coefficient drawn from its prior (seeded), so about one standard
// deviation per mode.
IdentityFitConfig synthetic() {
  IdentityFitConfig c;
  c.landmark_error = kSyntheticLandmarkError;
  return c;
}

Eigen::VectorXd true_alpha() {
  std::mt19937 rng(2024);
  std::normal_distribution<double> n01;
  Eigen::VectorXd a(model().identity.cols());
  for (Eigen::Index k = 0; k < a.size(); ++k) a[k] = n01(rng) * std::sqrt(double(model().identity_variance[k]));
  return a;
}

Eigen::VectorXf shape_of(const Eigen::VectorXd& alpha) { return model().neutral + model().identity * alpha.cast<float>(); }

std::vector<int> face_region() {
  std::vector<int> out;
  for (std::size_t v = 0; v < model().vertex_count(); ++v)
    if (model().units.middleRows(Eigen::Index(3 * v), 3).cwiseAbs().maxCoeff() > 0.0f) out.push_back(int(v));
  return out;
}

// Mean distance over the face region, in millimetres, as they stand and after the similarity transform
// that best aligns `fitted` to `truth`. One image fixes a face's shape but hardly its absolute size: a
// face 4% smaller and 4% nearer projects almost alike, and the prior then prefers the smaller
// coefficients. So the shape is judged after a similarity alignment (as monocular face-reconstruction
// benchmarks do), and the size through the depth error beside it.
struct FaceError {
  double raw_mm = 0, aligned_mm = 0, scale = 1;
};
FaceError face_error(const Eigen::VectorXf& fitted, const Eigen::VectorXf& truth) {
  static const std::vector<int> region = face_region();
  Eigen::Matrix3Xd a(3, region.size()), b(3, region.size());
  for (std::size_t i = 0; i < region.size(); ++i) {
    a.col(Eigen::Index(i)) = fitted.segment<3>(3 * region[i]).cast<double>();
    b.col(Eigen::Index(i)) = truth.segment<3>(3 * region[i]).cast<double>();
  }
  const Eigen::Matrix4d t = Eigen::umeyama(a, b, true);
  const Eigen::Matrix3Xd aligned = (t.topLeftCorner<3, 3>() * a).colwise() + t.topRightCorner<3, 1>();
  FaceError e;
  e.raw_mm = 1000.0 * (a - b).colwise().norm().mean();
  e.aligned_mm = 1000.0 * (aligned - b).colwise().norm().mean();
  e.scale = std::cbrt(t.topLeftCorner<3, 3>().determinant());
  return e;
}

struct Scene {
  Eigen::VectorXf truth;
  RigidPose pose;
  PinholeCamera camera = PinholeCamera::for_frame(640, 480);
  std::array<int, 68> vertices{};
  Landmarks68 landmarks{};
};

Scene make_scene(double yaw, double pitch, double noise_px = 0.0, unsigned seed = 99) {
  Scene s;
  s.truth = shape_of(true_alpha());
  // 55 cm from the camera, a little off-centre: the face is about 240 pixels wide.
  s.pose = RigidPose::from_angles(yaw, pitch, 0.0, Eigen::Vector3d(0.02, -0.01, 0.55));
  s.vertices = landmark_vertices_for_pose(model(), s.truth, s.pose, s.camera);
  s.landmarks = project_vertices(s.truth, s.vertices, s.pose, s.camera);
  if (noise_px > 0) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> n(0.0f, float(noise_px));
    for (auto& p : s.landmarks) p += glm::vec2(n(rng), n(rng));
  }
  return s;
}

double rotation_error_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180.0 / 3.14159265358979;
}

// Bounds: the measured figure (RelWithDebInfo, this seed; the printouts give them) plus a margin.
// Noise-free, six poses: aligned 1.25-1.50 mm (the mean face 2.19 mm), so at most 0.69 of the mean
// face's; as fitted 3.58-3.81 mm (the fitted face comes out 3.4-4% small and 20-23 mm near: the
// size-distance ambiguity); rotation 0.25-1.61 degrees. Margins: 0.3 mm, 0.1 of the ratio, 0.7 mm, 0.4 deg.
constexpr double kAlignedBoundMm = 1.8, kAlignedRatio = 0.8, kRawBoundMm = 4.5, kRotationBoundDeg = 2.0;
// 1 px noise at yaw 20, pitch 10: aligned 1.20 mm (0.55 of the mean face's). Margin 0.4 mm.
constexpr double kNoisyAlignedBoundMm = 1.6;
// Yaw 30: with the contour update 1.31 mm aligned, 0.51 px; with the annotated jaw line 4.25 mm,
// 3.30 px (ratios 0.31 and 0.16). Bound: both at most half.
constexpr double kContourGain = 0.5;

struct PoseCase {
  const char* name;
  double yaw, pitch;
};

void PrintTo(const PoseCase& c, std::ostream* os) { *os << c.name; }

class IdentityFitPose : public testing::TestWithParam<PoseCase> {};

// Noise-free landmarks: the fitted shape lands much closer to the truth than the mean face does
// (figures and bounds above).
TEST_P(IdentityFitPose, RecoversTheIdentity) {
  const PoseCase& c = GetParam();
  const Scene s = make_scene(c.yaw, c.pitch);
  auto fit = fit_identity(model(), s.landmarks, s.camera, synthetic());
  ASSERT_TRUE(fit.ok()) << fit.error().describe();
  const FaceError err = face_error(fit->neutral, s.truth), mean_err = face_error(model().neutral, s.truth);
  const double rot = rotation_error_deg(fit->pose.rotation, s.pose.rotation);
  std::printf("%s: face error %.3f mm aligned (mean face %.3f), %.3f mm as fitted (mean face %.3f; scale %.3f, depth "
              "error %.1f mm); rotation error %.3f deg; rms px per round:", c.name, err.aligned_mm,
              mean_err.aligned_mm, err.raw_mm, mean_err.raw_mm, err.scale,
              1000.0 * (fit->pose.translation.z() - s.pose.translation.z()), rot);
  for (double r : fit->rms_px_per_round) std::printf(" %.3f", r);
  std::printf("\n");
  EXPECT_LT(err.aligned_mm, kAlignedBoundMm);
  EXPECT_LT(err.aligned_mm, kAlignedRatio * mean_err.aligned_mm);
  EXPECT_LT(err.raw_mm, kRawBoundMm);
  EXPECT_LT(rot, kRotationBoundDeg);
  EXPECT_LT(fit->rms_px, 1.0);
}

INSTANTIATE_TEST_SUITE_P(Poses, IdentityFitPose,
                         testing::Values(PoseCase{"frontal", 0, 0}, PoseCase{"yaw_p30", 30, 0},
                                         PoseCase{"yaw_m30", -30, 0}, PoseCase{"pitch_p15", 0, 15},
                                         PoseCase{"pitch_m15", 0, -15}, PoseCase{"yaw_p30_pitch_p15", 30, 15}),
                         [](const testing::TestParamInfo<PoseCase>& i) { return std::string(i.param.name); });

// One pixel of landmark noise (dlib's own jitter on a still face is of that order): the fit still beats
// the mean face clearly.
TEST(IdentityFit, ToleratesPixelNoise) {
  const Scene s = make_scene(20, 10, 1.0);
  auto fit = fit_identity(model(), s.landmarks, s.camera, synthetic());
  ASSERT_TRUE(fit.ok()) << fit.error().describe();
  const FaceError err = face_error(fit->neutral, s.truth), mean_err = face_error(model().neutral, s.truth);
  std::printf("1 px noise: face error %.3f mm aligned (mean face %.3f), %.3f mm as fitted; rms %.3f px\n",
              err.aligned_mm, mean_err.aligned_mm, err.raw_mm, fit->rms_px);
  EXPECT_LT(err.aligned_mm, kNoisyAlignedBoundMm);
  EXPECT_LT(err.aligned_mm, 0.7 * mean_err.aligned_mm);
  EXPECT_LT(fit->rms_px, 2.0);  // about the noise itself
}

// Several neutral frames (a still start, the head moving a little) share one identity. dlib-like noise
// (3.6 px, 4% of the eye-corner distance) on five views within 12 degrees, fitted with dlib's landmark
// error. Measured: one noisy frame 1.79 mm aligned on average, a noise-free frontal frame 1.78 mm (the
// prior's pull towards the mean face, which one frame cannot outweigh), the five noisy frames together
// 1.58 mm: more views outweigh the one prior and pin the depth. Bound: the five beat the noise-free
// single frame by 5% (measured 11%).
TEST(IdentityFit, SeveralFramesBeatOne) {
  const double views[5][2] = {{0, 0}, {10, 4}, {-12, -3}, {6, -6}, {-5, 7}};
  std::vector<Landmarks68> frames;
  double single = 0;
  Eigen::VectorXf truth;
  PinholeCamera camera;
  for (unsigned i = 0; i < 5; ++i) {
    const Scene s = make_scene(views[i][0], views[i][1], 3.6, 100 + i);
    auto fit = fit_identity(model(), s.landmarks, s.camera);
    ASSERT_TRUE(fit.ok()) << fit.error().describe();
    single += face_error(fit->neutral, s.truth).aligned_mm / 5.0;
    frames.push_back(s.landmarks);
    truth = s.truth;
    camera = s.camera;
  }
  auto joint = fit_identity(model(), std::span<const Landmarks68>(frames), camera);
  ASSERT_TRUE(joint.ok()) << joint.error().describe();
  ASSERT_EQ(joint->poses.size(), 5u);
  const double multi = face_error(joint->neutral, truth).aligned_mm;
  const Scene clean = make_scene(0, 0);
  auto noiseless = fit_identity(model(), clean.landmarks, clean.camera);
  ASSERT_TRUE(noiseless.ok());
  const double bound = face_error(noiseless->neutral, clean.truth).aligned_mm;
  std::printf("3.6 px noise: one frame %.3f mm aligned on average (noise-free frontal %.3f), five frames together "
              "%.3f mm (rms %.2f px)\n", single, bound, multi, joint->rms_px);
  EXPECT_LT(multi, 0.95 * bound);
  EXPECT_LT(multi, single);
  EXPECT_LT(rotation_error_deg(joint->poses[1].rotation, RigidPose::from_angles(10, 4, 0, {}).rotation), 2.0);
  EXPECT_EQ(fit_identity(model(), std::span<const Landmarks68>(), camera).error().code, ErrorCode::invalid_argument);
}

// At yaw 30 the jaw line the camera sees is not the annotated (frontal) one. The contour update
// re-chooses those vertices; without it the fit has to bend the identity to explain the silhouette.
TEST(IdentityFit, ContourUpdateFollowsTheSilhouette) {
  const Scene s = make_scene(30, 0);
  IdentityFitConfig fixed = synthetic();
  fixed.update_contour = false;
  auto with = fit_identity(model(), s.landmarks, s.camera, synthetic());
  auto without = fit_identity(model(), s.landmarks, s.camera, fixed);
  ASSERT_TRUE(with.ok() && without.ok());
  const FaceError err_with = face_error(with->neutral, s.truth), err_without = face_error(without->neutral, s.truth);
  int truth_matches = 0;
  for (std::size_t k = 0; k < 17; ++k) truth_matches += with->landmark_vertices[k] == s.vertices[k];
  std::printf("yaw 30: contour update re-chose %d of 17 (%d equal to the truth's), %.3f px, %.3f mm aligned; fixed "
              "contour %.3f px, %.3f mm aligned\n", with->contour_changes, truth_matches, with->rms_px,
              err_with.aligned_mm, without->rms_px, err_without.aligned_mm);
  EXPECT_GE(with->contour_changes, 5);
  EXPECT_GE(truth_matches, 12);
  EXPECT_EQ(without->contour_changes, 0);
  EXPECT_LT(with->rms_px, 0.5 * without->rms_px);
  EXPECT_LT(err_with.aligned_mm, kContourGain * err_without.aligned_mm);
}

// The focal length is a guess (PinholeCamera::kDefaultHorizontalFovDeg): landmarks made with a 60-degree
// camera, fitted with 45 and 75 degrees, give nearly the same shape (the fit trades focal length for
// distance). Measured at yaw 20, pitch 5: 1.50 mm (45) and 1.28 mm (75) against 1.23 mm, while the depth
// is 709 and 415 mm for 550. Bound: the aligned error at most 1.4 times the right camera's.
TEST(IdentityFit, AWrongFocalLengthCostsLittleShape) {
  const Scene s = make_scene(20, 5);
  auto right = fit_identity(model(), s.landmarks, s.camera, synthetic());
  ASSERT_TRUE(right.ok());
  const double right_mm = face_error(right->neutral, s.truth).aligned_mm;
  for (double fov : {45.0, 75.0}) {
    auto wrong = fit_identity(model(), s.landmarks, PinholeCamera::for_frame(640, 480, fov), synthetic());
    ASSERT_TRUE(wrong.ok());
    const double wrong_mm = face_error(wrong->neutral, s.truth).aligned_mm;
    std::printf("fitted with %.0f degrees for 60: %.3f mm aligned (right camera %.3f mm), %.3f px, depth %.0f mm "
                "(truth %.0f)\n", fov, wrong_mm, right_mm, wrong->rms_px, 1000.0 * wrong->pose.translation.z(),
                1000.0 * s.pose.translation.z());
    EXPECT_LT(wrong_mm, 1.4 * right_mm) << fov;
  }
}

TEST(IdentityFit, BadInputIsAnError) {
  Scene s = make_scene(0, 0);
  PinholeCamera no_focal = s.camera;
  no_focal.focal_px = 0;
  EXPECT_EQ(fit_identity(model(), s.landmarks, no_focal).error().code, ErrorCode::invalid_argument);
  Landmarks68 nan = s.landmarks;
  nan[30].x = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(fit_identity(model(), nan, s.camera).error().code, ErrorCode::invalid_argument);
  Landmarks68 point{};
  EXPECT_EQ(fit_identity(model(), point, s.camera).error().code, ErrorCode::invalid_argument);
  FaceModel broken = model();
  broken.landmarks[3] = int(broken.vertex_count()) + 5;
  EXPECT_EQ(fit_identity(broken, s.landmarks, s.camera).error().code, ErrorCode::invalid_data);
}

}  // namespace
}  // namespace persona::face
