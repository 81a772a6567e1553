#pragma once
// The per-frame solve of paper section 4.3: head pose and the 46 unit coefficients of one frame from its
// landmarks (video), the audio path's coefficients M p^t at its time (audio), or both (joint):
//   E = E_landmark + w_p |b - M p|^2 + w_s |b - b_prev|^2,   b in [0, 1]^46,
// plus a sparsity prior w_1 sum(b) where there is no phoneme term (FrameSolverConfig),
// by coordinate descent between the rigid pose (Gauss-Newton) and the coefficients (the Gauss-Newton
// model of E in b, a box-constrained quadratic, by persona::animation::solve_box_qp), warm-started
// from the previous frame. E_landmark counts reprojection errors in the detector's expected error
// (face.h), so the weights mean the same on a face of any size.
#include <array>
#include <vector>

#include <Eigen/Core>

#include "persona/assets/face_model.h"
#include "persona/core/error.h"
#include "persona/core/face_state.h"
#include "persona/tracker/animation.h"
#include "persona/tracker/face.h"
#include "persona/tracker/landmarks.h"

namespace persona::face {

// The user's blendshape model (paper eq. 5): F = neutral + units * b.
struct UserFace {
  Eigen::VectorXf neutral;  // 3V (B0: the identity fit's neutral)
  Eigen::MatrixXf units;    // 3V x 46 (B_i: deformation transfer of the generic units)
};

struct FrameSolverConfig {
  double phoneme_weight = 15.0;  // the paper's w_p
  double smooth_weight = 10.0;   // the paper's w_s
  // While a closure phone (P B M F V) holds the lips and jaw, the phoneme term weighs this many times
  // phoneme_weight: the animation stage's closure weight (animation.h), so audio mode here is animate().
  double closure_weight = animation::AnimationConfig{}.closure_weight;
  // w_1 of a sparsity prior w_1 sum(b) (the L1 norm on the box, Bouaziz et al. 2013) in frames solved
  // without a phoneme term (video mode; joint frames past the audio): there the landmarks alone choose
  // among units that move them alike (brows down and outer brows up, lips funnelled and the lower lip
  // down), and without a prior the solve mixes antagonists to follow the detector's noise. With a
  // phoneme term, M p^t is the prior and this term is off. Off by default (the paper's energy): 3 lowers
  // the closed loop's video error by 12-24% on renders, but lowers the video jaw's agreement with the
  // speech on GRID's real faces (docs/closed_loop.md), so it waits for real faces with ground truth.
  double sparsity_weight = 0.0;
  double landmark_error = kDlibLandmarkError;  // sigma of E_landmark, a share of the eye-corner distance
  // Pose / coefficient alternations per frame: until the energy falls by less than `tolerance` (relative)
  // in a round, at most `max_rounds`. Coordinate descent converges slowly here (the pose and the
  // expression trade against each other: pitch against jaw and brows): the paper's 3 rounds leave a
  // cold start 1.7 mm off on synthetic frames, 24 rounds reach 0.12 mm, and warm-started frames of a
  // sequence take about 17 (tests/tracker/face). A joint pose-and-coefficient step would be faster.
  int max_rounds = 30;
  double tolerance = 1e-3;
  int pose_steps = 10;           // Gauss-Newton steps per pose update
  int coefficient_steps = 1;     // Gauss-Newton steps (box QPs) per coefficient update
  bool update_contour = true;    // jaw-line vertices from the current pose and expression
};

struct FrameState {
  RigidPose pose;
  Eigen::VectorXd coefficients = Eigen::VectorXd::Zero(46);
  std::array<int, 68> landmark_vertices{};
  double rms_px = 0.0;  // landmark residual (0 without landmarks)
  double energy = 0.0;  // E at the result
  int rounds = 0;       // alternations used
};

// The frame as the engine takes it: the coefficients, and the pose in FaceState's camera frame (x right,
// y up, z toward the viewer), where a head looking into the camera has the identity rotation.
FaceState to_face_state(const FrameState& state, double time_s, std::uint64_t frame);

class FrameSolver {
 public:
  // Fails (invalid_argument) when the user face does not match the model or the camera has no focal
  // length. The solver keeps what it needs of the model.
  static Result<FrameSolver> create(const FaceModel& model, UserFace face, const PinholeCamera& camera,
                                    const FrameSolverConfig& config = {});

  // One frame. `landmarks` absent: audio mode (the pose stays the previous one); `phoneme_target`
  // (46 coefficients, M p^t) absent: video mode; `closure` in [0, 1] its PhoneWeights::closure.
  // `previous` is the last frame's state, or start_state() for the first frame.
  Result<FrameState> solve(const Landmarks68* landmarks, const Eigen::VectorXd* phoneme_target,
                           const FrameState& previous, double closure = 0.0) const;

  // A neutral face at `pose` (the identity fit's, typically), with the annotated landmark vertices.
  FrameState start_state(const RigidPose& pose) const;

  // Where `state`'s face puts the 68 landmarks in the image (its landmark vertices projected).
  // invalid_argument for a state without 46 coefficients or with a vertex outside the face.
  Result<Landmarks68> project_landmarks(const FrameState& state) const;

  const UserFace& face() const { return face_; }

 private:
  FrameSolver() = default;
  std::array<int, 68> contour_update(const Eigen::VectorXf& shape, const RigidPose& pose) const;
  std::array<int, 68> landmarks_{};            // the model's annotation
  std::array<std::vector<int>, 17> contour_;   // and its jaw-line candidates
  std::vector<int> needed_;                    // the vertices either uses: the only ones evaluated
  std::vector<int> row_of_;                    // per vertex: its first row in compact_units_, or -1
  Eigen::Matrix<double, Eigen::Dynamic, 46, Eigen::RowMajor> compact_units_;
  UserFace face_;
  PinholeCamera camera_;
  FrameSolverConfig config_;
};

}  // namespace persona::face
