// persona track: a face video -> head pose, 46 unit coefficients, ARKit weights, landmarks and confidence
// per frame (video mode: landmarks, the identity fit on the first frame with a face, deformation transfer,
// the per-frame solve). Audio and joint modes are to follow. Output:
//   {"fps", "mode", "frames": [{"t", "confidence", "landmarks": 68 x [x, y] pixels (empty without a face),
//     "rotation": [w, x, y, z], "translation": [x, y, z] (FaceState's camera frame: x right, y up, z toward
//     the viewer, metres; facing the camera is the identity), "coefficients": 46, "arkit": {name: weight}}]}
// Pose and coefficients start at the first frame with a face and are held through frames without one.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>

#include <nlohmann/json.hpp>

#include "command.h"
#include "persona/assets/face_model.h"
#include "persona/core/blendshapes.h"
#include "persona/core/log.h"
#include "persona/tracker/frame_solver.h"
#include "persona/tracker/landmarks.h"
#include "persona/tracker/video.h"

namespace persona::cli {
namespace {

struct TrackOptions {
  std::string video;
  std::string out;
  double fps = 25.0;  // for a folder of images
  std::string face_model = std::string(PERSONA_ASSETS_BUILD_DIR) + "/face_model.bin";
  double fov_deg = face::PinholeCamera::kDefaultHorizontalFovDeg;
};

int fail_with(const Error& e) {
  log::error("{}", e.describe());
  return exit_code_for(e);
}

double round_ms(double t) { return std::round(t * 1000.0) / 1000.0; }

int run_track(const TrackOptions& o) {
  if (o.out.size() < 5 || o.out.substr(o.out.size() - 5) != ".json")
    return fail_with(Error{ErrorCode::invalid_argument, "--out must end in .json", o.out});
  auto model = load_face_model(o.face_model);
  if (!model) return fail_with(model.error());
  std::error_code ec;
  auto source = std::filesystem::is_directory(o.video, ec) ? open_image_sequence(o.video, o.fps) : open_video_file(o.video);
  if (!source) return fail_with(source.error());
  auto detector = make_dlib_landmark_detector();
  if (!detector) return fail_with(detector.error());
  const face::PinholeCamera camera = face::PinholeCamera::for_frame((*source)->width(), (*source)->height(), o.fov_deg);

  std::optional<face::FrameSolver> solver;
  face::FrameState state;
  nlohmann::json frames = nlohmann::json::array();
  int with_face = 0;
  for (;;) {
    auto next = (*source)->next();
    if (!next) return fail_with(next.error());
    if (!next->has_value()) break;
    const VideoFrame& frame = **next;
    auto lm = (*detector)->process(frame);
    if (!lm) return fail_with(lm.error());
    nlohmann::json f;
    f["t"] = round_ms(frame.time_s);
    f["confidence"] = lm->confidence;
    f["landmarks"] = nlohmann::json::array();
    if (lm->has_face()) {
      ++with_face;
      for (const glm::vec2& p : lm->points) f["landmarks"].push_back({p.x, p.y});
      if (!solver) {
        // The first frame with a face is taken as neutral: the user's identity and blendshapes.
        auto fit = face::fit_identity(*model, lm->points, camera);
        if (!fit) return fail_with(fit.error());
        auto transfer = face::DeformationTransfer::create(*model, fit->neutral);
        if (!transfer) return fail_with(transfer.error());
        auto units = transfer->transfer_units();
        if (!units) return fail_with(units.error());
        auto created = face::FrameSolver::create(*model, face::UserFace{fit->neutral, *units}, camera);
        if (!created) return fail_with(created.error());
        solver.emplace(std::move(*created));
        state = solver->start_state(fit->pose);
        log::info("track: identity fitted at {:.3f} s ({:.2f} px rms)", frame.time_s, fit->rms_px);
      }
      auto solved = solver->solve(&lm->points, nullptr, state);
      if (!solved) return fail_with(solved.error());
      state = *solved;
    }
    if (solver) {
      const FaceState face_state = face::to_face_state(state, frame.time_s, frames.size());
      const auto& r = face_state.pose.rotation;  // x, y, z, w
      f["rotation"] = {r[3], r[0], r[1], r[2]};
      f["translation"] = face_state.pose.translation;
      f["coefficients"] = face_state.units;
      const auto arkit = face_state.arkit();
      nlohmann::json named = nlohmann::json::object();
      for (std::size_t i = 0; i < kNumArkit; ++i) named[std::string(arkit_names()[i])] = arkit[i];
      f["arkit"] = named;
    }
    frames.push_back(std::move(f));
  }
  nlohmann::json out;
  out["fps"] = (*source)->fps();
  out["mode"] = "video";
  out["frames"] = std::move(frames);
  std::ofstream file(o.out);
  if (!file) return fail_with(Error{ErrorCode::io, "cannot open for writing", o.out});
  file << out.dump() << "\n";
  if (!file) return fail_with(Error{ErrorCode::io, "write failed", o.out});
  log::info("track: {} frames, {} with a face -> {}", out["frames"].size(), with_face, o.out);
  return kOk;
}

PERSONA_COMMAND(
    "track", "Head pose, 46 unit coefficients and ARKit weights per frame from a face video (video mode)",
    [](CLI::App& sub) {
      auto o = std::make_shared<TrackOptions>();
      sub.add_option("--video", o->video, "face video (mp4, avi, webm, mpg ...) or a folder of images")->required();
      sub.add_option("--fps", o->fps, "frame rate of a folder of images")->check(CLI::Range(1.0, 1000.0))->capture_default_str();
      sub.add_option("--out", o->out, "output file (.json)")->required();
      sub.add_option("--fov", o->fov_deg, "the camera's horizontal field of view, degrees")
          ->check(CLI::Range(10.0, 150.0))
          ->capture_default_str();
      sub.add_option("--face-model", o->face_model, "face model (face_model.bin)")->capture_default_str();
      return [o] { return run_track(*o); };
    });

}  // namespace
}  // namespace persona::cli
