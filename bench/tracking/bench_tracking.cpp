// bench_tracking: medians of the video path's steps at 640x480 on renders of the reference head (a
// talking, turning head): the landmark detector per tracked frame (and with its check on every frame),
// dlib's shape predictor alone from
// the same boxes and the packed one the detector uses (the floor of the landmark step), the per-frame solve in video and joint
// mode, the pupils, the whole tracker per frame, the identity fit and the deformation transfer of the 46
// units. One thread. Results:
// docs/perf.md.
//
//   bench_tracking [--frames N]      (VK_ICD_FILENAMES selects the driver for the renders)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <vector>

#include <dlib/image_processing.h>
#include <dlib/opencv/cv_image.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "persona/assets/face_model.h"
#include "persona/core/blendshapes.h"
#include "persona/core/log.h"
#include "persona/engine/engine.h"
#include "persona/engine/gltf_loader.h"
#include "persona/engine/retarget.h"
#include "persona/tracker/face.h"
#include "persona/tracker/frame_solver.h"
#include "persona/tracker/eyes.h"
#include "persona/tracker/landmarks.h"
#include "persona/tracker/tracker.h"
#include "packed_shape_predictor.h"

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}
double mean(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v) sum += x;
  return v.empty() ? 0.0 : sum / double(v.size());
}
double percentile90(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[std::min(v.size() - 1, v.size() * 9 / 10)];
}
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

int fail(const persona::Error& e) {
  std::fprintf(stderr, "bench_tracking: %s\n", e.describe().c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace persona;
  int frames = 60;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--frames") == 0) frames = std::max(5, std::atoi(argv[i + 1]));
  set_log_level(LogLevel::warn);

  auto model = load_face_model(std::string(PERSONA_ASSETS_BUILD_DIR) + "/face_model.bin");
  if (!model) return fail(model.error());
  auto asset = load_gltf(std::string(PERSONA_ASSETS_BUILD_DIR) + "/reference_head.glb");
  if (!asset) return fail(asset.error());
  EngineConfig engine_config;
  engine_config.validation = false;
  auto engine = Engine::create(engine_config);
  if (!engine) return fail(engine.error());
  auto id = (*engine)->add_avatar(*asset);
  if (!id) return fail(id.error());
  const ArkitBinding binding = bind_arkit(**asset);

  // The frames: neutral first, then the jaw, a smile and the head moving.
  std::vector<VideoFrame> video;
  face::PinholeCamera camera;
  for (int i = 0; i < frames; ++i) {
    const double t = i / 30.0;
    FaceState s;
    s.unit(Unit::jawOpen) = float(0.3 * (1.0 - std::cos(2.0 * 3.14159265 * t / 0.9)) * (i > 0));
    s.unit(Unit::mouthSmile_L) = s.unit(Unit::mouthSmile_R) = float(0.2 * (1.0 - std::cos(t)) * (i > 0));
    apply_arkit_weights(binding, s.arkit(), *(*engine)->pose(*id));
    RenderView view;
    view.width = 640;
    view.height = 480;
    view.yaw_deg = float(20.0 * std::sin(t) * (i > 0));
    view.pitch_deg = float(8.0 * std::sin(1.3 * t) * (i > 0));
    view.clear_color = {0.45f, 0.5f, 0.55f, 1.0f};
    auto image = (*engine)->render_offscreen(*id, view);
    if (!image) return fail(image.error());
    camera = face::PinholeCamera{0.5 * image->projection[0][0] * image->width, 0.5 * image->width, 0.5 * image->height};
    auto frame = frame_from_host({image->rgba8.data(), image->rgba8.size(), int(image->width), int(image->height), 0,
                                  PixelFormat::rgba8}, t);
    if (!frame) return fail(frame.error());
    video.push_back(std::move(*frame));
  }

  // Landmarks per frame (the first acquires), and the predictor alone from the same boxes.
  auto detector = make_dlib_landmark_detector();
  if (!detector) return fail(detector.error());
  dlib::shape_predictor predictor;
  dlib::deserialize(PERSONA_DLIB_LANDMARK_MODEL) >> predictor;
  std::ifstream model_file(PERSONA_DLIB_LANDMARK_MODEL, std::ios::binary);
  const PackedShapePredictor packed = PackedShapePredictor::deserialize(model_file);
  DlibLandmarkConfig always;
  always.check_every = 1;
  auto checked = make_dlib_landmark_detector(always);
  if (!checked) return fail(checked.error());
  std::vector<FrameLandmarks> found;
  std::vector<double> landmark_ms, checked_ms, predictor_ms, packed_ms;
  for (const VideoFrame& f : video) {
    const auto t0 = Clock::now();
    auto r = (*detector)->process(f);
    const double ms = ms_since(t0);
    if (!r) return fail(r.error());
    if (!r->has_face()) return fail(Error{ErrorCode::invalid_data, "no face in a render", "bench_tracking"});
    if (r->mode == LandmarkMode::tracked) landmark_ms.push_back(ms);
    const auto tc = Clock::now();
    auto c = (*checked)->process(f);
    const double check_ms = ms_since(tc);
    if (!c) return fail(c.error());
    if (c->mode == LandmarkMode::tracked) checked_ms.push_back(check_ms);
    dlib::array2d<dlib::rgb_pixel> img(f.height, f.width);
    for (int y = 0; y < f.height; ++y)
      for (int x = 0; x < f.width; ++x) {
        const std::uint8_t* p = &f.rgb[(std::size_t(y) * std::size_t(f.width) + std::size_t(x)) * 3];
        img[y][x] = dlib::rgb_pixel(p[0], p[1], p[2]);
      }
    const dlib::rectangle box(long(r->box.left), long(r->box.top), long(r->box.left + r->box.width),
                              long(r->box.top + r->box.height));
    const auto t1 = Clock::now();
    const dlib::full_object_detection shape = predictor(img, box);
    predictor_ms.push_back(ms_since(t1));
    if (shape.num_parts() != 68) return fail(Error{ErrorCode::internal, "predictor gave no shape", "bench_tracking"});
    cv::Mat grey;
    cv::cvtColor(cv::Mat(f.height, f.width, CV_8UC3, const_cast<std::uint8_t*>(f.rgb.data())), grey, cv::COLOR_RGB2GRAY);
    const auto t2 = Clock::now();
    const dlib::full_object_detection packed_shape = packed(dlib::cv_image<unsigned char>(grey), box);
    packed_ms.push_back(ms_since(t2));
    if (packed_shape.num_parts() != 68) return fail(Error{ErrorCode::internal, "packed predictor gave no shape", "bench_tracking"});
    found.push_back(*r);
  }

  // The user's face: identity fit (5 runs), deformation transfer (3 runs).
  std::vector<double> fit_ms, transfer_ms;
  face::IdentityFit fit;
  for (int k = 0; k < 5; ++k) {
    const auto t0 = Clock::now();
    auto r = face::fit_identity(*model, found.front().points, camera);
    fit_ms.push_back(ms_since(t0));
    if (!r) return fail(r.error());
    fit = *r;
  }
  Eigen::MatrixXf units;
  for (int k = 0; k < 3; ++k) {
    const auto t0 = Clock::now();
    auto dt = face::DeformationTransfer::create(*model, fit.neutral);
    if (!dt) return fail(dt.error());
    auto u = dt->transfer_units();
    transfer_ms.push_back(ms_since(t0));
    if (!u) return fail(u.error());
    units = *u;
  }

  // The per-frame solve, video and joint (a constant phoneme target: its cost, not its value, counts).
  auto solver = face::FrameSolver::create(*model, face::UserFace{fit.neutral, units}, camera);
  if (!solver) return fail(solver.error());
  const Eigen::VectorXd target = Eigen::VectorXd::Constant(46, 0.05);
  const face::PhonemeTarget phoneme{target, 0.0};
  std::vector<double> video_ms, joint_ms;
  for (int mode = 0; mode < 2; ++mode) {
    face::FrameState state = solver->start_state(fit.pose);
    for (std::size_t i = 1; i < found.size(); ++i) {
      const auto t0 = Clock::now();
      auto r = solver->solve(&found[i].points, mode ? &target : nullptr, state);
      (mode ? joint_ms : video_ms).push_back(ms_since(t0));
      if (!r) return fail(r.error());
      state = *r;
    }
  }

  // The pupils alone, and the whole tracker per frame (face::Tracker in joint mode: landmarks, the
  // solve, the eyes from the pupils), as `persona track` runs it; the first frame (the identity fit) apart.
  std::vector<double> pupil_ms, tracker_ms;
  for (std::size_t i = 0; i < video.size(); ++i) {
    const auto t0 = Clock::now();
    auto r = locate_pupils(video[i], found[i]);
    pupil_ms.push_back(ms_since(t0));
    if (!r) return fail(r.error());
  }
  {
    auto d = make_dlib_landmark_detector();
    if (!d) return fail(d.error());
    face::TrackerConfig tc;
    tc.horizontal_fov_deg = 2.0 * std::atan(0.5 * video.front().width / camera.focal_px) * 180.0 / 3.14159265358979;
    auto tracker = face::Tracker::create(*model, std::move(*d), video.front().width, video.front().height, tc);
    if (!tracker) return fail(tracker.error());
    for (std::size_t i = 0; i < video.size(); ++i) {
      const auto t0 = Clock::now();
      auto r = tracker->track(video[i], &phoneme);
      const double ms = ms_since(t0);
      if (!r) return fail(r.error());
      if (i > 0 && r->landmarks.mode == LandmarkMode::tracked) tracker_ms.push_back(ms);
    }
  }

  std::printf("device: %s; %d frames at 640x480 (%zu tracked)\n", (*engine)->device_name().c_str(), frames,
              landmark_ms.size());
  std::printf("| step | median ms |\n|---|---|\n");
  std::printf("| landmarks per tracked frame (detector: predictor, the check every few frames) | %.2f |\n", median(landmark_ms));
  std::printf("| the same, mean / 90th percentile | %.2f / %.2f |\n", mean(landmark_ms), percentile90(landmark_ms));
  std::printf("| landmarks per tracked frame, the check on every frame (check_every 1) | %.2f |\n", median(checked_ms));
  std::printf("| dlib shape predictor alone | %.2f |\n", median(predictor_ms));
  std::printf("| packed shape predictor alone (the detector's) | %.2f |\n", median(packed_ms));
  std::printf("| per-frame solve, video | %.2f |\n", median(video_ms));
  std::printf("| per-frame solve, joint | %.2f |\n", median(joint_ms));
  std::printf("| landmarks + joint solve | %.2f |\n", median(landmark_ms) + median(joint_ms));
  std::printf("| pupils (locate_pupils) | %.2f |\n", median(pupil_ms));
  std::printf("| whole tracker per frame, joint (face::Tracker: landmarks, solve, eyes) | %.2f |\n", median(tracker_ms));
  std::printf("| the same, mean / 90th percentile | %.2f / %.2f |\n", mean(tracker_ms), percentile90(tracker_ms));
  std::printf("| identity fit | %.1f |\n", median(fit_ms));
  std::printf("| deformation transfer, 46 units | %.0f |\n", median(transfer_ms));
  return 0;
}
