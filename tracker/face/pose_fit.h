#pragma once
// What the identity fit and the per-frame solve share: projection derivatives and the rigid-pose update.
#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "persona/tracker/face.h"

namespace persona::face::detail {

inline Eigen::Vector3d vertex(const Eigen::VectorXf& shape, int v) {
  return shape.segment<3>(Eigen::Index(3) * v).cast<double>();
}

inline Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d s;
  s << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return s;
}

// d(projection)/d(camera point), 2x3.
inline Eigen::Matrix<double, 2, 3> projection_jacobian(const PinholeCamera& camera, const Eigen::Vector3d& p) {
  const double iz = 1.0 / p.z();
  Eigen::Matrix<double, 2, 3> j;
  j << camera.focal_px * iz, 0, -camera.focal_px * p.x() * iz * iz, 0, camera.focal_px * iz,
      -camera.focal_px * p.y() * iz * iz;
  return j;
}

inline double landmark_rms(const Eigen::VectorXf& shape, const std::array<int, 68>& vertices, const RigidPose& pose,
           const PinholeCamera& camera, const Landmarks68& landmarks) {
  double sum = 0;
  for (std::size_t k = 0; k < 68; ++k) {
    const Eigen::Vector2d q = camera.project(pose.rotation * vertex(shape, vertices[k]) + pose.translation);
    sum += (q - Eigen::Vector2d(landmarks[k].x, landmarks[k].y)).squaredNorm();
  }
  return std::sqrt(sum / 68.0);
}

// 1 / sigma^2 of E_landmark (face.h): sigma = landmark_error times the outer eye corners' distance in
// pixels, the model's 3D distance at the corners' mean depth (it does not foreshorten with yaw).
inline double landmark_precision(const Eigen::VectorXf& shape, const std::array<int, 68>& vertices,
                                 const RigidPose& pose, const PinholeCamera& camera, double landmark_error) {
  const Eigen::Vector3d a = vertex(shape, vertices[36]), b = vertex(shape, vertices[45]);
  const double depth = 0.5 * (pose.rotation.row(2).dot(a + b)) + pose.translation.z();
  const double sigma = landmark_error * camera.focal_px * (a - b).norm() / std::max(depth, 1e-6);
  return 1.0 / std::max(sigma * sigma, 1e-12);
}

// Gauss-Newton (Levenberg-Marquardt damped) on the six pose parameters, rotation updated on the left.
inline void fit_pose(const Eigen::VectorXf& shape, const std::array<int, 68>& vertices, const PinholeCamera& camera,
              const Landmarks68& landmarks, int steps, RigidPose& pose) {
  double lambda = 1e-3;
  double current = landmark_rms(shape, vertices, pose, camera, landmarks);
  for (int step = 0; step < steps; ++step) {
    Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    for (std::size_t k = 0; k < 68; ++k) {
      const Eigen::Vector3d rx = pose.rotation * vertex(shape, vertices[k]);
      const Eigen::Vector3d p = rx + pose.translation;
      const Eigen::Vector2d r = camera.project(p) - Eigen::Vector2d(landmarks[k].x, landmarks[k].y);
      Eigen::Matrix<double, 3, 6> dp;
      dp.leftCols<3>() = -skew(rx);
      dp.rightCols<3>().setIdentity();
      const Eigen::Matrix<double, 2, 6> j = projection_jacobian(camera, p) * dp;
      h += j.transpose() * j;
      g += j.transpose() * r;
    }
    // Retry with more damping until the step lowers the error.
    bool improved = false;
    for (int attempt = 0; attempt < 8 && !improved; ++attempt) {
      Eigen::Matrix<double, 6, 6> damped = h;
      damped.diagonal() *= 1.0 + lambda;
      const Eigen::Matrix<double, 6, 1> delta = -damped.ldlt().solve(g);
      RigidPose trial = pose;
      const Eigen::Vector3d w = delta.head<3>();
      if (w.norm() > 0) trial.rotation = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() * pose.rotation;
      trial.translation += delta.tail<3>();
      const double e = trial.translation.z() > 0 ? landmark_rms(shape, vertices, trial, camera, landmarks) : HUGE_VAL;
      if (e < current) {
        improved = true;
        const bool converged = current - e < 1e-9 * (1.0 + current);
        pose = trial;
        current = e;
        lambda = std::max(lambda * 0.3, 1e-7);
        if (converged) return;
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) return;
  }
}

}  // namespace persona::face::detail
