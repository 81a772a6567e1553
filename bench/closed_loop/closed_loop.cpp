#include "closed_loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <optional>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "persona/assets/face_model.h"
#include "persona/core/blendshapes.h"
#include "persona/core/face_state.h"
#include "persona/core/log.h"
#include "persona/engine/engine.h"
#include "persona/engine/gltf_loader.h"
#include "persona/engine/retarget.h"
#include "persona/tracker/animation.h"
#include "persona/tracker/audio.h"
#include "persona/tracker/face.h"
#include "persona/tracker/frame_solver.h"
#include "persona/tracker/landmarks.h"
#include "persona/tracker/phoneme_map.h"
#include "persona/tracker/speech.h"
#include "persona/tracker/synth.h"
#include "persona/tracker/tracker.h"
#include "persona/tracker/video.h"

namespace persona::bench {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// 0 at t = 0, 1 from 0.5 s on: every motion of the truth starts from the neutral first frame the
// identity fit needs.
double onset(double t) {
  const double x = std::clamp(t / 0.5, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}
double raised(double t, double period, double phase = 0.0) { return 0.5 - 0.5 * std::cos(kTwoPi * t / period + phase); }

// What the audio path cannot know: brows, blinks, gaze and a smile, each on a clock of its own.
void add_own_motion(double t, FaceState& s) {
  const double e = onset(t);
  s.unit(Unit::browInnerUp) = float(0.5 * e * raised(t, 2.7));
  s.unit(Unit::browOuterUp_L) = s.unit(Unit::browOuterUp_R) = float(0.4 * e * raised(t, 3.1, 1.0));
  double blink = 0.0;
  for (double centre = 1.0; centre < t + 1.0; centre += 2.2) blink = std::max(blink, 1.0 - std::abs(t - centre) / 0.08);
  s.unit(Unit::eyeBlink_L) = s.unit(Unit::eyeBlink_R) = float(std::max(0.0, blink));
  const double gaze = 0.4 * e * std::sin(kTwoPi * t / 3.3);
  // Looking to the subject's left: the left eye out, the right eye in (and the other way round).
  s.unit(Unit::eyeOut_L) = s.unit(Unit::eyeIn_R) = float(std::max(0.0, gaze));
  s.unit(Unit::eyeIn_L) = s.unit(Unit::eyeOut_R) = float(std::max(0.0, -gaze));
  const float smile = float(0.4 * e * raised(t, 4.1, 2.0));
  s.unit(Unit::mouthSmile_L) = std::max(s.unit(Unit::mouthSmile_L), smile);
  s.unit(Unit::mouthSmile_R) = std::max(s.unit(Unit::mouthSmile_R), smile);
}

enum Region { kMouth, kEyes, kBrows, kRegions };
Region region_of(Unit u);

// A speaker does not articulate exactly as the matrix M predicts: each phone of the truth is said
// with a mouth opening of its own, 0.6 to 1.4 times the audio path's (JALI's observation that
// loudness and stress scale the jaw and lips), interpolated between phone centres. The audio path,
// which does not hear this, then errs on the mouth as it would on a real face; the video sees it.
void vary_articulation(const std::vector<TimedPhone>& phones, std::mt19937& rng, std::vector<FaceState>& frames) {
  std::uniform_real_distribution<double> scale(0.6, 1.4);
  std::vector<std::pair<double, double>> knots;  // (phone centre, scale)
  for (const TimedPhone& p : phones) knots.emplace_back(0.5 * (p.start + p.end), scale(rng));
  if (knots.empty()) return;
  for (FaceState& s : frames) {
    auto hi = std::lower_bound(knots.begin(), knots.end(), s.time_s,
                               [](const std::pair<double, double>& k, double t) { return k.first < t; });
    double f = hi == knots.end() ? knots.back().second : hi->second;
    if (hi != knots.begin() && hi != knots.end()) {
      const auto lo = hi - 1;
      const double w = (s.time_s - lo->first) / std::max(hi->first - lo->first, 1e-9);
      f = lo->second + w * (hi->second - lo->second);
    }
    for (std::size_t u = 0; u < kNumUnits; ++u)
      if (region_of(Unit(u)) == kMouth) s.units[u] = std::clamp(float(f * s.units[u]), 0.0f, 1.0f);
  }
}

Region region_of(Unit u) {
  const std::string_view n = name(u);
  if (n.starts_with("brow")) return kBrows;
  if (n.starts_with("eye") || u == Unit::cheekSquint) return kEyes;
  return kMouth;
}

// The face region: the skin vertices some unit moves by more than 1 mm, each in the region of the
// units that move it most.
struct FaceRegion {
  std::vector<int> vertices;
  std::vector<Region> region;
};

FaceRegion face_region(const FaceModel& model) {
  FaceRegion f;
  const auto v_count = static_cast<Eigen::Index>(model.vertex_count());
  for (Eigen::Index v = 0; v < v_count; ++v) {
    double most[kRegions] = {0, 0, 0};
    for (std::size_t u = 0; u < kNumUnits; ++u) {
      const double d = model.units.block<3, 1>(3 * v, Eigen::Index(u)).cast<double>().norm();
      double& m = most[region_of(Unit(u))];
      m = std::max(m, d);
    }
    const auto best = std::max_element(most, most + kRegions);
    if (*best <= 1e-3) continue;
    f.vertices.push_back(int(v));
    f.region.push_back(Region(best - most));
  }
  return f;
}

// Rows of a 3V-stacked shape or basis at the face region's vertices.
Eigen::MatrixXd rows_at(const Eigen::MatrixXf& m, const std::vector<int>& vertices) {
  Eigen::MatrixXd out(3 * Eigen::Index(vertices.size()), m.cols());
  for (std::size_t i = 0; i < vertices.size(); ++i)
    out.middleRows<3>(3 * Eigen::Index(i)) = m.middleRows<3>(3 * Eigen::Index(vertices[i])).cast<double>();
  return out;
}

// Mean distance (mm) per region and over the face between two shapes on the face region.
struct ErrorSum {
  double sum[kRegions + 1] = {0, 0, 0, 0};
  std::size_t count[kRegions + 1] = {0, 0, 0, 0};
  void add(const Eigen::VectorXd& a, const Eigen::VectorXd& b, const FaceRegion& f) {
    for (std::size_t i = 0; i < f.vertices.size(); ++i) {
      const double d = 1000.0 * (a.segment<3>(3 * Eigen::Index(i)) - b.segment<3>(3 * Eigen::Index(i))).norm();
      sum[f.region[i]] += d;
      ++count[f.region[i]];
      sum[kRegions] += d;
      ++count[kRegions];
    }
  }
  double mean(int r) const { return count[r] ? sum[r] / double(count[r]) : 0.0; }
  RegionErrors errors() const { return {mean(kRegions), mean(kMouth), mean(kEyes), mean(kBrows)}; }
};

// A smooth displacement of the skin outside the identity basis' span: Gaussian bumps (25 mm wide,
// up to 3 mm) at random face vertices, less its projection onto the (orthonormal) basis.
Eigen::VectorXf outside_span_displacement(const FaceModel& model, const FaceRegion& face, std::mt19937& rng) {
  std::uniform_int_distribution<std::size_t> pick(0, face.vertices.size() - 1);
  std::normal_distribution<float> n01;
  Eigen::VectorXf d = Eigen::VectorXf::Zero(model.neutral.size());
  const auto v_count = static_cast<Eigen::Index>(model.vertex_count());
  for (int bump = 0; bump < 6; ++bump) {
    const Eigen::Vector3f centre = model.neutral.segment<3>(3 * Eigen::Index(face.vertices[pick(rng)]));
    const Eigen::Vector3f dir = Eigen::Vector3f(n01(rng), n01(rng), n01(rng)).normalized() * 0.003f;
    for (Eigen::Index v = 0; v < v_count; ++v) {
      const float r2 = (model.neutral.segment<3>(3 * v) - centre).squaredNorm();
      d.segment<3>(3 * v) += dir * std::exp(-r2 / (2.0f * 0.025f * 0.025f));
    }
  }
  d -= model.identity * (model.identity.transpose() * d);
  return d;
}

Eigen::VectorXd units_of(const FaceState& s) {
  Eigen::VectorXd b(static_cast<Eigen::Index>(kNumUnits));
  for (std::size_t u = 0; u < kNumUnits; ++u) b[Eigen::Index(u)] = s.units[u];
  return b;
}

// The perfect detector: it returns the landmarks it is handed for the frame (the true vertices
// projected), with full confidence.
class ExactLandmarks final : public LandmarkDetector {
 public:
  Result<FrameLandmarks> process(const VideoFrame& frame) override {
    FrameLandmarks out;
    out.time_s = frame.time_s;
    out.mode = LandmarkMode::tracked;
    out.points = next;
    out.box = landmark_bounds(next);
    out.confidence = 1.0f;
    return out;
  }
  void reset() override {}
  Landmarks68 next{};
};

struct Truth {
  std::vector<FaceState> frames;
  std::vector<float> yaw, pitch;
};

}  // namespace

Result<ClosedLoopResult> run_closed_loop(const ClosedLoopConfig& config) {
  return capture([&]() -> ClosedLoopResult {
    const auto t0 = std::chrono::steady_clock::now();
    auto require = [](auto r) {
      if (!r) throw Exception(r.error());
      return std::move(r.value());
    };
    const FaceModel model = require(load_face_model(std::string(PERSONA_ASSETS_BUILD_DIR) + "/face_model.bin"));
    std::shared_ptr<AvatarAsset> head = require(load_gltf(std::string(PERSONA_ASSETS_BUILD_DIR) + "/reference_head.glb"));
    const animation::PhonemeMap map =
        require(animation::load_phoneme_map(std::string(PERSONA_ASSETS_DIR) + "/phoneme_map/phone_to_units.json"));
    const FaceRegion face = face_region(model);

    // The truth: identity, speech with its exact phones, coefficients and head motion per frame.
    std::mt19937 rng(config.seed);
    std::normal_distribution<float> n01;
    Eigen::VectorXf alpha(model.identity.cols());
    for (Eigen::Index k = 0; k < alpha.size(); ++k)
      alpha[k] = float(config.identity_sigmas) * n01(rng) * std::sqrt(model.identity_variance[k]);
    Eigen::VectorXf true_neutral = model.neutral + model.identity * alpha;
    if (config.outside_span) true_neutral += outside_span_displacement(model, face, rng);

    const synth::SynthUtterance speech = require(synth::synthesize(config.text, config.voice));
    Alignment true_phones;
    true_phones.phones = speech.phones;
    animation::AnimationConfig anim;
    anim.fps = config.fps;
    Truth truth;
    truth.frames = require(animation::animate(true_phones, map, anim, speech.duration()));
    if (config.max_frames > 0 && truth.frames.size() > std::size_t(config.max_frames))
      truth.frames.resize(std::size_t(config.max_frames));
    vary_articulation(speech.phones, rng, truth.frames);
    for (FaceState& s : truth.frames) {
      add_own_motion(s.time_s, s);
      const double e = onset(s.time_s);
      truth.yaw.push_back(float(config.max_yaw_deg * e * std::sin(kTwoPi * s.time_s / 4.0)));
      truth.pitch.push_back(float(config.max_pitch_deg * e * std::sin(kTwoPi * s.time_s / 3.0)));
    }

    // The audio path from the speech: what the phoneme term says at each frame's time.
    SpeechEngine speech_engine = require(SpeechEngine::create());
    const AudioClip clip = require(convert_audio(speech.samples, speech.sample_rate, 1));
    const Alignment aligned = require(speech_engine.align_transcript(clip, config.text));
    const face::PhonemeTargets targets = require(face::PhonemeTargets::create(aligned, map, speech.duration()));
    std::vector<face::PhonemeTarget> heard;
    for (const FaceState& s : truth.frames) heard.push_back(targets.at(s.time_s).value());

    // Render every frame of the avatar with the true identity; video and joint modes track them as
    // `persona track` does (face::Tracker: identity fit on the first frame, transfer, the per-frame
    // solve, the eyes from the pupils), each with its own detector.
    auto avatar = std::make_shared<AvatarAsset>(*head);
    auto& skin = avatar->meshes[0].primitives[0].positions;
    if (skin.size() != model.vertex_count()) fail(ErrorCode::invalid_data, "the reference head and its face model differ");
    for (std::size_t v = 0; v < skin.size(); ++v)
      skin[v] = {true_neutral[Eigen::Index(3 * v)], true_neutral[Eigen::Index(3 * v + 1)], true_neutral[Eigen::Index(3 * v + 2)]};
    auto engine = require(Engine::create());
    const AvatarId id = require(engine->add_avatar(avatar));
    const ArkitBinding binding = bind_arkit(*avatar);
    const double landmark_error = config.landmark_error > 0 ? config.landmark_error
                                  : config.exact_landmarks    ? kExactLandmarkError
                                                              : face::kDlibLandmarkError;
    struct ModeTrack {
      std::optional<face::Tracker> tracker;
      ExactLandmarks* exact = nullptr;           // the tracker's detector with --exact-landmarks
      std::vector<Eigen::VectorXd> coefficients;  // per frame (held where there is no face)
    };
    ModeTrack video, joint;
    std::optional<face::PinholeCamera> camera;
    int with_face = 0;
    Progress progress("closed loop: rendering and tracking", truth.frames.size(), 2.0);
    for (std::size_t i = 0; i < truth.frames.size(); ++i) {
      const FaceState& s = truth.frames[i];
      apply_arkit_weights(binding, s.arkit(), *engine->pose(id));
      RenderView view;
      view.width = std::uint32_t(config.width);
      view.height = std::uint32_t(config.height);
      view.yaw_deg = truth.yaw[i];
      view.pitch_deg = truth.pitch[i];
      view.clear_color = {0.45f, 0.5f, 0.55f, 1.0f};
      const RenderedImage image = require(engine->render_offscreen(id, view));
      const VideoFrame frame = require(frame_from_host(
          {image.rgba8.data(), image.rgba8.size(), int(image.width), int(image.height), 0, PixelFormat::rgba8}, s.time_s));
      if (!camera) {
        // The render's own intrinsics (a symmetric frustum): the tracker is told the true camera.
        camera = face::PinholeCamera{0.5 * image.projection[0][0] * image.width, 0.5 * image.width, 0.5 * image.height};
        face::TrackerConfig tc;
        tc.solver.phoneme_weight = config.phoneme_weight;
        tc.solver.smooth_weight = config.smooth_weight;
        tc.solver.sparsity_weight = config.sparsity_weight;
        tc.set_landmark_error(landmark_error);
        tc.horizontal_fov_deg = 2.0 * std::atan(0.5 * image.width / camera->focal_px) * 180.0 / std::numbers::pi;
        for (ModeTrack* m : {&video, &joint}) {
          std::unique_ptr<LandmarkDetector> detector;
          if (config.exact_landmarks) {
            auto exact = std::make_unique<ExactLandmarks>();
            m->exact = exact.get();
            detector = std::move(exact);
          } else {
            detector = require(make_dlib_landmark_detector());
          }
          m->tracker.emplace(require(face::Tracker::create(model, std::move(detector), frame.width, frame.height, tc)));
        }
      }
      if (config.exact_landmarks) {
        // A perfect detector: the true landmark vertices (jaw line for this view) projected with the
        // render's own camera, in the tracker's camera frame (x right, y down, z forward).
        face::RigidPose pose;
        const Eigen::Matrix3d flip = Eigen::Vector3d(1, -1, -1).asDiagonal();
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) pose.rotation(r, c) = image.view[c][r];
          pose.translation[r] = image.view[3][r];
        }
        pose.rotation = flip * pose.rotation;
        pose.translation = flip * pose.translation;
        const Eigen::VectorXf shape = true_neutral + model.units * units_of(s).cast<float>();
        const Landmarks68 points =
            face::project_vertices(shape, face::landmark_vertices_for_pose(model, shape, pose, *camera), pose, *camera);
        video.exact->next = joint.exact->next = points;
      }
      for (ModeTrack* m : {&video, &joint}) {
        const face::TrackedFrame tracked =
            require(m->tracker->track(frame, m == &joint ? &heard[i] : nullptr));
        if (m == &video && tracked.landmarks.has_face()) ++with_face;
        if (!tracked.solved) fail(ErrorCode::invalid_data, "no face in the first (neutral) frame");
        m->coefficients.push_back(tracked.solved->coefficients);
      }
      progress.step(i + 1);
    }
    ClosedLoopResult result;
    result.frames = int(truth.frames.size());
    result.frames_with_face = with_face;
    result.landmark_error = landmark_error;

    // The user's face, fitted on the first frame (the same for both trackers).
    const face::FrameSolver& solver = *video.tracker->solver();
    const face::UserFace& user = solver.face();
    // Audio mode: the user's face moved by the phoneme term alone (the solve without landmarks).
    std::vector<Eigen::VectorXd> audio;
    face::FrameState state = solver.start_state(face::RigidPose{});
    for (const face::PhonemeTarget& target : heard) {
      state = require(solver.solve(nullptr, &target.units, state, target.closure));
      audio.push_back(state.coefficients);
    }

    // Shapes are compared on the face region in the model frame.
    const Eigen::MatrixXd true_basis = rows_at(model.units, face.vertices);
    const Eigen::VectorXd true_rest = rows_at(true_neutral, face.vertices);
    const Eigen::MatrixXd user_basis = rows_at(user.units, face.vertices);
    const Eigen::VectorXd user_rest = rows_at(user.neutral, face.vertices);
    ErrorSum identity;
    identity.add(user_rest, true_rest, face);
    result.identity_mm = identity.mean(kRegions);
    std::vector<Eigen::VectorXd> real;
    for (const FaceState& s : truth.frames) real.push_back(true_rest + true_basis * units_of(s));
    // The mean length (mm) of the second difference of a sequence of face shapes, over its vertices.
    auto jitter_of = [&](const std::vector<Eigen::VectorXd>& shapes) {
      double sum = 0;
      std::size_t n = 0;
      for (std::size_t i = 1; i + 1 < shapes.size(); ++i) {
        const Eigen::VectorXd d = shapes[i + 1] - 2.0 * shapes[i] + shapes[i - 1];
        for (std::size_t v = 0; v < face.vertices.size(); ++v, ++n) sum += 1000.0 * d.segment<3>(3 * Eigen::Index(v)).norm();
      }
      return n ? sum / double(n) : 0.0;
    };
    auto errors_of = [&](const std::vector<Eigen::VectorXd>& coefficients, std::vector<Eigen::VectorXd>* shapes) {
      ErrorSum err;
      for (std::size_t i = 0; i < coefficients.size(); ++i) {
        const Eigen::VectorXd shape = user_rest + user_basis * coefficients[i];
        err.add(shape, real[i], face);
        if (shapes) shapes->push_back(shape);
      }
      return err.errors();
    };
    std::vector<Eigen::VectorXd> video_track;  // kept for its jitter only
    result.audio = errors_of(audio, nullptr);
    result.video = errors_of(video.coefficients, &video_track);
    result.joint = errors_of(joint.coefficients, nullptr);
    result.jitter_mm = jitter_of(video_track);
    result.truth_jitter_mm = jitter_of(real);
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
  });
}

std::string to_json(const ClosedLoopResult& r, const ClosedLoopConfig& c) {
  auto rounded = [](double x) { return std::round(x * 1000.0) / 1000.0; };
  auto region = [&](double RegionErrors::*field) {
    return nlohmann::json{{"audio", rounded(r.audio.*field)}, {"video", rounded(r.video.*field)},
                          {"joint", rounded(r.joint.*field)}};
  };
  nlohmann::json j = {{"audio_mm", rounded(r.audio.face)},
                      {"video_mm", rounded(r.video.face)},
                      {"joint_mm", rounded(r.joint.face)},
                      {"mouth_mm", region(&RegionErrors::mouth)},
                      {"eyes_mm", region(&RegionErrors::eyes)},
                      {"brows_mm", region(&RegionErrors::brows)},
                      {"jitter_mm", rounded(r.jitter_mm)},
                      {"truth_jitter_mm", rounded(r.truth_jitter_mm)},
                      {"identity_mm", rounded(r.identity_mm)},
                      {"frames", r.frames},
                      {"frames_with_face", r.frames_with_face},
                      {"fps", c.fps},
                      {"size", {c.width, c.height}},
                      {"seed", c.seed},
                      {"outside_span", c.outside_span},
                      {"landmarks", c.exact_landmarks ? "exact" : "dlib"},
                      {"phoneme_weight", c.phoneme_weight},
                      {"smooth_weight", c.smooth_weight},
                      {"sparsity_weight", c.sparsity_weight},
                      {"landmark_error", r.landmark_error},
                      {"seconds", rounded(r.seconds)}};
  return j.dump(2);
}

}  // namespace persona::bench
