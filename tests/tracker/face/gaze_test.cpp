// Gaze and pupils on engine renders of the reference head (lavapipe, validation on): the head shows
// known eye-look coefficients and is turned by the camera; dlib finds the landmarks, locate_pupils the
// irises, and estimate_gaze turns them into the eight eye-look units with the head's rotation (the
// render's own, and the identity fit's, as a tracker has it). The eye geometry the mapping uses is
// checked against the avatar file and the face model. The dlib model and a Vulkan device are
// required: their absence fails.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include <Eigen/Dense>

#include "generated_model.h"
#include "persona/core/blendshapes.h"
#include "persona/engine/deform.h"
#include "persona/tracker/eyes.h"
#include "persona/tracker/frame_solver.h"
#include "persona/tracker/gaze.h"
#include "persona/tracker/landmarks.h"
#include "support/reference_head_scene.h"
#include "support/test_env.h"

namespace persona::face {
namespace {

constexpr std::size_t kEyePrimitive[2] = {2, 1};  // by EyeSide: right, left (FORMAT.md's primitive order)

// The scene, and the landmark detector the tests share.
test::ReferenceHeadScene& scene() { return test::reference_head_scene(); }

LandmarkDetector& detector() {
  static std::unique_ptr<LandmarkDetector> d = [] {
    auto r = make_dlib_landmark_detector();
    EXPECT_TRUE(r.ok()) << r.error().describe();
    return r.ok() ? std::move(*r) : nullptr;
  }();
  if (!d) throw std::runtime_error("no dlib landmark detector");
  return *d;
}

struct Shot {
  float yaw = 0, pitch = 0;
  std::map<std::string, float> weights;  // ARKit names
};

struct Rendered {
  VideoFrame frame;
  RigidPose pose;                      // the head in the camera, as the render has it
  PinholeCamera camera;
  std::array<glm::vec2, 2> iris{};     // the true iris centres in pixels, by EyeSide
};

// The eyeball's sphere (the mesh is a cap of it, so the mean of its vertices is not the centre): the
// least-squares fit of |p|^2 = 2 c.p + (r^2 - |c|^2).
struct Sphere {
  glm::vec3 centre{0.0f};
  float radius = 0;
};
Sphere fit_sphere(const std::vector<glm::vec3>& points) {
  Eigen::MatrixXd a(Eigen::Index(points.size()), 4);
  Eigen::VectorXd b(Eigen::Index(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p = Eigen::Vector3d(points[i].x, points[i].y, points[i].z);
    a.row(Eigen::Index(i)) << 2 * p.x(), 2 * p.y(), 2 * p.z(), 1.0;
    b[Eigen::Index(i)] = p.squaredNorm();
  }
  const Eigen::Vector4d x = a.colPivHouseholderQr().solve(b);
  const Eigen::Vector3d c = x.head<3>();
  return {glm::vec3(float(c.x()), float(c.y()), float(c.z())), float(std::sqrt(x[3] + c.squaredNorm()))};
}

// The centre of the iris's rim where the render puts it. The eye-look targets turn the eyeball about
// its centre c (a linear map M of p - c, blended), so the rim centre, at depth d on the axis through the
// front pole P, lands at c + (d / |P - c|) (P' - c), with P' the deformed pole.
glm::vec3 iris_centre_world(const DeformedInstance& deformed, const Primitive& eye, std::size_t primitive) {
  const glm::vec3 c = fit_sphere(eye.positions).centre;
  std::size_t pole = 0;
  for (std::size_t v = 0; v < eye.positions.size(); ++v)
    if (eye.positions[v].z > eye.positions[pole].z) pole = v;
  const float r = glm::length(eye.positions[pole] - c);
  const float d = std::sqrt(r * r - float(reference_head_eyes().iris_radius * reference_head_eyes().iris_radius));
  const glm::vec3 moved = deformed.primitives[primitive].positions[pole];
  const glm::vec3 local = c + (d / r) * (moved - c);  // the eye joint is at rest: the centre stays
  return glm::vec3(deformed.model * glm::vec4(local, 1.0f));
}

Rendered render(const Shot& shot) {
  test::ReferenceHeadScene& s = scene();
  Rendered out;
  AvatarPose pose;
  const RenderedImage image = test::render_reference_head(pose, shot.weights, shot.yaw, shot.pitch);
  if (image.rgba8.empty()) return out;
  auto frame = frame_from_host({image.rgba8.data(), image.rgba8.size(), int(image.width), int(image.height), 0,
                                PixelFormat::rgba8}, 0.0);
  EXPECT_TRUE(frame.ok());
  if (frame.ok()) out.frame = std::move(*frame);
  out.camera.focal_px = std::abs(double(image.projection[1][1])) * 0.5 * double(image.height);
  out.camera.cx = 0.5 * double(image.width);
  out.camera.cy = 0.5 * double(image.height);
  const auto deformed = deform_cpu(*s.asset, pose);
  EXPECT_FALSE(deformed.empty());
  if (deformed.empty()) return out;
  // Model to OpenCV camera: the view's rotation (y up, z towards the viewer) flipped to y down, z ahead.
  const glm::mat3 r = glm::mat3(image.view * deformed[0].model);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out.pose.rotation(i, j) = double(r[j][i]) * (i == 0 ? 1.0 : -1.0);
  const Mesh& mesh = s.asset->meshes[std::size_t(deformed[0].instance.mesh)];
  std::vector<glm::vec3> centres;
  for (EyeSide side : {EyeSide::right, EyeSide::left}) {
    const std::size_t prim = kEyePrimitive[std::size_t(side)];
    centres.push_back(iris_centre_world(deformed[0], mesh.primitives[prim], prim));
  }
  const auto px = project_landmarks(centres, std::vector<int>{0, 1}, image.projection * image.view,
                                    int(image.width), int(image.height));
  out.iris = {px[0], px[1]};
  return out;
}

// The eight eye-look weights of a gaze towards (right, up) in [-1, 1]: positive `right` looks towards
// the subject's right, which is the right eye's "out" and the left eye's "in".
std::map<std::string, float> looking(float right, float up, std::map<std::string, float> extra = {}) {
  std::map<std::string, float> w = std::move(extra);
  w["eyeLookOutRight"] = w["eyeLookInLeft"] = std::max(0.0f, right);
  w["eyeLookInRight"] = w["eyeLookOutLeft"] = std::max(0.0f, -right);
  w["eyeLookUpRight"] = w["eyeLookUpLeft"] = std::max(0.0f, up);
  w["eyeLookDownRight"] = w["eyeLookDownLeft"] = std::max(0.0f, -up);
  return w;
}

// The measured (right, up) of one eye in the same terms as `looking`.
glm::vec2 direction(const EyeGaze& e, EyeSide side) {
  const float towards_right = side == EyeSide::right ? float(e.out - e.in) : float(e.in - e.out);
  return {towards_right, float(e.up - e.down)};
}

TEST(EyeGeometry, MatchesTheReferenceHead) {
  ASSERT_TRUE(scene().error.empty()) << scene().error;
  const EyeGeometry g = reference_head_eyes();
  const Mesh& mesh = scene().asset->meshes[0];
  const Primitive& eye = mesh.primitives[kEyePrimitive[std::size_t(EyeSide::left)]];
  const Sphere sphere = fit_sphere(eye.positions);
  const glm::vec3 c = sphere.centre;
  const float radius = sphere.radius;
  std::size_t pole = 0;
  for (std::size_t v = 0; v < eye.positions.size(); ++v)
    if (eye.positions[v].z > eye.positions[pole].z) pole = v;
  EXPECT_NEAR(g.centre.x(), c.x, 1e-4);
  EXPECT_NEAR(g.centre.y(), c.y, 1e-4);
  EXPECT_NEAR(g.centre.z(), c.z, 1e-4);
  EXPECT_NEAR(g.radius, radius, 1e-4);
  // Each eye-look target's angle: the front pole's delta (R - I)(P - c).
  auto angle_deg = [&](std::string_view target, bool vertical) {
    const auto it = std::find(mesh.target_names.begin(), mesh.target_names.end(), target);
    EXPECT_NE(it, mesh.target_names.end()) << target;
    if (it == mesh.target_names.end()) return 0.0;
    const glm::vec3 d = eye.targets[std::size_t(it - mesh.target_names.begin())].positions[pole];
    const glm::vec3 p = eye.positions[pole] - c;
    const double side = vertical ? double(p.y + d.y) : double(p.x + d.x);
    return std::abs(std::atan2(side, double(p.z + d.z))) * 180.0 / 3.14159265358979;
  };
  std::printf("eyeball r %.2f mm at (%.2f, %.2f, %.2f) mm; eyeLook in %.2f, out %.2f, up %.2f, down %.2f deg\n",
              1000.0 * double(radius), 1000.0 * double(c.x), 1000.0 * double(c.y), 1000.0 * double(c.z),
              angle_deg("eyeLookInLeft", false), angle_deg("eyeLookOutLeft", false), angle_deg("eyeLookUpLeft", true),
              angle_deg("eyeLookDownLeft", true));
  EXPECT_NEAR(g.in_deg, angle_deg("eyeLookInLeft", false), 0.2);
  EXPECT_NEAR(g.out_deg, angle_deg("eyeLookOutLeft", false), 0.2);
  EXPECT_NEAR(g.up_deg, angle_deg("eyeLookUpLeft", true), 0.2);
  EXPECT_NEAR(g.down_deg, angle_deg("eyeLookDownLeft", true), 0.2);
  // The corners: the face model's landmark vertices 42 and 45 at neutral.
  const FaceModel& m = model();
  auto vertex = [&](int k) { return m.neutral.segment<3>(3 * m.landmarks[std::size_t(k)]).cast<double>(); };
  std::printf("inner corner (%.2f, %.2f, %.2f) mm, outer (%.2f, %.2f, %.2f) mm\n", 1000 * vertex(42).x(),
              1000 * vertex(42).y(), 1000 * vertex(42).z(), 1000 * vertex(45).x(), 1000 * vertex(45).y(),
              1000 * vertex(45).z());
  EXPECT_LT((g.inner_corner - vertex(42)).norm(), 1e-4);
  EXPECT_LT((g.outer_corner - vertex(45)).norm(), 1e-4);
}

struct Case {
  float yaw, pitch, right, up;
};

// Error statistics of one way of getting the gaze.
struct Errors {
  double sideways = 0, vertical = 0, worst_sideways = 0, worst_vertical = 0;
  int n = 0;
  void add(glm::vec2 got, const Case& c) {
    const double h = std::abs(double(got.x - c.right)), v = std::abs(double(got.y - c.up));
    sideways += h, vertical += v, worst_sideways = std::max(worst_sideways, h), worst_vertical = std::max(worst_vertical, v);
    ++n;
  }
  double mean_sideways() const { return n ? sideways / n : 0.0; }
  double mean_vertical() const { return n ? vertical / n : 0.0; }
};

// 25 frontal gazes (each direction at 0.5 and 1) and 24 with the head turned (yaw +-20, pitch +-10)
// looking +-0.8 sideways and +-0.6 up or down, rendered at 640x480; dlib's landmarks from a detection
// in each frame. Only confident pupils count for accuracy (a tracker keeps the previous gaze for the
// others). Three ways to the units: dlib's eye corners with the render's head rotation; dlib's corners
// with the identity fit's rotation; the fitted model's projected corners with its rotation.
// Measured (errors in coefficient units, sideways = out - in, vertical = up - down):
//   88 of 98 eyes confident; the other 10 all look down (8 of them fully): the iris is mostly under
//   the lower lid and dlib's lids stay where an open eye's are (tracker/video/README.md)
//   iris centre: mean 2.0 px; 3 eyes beyond 8 px (12-21 px: at yaw -20, pitch -10 the far eye's
//   inner corner is a dark hollow on these renders, which beats an iris pressed into the outer corner)
//   dlib corners, render rotation: sideways mean 0.32, vertical 0.30 (an eye is about 34 px wide and
//   one unit sideways 8 px; dlib's corners on these renders are 2-3 px off, 0.3 units)
//   dlib corners, fitted rotation: sideways 0.32, vertical 0.31
//   model corners, fitted rotation: sideways 0.20, vertical 0.34
//   sideways direction wrong (where it is 0.5 or more): the 2 eyes of the dark hollow
// Bounds (measured + margin): iris mean 2.5 px, at most 5 eyes beyond 8 px; sideways mean 0.40 (dlib
// corners) and 0.26 (model corners), vertical 0.38 and 0.42; at most 12 eyes not confident, none of
// them looking level or up; at most 3 eyes looking the wrong way.
TEST(Gaze, RecoversKnownGazeOnRenders) {
  ASSERT_TRUE(scene().error.empty()) << scene().error;
  std::vector<Case> cases;
  for (float right : {-1.0f, -0.5f, 0.0f, 0.5f, 1.0f})
    for (float up : {-1.0f, -0.5f, 0.0f, 0.5f, 1.0f}) cases.push_back({0, 0, right, up});
  for (float yaw : {-20.0f, 20.0f})
    for (float pitch : {-10.0f, 10.0f})
      for (float right : {-0.8f, 0.0f, 0.8f})
        for (float up : {-0.6f, 0.6f}) cases.push_back({yaw, pitch, right, up});
  Errors dlib_corners, fitted_pose, model_corners;
  double pupil_sum = 0, pupil_worst = 0;
  int eyes = 0, unsure = 0, unsure_level_or_up = 0, wrong_direction = 0, far_off = 0;
  for (const Case& c : cases) {
    const Rendered r = render({c.yaw, c.pitch, looking(c.right, c.up)});
    ASSERT_FALSE(r.frame.empty());
    detector().reset();
    auto lm = detector().process(r.frame);
    ASSERT_TRUE(lm.ok() && lm->has_face());
    auto pupils = locate_pupils(r.frame, *lm);
    ASSERT_TRUE(pupils.ok()) << pupils.error().describe();
    auto gaze = estimate_gaze(lm->points, *pupils, r.pose, nullptr);
    ASSERT_TRUE(gaze.ok()) << gaze.error().describe();
    auto fit = fit_identity(model(), lm->points, r.camera);
    ASSERT_TRUE(fit.ok());
    auto fitted_gaze = estimate_gaze(lm->points, *pupils, fit->pose, nullptr);
    ASSERT_TRUE(fitted_gaze.ok());
    const Landmarks68 projected = project_vertices(fit->neutral, fit->landmark_vertices, fit->pose, r.camera);
    auto model_gaze = estimate_gaze(projected, *pupils, fit->pose, nullptr);
    ASSERT_TRUE(model_gaze.ok());
    for (EyeSide side : {EyeSide::right, EyeSide::left}) {
      ++eyes;
      const Pupil& p = (*pupils)[side];
      EXPECT_EQ(p.status, PupilStatus::found);
      const double e_px = double(glm::length(p.centre - r.iris[std::size_t(side)]));
      std::printf("yaw %5.1f pitch %5.1f look (%5.2f, %5.2f) %s eye: iris error %5.2f px, confidence %.2f (aspect "
                  "ratio %.3f, contrast %.2f); gaze (%5.2f, %5.2f), fitted pose (%5.2f, %5.2f), model corners "
                  "(%5.2f, %5.2f)\n", double(c.yaw), double(c.pitch), double(c.right), double(c.up),
                  side == EyeSide::right ? "right" : "left ", e_px, double(p.confidence), double(p.aspect_ratio),
                  double(p.contrast), double(direction((*gaze)[side], side).x), double(direction((*gaze)[side], side).y),
                  double(direction((*fitted_gaze)[side], side).x), double(direction((*fitted_gaze)[side], side).y),
                  double(direction((*model_gaze)[side], side).x), double(direction((*model_gaze)[side], side).y));
      if (p.confidence < GazeConfig{}.min_confidence) {
        ++unsure;
        unsure_level_or_up += c.up >= 0.0f;
        continue;
      }
      pupil_sum += e_px, pupil_worst = std::max(pupil_worst, e_px);
      far_off += e_px > 8.0;
      dlib_corners.add(direction((*gaze)[side], side), c);
      fitted_pose.add(direction((*fitted_gaze)[side], side), c);
      model_corners.add(direction((*model_gaze)[side], side), c);
      const float got = direction((*model_gaze)[side], side).x;
      if (std::abs(c.right) >= 0.5f && got * c.right <= 0.0f) ++wrong_direction;
    }
  }
  const int n = dlib_corners.n;
  std::printf("%d eyes, %d confident: iris error mean %.2f px (worst %.2f, %d beyond 8 px); %d looking the wrong way; gaze error, dlib corners and the render's "
              "rotation: sideways %.3f (worst %.3f), vertical %.3f (worst %.3f); dlib corners, fitted rotation: %.3f "
              "(%.3f), %.3f (%.3f); model corners, fitted rotation: %.3f (%.3f), %.3f (%.3f)\n", eyes, n,
              pupil_sum / std::max(1, n), pupil_worst, far_off, wrong_direction, dlib_corners.mean_sideways(), dlib_corners.worst_sideways,
              dlib_corners.mean_vertical(), dlib_corners.worst_vertical, fitted_pose.mean_sideways(),
              fitted_pose.worst_sideways, fitted_pose.mean_vertical(), fitted_pose.worst_vertical,
              model_corners.mean_sideways(), model_corners.worst_sideways, model_corners.mean_vertical(),
              model_corners.worst_vertical);
  EXPECT_LE(unsure, 12);
  EXPECT_EQ(unsure_level_or_up, 0);
  ASSERT_GT(n, 0);
  EXPECT_LE(pupil_sum / n, 2.5);
  EXPECT_LE(far_off, 5);
  EXPECT_LE(dlib_corners.mean_sideways(), 0.40);
  EXPECT_LE(dlib_corners.mean_vertical(), 0.38);
  EXPECT_LE(model_corners.mean_sideways(), 0.26);
  EXPECT_LE(model_corners.mean_vertical(), 0.42);
  EXPECT_LE(wrong_direction, 3);
}

// Closed eyes: the pupils say so (closed, or no confidence) and the gaze stays where it was; one eye
// closed (a wink) follows the open one. dlib does not close its lid points on these renders (aspect
// ratio 0.32 at eyeBlink 1, as open), so it is the missing iris-sclera contrast (0.13 against 0.3-0.6
// open) that makes the confidence 0.
TEST(Gaze, ClosedEyesKeepTheGaze) {
  ASSERT_TRUE(scene().error.empty()) << scene().error;
  Gaze previous;
  previous.eyes[std::size_t(EyeSide::right)].out = 0.4;
  previous.eyes[std::size_t(EyeSide::left)].in = 0.4;
  {
    const float blink = 1.0f;
    const Rendered r = render({10, 5, looking(-0.8f, 0.5f, {{"eyeBlinkLeft", blink}, {"eyeBlinkRight", blink}})});
    detector().reset();
    auto lm = detector().process(r.frame);
    ASSERT_TRUE(lm.ok() && lm->has_face());
    auto pupils = locate_pupils(r.frame, *lm);
    ASSERT_TRUE(pupils.ok());
    for (const Pupil& p : pupils->eyes) {
      std::printf("blink %.2f: %s, confidence %.2f, aspect ratio %.3f, contrast %.3f\n", double(blink),
                  to_string(p.status), double(p.confidence), double(p.aspect_ratio), double(p.contrast));
      EXPECT_LT(p.confidence, GazeConfig{}.min_confidence);
    }
    auto gaze = estimate_gaze(lm->points, *pupils, r.pose, &previous);
    ASSERT_TRUE(gaze.ok());
    for (std::size_t k = 0; k < 2; ++k) {
      EXPECT_FALSE(gaze->eyes[k].measured);
      EXPECT_EQ(gaze->eyes[k].in, previous.eyes[k].in);
      EXPECT_EQ(gaze->eyes[k].out, previous.eyes[k].out);
      EXPECT_EQ(gaze->eyes[k].up, previous.eyes[k].up);
      EXPECT_EQ(gaze->eyes[k].down, previous.eyes[k].down);
    }
  }
  // A wink: the closed left eye takes the open right eye's gaze (its "out" is the left's "in").
  const Rendered r = render({0, 0, looking(0.8f, 0.0f, {{"eyeBlinkLeft", 1.0f}})});
  detector().reset();
  auto lm = detector().process(r.frame);
  ASSERT_TRUE(lm.ok() && lm->has_face());
  auto pupils = locate_pupils(r.frame, *lm);
  ASSERT_TRUE(pupils.ok());
  EXPECT_LT((*pupils)[EyeSide::left].confidence, GazeConfig{}.min_confidence);
  auto gaze = estimate_gaze(lm->points, *pupils, r.pose, &previous);
  ASSERT_TRUE(gaze.ok());
  EXPECT_TRUE((*gaze)[EyeSide::right].measured);
  EXPECT_FALSE((*gaze)[EyeSide::left].measured);
  EXPECT_EQ((*gaze)[EyeSide::left].in, (*gaze)[EyeSide::right].out);
  EXPECT_EQ((*gaze)[EyeSide::left].out, (*gaze)[EyeSide::right].in);
  EXPECT_GT((*gaze)[EyeSide::right].out, 0.5);
}

// Blinks on renders: what each cue says as eyeBlink goes 0, 0.25, 0.5, 0.75, 1 (head frontal, dlib
// tracking from the neutral frame as a tracker does): dlib's eye aspect ratio, the per-frame solve's
// eyeBlink (video mode, identity fit and transfer on the neutral frame), the pupils' iris-sclera
// contrast, and eye_blink from both. Measured: dlib hardly closes its lid points (aspect ratio 0.40
// open, 0.36-0.43 half-closed, 0.32 closed), so the solve's eyeBlink is 0.00 in every frame (mean
// error 0.50); the contrast goes 0.55, 0.49, 0.39, 0.38, 0.12, and eye_blink (against the neutral
// frame's pupils) gives 0.06, 0.16, 0.04,
// 0.16, 1.00 (mean error 0.24: closed eyes are seen, partly closed ones are not). Bounds: eye_blink at
// most 0.1 open and at least 0.9 closed, mean error at most 0.30; closed: contrast under 0.22,
// confidence under 0.1, and dlib's aspect ratio still above 0.6 of open (so that this test notices
// when a detector starts seeing blinks); the solve's eyeBlink under 0.3 closed; open: contrast over
// 0.35 and confidence over 0.9.
TEST(Blink, WhatTheLandmarksAndThePupilsSee) {
  ASSERT_TRUE(scene().error.empty()) << scene().error;
  auto tracker = make_dlib_landmark_detector();
  ASSERT_TRUE(tracker.ok());
  const Rendered neutral = render({0, 0, {}});
  auto first = (*tracker)->process(neutral.frame);
  ASSERT_TRUE(first.ok() && first->has_face());
  auto fit = fit_identity(model(), first->points, neutral.camera);
  ASSERT_TRUE(fit.ok());
  auto transfer = DeformationTransfer::create(model(), fit->neutral);
  ASSERT_TRUE(transfer.ok());
  auto units = transfer->transfer_units();
  ASSERT_TRUE(units.ok());
  auto solver = FrameSolver::create(model(), UserFace{fit->neutral, *units}, neutral.camera);
  ASSERT_TRUE(solver.ok());
  FrameState state = solver->start_state(fit->pose);
  const float open_ear = eye_aspect_ratio(first->points, EyeSide::right);
  auto open = locate_pupils(neutral.frame, *first);
  ASSERT_TRUE(open.ok());
  double blink_error = 0, solve_error = 0;
  int eyes = 0;
  for (float blink : {0.0f, 0.25f, 0.5f, 0.75f, 1.0f}) {
    const Rendered r = render({0, 0, {{"eyeBlinkLeft", blink}, {"eyeBlinkRight", blink}}});
    auto lm = (*tracker)->process(r.frame);
    ASSERT_TRUE(lm.ok() && lm->has_face());
    auto solved = solver->solve(&lm->points, nullptr, state);
    ASSERT_TRUE(solved.ok());
    state = *solved;
    auto pupils = locate_pupils(r.frame, *lm);
    ASSERT_TRUE(pupils.ok());
    const double solve_blink = 0.5 * (solved->coefficients[Eigen::Index(Unit::eyeBlink_L)] +
                                      solved->coefficients[Eigen::Index(Unit::eyeBlink_R)]);
    std::array<float, 2> measured{};
    for (EyeSide side : {EyeSide::right, EyeSide::left})
      measured[std::size_t(side)] = eye_blink((*pupils)[side], (*open)[side]);
    for (float m : measured) {
      blink_error += std::abs(double(m - blink)), solve_error += std::abs(solve_blink - double(blink));
      ++eyes;
    }
    std::printf("eyeBlink %.2f: eye_blink %.2f / %.2f; dlib aspect ratio %.3f / %.3f, solved eyeBlink %.2f, contrast "
                "%.2f / %.2f, pupil confidence %.2f / %.2f\n", double(blink), double(measured[0]), double(measured[1]), double((*pupils)[EyeSide::right].aspect_ratio),
                double((*pupils)[EyeSide::left].aspect_ratio), solve_blink, double((*pupils)[EyeSide::right].contrast),
                double((*pupils)[EyeSide::left].contrast), double((*pupils)[EyeSide::right].confidence),
                double((*pupils)[EyeSide::left].confidence));
    for (const Pupil& p : pupils->eyes) {
      if (blink == 0.0f) {
        EXPECT_GT(p.contrast, 0.35f);
        EXPECT_GT(p.confidence, 0.9f);
      }
      if (blink == 1.0f) {
        EXPECT_LT(p.contrast, 0.22f);
        EXPECT_LT(p.confidence, 0.1f);
        EXPECT_GT(p.aspect_ratio, 0.6f * open_ear);
      }
    }
    if (blink == 1.0f) {
      EXPECT_LT(solve_blink, 0.3);
      for (float m : measured) EXPECT_GE(m, 0.9f);
    }
    if (blink == 0.0f) {
      for (float m : measured) EXPECT_LE(m, 0.1f);
    }
  }
  std::printf("mean eyeBlink error: eye_blink %.3f, the per-frame solve %.3f\n", blink_error / eyes, solve_error / eyes);
  EXPECT_LE(blink_error / eyes, 0.30);
}

TEST(Gaze, BadInputIsAnError) {
  ASSERT_TRUE(scene().error.empty()) << scene().error;
  const Rendered r = render({0, 0, {}});
  detector().reset();
  auto lm = detector().process(r.frame);
  ASSERT_TRUE(lm.ok() && lm->has_face());
  // Frames and landmarks that cannot be searched.
  EXPECT_EQ(locate_pupils(VideoFrame{}, *lm).error().code, ErrorCode::invalid_argument);
  VideoFrame short_frame = r.frame;
  short_frame.rgb.resize(100);
  EXPECT_EQ(locate_pupils(short_frame, *lm).error().code, ErrorCode::invalid_argument);
  EXPECT_EQ(locate_pupils(r.frame, FrameLandmarks{}).error().code, ErrorCode::invalid_argument);
  FrameLandmarks nan = *lm;
  nan.points[40].x = std::nanf("");
  EXPECT_EQ(locate_pupils(r.frame, nan).error().code, ErrorCode::invalid_argument);
  // Eyes that cannot be measured are stated, not errors: off the frame, too small, a flat image.
  FrameLandmarks shifted = *lm;
  for (int k = 36; k < 42; ++k) shifted.points[std::size_t(k)].x -= lm->points[39].x + 5.0f;
  auto off = locate_pupils(r.frame, shifted);
  ASSERT_TRUE(off.ok());
  EXPECT_EQ((*off)[EyeSide::right].status, PupilStatus::outside_frame);
  EXPECT_EQ((*off)[EyeSide::right].confidence, 0.0f);
  EXPECT_EQ((*off)[EyeSide::left].status, PupilStatus::found);
  FrameLandmarks tiny = *lm;
  for (glm::vec2& p : tiny.points) p = lm->points[30] + 0.05f * (p - lm->points[30]);
  auto small = locate_pupils(r.frame, tiny);
  ASSERT_TRUE(small.ok());
  for (const Pupil& p : small->eyes) EXPECT_EQ(p.status, PupilStatus::too_small);
  VideoFrame flat = r.frame;
  std::fill(flat.rgb.begin(), flat.rgb.end(), std::uint8_t(128));
  auto none = locate_pupils(flat, *lm);
  ASSERT_TRUE(none.ok());
  for (const Pupil& p : none->eyes) {
    EXPECT_EQ(p.status, PupilStatus::no_iris);
    EXPECT_EQ(p.confidence, 0.0f);
  }
  // Gaze from a pose that is not a rotation, or into a vector that is not 46 units.
  auto pupils = locate_pupils(r.frame, *lm);
  ASSERT_TRUE(pupils.ok());
  RigidPose squashed = r.pose;
  squashed.rotation *= 0.5;
  EXPECT_EQ(estimate_gaze(lm->points, *pupils, squashed, nullptr).error().code, ErrorCode::invalid_argument);
  GazeConfig no_eyeball;
  no_eyeball.eye.radius = 0.0;
  EXPECT_EQ(estimate_gaze(lm->points, *pupils, r.pose, nullptr, no_eyeball).error().code, ErrorCode::invalid_argument);
  auto gaze = estimate_gaze(lm->points, *pupils, r.pose, nullptr);
  ASSERT_TRUE(gaze.ok());
  Eigen::VectorXd wrong = Eigen::VectorXd::Zero(45);
  EXPECT_EQ(set_gaze_units(*gaze, wrong).error().code, ErrorCode::invalid_argument);
  Eigen::VectorXd b = Eigen::VectorXd::Constant(46, 0.25);
  ASSERT_TRUE(set_gaze_units(*gaze, b).ok());
  EXPECT_EQ(b[Eigen::Index(Unit::jawOpen)], 0.25);
  EXPECT_EQ(b[Eigen::Index(Unit::eyeIn_L)], (*gaze)[EyeSide::left].in);
}

}  // namespace
}  // namespace persona::face
