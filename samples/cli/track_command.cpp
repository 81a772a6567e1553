// persona track: a face video (and its speech) -> head pose, 46 unit coefficients, ARKit weights, landmarks
// and confidence per frame. Video mode: landmarks, the identity fit on the first frame with a face,
// deformation transfer, the per-frame solve. Joint mode (the default with --audio) adds the phoneme term
// M p^t at each frame's time; audio mode uses the speech alone (no landmarks, the pose held). Output:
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
#include "speech_support.h"
#include "persona/assets/face_model.h"
#include "persona/core/blendshapes.h"
#include "persona/core/log.h"
#include "persona/tracker/animation.h"
#include "persona/tracker/frame_solver.h"
#include "persona/tracker/landmarks.h"
#include "persona/tracker/phoneme_map.h"
#include "persona/tracker/video.h"

namespace persona::cli {
namespace {

struct TrackOptions {
  std::string video;
  std::string out;
  double fps = 25.0;  // for a folder of images
  std::string mode;   // joint (default with --audio), video (default without), audio
  SpeechRequest speech;
  std::string phoneme_map = std::string(PERSONA_ASSETS_DIR) + "/phoneme_map/phone_to_units.json";
  double w_phoneme = 15.0;
  double w_smooth = 10.0;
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
  const std::string mode = o.mode.empty() ? (o.speech.audio.empty() ? "video" : "joint") : o.mode;
  if (mode != "video" && o.speech.audio.empty())
    return fail_with(Error{ErrorCode::invalid_argument, "--mode " + mode + " needs --audio", "track"});
  // The phoneme term's target at any time, from the speech's timed phones.
  std::optional<animation::PhonemeMap> map;
  std::optional<animation::Coarticulator> coarticulator;
  if (mode != "video") {
    double duration = 0;
    auto alignment = align_speech(o.speech, "track", duration);
    if (!alignment) return fail_with(alignment.error());
    auto m = animation::load_phoneme_map(o.phoneme_map);
    if (!m) return fail_with(m.error());
    map = std::move(*m);
    auto c = animation::Coarticulator::create(*alignment);
    if (!c) return fail_with(c.error());
    coarticulator = std::move(*c);
  }
  auto model = load_face_model(o.face_model);
  if (!model) return fail_with(model.error());
  std::error_code ec;
  auto source = std::filesystem::is_directory(o.video, ec) ? open_image_sequence(o.video, o.fps) : open_video_file(o.video);
  if (!source) return fail_with(source.error());
  std::unique_ptr<LandmarkDetector> detector;
  if (mode != "audio") {
    auto d = make_dlib_landmark_detector();
    if (!d) return fail_with(d.error());
    detector = std::move(*d);
  }
  const face::PinholeCamera camera = face::PinholeCamera::for_frame((*source)->width(), (*source)->height(), o.fov_deg);

  face::FrameSolverConfig solver_config;
  solver_config.phoneme_weight = o.w_phoneme;
  solver_config.smooth_weight = o.w_smooth;
  std::optional<face::FrameSolver> solver;
  face::FrameState state;
  if (mode == "audio") {
    // No identity to fit: the generic face, facing the camera.
    auto created = face::FrameSolver::create(*model, face::UserFace{model->neutral, model->units}, camera, solver_config);
    if (!created) return fail_with(created.error());
    solver.emplace(std::move(*created));
    state = solver->start_state(face::RigidPose{});
  }
  nlohmann::json frames = nlohmann::json::array();
  int with_face = 0;
  for (;;) {
    auto next = (*source)->next();
    if (!next) return fail_with(next.error());
    if (!next->has_value()) break;
    const VideoFrame& frame = **next;
    Eigen::VectorXd target;
    if (coarticulator) target = animation::phoneme_target(*map, coarticulator->weights(frame.time_s)).head(46);
    const Eigen::VectorXd* phonemes = coarticulator ? &target : nullptr;
    auto lm = mode == "audio" ? Result<FrameLandmarks>(FrameLandmarks{}) : detector->process(frame);
    if (!lm) return fail_with(lm.error());
    lm->time_s = frame.time_s;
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
        auto created = face::FrameSolver::create(*model, face::UserFace{fit->neutral, *units}, camera, solver_config);
        if (!created) return fail_with(created.error());
        solver.emplace(std::move(*created));
        state = solver->start_state(fit->pose);
        log::info("track: identity fitted at {:.3f} s ({:.2f} px rms)", frame.time_s, fit->rms_px);
      }
      auto solved = solver->solve(&lm->points, phonemes, state);
      if (!solved) return fail_with(solved.error());
      state = *solved;
    } else if (solver && phonemes) {
      // No face in this frame (or audio mode): the speech alone moves the face.
      auto solved = solver->solve(nullptr, phonemes, state);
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
  out["mode"] = mode;
  out["frames"] = std::move(frames);
  std::ofstream file(o.out);
  if (!file) return fail_with(Error{ErrorCode::io, "cannot open for writing", o.out});
  file << out.dump() << "\n";
  if (!file) return fail_with(Error{ErrorCode::io, "write failed", o.out});
  log::info("track: {} frames, {} with a face -> {}", out["frames"].size(), with_face, o.out);
  return kOk;
}

PERSONA_COMMAND(
    "track", "Head pose, 46 unit coefficients and ARKit weights per frame from a face video and its speech",
    [](CLI::App& sub) {
      auto o = std::make_shared<TrackOptions>();
      sub.add_option("--video", o->video, "face video (mp4, avi, webm, mpg ...) or a folder of images")->required();
      sub.add_option("--fps", o->fps, "frame rate of a folder of images")->check(CLI::Range(1.0, 1000.0))->capture_default_str();
      auto* audio = sub.add_option("--audio", o->speech.audio, "the speech of the video (WAV, FLAC, Ogg, ...)");
      auto* text = sub.add_option("--text", o->speech.text, "the script spoken in the audio");
      auto* text_file = sub.add_option("--text-file", o->speech.text_file, "... read from a file");
      text->excludes(text_file);
      text->needs(audio);
      text_file->needs(audio);
      sub.add_option("--mode", o->mode, "joint (default with --audio), video (default without), audio")
          ->check(CLI::IsMember({"joint", "video", "audio"}));
      sub.add_option("--phoneme-map", o->phoneme_map, "phone-to-units table (JSON)")->capture_default_str();
      sub.add_option("--w-phoneme", o->w_phoneme, "weight of the phoneme term")->check(CLI::NonNegativeNumber)->capture_default_str();
      sub.add_option("--w-smooth", o->w_smooth, "weight of the smoothness term")->check(CLI::NonNegativeNumber)->capture_default_str();
      sub.add_option("--out", o->out, "output file (.json)")->required();
      sub.add_option("--fov", o->fov_deg, "the camera's horizontal field of view, degrees")
          ->check(CLI::Range(10.0, 150.0))
          ->capture_default_str();
      sub.add_option("--face-model", o->face_model, "face model (face_model.bin)")->capture_default_str();
      return [o] { return run_track(*o); };
    });

}  // namespace
}  // namespace persona::cli
