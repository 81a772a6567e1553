#pragma once
// The user's face from landmarks (paper section 4.2): the identity fit of the face model
// (assets/reference_head/FORMAT.md) to a neutral frame's 68 landmarks, and the user's expression
// blendshapes by deformation transfer of the model's 46 generic units onto the fitted neutral.
#include <array>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "persona/assets/face_model.h"
#include "persona/core/error.h"
#include "persona/tracker/landmarks.h"

namespace persona::face {

// A pinhole camera in OpenCV's frame: x right, y down, z forward (into the scene); pixels with x right,
// y down and pixel centres at +0.5, as the landmarks are.
struct PinholeCamera {
  double focal_px = 0.0;
  double cx = 0.0, cy = 0.0;  // principal point (pixels)

  // The default horizontal field of view. Webcams and phone front cameras span about 55-75 degrees
  // horizontally; 60 sits in that range. A wrong guess costs mostly depth, little shape: the fit trades
  // focal length for distance (landmarks from a 60-degree camera fitted with 45 or 75 degrees: the
  // shape error grows from 1.23 to 1.50 or 1.28 mm, the distance is 29% or 25% off; tests/tracker/face).
  static constexpr double kDefaultHorizontalFovDeg = 60.0;

  // The camera of a width x height frame: principal point at the centre, focal length from the
  // horizontal field of view.
  static PinholeCamera for_frame(int width, int height, double horizontal_fov_deg = kDefaultHorizontalFovDeg);

  Eigen::Vector2d project(const Eigen::Vector3d& p) const {
    return {focal_px * p.x() / p.z() + cx, focal_px * p.y() / p.z() + cy};
  }
};

// Model to camera: p_camera = rotation * p_model + translation (model frame: x = subject's left, y up,
// z forward out of the face; so a face looking into the camera has rotation diag(1, -1, -1)).
struct RigidPose {
  Eigen::Matrix3d rotation = Eigen::Vector3d(1, -1, -1).asDiagonal();
  Eigen::Vector3d translation = Eigen::Vector3d(0, 0, 0.6);

  // The pose of a head turned by yaw (about the model's up axis, positive: the subject turns to their
  // left), pitch (about the model's x axis, positive: looking up) and roll, at `translation`.
  static RigidPose from_angles(double yaw_deg, double pitch_deg, double roll_deg, const Eigen::Vector3d& translation);
};

// The unit of every landmark term. A detector's landmarks are off by an amount that grows with the face's
// size in the image, so reprojection errors are counted in the detector's expected error,
//   E_landmark = sum_k |proj_k - p_k|^2 / sigma^2,   sigma = landmark_error * d,
// with d the distance in pixels between the outer eye corners (landmarks 36 and 45) of the model at the
// current depth (so it does not shrink when the head turns). In that unit a prior weighs the same on a
// face 100 or 400 pixels wide, and the paper's weights say what a prior says: w/2 |alpha / sd|^2 on the
// identity, w_p |b - M p|^2 on the coefficients.
// The default is dlib's 68-point model's: Kazemi and Sullivan (2014) report a mean error of 0.049 of the
// inter-ocular distance on HELEN; on renders of the reference head its per-view means are 0.028-0.058 of
// the eye-corner distance (tests/assets/reference_head_dlib_test.cpp). A detector of its own says its own.
inline constexpr double kDlibLandmarkError = 0.05;

struct IdentityFitConfig {
  int iterations = 3;             // coordinate-descent rounds (the paper's 3)
  double regularization = 5.0;    // the paper's w: E = E_landmark + w * 1/2 sum alpha_k^2 / variance_k
  double landmark_error = kDlibLandmarkError;  // sigma of E_landmark, a share of the eye-corner distance
  bool update_contour = true;     // re-choose the jaw-line vertices from the current pose each round
  int pose_steps = 15;            // Gauss-Newton steps of each pose update
  int identity_steps = 3;         // Gauss-Newton steps of each identity update (projection is nonlinear)
};

struct IdentityFit {
  RigidPose pose;                       // the (first) frame's
  std::vector<RigidPose> poses;         // one per frame fitted
  Eigen::VectorXd alpha;                // K identity coefficients (metres along orthonormal modes)
  Eigen::VectorXf neutral;              // the fitted neutral B0 = neutral + identity * alpha, 3V
  std::array<int, 68> landmark_vertices{};  // the vertices used in the last round (jaw line per view)
  double rms_px = 0.0;                  // landmark residual at the result (over the frames)
  std::vector<double> rms_px_per_round; // after each round
  int contour_changes = 0;              // jaw-line landmarks whose vertex differs from the annotation
};

// Fits pose and identity to one neutral frame's landmarks by coordinate descent (pose by Gauss-Newton
// on the reprojection error, then the identity coefficients by regularised Gauss-Newton), re-choosing
// the jaw-line vertices from the silhouette each round. Errors: invalid_argument for non-finite
// landmarks or a camera without a focal length; invalid_data when the model does not fit (a landmark
// vertex out of range).
Result<IdentityFit> fit_identity(const FaceModel& model, const Landmarks68& landmarks, const PinholeCamera& camera,
                                 const IdentityFitConfig& config = {});

// The same on several neutral frames of one face (a few frames of a still start, or views from several
// angles): one identity, a pose per frame; the landmark terms add up, so a detector's independent
// errors average out while the prior stays one. invalid_argument for no frames.
Result<IdentityFit> fit_identity(const FaceModel& model, std::span<const Landmarks68> frames,
                                 const PinholeCamera& camera, const IdentityFitConfig& config = {});

// The landmark vertices for a shape seen in a pose: the annotated inner points, the jaw line through the
// contour update (persona::landmarks_for_view).
std::array<int, 68> landmark_vertices_for_pose(const FaceModel& model, const Eigen::VectorXf& shape,
                                               const RigidPose& pose, const PinholeCamera& camera);

// The pixel positions of the given vertices of `shape` (3V, model frame) in the camera.
Landmarks68 project_vertices(const Eigen::VectorXf& shape, const std::array<int, 68>& vertices, const RigidPose& pose,
                             const PinholeCamera& camera);

// Deformation transfer (Sumner and Popovic 2004) from the model's generic neutral onto a target
// neutral of the same topology. Each triangle gets a fourth vertex along its normal; the target's
// deformed vertices minimise the difference between their per-triangle deformation gradients and the
// source's. The normal equations depend only on the target neutral, so they are factorised once
// (sparse LDL^T) and every shape is one back-substitution per coordinate. The vertices no unit moves
// (the back of the head, the neck) are held at the target neutral: that fixes the translation the
// gradients leave free, and is exact because no source shape moves them either. The transfer keeps a
// copy of the model.
class DeformationTransfer {
 public:
  // invalid_argument when the target's size differs from the model's; invalid_data when the system
  // cannot be factorised (a degenerate target).
  static Result<DeformationTransfer> create(const FaceModel& model, const Eigen::VectorXf& target_neutral);
  ~DeformationTransfer();
  DeformationTransfer(DeformationTransfer&&) noexcept;
  DeformationTransfer& operator=(DeformationTransfer&&) noexcept;

  // The target's shape for a deformation of the source given as deltas from the generic neutral (3V).
  Result<Eigen::VectorXf> transfer_delta(const Eigen::VectorXf& source_delta) const;
  // All 46 units: 3V x 46 deltas from the target neutral (the user's B_i of the paper's eq. 5).
  Result<Eigen::MatrixXf> transfer_units() const;

  std::size_t fixed_vertex_count() const;

  struct Impl;

 private:
  explicit DeformationTransfer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace persona::face
