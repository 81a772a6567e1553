// Gaze from the pupils. An eye-look unit is a morph target that turns the eyeball by an angle theta at
// coefficient 1; as a blend it moves each point of the eyeball along the chord to its turned place, so
// the iris centre (at depth d = sqrt(radius^2 - iris_radius^2) in front of the eyeball's centre: the
// centre of the iris's rim, which is what the image's iris disc is centred on) moves by
// c * (d sin theta, d (cos theta - 1)) sideways and back: linear in c. The head's rotation and the eye's
// size in the image (corner distance against the model's) turn that into pixels (weak perspective at
// the eye), and the iris's offset from its rest place between the corners gives the coefficients by a
// two-unknown non-negative least squares per quadrant (in or out, up or down).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Dense>

#include "persona/core/blendshapes.h"
#include "persona/tracker/gaze.h"

namespace persona::face {
namespace {

double radians(double deg) { return deg * std::numbers::pi / 180.0; }

// Unit deltas of the iris centre (model frame) for the eye on `side`: in, out, up, down.
struct UnitDeltas {
  Eigen::Vector3d in, out, up, down;
};

UnitDeltas unit_deltas(const EyeGeometry& g, EyeSide side) {
  const double d = std::sqrt(std::max(0.0, g.radius * g.radius - g.iris_radius * g.iris_radius));
  // "In" is towards the nose: -x for the left eye, +x for the right.
  const double nose = side == EyeSide::left ? -1.0 : 1.0;
  auto sideways = [&](double deg, double dir) {
    return Eigen::Vector3d(dir * d * std::sin(radians(deg)), 0.0, d * (std::cos(radians(deg)) - 1.0));
  };
  auto vertical = [&](double deg, double dir) {
    return Eigen::Vector3d(0.0, dir * d * std::sin(radians(deg)), d * (std::cos(radians(deg)) - 1.0));
  };
  return {sideways(g.in_deg, nose), sideways(g.out_deg, -nose), vertical(g.up_deg, 1.0), vertical(g.down_deg, -1.0)};
}

Eigen::Vector3d mirrored(const Eigen::Vector3d& p, EyeSide side) {
  return side == EyeSide::left ? p : Eigen::Vector3d(-p.x(), p.y(), p.z());
}

// min |a x + b y - u| over x, y >= 0.
struct Pair {
  double x = 0, y = 0, residual = std::numeric_limits<double>::infinity();
};
Pair nonnegative_pair(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& u) {
  Pair best;
  auto consider = [&](double x, double y) {
    if (!(x >= 0.0 && y >= 0.0)) return;
    const double r = (a * x + b * y - u).norm();
    if (r < best.residual) best = {x, y, r};
  };
  Eigen::Matrix2d m;
  m << a, b;
  if (std::abs(m.determinant()) > 1e-12) {
    const Eigen::Vector2d xy = m.inverse() * u;
    consider(xy.x(), xy.y());
  }
  if (a.squaredNorm() > 0) consider(a.dot(u) / a.squaredNorm(), 0.0);
  if (b.squaredNorm() > 0) consider(0.0, b.dot(u) / b.squaredNorm());
  consider(0.0, 0.0);
  return best;
}

// The gaze of one eye from its pupil, or nothing measured when the eye's image is degenerate.
EyeGaze eye_gaze(const Landmarks68& points, const Pupil& pupil, EyeSide side, const Eigen::Matrix3d& rotation,
                 const EyeGeometry& g) {
  EyeGaze out;
  const glm::vec2 inner_px = side == EyeSide::left ? points[42] : points[39];
  const glm::vec2 outer_px = side == EyeSide::left ? points[45] : points[36];
  const Eigen::Vector3d inner = mirrored(g.inner_corner, side), outer = mirrored(g.outer_corner, side);
  const Eigen::Vector3d centre = mirrored(g.centre, side);
  // Pixels per metre at the eye: the corner distance against the model's, as the head turns it.
  const double model_width = (rotation * (outer - inner)).head<2>().norm();
  const double image_width = double(glm::length(outer_px - inner_px));
  if (!(model_width > 1e-6 && image_width > 0.0)) return out;
  const double s = image_width / model_width;
  const auto to_image = [&](const Eigen::Vector3d& v) -> Eigen::Vector2d { return s * (rotation * v).head<2>(); };
  const double d = std::sqrt(std::max(0.0, g.radius * g.radius - g.iris_radius * g.iris_radius));
  const Eigen::Vector3d rest = centre + Eigen::Vector3d(0.0, 0.0, d);
  const glm::vec2 mid_px = 0.5f * (inner_px + outer_px);
  const Eigen::Vector2d rest_px = Eigen::Vector2d(mid_px.x, mid_px.y) + to_image(rest - 0.5 * (inner + outer));
  const Eigen::Vector2d offset = Eigen::Vector2d(pupil.centre.x, pupil.centre.y) - rest_px;
  const UnitDeltas u = unit_deltas(g, side);
  Pair best;
  for (int h = 0; h < 2; ++h)
    for (int v = 0; v < 2; ++v) {
      const Pair p = nonnegative_pair(to_image(h ? u.out : u.in), to_image(v ? u.down : u.up), offset);
      if (p.residual < best.residual) {
        best = p;
        out.in = h ? 0.0 : std::min(1.0, p.x);
        out.out = h ? std::min(1.0, p.x) : 0.0;
        out.up = v ? 0.0 : std::min(1.0, p.y);
        out.down = v ? std::min(1.0, p.y) : 0.0;
      }
    }
  out.measured = true;
  out.confidence = pupil.confidence;
  return out;
}

// The other eye's gaze for this one: the eyes turn together, so one's "in" is the other's "out".
EyeGaze conjugate(const EyeGaze& e) {
  EyeGaze out = e;
  std::swap(out.in, out.out);
  out.measured = false;
  return out;
}

}  // namespace

EyeGeometry reference_head_eyes() {
  EyeGeometry g;
  g.centre = {0.032, 0.010, 0.0685};
  g.radius = 0.0145;
  g.iris_radius = 0.0059;
  g.inner_corner = {0.01789, 0.01083, 0.07254};
  g.outer_corner = {0.04659, 0.01000, 0.07832};
  g.in_deg = 30.0;
  g.out_deg = 30.0;
  g.up_deg = 20.0;
  g.down_deg = 25.0;
  return g;
}

Result<Gaze> estimate_gaze(const Landmarks68& landmarks, const FramePupils& pupils, const RigidPose& pose,
                           const Gaze* previous, const GazeConfig& config) {
  for (const glm::vec2& p : landmarks)
    if (!std::isfinite(p.x) || !std::isfinite(p.y))
      return Error{ErrorCode::invalid_argument, "a landmark is not finite", "gaze"};
  for (const Pupil& p : pupils.eyes)
    if (p.status == PupilStatus::found && !(std::isfinite(p.centre.x) && std::isfinite(p.centre.y)))
      return Error{ErrorCode::invalid_argument, "a pupil is not finite", "gaze"};
  const Eigen::Matrix3d& r = pose.rotation;
  if (!r.allFinite() || (r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-3)
    return Error{ErrorCode::invalid_argument, "the head's rotation is not a rotation", "gaze"};
  const EyeGeometry& g = config.eye;
  if (!(g.radius > 0.0 && g.iris_radius >= 0.0 && g.iris_radius < g.radius))
    return Error{ErrorCode::invalid_argument, "the eye geometry has no eyeball radius (or an iris wider than it)", "gaze"};
  Gaze out;
  for (EyeSide side : {EyeSide::right, EyeSide::left}) {
    const Pupil& p = pupils[side];
    if (p.status == PupilStatus::found && p.confidence >= config.min_confidence)
      out.eyes[std::size_t(side)] = eye_gaze(landmarks, p, side, r, g);
  }
  EyeGaze& right = out.eyes[std::size_t(EyeSide::right)];
  EyeGaze& left = out.eyes[std::size_t(EyeSide::left)];
  if (right.measured && !left.measured) left = conjugate(right);
  else if (left.measured && !right.measured) right = conjugate(left);
  else if (!left.measured && !right.measured && previous) {
    for (std::size_t k = 0; k < 2; ++k) {
      out.eyes[k] = previous->eyes[k];
      out.eyes[k].measured = false;
      out.eyes[k].confidence = 0.0f;
    }
  }
  return out;
}

Result<void> set_gaze_units(const Gaze& gaze, Eigen::VectorXd& coefficients) {
  if (coefficients.size() != Eigen::Index(kNumUnits))
    return Error{ErrorCode::invalid_argument, "not 46 unit coefficients", "gaze"};
  auto set = [&](Unit u, double v) { coefficients[Eigen::Index(u)] = v; };
  const EyeGaze& l = gaze[EyeSide::left];
  const EyeGaze& r = gaze[EyeSide::right];
  set(Unit::eyeIn_L, l.in), set(Unit::eyeOut_L, l.out), set(Unit::eyeUp_L, l.up), set(Unit::eyeDown_L, l.down);
  set(Unit::eyeIn_R, r.in), set(Unit::eyeOut_R, r.out), set(Unit::eyeUp_R, r.up), set(Unit::eyeDown_R, r.down);
  return {};
}

}  // namespace persona::face
