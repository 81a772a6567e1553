// The per-frame solve (paper section 4.3). Only the landmark and jaw-line candidate vertices of the face
// are ever evaluated: the landmark term needs 68 of them, the contour update the candidate lines.
#include "persona/tracker/frame_solver.h"

#include <algorithm>
#include <set>

#include <Eigen/Geometry>

#include "persona/tracker/box_solver.h"
#include "pose_fit.h"

namespace persona::face {

using namespace detail;

Result<FrameSolver> FrameSolver::create(const FaceModel& model, UserFace face, const PinholeCamera& camera,
                                        const FrameSolverConfig& config) {
  const Eigen::Index rows = model.neutral.size();
  if (face.neutral.size() != rows || face.units.rows() != rows || face.units.cols() != 46)
    return Error{ErrorCode::invalid_argument, "the user face's shapes do not match the face model", "frame solver"};
  if (!face.neutral.allFinite() || !face.units.allFinite())
    return Error{ErrorCode::invalid_argument, "the user face is not finite", "frame solver"};
  if (!(camera.focal_px > 0))
    return Error{ErrorCode::invalid_argument, "the camera needs a positive focal length", "frame solver"};
  if (config.phoneme_weight < 0 || config.smooth_weight < 0 || !(config.sparsity_weight >= 0) || config.max_rounds < 1 || !(config.tolerance >= 0) ||
      !(config.landmark_error > 0) || !(config.closure_weight >= 1.0))
    return Error{ErrorCode::invalid_argument,
                 "negative weights, a closure weight below 1, no rounds or a landmark error that is not positive",
                 "frame solver"};
  FrameSolver s;
  s.landmarks_ = model.landmarks;
  s.contour_ = model.contour;
  std::set<int> needed(model.landmarks.begin(), model.landmarks.end());
  for (const auto& line : model.contour) needed.insert(line.begin(), line.end());
  for (int v : needed)
    if (v < 0 || Eigen::Index(3) * v >= rows)
      return Error{ErrorCode::invalid_data, "a landmark or contour vertex is out of range", "face model"};
  s.needed_.assign(needed.begin(), needed.end());
  // The needed rows of the units, contiguous (the 3V x 46 column-major matrix puts the 46 values of a
  // vertex coordinate in 46 far-apart cache lines).
  s.row_of_.assign(std::size_t(rows / 3), -1);
  s.compact_units_.resize(Eigen::Index(3 * s.needed_.size()), 46);
  for (std::size_t i = 0; i < s.needed_.size(); ++i) {
    s.row_of_[std::size_t(s.needed_[i])] = int(3 * i);
    s.compact_units_.middleRows(Eigen::Index(3 * i), 3) = face.units.middleRows(Eigen::Index(3) * s.needed_[i], 3).cast<double>();
  }
  s.face_ = std::move(face);
  s.camera_ = camera;
  s.config_ = config;
  return s;
}

// landmarks_for_view's rule (each jaw-line landmark takes the candidate furthest out from the projected
// nose, along the direction of its annotated vertex) on the needed vertices only.
std::array<int, 68> FrameSolver::contour_update(const Eigen::VectorXf& shape, const RigidPose& pose) const {
  auto project = [&](int v) { return camera_.project(pose.rotation * vertex(shape, v) + pose.translation); };
  std::array<int, 68> out = landmarks_;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (std::size_t k = 27; k <= 35; ++k) centre += project(landmarks_[k]) / 9.0;
  for (std::size_t k = 0; k < 17; ++k) {
    const Eigen::Vector2d u = project(landmarks_[k]) - centre;
    if (!(u.squaredNorm() > 0)) continue;
    double best = -HUGE_VAL;
    for (int v : contour_[k]) {
      const double d = (project(v) - centre).dot(u.normalized());
      if (d > best) {
        best = d;
        out[k] = v;
      }
    }
  }
  return out;
}

FaceState to_face_state(const FrameState& state, double time_s, std::uint64_t frame) {
  FaceState f;
  f.time_s = time_s;
  f.frame = frame;
  for (std::size_t i = 0; i < kNumUnits && Eigen::Index(i) < state.coefficients.size(); ++i)
    f.units[i] = float(state.coefficients[Eigen::Index(i)]);
  // OpenCV's camera frame to FaceState's is diag(1, -1, -1); the same flip takes the model frame to the
  // camera facing it, so the two cancel in the rotation.
  const Eigen::Matrix3d flip = Eigen::Vector3d(1, -1, -1).asDiagonal();
  const Eigen::Quaterniond q(flip * state.pose.rotation);
  f.pose.rotation = {float(q.x()), float(q.y()), float(q.z()), float(q.w())};
  const Eigen::Vector3d t = flip * state.pose.translation;
  f.pose.translation = {float(t.x()), float(t.y()), float(t.z())};
  f.has_pose = true;
  return f;
}

Result<Landmarks68> FrameSolver::project_landmarks(const FrameState& state) const {
  if (state.coefficients.size() != 46)
    return Error{ErrorCode::invalid_argument, "the state needs 46 coefficients", "frame solver"};
  Landmarks68 out{};
  for (std::size_t k = 0; k < 68; ++k) {
    const int v = state.landmark_vertices[k];
    if (v < 0 || std::size_t(v) >= row_of_.size())
      return Error{ErrorCode::invalid_argument, "a landmark vertex outside the face", "frame solver"};
    // The solver's own vertices from its compact rows; any other from the full units.
    const int row = row_of_[std::size_t(v)];
    const Eigen::Vector3d delta = row >= 0 ? Eigen::Vector3d(compact_units_.middleRows(row, 3) * state.coefficients)
                                           : Eigen::Vector3d(face_.units.middleRows(Eigen::Index(3) * v, 3).cast<double>() *
                                                             state.coefficients);
    const Eigen::Vector2d q = camera_.project(state.pose.rotation * (vertex(face_.neutral, v) + delta) + state.pose.translation);
    out[k] = glm::vec2(float(q.x()), float(q.y()));
  }
  return out;
}

FrameState FrameSolver::start_state(const RigidPose& pose) const {
  FrameState s;
  s.pose = pose;
  s.landmark_vertices = landmarks_;
  return s;
}

Result<FrameState> FrameSolver::solve(const Landmarks68* landmarks, const Eigen::VectorXd* phoneme_target,
                                      const FrameState& previous, double closure) const {
  if (previous.coefficients.size() != 46)
    return Error{ErrorCode::invalid_argument, "the previous state needs 46 coefficients", "frame solver"};
  if (phoneme_target && (phoneme_target->size() != 46 || !phoneme_target->allFinite()))
    return Error{ErrorCode::invalid_argument, "the phoneme target needs 46 finite coefficients", "frame solver"};
  if (landmarks)
    for (const glm::vec2& p : *landmarks)
      if (!std::isfinite(p.x) || !std::isfinite(p.y))
        return Error{ErrorCode::invalid_argument, "a landmark is not finite", "frame solver"};
  if (!(closure >= 0.0 && closure <= 1.0))
    return Error{ErrorCode::invalid_argument, "closure must be in [0, 1]", "frame solver"};
  if (!landmarks && !phoneme_target)
    return Error{ErrorCode::invalid_argument, "a frame needs landmarks, a phoneme target or both", "frame solver"};
  return capture([&] {
    const Eigen::VectorXd lo = Eigen::VectorXd::Zero(46), hi = Eigen::VectorXd::Ones(46);
    // Coefficients to 1e-6 are far below what a pixel of landmark noise moves them.
    animation::BoxSolverOptions qp_options;
    qp_options.tolerance = 1e-6;
    // All 46 units belong to the lips and jaw: a closure weighs the whole term (animation.h).
    const double wp =
        phoneme_target ? animation::closure_phoneme_weight(config_.phoneme_weight, config_.closure_weight, closure) : 0.0;
    const double ws = config_.smooth_weight;
    const double w1 = phoneme_target ? 0.0 : config_.sparsity_weight;
    FrameState state = previous;
    if (!landmarks) {
      // Audio mode: the minimiser of w_p |b - t|^2 + w_s |b - b_prev|^2 in the box, per coefficient.
      const Eigen::VectorXd mix = (wp * *phoneme_target + ws * previous.coefficients) / std::max(wp + ws, 1e-12);
      state.coefficients = mix.cwiseMax(lo).cwiseMin(hi);
      state.rms_px = 0.0;
      return state;
    }
    const Landmarks68& observed = *landmarks;
    // The face at the current coefficients, evaluated at the needed vertices only (others stay neutral).
    Eigen::VectorXf shape = face_.neutral;
    auto update_shape = [&] {
      for (int v : needed_) {
        const Eigen::Index r = Eigen::Index(3) * v;
        shape.segment<3>(r) = face_.neutral.segment<3>(r) +
                              (compact_units_.middleRows(row_of_[std::size_t(v)], 3) * state.coefficients).cast<float>();
      }
    };
    update_shape();
    // The landmark term's unit from the previous frame's pose: fixed through the frame, so that every
    // round minimises the same energy.
    const double precision =
        landmark_precision(face_.neutral, landmarks_, previous.pose, camera_, config_.landmark_error);
    auto energy = [&] {
      const double rms = landmark_rms(shape, state.landmark_vertices, state.pose, camera_, observed);
      double e = precision * 68.0 * rms * rms + ws * (state.coefficients - previous.coefficients).squaredNorm() +
                 w1 * state.coefficients.sum();
      if (phoneme_target) e += wp * (state.coefficients - *phoneme_target).squaredNorm();
      return e;
    };
    double last = energy();
    state.rounds = 0;
    for (int round = 0; round < config_.max_rounds; ++round) {
      if (config_.update_contour) state.landmark_vertices = contour_update(shape, state.pose);
      fit_pose(shape, state.landmark_vertices, camera_, observed, config_.pose_steps, state.pose);
      for (int step = 0; step < config_.coefficient_steps; ++step) {
        // The Gauss-Newton model in b' = b + delta: |r0 + J (b' - b)|^2 / sigma^2 + w_p |b' - t|^2 + w_s |b' - b_prev|^2,
        // as 1/2 b'^T H b' - g^T b' (halved).
        Eigen::Matrix<double, 136, 46> j;
        Eigen::Matrix<double, 136, 1> r0;
        for (std::size_t k = 0; k < 68; ++k) {
          const Eigen::Matrix<double, 3, 46> basis =
              compact_units_.middleRows(row_of_[std::size_t(state.landmark_vertices[k])], 3);
          const Eigen::Vector3d p = state.pose.rotation * vertex(shape, state.landmark_vertices[k]) + state.pose.translation;
          r0.segment<2>(Eigen::Index(2 * k)) = camera_.project(p) - Eigen::Vector2d(observed[k].x, observed[k].y);
          j.middleRows<2>(Eigen::Index(2 * k)) = projection_jacobian(camera_, p) * state.pose.rotation * basis;
        }
        Eigen::MatrixXd h = precision * (j.transpose() * j);
        h.diagonal().array() += wp + ws;
        Eigen::VectorXd g = ws * previous.coefficients - precision * (j.transpose() * (r0 - j * state.coefficients));
        if (phoneme_target) g += wp * *phoneme_target;
        g.array() -= 0.5 * w1;  // w_1 sum(b), halved
        auto report = animation::solve_box_qp(h, g, state.coefficients, lo, hi, qp_options);
        if (!report) throw Exception(report.error());
        update_shape();
      }
      ++state.rounds;
      const double e = energy();
      const bool converged = last - e <= config_.tolerance * last;
      last = e;
      if (converged) break;
    }
    state.energy = last;
    state.rms_px = landmark_rms(shape, state.landmark_vertices, state.pose, camera_, observed);
    return state;
  });
}

}  // namespace persona::face
