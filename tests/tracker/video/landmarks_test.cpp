// The dlib landmark detector on engine renders of the reference head (lavapipe, validation on): the
// box mapping the tracker uses, measured; a moving, talking head tracked in every frame, mostly without
// detection, against the annotated landmarks projected with each render's own matrices; a frame
// without a face. The dlib model and a Vulkan device are required: their absence fails.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <glm/gtc/matrix_transform.hpp>
#include <opencv2/core.hpp>

#include "persona/assets/face_model.h"
#include "persona/assets/rendered_landmarks.h"
#include "persona/engine/engine.h"
#include "persona/engine/gltf_loader.h"
#include "persona/engine/retarget.h"
#include "packed_shape_predictor.h"
#include "persona/tracker/landmarks.h"
#include "support/reference_head_scene.h"
#include "support/test_env.h"

namespace persona {
namespace {

// The shared scene (tests/support) and the head's landmark annotation.
struct Renderer {
  std::shared_ptr<AvatarAsset> asset;
  LandmarkAnnotation annotation;
  Engine* engine = nullptr;
  AvatarId id = 0;
  std::string error;  // why there is no renderer
};

Renderer& renderer() {
  static Renderer r = [] {
    Renderer x;
    const test::ReferenceHeadScene& scene = test::reference_head_scene();
    x.error = scene.error;
    if (!x.error.empty()) return x;
    x.asset = scene.asset;
    x.engine = scene.engine.get();
    x.id = scene.id;
    auto an = read_landmark_annotation(std::string(PERSONA_ASSETS_BUILD_DIR) + "/reference_head.glb");
    if (an) x.annotation = *an;
    else x.error = an.error().describe();
    return x;
  }();
  return r;
}

struct Shot {
  float yaw = 0, pitch = 0;
  glm::vec2 offset{0.0f};  // camera-space shift of the head (metres, x right, y up)
  std::map<std::string, float> weights;
  double time_s = 0;
};

struct Rendered {
  VideoFrame frame;
  std::vector<glm::vec2> truth;  // the annotated landmarks as the image shows them
  double iod = 0;                // outer eye corners, pixels
};

// Renders at 640x480 and hands the pixels over as a host RGBA buffer would be.
Rendered render(const Shot& shot) {
  Renderer& r = renderer();
  Rendered out;
  AvatarPose pose = AvatarPose::rest(*r.asset);
  NamedWeights named(*r.asset);
  EXPECT_TRUE(named.set(pose, shot.weights).empty());
  EXPECT_TRUE(r.engine->set_pose(r.id, pose).ok());
  RenderView view;
  view.width = 640;
  view.height = 480;
  view.yaw_deg = shot.yaw;
  view.pitch_deg = shot.pitch;
  view.clear_color = {0.45f, 0.5f, 0.55f, 1.0f};
  auto camera = r.engine->camera_for(r.id, view);
  EXPECT_TRUE(camera.ok());
  if (!camera.ok()) return out;
  camera->view = glm::translate(glm::mat4(1.0f), glm::vec3(shot.offset, 0.0f)) * camera->view;
  view.camera = *camera;
  auto image = r.engine->render_offscreen(r.id, view);
  EXPECT_TRUE(image.ok()) << image.error().describe();
  if (!image.ok()) return out;
  EXPECT_EQ(r.engine->validation_counts().total(), 0u) << "Vulkan validation messages (see the log)";
  auto frame = frame_from_host({image->rgba8.data(), image->rgba8.size(), int(image->width), int(image->height), 0,
                                PixelFormat::rgba8}, shot.time_s);
  EXPECT_TRUE(frame.ok());
  if (frame.ok()) out.frame = std::move(*frame);
  auto truth = rendered_landmarks(r.annotation, *r.asset, pose, image->view, image->projection, int(image->width),
                                  int(image->height));
  EXPECT_TRUE(truth.ok());
  if (truth.ok()) out.truth = *truth;
  if (out.truth.size() == 68) out.iod = double(glm::length(out.truth[45] - out.truth[36]));
  return out;
}

// Mean landmark error as a fraction of the outer-eye-corner distance.
double mean_error_iod(const Landmarks68& points, const Rendered& r) {
  double sum = 0;
  for (std::size_t k = 0; k < 68; ++k) sum += double(glm::length(points[k] - r.truth[k]));
  return sum / 68.0 / r.iod;
}

std::unique_ptr<LandmarkDetector> make_detector() {
  auto d = make_dlib_landmark_detector();
  EXPECT_TRUE(d.ok()) << d.error().describe();
  return d.ok() ? std::move(*d) : nullptr;
}

dlib::array2d<unsigned char> grey_of(const VideoFrame& f) {
  dlib::array2d<unsigned char> img(f.height, f.width);
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) {
      const std::uint8_t* p = &f.rgb[(std::size_t(y) * std::size_t(f.width) + std::size_t(x)) * 3];
      img[y][x] = std::uint8_t((299 * p[0] + 587 * p[1] + 114 * p[2] + 500) / 1000);
    }
  return img;
}

// The tracker's box mapping (detector_box_mapping) against what the HOG detector does on renders: for
// each view and expression, the detector's box is compared with the bounds of the landmarks the
// predictor finds from it. Measured over these 15 renders: see the printout (the figures in
// detector_box_mapping and the README come from it). Bounds: the constants within 0.02 face widths
// (offsets) and 3% (scale) of the measured means.
TEST(LandmarkBoxMapping, MatchesTheDetectorsBoxes) {
  ASSERT_TRUE(renderer().error.empty()) << renderer().error;
  ASSERT_TRUE(test::installed(PERSONA_DLIB_LANDMARK_MODEL, "libdlib-data"));
  dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
  dlib::shape_predictor predictor;
  dlib::deserialize(PERSONA_DLIB_LANDMARK_MODEL) >> predictor;
  std::vector<Shot> shots;
  for (float yaw : {-30.0f, -15.0f, 0.0f, 15.0f, 30.0f}) shots.push_back({yaw, 0, {}, {}, 0});
  for (float pitch : {-15.0f, 15.0f}) shots.push_back({0, pitch, {}, {}, 0});
  shots.push_back({0, 0, {0.03f, 0.02f}, {}, 0});
  shots.push_back({0, 0, {}, {{"jawOpen", 0.6f}}, 0});
  shots.push_back({0, 0, {}, {{"mouthSmileLeft", 1.0f}, {"mouthSmileRight", 1.0f}}, 0});
  shots.push_back({0, 0, {}, {{"eyeBlinkLeft", 1.0f}, {"eyeBlinkRight", 1.0f}}, 0});
  shots.push_back({0, 0, {}, {{"mouthPucker", 1.0f}}, 0});
  shots.push_back({20, 10, {}, {{"jawOpen", 0.3f}}, 0});
  shots.push_back({-20, -10, {}, {{"browInnerUp", 1.0f}}, 0});
  shots.push_back({10, -5, {-0.02f, 0.0f}, {{"mouthFunnel", 0.8f}}, 0});
  double sum[3] = {0, 0, 0}, sq[3] = {0, 0, 0};
  for (const Shot& s : shots) {
    const Rendered r = render(s);
    ASSERT_FALSE(r.frame.empty());
    const auto img = grey_of(r.frame);
    const std::vector<dlib::rectangle> faces = detector(img);
    ASSERT_EQ(faces.size(), 1u) << "yaw " << s.yaw << " pitch " << s.pitch;
    const dlib::full_object_detection shape = predictor(img, faces[0]);
    Landmarks68 points{};
    for (unsigned k = 0; k < 68; ++k)
      points[k] = {float(shape.part(k).x()) + 0.5f, float(shape.part(k).y()) + 0.5f};
    const FaceBox b = landmark_bounds(points);
    const FaceBox hog{float(faces[0].left()), float(faces[0].top()), float(faces[0].width()), float(faces[0].height())};
    const glm::vec2 c = landmark_centre(points);
    const double m[3] = {double((hog.centre().x - c.x) / b.width), double((hog.centre().y - c.y) / b.width),
                         double(hog.width / b.width)};
    for (int i = 0; i < 3; ++i) sum[i] += m[i], sq[i] += m[i] * m[i];
    std::printf("yaw %5.1f pitch %5.1f: dx %.4f, dy %.4f, scale %.4f\n", double(s.yaw), double(s.pitch), m[0], m[1], m[2]);
  }
  const double n = double(shots.size());
  double mean[3], sd[3];
  for (int i = 0; i < 3; ++i) {
    mean[i] = sum[i] / n;
    sd[i] = std::sqrt(std::max(0.0, sq[i] / n - mean[i] * mean[i]));
  }
  const BoxMapping used = detector_box_mapping();
  std::printf("HOG box from the landmarks over %zu renders: dx %.4f (sd %.4f), dy %.4f (sd %.4f), scale %.4f "
              "(sd %.4f) face widths; the tracker uses dx %.4f, dy %.4f, scale %.4f\n", shots.size(), mean[0], sd[0],
              mean[1], sd[1], mean[2], sd[2], double(used.dx), double(used.dy), double(used.scale));
  EXPECT_NEAR(used.dx, mean[0], 0.02);
  EXPECT_NEAR(used.dy, mean[1], 0.02);
  EXPECT_NEAR(used.scale, mean[2], 0.03 * mean[2]);
}

// A head turning (yaw +-25, pitch +-10), moving sideways and talking (jaw, smile, blink) over 40 frames
// at 25 fps: a face in every frame, found once and tracked after; the landmarks as close to the truth
// as detecting in every frame gets. Measured: 1 acquisition, 39 tracked frames; mean error 0.050 of the
// eye-corner distance (detection in every frame: see the printout), worst frame 0.079. Bounds: every
// frame has a face, at most 3 acquisitions, mean at most 0.065 and within 1.25 times the per-frame
// detection's, worst at most 0.10 (the single-render judge allows 0.06 frontal, 0.10 elsewhere). The
// detector's check every fourth frame against a detector that checks every frame: measured 0.0497
// against 0.050; bound: within 5%.
TEST(DlibLandmarks, TracksAMovingTalkingHead) {
  ASSERT_TRUE(renderer().error.empty()) << renderer().error;
  auto detector = make_detector();
  auto every_frame = make_detector();  // reset before each frame: detection only, for comparison
  DlibLandmarkConfig always;
  always.check_every = 1;
  auto checked = make_dlib_landmark_detector(always);  // the check on every tracked frame, for comparison
  ASSERT_TRUE(detector && every_frame && checked.ok());
  double sum_checked = 0;
  const int frames = 40;
  int acquired = 0, tracked = 0;
  double sum = 0, worst = 0, min_conf = 1, sum_detected = 0;
  std::vector<double> tracked_ms, detected_ms;
  const double two_pi = 2.0 * std::numbers::pi;
  for (int i = 0; i < frames; ++i) {
    Shot s;
    s.time_s = i / 25.0;
    s.yaw = float(25.0 * std::sin(two_pi * i / 40.0));
    s.pitch = float(10.0 * std::sin(two_pi * i / 27.0));
    s.offset = {float(0.02 * std::sin(two_pi * i / 33.0)), float(0.01 * std::cos(two_pi * i / 21.0))};
    const float smile = float(0.25 * (1.0 - std::cos(two_pi * i / 16.0)));
    s.weights = {{"jawOpen", float(0.25 * (1.0 - std::cos(two_pi * i / 10.0)))},
                 {"mouthSmileLeft", smile},
                 {"mouthSmileRight", smile},
                 {"eyeBlinkLeft", i % 13 == 6 ? 1.0f : 0.0f},
                 {"eyeBlinkRight", i % 13 == 6 ? 1.0f : 0.0f}};
    const Rendered r = render(s);
    ASSERT_FALSE(r.frame.empty());
    auto t0 = std::chrono::steady_clock::now();
    auto result = detector->process(r.frame);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_TRUE(result.ok()) << result.error().describe();
    ASSERT_TRUE(result->has_face()) << "frame " << i;
    EXPECT_EQ(result->time_s, s.time_s);
    acquired += result->mode == LandmarkMode::acquired;
    tracked += result->mode == LandmarkMode::tracked;
    if (result->mode == LandmarkMode::tracked) tracked_ms.push_back(ms);
    const double e = mean_error_iod(result->points, r);
    sum += e;
    worst = std::max(worst, e);
    min_conf = std::min(min_conf, double(result->confidence));

    auto with_check = (*checked)->process(r.frame);
    ASSERT_TRUE(with_check.ok() && with_check->has_face()) << "frame " << i;
    sum_checked += mean_error_iod(with_check->points, r);

    every_frame->reset();
    t0 = std::chrono::steady_clock::now();
    auto detected = every_frame->process(r.frame);
    detected_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    ASSERT_TRUE(detected.ok() && detected->has_face()) << "frame " << i;
    const double e_detected = mean_error_iod(detected->points, r);
    sum_detected += e_detected;
    std::printf("frame %2d yaw %6.1f pitch %6.1f: %-8s confidence %.3f, error %.4f (detected: %.4f)\n", i,
                double(s.yaw), double(s.pitch), to_string(result->mode), double(result->confidence), e, e_detected);
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
  };
  std::printf("%d frames: %d acquired, %d tracked; mean error %.4f (checking every frame %.4f, detecting every frame "
              "%.4f), worst %.4f of the eye-corner distance; lowest confidence %.3f; median %.2f ms per tracked frame, "
              "%.2f ms per detected frame (640x480)\n", frames, acquired, tracked, sum / frames, sum_checked / frames,
              sum_detected / frames, worst, min_conf, median(tracked_ms), median(detected_ms));
  EXPECT_GE(acquired, 1);
  EXPECT_LE(acquired, 3);
  EXPECT_EQ(acquired + tracked, frames);
  EXPECT_LE(sum / frames, 0.065);
  EXPECT_LE(sum / frames, 1.25 * sum_detected / frames);
  // Checking every fourth frame (and when the face looks different) loses nothing against every frame.
  EXPECT_LE(sum, 1.05 * sum_checked);
  EXPECT_LE(worst, 0.10);
}

// The head jumps 5 cm sideways between two frames (about 55 pixels, a third of the face's width): the
// box from the previous landmarks is off the face, the check sees the face where it went, and the frame
// starts again from that detection. Measured: error 0.029 of the eye-corner distance. Bound: 0.06.
TEST(DlibLandmarks, AJumpIsCaughtByTheCheck) {
  ASSERT_TRUE(renderer().error.empty()) << renderer().error;
  auto detector = make_detector();
  ASSERT_TRUE(detector);
  auto first = detector->process(render({0, 0, {}, {}, 0.0}).frame);
  ASSERT_TRUE(first.ok() && first->has_face());
  const Rendered jumped = render({0, 0, {0.05f, 0.0f}, {}, 0.04});
  auto after = detector->process(jumped.frame);
  ASSERT_TRUE(after.ok() && after->has_face());
  const double e = mean_error_iod(after->points, jumped);
  std::printf("after a jump of %.0f px: %s, error %.4f\n", double(jumped.truth[30].x - first->points[30].x),
              to_string(after->mode), e);
  EXPECT_EQ(after->mode, LandmarkMode::acquired);
  EXPECT_LT(e, 0.06);
}

// `src` scaled by `scale` (bilinear) with its top-left corner at (x0, y0) of `dst`.
void paste(const VideoFrame& src, float scale, int x0, int y0, VideoFrame& dst) {
  const int w = int(float(src.width) * scale), h = int(float(src.height) * scale);
  for (int y = 0; y < h && y0 + y < dst.height; ++y)
    for (int x = 0; x < w && x0 + x < dst.width; ++x) {
      const float sx = std::min((float(x) + 0.5f) / scale - 0.5f, float(src.width - 1));
      const float sy = std::min((float(y) + 0.5f) / scale - 0.5f, float(src.height - 1));
      const int ix = std::max(0, int(sx)), iy = std::max(0, int(sy));
      const int jx = std::min(ix + 1, src.width - 1), jy = std::min(iy + 1, src.height - 1);
      const float fx = std::max(0.0f, sx - float(ix)), fy = std::max(0.0f, sy - float(iy));
      for (int c = 0; c < 3; ++c) {
        auto at = [&](int px, int py) { return float(src.rgb[(std::size_t(py) * std::size_t(src.width) + std::size_t(px)) * 3 + std::size_t(c)]); };
        const float v = (1 - fy) * ((1 - fx) * at(ix, iy) + fx * at(jx, iy)) + fy * ((1 - fx) * at(ix, jy) + fx * at(jx, jy));
        dst.rgb[(std::size_t(y0 + y) * std::size_t(dst.width) + std::size_t(x0 + x)) * 3 + std::size_t(c)] = std::uint8_t(v + 0.5f);
      }
    }
}

VideoFrame canvas_like(const VideoFrame& f, int width, int height, double time_s) {
  VideoFrame out;
  out.width = width;
  out.height = height;
  out.time_s = time_s;
  out.rgb.resize(std::size_t(width) * std::size_t(height) * 3);
  for (std::size_t i = 0; i < out.rgb.size(); ++i) out.rgb[i] = f.rgb[i % 3];  // the render's background
  return out;
}

// Two faces side by side: the larger is taken at acquisition; when the other grows larger than the
// tracked one, the tracked one is kept. In an 1100-pixel frame downscaled to 320 the faces are below
// the detector's 80 pixels, so acquisition goes through the full-frame fallback.
TEST(DlibLandmarks, TheLargestFaceThenTheTrackedOne) {
  ASSERT_TRUE(renderer().error.empty()) << renderer().error;
  auto detector = make_detector();
  ASSERT_TRUE(detector);
  const Rendered head = render({0, 0, {}, {}, 0.0});
  ASSERT_FALSE(head.frame.empty());
  // Frame 1: the head at full size on the left, at 0.6 on the right.
  VideoFrame first = canvas_like(head.frame, 1100, 480, 0.0);
  paste(head.frame, 1.0f, 0, 0, first);
  paste(head.frame, 0.6f, 700, 96, first);
  auto a = detector->process(first);
  ASSERT_TRUE(a.ok() && a->has_face());
  EXPECT_EQ(a->mode, LandmarkMode::acquired);
  const double error_first = mean_error_iod(a->points, head);
  // Frame 2: the left head shrinks to 0.9, the right one grows to full size.
  VideoFrame second = canvas_like(head.frame, 1100, 480, 0.04);
  paste(head.frame, 0.9f, 32, 24, second);
  paste(head.frame, 1.0f, 460, 0, second);
  auto b = detector->process(second);
  ASSERT_TRUE(b.ok() && b->has_face());
  Rendered left = head;
  for (auto& p : left.truth) p = glm::vec2(32.0f, 24.0f) + p * 0.9f;
  left.iod *= 0.9;
  const double error_second = mean_error_iod(b->points, left);
  std::printf("two faces: the larger at %.0f px (error %.4f), then the tracked one at %.0f px (%s, error %.4f)\n",
              double(a->points[30].x), error_first, double(b->points[30].x), to_string(b->mode), error_second);
  EXPECT_LT(a->points[30].x, 640.0f);
  EXPECT_LT(error_first, 0.06);
  EXPECT_EQ(b->mode, LandmarkMode::tracked);
  EXPECT_LT(b->points[30].x, 460.0f);
  EXPECT_LT(error_second, 0.06);
}

// The face leaves (the camera sees the back of the head, then an empty frame) and returns: no face is
// reported as such, and the face is acquired again. The back of the head comes two frames after the
// acquisition, before the detector's check is due (every fourth tracked frame): the appearance test
// between checks must call it.
TEST(DlibLandmarks, NoFaceIsReportedAndTheFaceReacquired) {
  ASSERT_TRUE(renderer().error.empty()) << renderer().error;
  auto detector = make_detector();
  ASSERT_TRUE(detector);
  auto face = detector->process(render({0, 0, {}, {}, 0.0}).frame);
  ASSERT_TRUE(face.ok() && face->has_face());
  auto face2 = detector->process(render({5, 0, {}, {}, 0.04}).frame);
  ASSERT_TRUE(face2.ok());
  EXPECT_EQ(face2->mode, LandmarkMode::tracked);

  auto back = detector->process(render({180, 0, {}, {}, 0.08}).frame);
  ASSERT_TRUE(back.ok()) << back.error().describe();
  EXPECT_FALSE(back->has_face());
  EXPECT_EQ(back->confidence, 0.0f);
  std::printf("back of the head: %s\n", to_string(back->mode));

  std::vector<std::uint8_t> grey(640 * 480, 128);
  auto empty_frame = frame_from_host({grey.data(), grey.size(), 640, 480, 0, PixelFormat::grey8}, 0.12);
  ASSERT_TRUE(empty_frame.ok());
  auto empty = detector->process(*empty_frame);
  ASSERT_TRUE(empty.ok());
  EXPECT_FALSE(empty->has_face());

  auto again = detector->process(render({-5, 0, {}, {}, 0.16}).frame);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->mode, LandmarkMode::acquired);
}

// The packed predictor the detector uses against dlib's own on the same renders and boxes: the
// same parts, to the pixel (the same arithmetic in the same order), at a fraction of the time.
TEST(PackedShapePredictor, MatchesDlib) {
  ASSERT_TRUE(renderer().error.empty()) << renderer().error;
  ASSERT_TRUE(test::installed(PERSONA_DLIB_LANDMARK_MODEL, "libdlib-data"));
  dlib::shape_predictor reference;
  dlib::deserialize(PERSONA_DLIB_LANDMARK_MODEL) >> reference;
  std::ifstream in(PERSONA_DLIB_LANDMARK_MODEL, std::ios::binary);
  const PackedShapePredictor packed = PackedShapePredictor::deserialize(in);
  ASSERT_EQ(packed.num_parts(), reference.num_parts());
  dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
  std::vector<double> dlib_ms, packed_ms;
  int compared = 0;
  for (const Shot& s : {Shot{0, 0, {}, {}, 0}, Shot{25, -10, {}, {{"jawOpen", 0.5f}}, 0},
                        Shot{-20, 12, {0.02f, 0.01f}, {{"mouthSmileLeft", 1.0f}}, 0}}) {
    const Rendered r = render(s);
    ASSERT_FALSE(r.frame.empty());
    const auto img = grey_of(r.frame);
    const std::vector<dlib::rectangle> faces = detector(img);
    ASSERT_EQ(faces.size(), 1u);
    cv::Mat grey(int(img.nr()), int(img.nc()), CV_8U);
    for (long y = 0; y < img.nr(); ++y)
      for (long x = 0; x < img.nc(); ++x) grey.at<std::uint8_t>(int(y), int(x)) = img[y][x];
    // The detector's box, and boxes shifted and scaled from it, as tracking gives them.
    for (const dlib::rectangle& box : {faces[0], dlib::translate_rect(faces[0], 9, -6),
                                       dlib::centered_rect(faces[0], faces[0].width() * 11 / 10, faces[0].height() * 11 / 10)}) {
      auto t0 = std::chrono::steady_clock::now();
      const dlib::full_object_detection a = reference(img, box);
      dlib_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      t0 = std::chrono::steady_clock::now();
      const dlib::full_object_detection b = packed(dlib::cv_image<unsigned char>(grey), box);
      packed_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      ASSERT_EQ(a.num_parts(), b.num_parts());
      for (unsigned long k = 0; k < a.num_parts(); ++k) EXPECT_EQ(a.part(k), b.part(k)) << "part " << k;
      ++compared;
    }
  }
  std::sort(dlib_ms.begin(), dlib_ms.end());
  std::sort(packed_ms.begin(), packed_ms.end());
  std::printf("%d predictions identical; median %.2f ms with dlib's predictor, %.2f ms packed\n", compared,
              dlib_ms[dlib_ms.size() / 2], packed_ms[packed_ms.size() / 2]);
  // A corrupt model is an error, not a crash.
  std::istringstream junk(std::string("\x01\x02\x03 not a model", 16));
  EXPECT_THROW(PackedShapePredictor::deserialize(junk), dlib::serialization_error);
}

TEST(DlibLandmarks, BadInputIsAnError) {
  DlibLandmarkConfig missing;
  missing.model_path = "/nonexistent/shape_predictor.dat";
  auto r = make_dlib_landmark_detector(missing);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::not_found);
  // A file that is not a shape predictor.
  const test::TempDir tmp;
  const std::filesystem::path junk = tmp / "junk.dat";
  {
    std::ofstream out(junk, std::ios::binary);
    for (int i = 0; i < 4096; ++i) out.put(char((i * 37) & 0xff));
  }
  DlibLandmarkConfig not_a_model;
  not_a_model.model_path = junk.string();
  auto junk_result = make_dlib_landmark_detector(not_a_model);
  ASSERT_FALSE(junk_result.ok());
  EXPECT_EQ(junk_result.error().code, ErrorCode::invalid_data) << junk_result.error().describe();
  auto detector = make_detector();
  ASSERT_TRUE(detector);
  VideoFrame broken;
  broken.width = 10;
  broken.height = 10;
  broken.rgb.resize(5);
  EXPECT_EQ(detector->process(broken).error().code, ErrorCode::invalid_argument);
  EXPECT_EQ(detector->process(VideoFrame{}).error().code, ErrorCode::invalid_argument);
  DlibLandmarkConfig never_checked;
  never_checked.check_every = 0;
  auto unchecked = make_dlib_landmark_detector(never_checked);
  ASSERT_FALSE(unchecked.ok());
  EXPECT_EQ(unchecked.error().code, ErrorCode::invalid_argument);
}

}  // namespace
}  // namespace persona
