#pragma once
// Gaze from the pupils: the eight eye-look units (eyeIn/eyeOut/eyeUp/eyeDown of each eye) from where
// each iris sits between its eye corners, given the head's rotation from the per-frame solve. The
// mapping is geometry, not a fit to footage: an eye-look unit at coefficient 1 turns the eyeball by a
// known angle (the avatar's), so the iris centre moves by a known distance on the eyeball, which the
// head pose and the eye's size in the image turn into pixels. tracker/face/README.md has the figures.
#include <array>

#include <Eigen/Core>

#include "persona/core/error.h"
#include "persona/tracker/eyes.h"
#include "persona/tracker/face.h"
#include "persona/tracker/landmarks.h"

namespace persona::face {

// One eye of the avatar whose units are solved, in its model frame (metres; x = the subject's left,
// y up, z forward), given for the left eye (the right one mirrors x).
struct EyeGeometry {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // eyeball centre (its joint)
  double radius = 0.0;                               // eyeball radius
  double iris_radius = 0.0;                          // on the eyeball
  // The eye-corner landmarks at neutral (42: inner, 45: outer): they anchor the eyeball in the image.
  Eigen::Vector3d inner_corner = Eigen::Vector3d::Zero(), outer_corner = Eigen::Vector3d::Zero();
  // How far each eye-look unit turns the eyeball at coefficient 1 (degrees).
  double in_deg = 0, out_deg = 0, up_deg = 0, down_deg = 0;
};

// The generated reference head's eyes (assets/reference_head: eyeballs of 14.5 mm at the eye_L and eye_R
// joints, iris 5.9 mm; eyeLookIn/Out 30 degrees, Up 20, Down 25; tests/tracker/face checks these
// against reference_head.glb and face_model.bin).
EyeGeometry reference_head_eyes();

struct EyeGaze {
  // Unit coefficients in [0, 1]; of in/out and of up/down at most one is nonzero.
  double in = 0, out = 0, up = 0, down = 0;
  float confidence = 0.0f;  // the pupil's (0 when it was not measured)
  bool measured = false;    // false: taken from the other eye or held from the previous frame
};

struct Gaze {
  std::array<EyeGaze, 2> eyes;  // indexed by EyeSide
  const EyeGaze& operator[](EyeSide side) const { return eyes[std::size_t(side)]; }
};

struct GazeConfig {
  EyeGeometry eye = reference_head_eyes();
  // Pupils less confident than this are not used: that eye follows the other (eyes turn together), or
  // keeps the previous frame's gaze when neither is usable (a blink does not move the eyes).
  float min_confidence = 0.3f;
};

// The gaze of one frame from its landmarks, its pupils (locate_pupils) and the head's pose from the
// per-frame solve (only its rotation is used: the eye's place and scale come from its corners in the
// image). `previous` (may be null) is what an unusable frame keeps. Errors (invalid_argument):
// non-finite landmarks or pupils, a rotation that is not one, a geometry without a radius.
Result<Gaze> estimate_gaze(const Landmarks68& landmarks, const FramePupils& pupils, const RigidPose& pose,
                           const Gaze* previous, const GazeConfig& config = {});

// Writes the eight eye-look units of `gaze` into 46 unit coefficients (the other units untouched);
// invalid_argument when `coefficients` is not 46 long.
Result<void> set_gaze_units(const Gaze& gaze, Eigen::VectorXd& coefficients);

}  // namespace persona::face
