// The identity fit of paper section 4.2: E = sum_k |Pi(R F(alpha)_{v_k} + t) - p_k|^2 / sigma^2 + w/2 alpha^T Lambda^-1 alpha
// (sigma: the detector's expected landmark error, face.h),
// by coordinate descent between the rigid pose and the identity coefficients, the jaw-line vertices
// v_0..v_16 re-chosen from the current pose each round.
//
// The paper writes the regulariser as 1/2 a^T Lambda a with Lambda the PCA eigenvalues; as a prior it has to
// weigh each coefficient by the inverse of its variance (a mode of large spread is cheap to use), which
// is what this does: in standard deviations the term is w/2 |alpha / sigma|^2.
#include <cmath>
#include <numbers>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <glm/glm.hpp>

#include "persona/core/log.h"
#include "persona/tracker/face.h"
#include "pose_fit.h"

namespace persona::face {
namespace {

using namespace detail;

// One frame's part of the identity fit: its landmarks, pose, jaw-line vertices and the landmark term's unit.
struct FrameFit {
  const Landmarks68* landmarks;
  RigidPose pose;
  std::array<int, 68> vertices;
  double precision = 1.0;
};

// Gauss-Newton on the identity coefficients at fixed poses; only the landmark vertices' rows matter.
void fit_alpha(const FaceModel& model, const std::vector<FrameFit>& frames, const PinholeCamera& camera, double w,
               int steps, Eigen::VectorXd& alpha) {
  const Eigen::Index kcount = model.identity.cols();
  const Eigen::VectorXd prior = (0.5 * w) * model.identity_variance.cast<double>().cwiseInverse();
  for (int step = 0; step < steps; ++step) {
    Eigen::MatrixXd h = prior.asDiagonal();
    Eigen::VectorXd g = prior.cwiseProduct(alpha);
    for (const FrameFit& f : frames) {
      for (std::size_t k = 0; k < 68; ++k) {
        const Eigen::Index row = Eigen::Index(3) * f.vertices[k];
        const Eigen::MatrixXd basis = model.identity.middleRows(row, 3).cast<double>();  // 3 x K
        const Eigen::Vector3d x = model.neutral.segment<3>(row).cast<double>() + basis * alpha;
        const Eigen::Vector3d p = f.pose.rotation * x + f.pose.translation;
        const Eigen::Vector2d r = camera.project(p) - Eigen::Vector2d((*f.landmarks)[k].x, (*f.landmarks)[k].y);
        const Eigen::MatrixXd j = projection_jacobian(camera, p) * f.pose.rotation * basis;  // 2 x K
        h.noalias() += f.precision * (j.transpose() * j);
        g.noalias() += f.precision * (j.transpose() * r);
      }
    }
    const Eigen::VectorXd delta = -h.ldlt().solve(g);
    alpha += delta;
    if (delta.norm() < 1e-9 * double(kcount)) return;
  }
}

// Frontal, at the distance where the model's landmark spread matches the image's.
RigidPose initial_pose(const FaceModel& model, const Landmarks68& landmarks, const PinholeCamera& camera) {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const glm::vec2& p : landmarks) centre += Eigen::Vector2d(p.x, p.y) / 68.0;
  Eigen::Vector3d model_centre = Eigen::Vector3d::Zero();
  for (int v : model.landmarks) model_centre += vertex(model.neutral, v) / 68.0;
  double image_spread = 0, model_spread = 0;
  for (std::size_t k = 0; k < 68; ++k) {
    image_spread += (Eigen::Vector2d(landmarks[k].x, landmarks[k].y) - centre).norm();
    model_spread += (vertex(model.neutral, model.landmarks[k]) - model_centre).head<2>().norm();
  }
  if (!(image_spread > 1e-6)) fail(ErrorCode::invalid_argument, "the landmarks are all at one point", "identity fit");
  const double z = camera.focal_px * model_spread / image_spread;
  RigidPose pose;
  pose.rotation = Eigen::Vector3d(1, -1, -1).asDiagonal();
  const Eigen::Vector3d c = pose.rotation * model_centre;
  pose.translation = Eigen::Vector3d((centre.x() - camera.cx) * z / camera.focal_px - c.x(),
                                     (centre.y() - camera.cy) * z / camera.focal_px - c.y(), z - c.z());
  return pose;
}

void check_model(const FaceModel& model) {
  const Eigen::Index v = Eigen::Index(model.vertex_count());
  if (model.identity.rows() != 3 * v || model.identity_variance.size() != model.identity.cols())
    fail(ErrorCode::invalid_data, "the face model's identity basis does not match its neutral");
  if ((model.identity_variance.array() <= 0.0f).any())
    fail(ErrorCode::invalid_data, "the face model has an identity variance that is not positive");
  for (int i : model.landmarks)
    if (i < 0 || i >= v) fail(ErrorCode::invalid_data, "a landmark vertex is out of range");
  for (const auto& line : model.contour)
    for (int i : line)
      if (i < 0 || i >= v) fail(ErrorCode::invalid_data, "a contour vertex is out of range");
}

}  // namespace

PinholeCamera PinholeCamera::for_frame(int width, int height, double horizontal_fov_deg) {
  PinholeCamera c;
  c.cx = 0.5 * width;
  c.cy = 0.5 * height;
  c.focal_px = 0.5 * width / std::tan(0.5 * horizontal_fov_deg * std::numbers::pi / 180.0);
  return c;
}

RigidPose RigidPose::from_angles(double yaw_deg, double pitch_deg, double roll_deg, const Eigen::Vector3d& translation) {
  const double d = std::numbers::pi / 180.0;
  RigidPose pose;
  const Eigen::Matrix3d head = (Eigen::AngleAxisd(yaw_deg * d, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(-pitch_deg * d, Eigen::Vector3d::UnitX()) *
                                Eigen::AngleAxisd(roll_deg * d, Eigen::Vector3d::UnitZ()))
                                   .toRotationMatrix();
  pose.rotation = Eigen::Matrix3d(Eigen::Vector3d(1, -1, -1).asDiagonal()) * head;
  pose.translation = translation;
  return pose;
}

Landmarks68 project_vertices(const Eigen::VectorXf& shape, const std::array<int, 68>& vertices, const RigidPose& pose,
                             const PinholeCamera& camera) {
  Landmarks68 out{};
  for (std::size_t k = 0; k < 68; ++k) {
    const Eigen::Vector2d q = camera.project(pose.rotation * vertex(shape, vertices[k]) + pose.translation);
    out[k] = glm::vec2(float(q.x()), float(q.y()));
  }
  return out;
}

std::array<int, 68> landmark_vertices_for_pose(const FaceModel& model, const Eigen::VectorXf& shape,
                                               const RigidPose& pose, const PinholeCamera& camera) {
  // landmarks_for_view compares directions of projected points: give it pixel coordinates through a
  // clip matrix whose w is the camera depth.
  glm::mat4 m(0.0f);
  const Eigen::Matrix3d& r = pose.rotation;
  const Eigen::Vector3d& t = pose.translation;
  for (int col = 0; col < 3; ++col) {
    m[col][0] = float(camera.focal_px * r(0, col) + camera.cx * r(2, col));
    m[col][1] = float(camera.focal_px * r(1, col) + camera.cy * r(2, col));
    m[col][3] = float(r(2, col));
  }
  m[3][0] = float(camera.focal_px * t.x() + camera.cx * t.z());
  m[3][1] = float(camera.focal_px * t.y() + camera.cy * t.z());
  m[3][3] = float(t.z());
  std::vector<glm::vec3> positions(model.vertex_count());
  for (std::size_t v = 0; v < positions.size(); ++v)
    positions[v] = glm::vec3(shape[Eigen::Index(3 * v)], shape[Eigen::Index(3 * v + 1)], shape[Eigen::Index(3 * v + 2)]);
  return landmarks_for_view(model, positions, m);
}

Result<IdentityFit> fit_identity(const FaceModel& model, const Landmarks68& landmarks, const PinholeCamera& camera,
                                 const IdentityFitConfig& config) {
  return fit_identity(model, std::span<const Landmarks68>(&landmarks, 1), camera, config);
}

Result<IdentityFit> fit_identity(const FaceModel& model, std::span<const Landmarks68> frames,
                                 const PinholeCamera& camera, const IdentityFitConfig& config) {
  if (frames.empty()) return Error{ErrorCode::invalid_argument, "no frames to fit", "identity fit"};
  if (!(camera.focal_px > 0) || !std::isfinite(camera.focal_px))
    return Error{ErrorCode::invalid_argument, "the camera needs a positive focal length", "identity fit"};
  for (const Landmarks68& landmarks : frames)
    for (const glm::vec2& p : landmarks)
      if (!std::isfinite(p.x) || !std::isfinite(p.y))
        return Error{ErrorCode::invalid_argument, "a landmark is not finite", "identity fit"};
  if (config.iterations < 1 || config.regularization < 0 || !(config.landmark_error > 0))
    return Error{ErrorCode::invalid_argument,
                 "iterations must be at least 1, the regularisation not negative and the landmark error positive",
                 "identity fit"};
  return capture([&] {
    check_model(model);
    IdentityFit fit;
    fit.alpha = Eigen::VectorXd::Zero(model.identity.cols());
    fit.neutral = model.neutral;
    std::vector<FrameFit> views;
    for (const Landmarks68& landmarks : frames)
      views.push_back({&landmarks, initial_pose(model, landmarks, camera), model.landmarks, 1.0});

    for (int round = 0; round < config.iterations; ++round) {
      double sum_sq = 0;
      for (FrameFit& f : views) {
        if (config.update_contour && round > 0)
          f.vertices = landmark_vertices_for_pose(model, fit.neutral, f.pose, camera);
        fit_pose(fit.neutral, f.vertices, camera, *f.landmarks, config.pose_steps, f.pose);
        // The first round's contour comes from the pose just found (the start is frontal).
        if (config.update_contour && round == 0) {
          f.vertices = landmark_vertices_for_pose(model, fit.neutral, f.pose, camera);
          fit_pose(fit.neutral, f.vertices, camera, *f.landmarks, config.pose_steps, f.pose);
        }
        f.precision = landmark_precision(fit.neutral, f.vertices, f.pose, camera, config.landmark_error);
      }
      fit_alpha(model, views, camera, config.regularization, config.identity_steps, fit.alpha);
      fit.neutral = model.neutral + model.identity * fit.alpha.cast<float>();
      for (const FrameFit& f : views) {
        const double rms = landmark_rms(fit.neutral, f.vertices, f.pose, camera, *f.landmarks);
        sum_sq += rms * rms;
      }
      fit.rms_px_per_round.push_back(std::sqrt(sum_sq / double(views.size())));
    }
    fit.rms_px = fit.rms_px_per_round.back();
    fit.pose = views.front().pose;
    fit.landmark_vertices = views.front().vertices;
    for (const FrameFit& f : views) fit.poses.push_back(f.pose);
    for (std::size_t k = 0; k < 17; ++k) fit.contour_changes += fit.landmark_vertices[k] != model.landmarks[k];
    log::debug("identity fit on {} frame(s): {:.2f} px rms after {} rounds, {} jaw-line vertices re-chosen",
               views.size(), fit.rms_px, config.iterations, fit.contour_changes);
    return fit;
  });
}

}  // namespace persona::face
