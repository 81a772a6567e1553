// The 52 ARKit targets: displacement fields over anatomical regions with smooth falloff. The jaw
// rotates about the condyle axis; lids slide over the eyeball sphere; eyeballs rotate about their
// centres. "Left" is the subject's left (+x).
#include <algorithm>
#include <cmath>
#include <functional>

#include "head.h"

namespace persona::head {
namespace {

float front(const glm::vec3& p) { return smoothstep(25.0f, 55.0f, p.z); }
// 1 on side s (+1 = left, +x), fading across the midline.
float side_mask(const glm::vec3& p, float s, float width = 8.0f) { return smoothstep(-width, width, s * p.x); }

glm::vec3 rotate_about(const glm::vec3& p, const glm::vec3& c, const glm::vec3& axis, float angle) {
  glm::vec3 v = p - c;
  float co = std::cos(angle), si = std::sin(angle);
  glm::vec3 r = v * co + glm::cross(axis, v) * si + axis * glm::dot(axis, v) * (1 - co);
  return c + r;
}

// Everything a shape needs to know about one vertex.
struct V {
  int part;
  glm::vec3 p;
  float jaw;        // jaw mask (skin) or jaw weight (other parts)
  int lid;          // skin: +1 upper-lid side of the eye row, -1 lower, 0 elsewhere
  bool margin;      // skin: a slit copy on the eye row
};

glm::vec3 eye_centre(float s) { return {s * kEyeX, kEyeY, kEyeballZ}; }

// Move a lid vertex by dy while keeping it on its sphere about the eyeball centre.
glm::vec3 lid_slide(const V& v, float s, float dy) {
  glm::vec3 c = eye_centre(s);
  float r = glm::length(v.p - c);
  glm::vec3 q = v.p + glm::vec3(0, dy, 0);
  if (r < kEyeballR + 2.2f) {
    float dxy2 = (q.x - c.x) * (q.x - c.x) + (q.y - c.y) * (q.y - c.y);
    q.z = c.z + std::sqrt(std::max(0.0f, r * r - dxy2));
  }
  return q - v.p;
}

// Weight of the upper (lower) lid band of eye s: 1 at the margin, 0 by `reach` mm away from it.
float lid_band(const V& v, float s, int which, float reach) {
  if (v.part != int(Part::skin) || v.lid != which || s * v.p.x <= 0) return 0.0f;
  float ax = std::abs(v.p.x);
  float open = which > 0 ? lid_upper(ax) : lid_lower(ax);
  if (open <= 0.0f) return 0.0f;
  float d = which > 0 ? v.p.y - (kEyeY + open) : (kEyeY - open) - v.p.y;
  float g = std::max(0.0f, 1.0f - std::max(d, 0.0f) / reach);
  return g * g * (open / (which > 0 ? kLidUp : kLidDown));
}

float mouth_area(const glm::vec3& p, float sx = 24.0f, float sy = 11.0f) {
  float ux = p.x / sx, uy = (p.y - kMouthY) / sy;
  return std::exp(-0.5f * ux * ux * ux * ux) * std::exp(-0.5f * uy * uy) * front(p);
}

// The jaw opens about the ramus (kJawPivot), not about the condyle: the condyle glides forward as the
// jaw opens, so the jaw's angle and lower border barely travel back over the neck.
glm::vec3 jaw_rotation(const glm::vec3& p, float deg) {
  return rotate_about(p, kJawPivot, {1, 0, 0}, deg * kPi / 180.0f) - p;
}

// About kJawPivot this drops the stomion as far as 23 degrees about the condyles did: the lips open as
// much as before (M and the lip-sync figures are tuned to it); only the chin and the jaw's angle
// travel back less.
constexpr float kJawOpenDeg = 21.6f;
constexpr float kTongueOutJawDeg = 5.0f;

using Field = std::function<glm::vec3(const V&)>;

glm::vec3 brow(const V& v, float cx, float sx, glm::vec3 d) {
  if (v.part != int(Part::skin)) return {};
  const glm::vec3& p = v.p;
  float w = std::exp(-0.5f * ((p.x - cx) / sx) * ((p.x - cx) / sx)) * smoothstep(kEyeY + 6.0f, kEyeY + 14.0f, p.y) *
            (1.0f - smoothstep(45.0f, 75.0f, p.y)) * front(p);
  return w * d;
}

std::array<Field, kNumArkit> make_fields() {
  std::array<Field, kNumArkit> f;
  auto A = [](Arkit a) { return std::size_t(a); };
  auto skin_only = [](const V& v) { return v.part == int(Part::skin); };
  for (float s : {1.0f, -1.0f}) {
    bool L = s > 0;
    f[A(L ? Arkit::browDownLeft : Arkit::browDownRight)] = [s](const V& v) {
      return brow(v, s * 30.0f, 15.0f, {-s * 1.8f, -4.5f, -1.0f});
    };
    f[A(L ? Arkit::browOuterUpLeft : Arkit::browOuterUpRight)] = [s](const V& v) {
      return brow(v, s * 44.0f, 12.0f, {s * 0.5f, 5.0f, 0.0f});
    };
    f[A(L ? Arkit::cheekSquintLeft : Arkit::cheekSquintRight)] = [s, skin_only](const V& v) -> glm::vec3 {
      if (!skin_only(v)) return {};
      float w = gauss(v.p.x, v.p.y, s * 40.0f, -6.0f, 12.0f, 9.0f) * front(v.p) * (v.lid > 0 ? 0.0f : 1.0f);
      glm::vec3 d = w * glm::vec3(0, 3.0f, 1.0f);
      float lb = lid_band(v, s, -1, 5.0f);
      if (lb > 0) d = (1 - lb) * d + lb * lid_slide(v, s, 1.2f);
      return d;
    };
    f[A(L ? Arkit::eyeBlinkLeft : Arkit::eyeBlinkRight)] = [s](const V& v) -> glm::vec3 {
      float w = lid_band(v, s, 1, 9.0f);
      if (w <= 0) return {};
      float ax = std::abs(v.p.x);
      float close = lid_upper(ax) + lid_lower(ax);
      // The margin lands exactly on the lower margin; the lid above follows with falloff.
      float g = v.margin ? 1.0f : w * kLidUp / std::max(lid_upper(ax), 1e-3f);
      return lid_slide(v, s, -close * std::min(g, 1.0f));
    };
    f[A(L ? Arkit::eyeSquintLeft : Arkit::eyeSquintRight)] = [s](const V& v) -> glm::vec3 {
      float up = lid_band(v, s, 1, 6.0f), lo = lid_band(v, s, -1, 6.0f);
      if (up > 0) return lid_slide(v, s, -1.0f * up);
      if (lo > 0) return lid_slide(v, s, 2.0f * lo);
      return {};
    };
    f[A(L ? Arkit::eyeWideLeft : Arkit::eyeWideRight)] = [s](const V& v) -> glm::vec3 {
      float up = lid_band(v, s, 1, 10.0f), lo = lid_band(v, s, -1, 6.0f);
      if (up > 0) return lid_slide(v, s, 2.6f * up);
      if (lo > 0) return lid_slide(v, s, -0.8f * lo);
      return {};
    };
    // Gaze: rotate the eyeball; the lids follow vertical gaze a little.
    auto gaze = [s](Arkit a, glm::vec3 axis, float deg, float lid_follow) {
      (void)a;
      return [s, axis, deg, lid_follow](const V& v) -> glm::vec3 {
        int eye = s > 0 ? int(Part::eye_left) : int(Part::eye_right);
        if (v.part == eye) return rotate_about(v.p, eye_centre(s), axis, deg * kPi / 180.0f) - v.p;
        if (lid_follow != 0.0f) {
          float up = lid_band(v, s, 1, 8.0f), lo = lid_band(v, s, -1, 5.0f);
          if (up > 0) return lid_slide(v, s, lid_follow * up);
          if (lo > 0) return lid_slide(v, s, 0.4f * lid_follow * lo);
        }
        return {};
      };
    };
    f[A(L ? Arkit::eyeLookDownLeft : Arkit::eyeLookDownRight)] = gaze(Arkit::eyeLookDownLeft, {1, 0, 0}, 25.0f, -2.2f);
    f[A(L ? Arkit::eyeLookUpLeft : Arkit::eyeLookUpRight)] = gaze(Arkit::eyeLookUpLeft, {1, 0, 0}, -20.0f, 1.8f);
    // Rotation about +y turns the front towards +x: "in" (towards the nose) is -x for the left eye.
    f[A(L ? Arkit::eyeLookInLeft : Arkit::eyeLookInRight)] = gaze(Arkit::eyeLookInLeft, {0, 1, 0}, -s * 30.0f, 0.0f);
    f[A(L ? Arkit::eyeLookOutLeft : Arkit::eyeLookOutRight)] = gaze(Arkit::eyeLookOutLeft, {0, 1, 0}, s * 30.0f, 0.0f);

    auto corner = [s](const V& v, float sx = 9.0f, float sy = 9.0f) {
      return gauss(v.p.x, v.p.y, s * kMouthX, kMouthY, sx, sy) * front(v.p);
    };
    f[A(L ? Arkit::mouthDimpleLeft : Arkit::mouthDimpleRight)] = [corner, s, skin_only](const V& v) -> glm::vec3 {
      if (!skin_only(v)) return {};
      return corner(v) * glm::vec3(s * 2.5f, 0.5f, -3.0f);
    };
    f[A(L ? Arkit::mouthFrownLeft : Arkit::mouthFrownRight)] = [corner, s, skin_only](const V& v) -> glm::vec3 {
      if (!skin_only(v)) return {};
      return corner(v, 10.0f, 11.0f) * glm::vec3(s * 1.0f, -5.0f, -0.5f);
    };
    f[A(L ? Arkit::mouthSmileLeft : Arkit::mouthSmileRight)] = [corner, s, skin_only](const V& v) -> glm::vec3 {
      if (!skin_only(v)) return {};
      glm::vec3 d = corner(v, 11.0f, 10.0f) * glm::vec3(s * 6.0f, 6.5f, -2.5f);
      d += gauss(v.p.x, v.p.y, s * 38.0f, -30.0f, 12.0f, 12.0f) * front(v.p) * glm::vec3(s * 1.0f, 3.0f, 2.0f);
      return d;
    };
    f[A(L ? Arkit::mouthStretchLeft : Arkit::mouthStretchRight)] = [corner, s, skin_only](const V& v) -> glm::vec3 {
      if (!skin_only(v)) return {};
      return corner(v, 11.0f, 10.0f) * glm::vec3(s * 6.0f, -2.0f, -1.5f);
    };
    f[A(L ? Arkit::mouthLowerDownLeft : Arkit::mouthLowerDownRight)] = [s, skin_only](const V& v) -> glm::vec3 {
      if (!skin_only(v)) return {};
      return mouth_area(v.p) * v.jaw * side_mask(v.p, s, 10.0f) * glm::vec3(0, -4.0f, 0.5f);
    };
    f[A(L ? Arkit::mouthUpperUpLeft : Arkit::mouthUpperUpRight)] = [s, skin_only](const V& v) -> glm::vec3 {
      if (!skin_only(v)) return {};
      return mouth_area(v.p) * (1 - v.jaw) * side_mask(v.p, s, 10.0f) * glm::vec3(0, 4.0f, 0.5f);
    };
    f[A(L ? Arkit::mouthPressLeft : Arkit::mouthPressRight)] = [s, skin_only](const V& v) -> glm::vec3 {
      if (!skin_only(v)) return {};
      // Lips flatten towards the mouth line.
      float w = mouth_area(v.p, 24.0f, 9.0f) * side_mask(v.p, s, 10.0f);
      return w * glm::vec3(0, -0.3f * (v.p.y - kMouthY), -1.0f);
    };
    f[A(L ? Arkit::noseSneerLeft : Arkit::noseSneerRight)] = [s, skin_only](const V& v) -> glm::vec3 {
      if (!skin_only(v)) return {};
      float w = gauss(v.p.x, v.p.y, s * 13.0f, -22.0f, 7.0f, 10.0f) * front(v.p) * (v.lid != 0 ? 0.0f : 1.0f);
      float lip = mouth_area(v.p) * (1 - v.jaw) * side_mask(v.p, s, 10.0f);
      return w * glm::vec3(0, 3.5f, 0.5f) + lip * glm::vec3(0, 1.2f, 0);
    };
    f[A(L ? Arkit::mouthLeft : Arkit::mouthRight)] = [s, skin_only](const V& v) -> glm::vec3 {
      if (!skin_only(v)) return {};
      return mouth_area(v.p, 30.0f, 13.0f) * glm::vec3(s * 7.0f, 0, -0.5f);
    };
    f[A(L ? Arkit::jawLeft : Arkit::jawRight)] = [s](const V& v) -> glm::vec3 {
      if (v.part == int(Part::eye_left) || v.part == int(Part::eye_right)) return {};
      return v.jaw * glm::vec3(s * 6.0f, 0, 0);
    };
  }
  f[A(Arkit::browInnerUp)] = [](const V& v) {
    float s = v.p.x >= 0 ? 1.0f : -1.0f;
    return brow(v, s * 14.0f, 10.0f, {-s * 0.8f, 5.0f, 0.3f});
  };
  f[A(Arkit::cheekPuff)] = [skin_only](const V& v) -> glm::vec3 {
    if (!skin_only(v)) return {};
    float s = v.p.x >= 0 ? 1.0f : -1.0f;
    float w = gauss(v.p.x, v.p.y, s * 40.0f, -48.0f, 12.0f, 14.0f) * front(v.p);
    return w * 7.0f * glm::normalize(glm::vec3(s, 0.0f, 0.5f));
  };
  f[A(Arkit::jawOpen)] = [](const V& v) -> glm::vec3 {
    if (v.part == int(Part::eye_left) || v.part == int(Part::eye_right)) return {};
    glm::vec3 d = jaw_rotation(v.p, kJawOpenDeg) + glm::vec3(0, -0.5f, 2.5f);
    // Under the chin the skin stretches down to the neck instead of being pushed back into it.
    if (v.part == int(Part::skin) && d.z < 0.0f)
      d.z *= 1.0f - smoothstep(-4.0f, 12.0f, mandible_y(std::abs(v.p.x)) - v.p.y);
    return v.jaw * d;
  };
  f[A(Arkit::jawForward)] = [](const V& v) -> glm::vec3 {
    if (v.part == int(Part::eye_left) || v.part == int(Part::eye_right)) return {};
    return v.jaw * glm::vec3(0, 0, 5.0f);
  };
  f[A(Arkit::mouthClose)] = [skin_only](const V& v) -> glm::vec3 {
    if (!skin_only(v)) return {};
    // With jawOpen at the same weight the lips meet where the upper lip comes straight down 40% of
    // the jaw's drop (straight: following the jaw back would push it behind the upper teeth); each
    // vertex takes back its own share of the jaw motion, so both copies of the slit land on the same
    // point. The field is 1 along the whole slit (else the lips meet only in the middle) and fades
    // beyond the corners.
    float ax = std::abs(v.p.x);
    float dy = (v.p.y - kMouthY) / 12.0f;
    float lip = (1.0f - smoothstep(kMouthX, kMouthX + 14.0f, ax)) * std::exp(-0.5f * dy * dy) * front(v.p);
    glm::vec3 j = jaw_rotation(v.p, kJawOpenDeg) + glm::vec3(0, -0.5f, 2.5f);
    return lip * (glm::vec3(0, 0.4f * j.y, 0) - v.jaw * j);
  };
  f[A(Arkit::mouthFunnel)] = [skin_only](const V& v) -> glm::vec3 {
    if (!skin_only(v)) return {};
    float w = mouth_area(v.p, 26.0f, 11.0f);
    float c = 1.0f - std::min(1.0f, (v.p.x / kMouthX) * (v.p.x / kMouthX));
    float up = v.jaw < 0.5f ? 1.0f : -1.0f;
    return w * glm::vec3(-0.15f * v.p.x, up * 2.5f * c, 5.0f);
  };
  f[A(Arkit::mouthPucker)] = [skin_only](const V& v) -> glm::vec3 {
    if (!skin_only(v)) return {};
    float w = mouth_area(v.p, 28.0f, 13.0f);
    float c = std::max(0.0f, 1.0f - (v.p.x / 38.0f) * (v.p.x / 38.0f));
    return w * glm::vec3(-0.38f * v.p.x, -0.1f * (v.p.y - kMouthY), 9.0f * c);
  };
  f[A(Arkit::mouthRollLower)] = [skin_only](const V& v) -> glm::vec3 {
    if (!skin_only(v)) return {};
    float w = mouth_area(v.p, 24.0f, 8.0f) * v.jaw;
    return w * glm::vec3(0, 1.5f, -3.0f);
  };
  f[A(Arkit::mouthRollUpper)] = [skin_only](const V& v) -> glm::vec3 {
    if (!skin_only(v)) return {};
    float w = mouth_area(v.p, 24.0f, 7.0f) * (1 - v.jaw);
    return w * glm::vec3(0, -1.5f, -3.0f);
  };
  f[A(Arkit::mouthShrugLower)] = [skin_only](const V& v) -> glm::vec3 {
    if (!skin_only(v)) return {};
    float lip = mouth_area(v.p) * v.jaw;
    float chin = gauss(v.p.x, v.p.y, 0, -88.0f, 16.0f, 12.0f) * front(v.p);
    return lip * glm::vec3(0, 2.0f, 1.5f) + chin * glm::vec3(0, 3.0f, 1.0f);
  };
  f[A(Arkit::mouthShrugUpper)] = [skin_only](const V& v) -> glm::vec3 {
    if (!skin_only(v)) return {};
    return mouth_area(v.p) * (1 - v.jaw) * glm::vec3(0, 2.0f, 1.0f);
  };
  // The tongue comes out over the lower lip; the jaw opens a little with it, as in ARKit, so that
  // it parts the lips instead of passing through them (a little: TH and DH sit beside closures).
  f[A(Arkit::tongueOut)] = [](const V& v) -> glm::vec3 {
    if (v.part == int(Part::eye_left) || v.part == int(Part::eye_right)) return {};
    glm::vec3 d = v.jaw * jaw_rotation(v.p, kTongueOutJawDeg);
    // It rises as it comes forward: its underside clears the lower incisors instead of passing
    // through them and the lower lip.
    if (v.part == int(Part::tongue)) d += smoothstep(36.0f, 80.0f, v.p.z) * glm::vec3(0, 7.5f, 24.0f);
    return d;
  };
  return f;
}

}  // namespace

void build_shapes(Head& h) {
  auto fields = make_fields();
  for (int pi = 0; pi < kNumParts; ++pi) {
    Mesh& m = h.parts[pi];
    m.targets.assign(kNumArkit, std::vector<glm::vec3>(m.pos.size(), glm::vec3(0)));
    for (std::size_t i = 0; i < m.pos.size(); ++i) {
      V v{pi, m.pos[i], 0.0f, 0, false};
      if (pi == int(Part::skin)) {
        v.jaw = h.info.jaw[i];
        int r = h.info.row[i];
        if (r > h.info.eye_row) v.lid = 1;
        else if (r < h.info.eye_row) v.lid = -1;
        else v.lid = h.info.side[i];
        v.margin = r == h.info.eye_row && h.info.side[i] != 0;
        // Only the eye region carries lid motion.
        if (std::abs(v.p.y - kEyeY) > 20.0f || v.p.z < 40.0f) v.lid = 0;
      } else {
        v.jaw = m.skin[i][kJaw];
      }
      for (std::size_t t = 0; t < kNumArkit; ++t) {
        if (!fields[t]) continue;
        glm::vec3 d = fields[t](v);
        if (glm::dot(d, d) < 1e-10f) d = glm::vec3(0);
        m.targets[t][i] = d;
      }
    }
  }
  // The cavity's wall follows its lip vertex near the rim (exactly on it), its own fields deeper.
  Mesh& mouth = h.parts[int(Part::mouth)];
  const Mesh& skin = h.parts[int(Part::skin)];
  for (std::size_t i = 0; i < mouth.pos.size(); ++i) {
    const float a = h.mouth_attach[i];
    const std::size_t rim = std::size_t(h.mouth_rim[i]);
    for (std::size_t t = 0; t < kNumArkit; ++t)
      mouth.targets[t][i] = a * skin.targets[t][rim] + (1 - a) * mouth.targets[t][i];
  }
}

}  // namespace persona::head
