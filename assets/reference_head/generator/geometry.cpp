// The head's surfaces: a lofted skin (stacked horizontal cross-sections from anthropometric
// widths and depths, plus frontal features), cut along the eye fissures and the mouth line, wrapped
// onto the eyeballs around the fissures; eyeballs, teeth, tongue and the mouth cavity.
#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "head.h"

namespace persona::head {
namespace {

float smax(float a, float b, float k) {
  float h = std::max(k - std::abs(a - b), 0.0f) / k;
  return std::max(a, b) + h * h * k * 0.25f;
}

// Horizontal cross-section of the head at height y (mm).
struct Section {
  float w, zf, zb, zc, nf;
};
const float kTable[][6] = {
    // y      W     zf     zb    zc    n(front)
    {-190, 54, 36, -62, -13, 2.0f}, {-140, 52, 40, -58, -10, 2.0f}, {-122, 54, 46, -58, -8, 2.0f},
    {-112, 55, 58, -60, -6, 2.1f},  {-104, 53, 74, -62, -4, 2.2f},  {-96, 51, 85, -63, -2, 2.3f},
    {-86, 51, 89, -64, 0, 2.4f},    {-76, 53, 88, -66, 2, 2.5f},    {-66, 55, 90, -70, 4, 2.5f},
    {-58, 57, 91, -74, 6, 2.6f},    {-45, 61, 92, -80, 8, 2.6f},    {-30, 65, 93, -86, 10, 2.6f},
    {-15, 68, 94, -91, 12, 2.6f},   {0, 70, 95, -96, 12, 2.6f},     {10, 71, 96, -98, 10, 2.6f},
    {28, 72, 97, -100, 6, 2.5f},    {45, 74, 93, -101, 0, 2.4f},    {66, 75, 85, -100, -8, 2.3f},
};
constexpr int kTableN = sizeof(kTable) / sizeof(kTable[0]);
constexpr float kDomeY = 66.0f, kDomeH = 59.0f;

Section section_at(float y) {
  y = std::clamp(y, kTable[0][0], kTable[kTableN - 1][0]);
  int k = 0;
  while (k + 2 < kTableN && kTable[k + 1][0] < y) ++k;
  // Catmull-Rom over the (non-uniform) table, per column.
  auto at = [&](int i, int c) { return kTable[std::clamp(i, 0, kTableN - 1)][c]; };
  float t = (y - at(k, 0)) / (at(k + 1, 0) - at(k, 0));
  float v[5];
  for (int c = 1; c < 6; ++c) {
    float p0 = at(k - 1, c), p1 = at(k, c), p2 = at(k + 1, c), p3 = at(k + 2, c);
    float m1 = 0.5f * (p2 - p0), m2 = 0.5f * (p3 - p1);
    float t2 = t * t, t3 = t2 * t;
    v[c - 1] = (2 * t3 - 3 * t2 + 1) * p1 + (t3 - 2 * t2 + t) * m1 + (-2 * t3 + 3 * t2) * p2 + (t3 - t2) * m2;
  }
  return {v[0], v[1], v[2], v[3], v[4]};
}

float spow(float v, float e) { return std::copysign(std::pow(std::abs(v), e), v); }

// Base point of the section at height y, angle theta (0 = front, +pi/2 = subject's left), with
// `scale` shrinking the section towards the crown.
glm::vec3 base_point(float theta, float y, float scale, float& front) {
  Section s = section_at(std::min(y, kDomeY));
  float st = std::sin(theta), ct = std::cos(theta);
  float n = ct > 0 ? s.nf : 2.0f;
  float x = s.w * scale * spow(st, 2.0f / n);
  float d = ct > 0 ? (s.zf - s.zc) : (s.zc - s.zb);
  float z = s.zc + d * scale * spow(ct, 2.0f / n);
  front = ct > 0 ? spow(ct, 2.0f / n) : -1.0f;
  return {x, y, z};
}

// Frontal relief (mm along +z) at (x, y): nose, orbits, brows, cheekbones, lips, chin.
float relief(float x, float y) {
  float ax = std::abs(x);
  float dz = 0;
  // Nose: dorsum height and half-width along y, a rounded cross-profile, alae, a nasion dip.
  {
    const float ny[] = {20, 10, 0, -10, -20, -26, -31, -35, -39};
    const float nh[] = {0, 4.5f, 8.5f, 13, 18.5f, 21, 17, 8, 0};
    const float nw[] = {9, 9, 9.5f, 10.5f, 12, 12.5f, 13, 13, 13};
    if (y < ny[0] && y > ny[8]) {
      int k = 0;
      while (y < ny[k + 1]) ++k;
      float t = (y - ny[k]) / (ny[k + 1] - ny[k]);
      t = t * t * (3 - 2 * t);
      float h = nh[k] + (nh[k + 1] - nh[k]) * t, w = nw[k] + (nw[k + 1] - nw[k]) * t;
      float u = ax / w;
      if (u < 1.6f) dz += h * std::exp(-2.2f * u * u);
    }
    dz += 6.5f * gauss(ax, y, 13.5f, -31.0f, 4.5f, 4.0f);   // alae
    dz -= 2.5f * gauss(ax, y, 0.0f, 17.0f, 10.0f, 5.0f);    // sellion
  }
  // Orbits (the eyeball wrap lifts the lids back out), brow ridge, cheekbones.
  dz -= 12.0f * gauss(ax, y, kEyeX, kEyeY - 1.0f, 12.5f, 9.0f);
  dz += 3.0f * gauss(ax, y, 30.0f, 27.0f, 17.0f, 6.0f);
  dz += 4.0f * gauss(ax, y, 48.0f, -8.0f, 12.0f, 10.0f);
  // Lips: an upper and a lower roll, a crease along the mouth line, a recess at the corners.
  float lipx = 1.0f - smoothstep(kMouthX - 6.0f, kMouthX + 4.0f, ax);
  dz += 3.5f * lipx * gauss(0, y, 0, kMouthY + 4.5f, 1, 4.0f);
  dz += 4.0f * lipx * gauss(0, y, 0, kMouthY - 5.0f, 1, 4.5f);
  dz -= 2.0f * lipx * gauss(0, y, 0, kMouthY, 1, 1.6f);
  dz -= 3.0f * gauss(ax, y, kMouthX + 2.0f, kMouthY, 5.0f, 6.0f);
  // Philtrum groove, mentolabial sulcus, chin.
  dz -= 1.0f * gauss(ax, y, 0.0f, -44.0f, 3.0f, 5.0f);
  dz -= 3.5f * gauss(ax, y, 0.0f, -75.0f, 16.0f, 4.5f);
  dz += 3.0f * gauss(ax, y, 0.0f, -90.0f, 13.0f, 7.0f);
  return dz;
}

// Row heights: exact rows at the mouth and eye lines; the last `dome` rows follow latitude.
struct Rows {
  std::vector<float> y, scale;
  int eye = -1, mouth = -1;
};
Rows make_rows() {
  Rows r;
  auto seg = [&](float a, float b, int n, bool first) {
    for (int k = first ? 0 : 1; k <= n; ++k) {
      r.y.push_back(a + (b - a) * float(k) / float(n));
      r.scale.push_back(1.0f);
    }
  };
  seg(-190, -122, 7, true);
  seg(-122, -100, 9, false);
  seg(-100, kMouthY, 28, false);
  r.mouth = int(r.y.size()) - 1;
  seg(kMouthY, kEyeY, 46, false);
  r.eye = int(r.y.size()) - 1;
  seg(kEyeY, kDomeY, 37, false);
  const int dome = 18;
  for (int k = 1; k <= dome; ++k) {
    float a = 0.5f * kPi * float(k) / float(dome);
    r.y.push_back(kDomeY + kDomeH * std::sin(a));
    r.scale.push_back(k == dome ? 0.0f : std::cos(a));
  }
  return r;
}

// Column angles: dense over the face, sparse at the back.
float column_theta(int i, int n) {
  float u = -1.0f + 2.0f * float(i) / float(n);
  return kPi * (0.36f * u + 0.64f * u * u * u);
}

void add_quad(std::vector<std::uint32_t>& t, int a, int b, int c, int d) {
  t.insert(t.end(), {std::uint32_t(a), std::uint32_t(b), std::uint32_t(c), std::uint32_t(a), std::uint32_t(c),
                     std::uint32_t(d)});
}

// A UV sphere around +z (the eye's optical axis), rings denser at the front.
Mesh make_eye(const glm::vec3& c, const std::string& name) {
  Mesh m;
  m.name = name;
  const int seg = 36;
  std::vector<float> gam = {0.0f};
  for (float g = 0.05f; g < 2.6f; g += (g < 0.5f ? 0.05f : 0.16f)) gam.push_back(g);
  gam.push_back(kPi);
  const float gmax = kPi;
  for (std::size_t k = 0; k < gam.size(); ++k) {
    for (int s = 0; s <= seg; ++s) {
      float phi = 2 * kPi * float(s) / float(seg);
      float g = gam[k];
      glm::vec3 d{std::sin(g) * std::cos(phi), std::sin(g) * std::sin(phi), std::cos(g)};
      m.pos.push_back(c + kEyeballR * d);
      m.uv.push_back({0.25f * float(s) / float(seg), 0.75f + 0.25f * g / gmax});
    }
  }
  for (std::size_t k = 0; k + 1 < gam.size(); ++k) {
    for (int s = 0; s < seg; ++s) {
      int a = int(k) * (seg + 1) + s, b = a + 1, cc = a + seg + 1 + 1, d = a + seg + 1;
      // Outward-facing: rings go from the front pole backwards.
      add_quad(m.tri, a, d, cc, b);
    }
  }
  return m;
}

// A dental arch: a closed band along a U curve between y0 (gum) and y1 (incisal edge).
void add_teeth_arch(Mesh& m, float y_gum, float y_edge, float z_front, float radius, float v0, float v1) {
  const int n = 40;
  int base = int(m.pos.size());
  const float thick = 4.5f;  // thicker reads as a white slab from above
  // Four rails: outer gum, outer edge, inner edge, inner gum.
  for (int k = 0; k <= n; ++k) {
    float a = -1.75f + 3.5f * float(k) / float(n);
    glm::vec3 p{radius * std::sin(a), 0, z_front - radius + radius * std::cos(a) * 1.05f};
    glm::vec3 out{std::sin(a), 0, std::cos(a)};
    glm::vec3 in = p - thick * out;
    float u = 0.25f + 0.25f * float(k) / float(n);
    m.pos.push_back({p.x, y_gum, p.z});
    m.uv.push_back({u, v0});
    m.pos.push_back({p.x, y_edge, p.z});
    m.uv.push_back({u, v1});
    m.pos.push_back({in.x, y_edge, in.z});
    m.uv.push_back({u, v1});
    m.pos.push_back({in.x, y_gum, in.z});
    m.uv.push_back({u, v0});
  }
  bool upper = y_gum > y_edge;
  for (int k = 0; k < n; ++k) {
    for (int r = 0; r < 3; ++r) {
      int a = base + 4 * k + r, b = base + 4 * (k + 1) + r, c = b + 1, d = a + 1;
      if (upper) add_quad(m.tri, a, d, c, b);
      else add_quad(m.tri, a, b, c, d);
    }
  }
}

// Half-ellipsoid shell; `inward` flips the winding (seen from inside).
void add_ellipsoid(Mesh& m, glm::vec3 c, glm::vec3 r, float y_min_frac, bool inward, glm::vec2 uv0, glm::vec2 uv1) {
  const int nu = 28, nv = 16;
  int base = int(m.pos.size());
  for (int j = 0; j <= nv; ++j) {
    float lat = -0.5f * kPi + kPi * float(j) / float(nv);
    lat = std::max(lat, std::asin(std::clamp(y_min_frac, -1.0f, 1.0f)));
    for (int i = 0; i <= nu; ++i) {
      float lon = -kPi + 2 * kPi * float(i) / float(nu);
      glm::vec3 d{std::cos(lat) * std::sin(lon), std::sin(lat), std::cos(lat) * std::cos(lon)};
      m.pos.push_back(c + r * d);
      m.uv.push_back(uv0 + (uv1 - uv0) * glm::vec2(float(i) / nu, float(j) / nv));
    }
  }
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      int a = base + j * (nu + 1) + i, b = a + 1, cc = b + nu + 1, d = a + nu + 1;
      if (inward) add_quad(m.tri, a, d, cc, b);
      else add_quad(m.tri, a, b, cc, d);
    }
  }
}


// The mouth cavity: a sack whose rim is the mouth slit itself (upper rim on the upper lip's edge,
// lower rim on the lower lip's, meeting at the corners), so that nothing but the cavity shows
// through the opening at any weight. Each column of the slit is one cross-section running from the
// upper rim over the palate, down the throat and along the floor back to the lower rim; the two
// corner cross-sections are closed with fans. The teeth pass through its walls as through gums.
void build_mouth_cavity(Head& h, int mouth_row, const std::vector<float>& frontness) {
  const SkinInfo& info = h.info;
  const Mesh& skin = h.parts[int(Part::skin)];
  Mesh& mouth = h.parts[int(Part::mouth)];
  mouth.name = "mouth";
  // Slit columns plus one shared corner vertex on each side, ordered along +x.
  std::vector<int> cols;
  for (int i = 0; i < info.cols - 1; ++i) {
    int k = mouth_row * info.cols + i;
    if (frontness[k] < 0.3f || std::abs(skin.pos[info.up[k]].x) > kMouthX + 6.0f) continue;
    cols.push_back(i);
  }
  std::sort(cols.begin(), cols.end(), [&](int a, int b) {
    return skin.pos[info.up[mouth_row * info.cols + a]].x < skin.pos[info.up[mouth_row * info.cols + b]].x;
  });
  auto split = [&](std::size_t c) {
    const int k = mouth_row * info.cols + cols[c];
    return info.up[k] != info.down[k];
  };
  std::vector<int> slit;
  for (std::size_t c = 0; c < cols.size(); ++c)
    if (split(c) || (c + 1 < cols.size() && split(c + 1)) || (c > 0 && split(c - 1)))
      slit.push_back(mouth_row * info.cols + cols[c]);
  // Cross-section (y, z) control points after the rim, relative to the stomion row; the rim itself
  // is the lip vertex. Upper half first, then the lower half back to the rim.
  const glm::vec2 section[] = {{5.0f, 86.0f},  {11.0f, 77.0f}, {13.0f, 58.0f},  {7.0f, 38.0f},  {-5.0f, 32.0f},
                               {-15.0f, 38.0f}, {-18.0f, 58.0f}, {-15.0f, 76.0f}, {-7.0f, 85.0f}};
  constexpr int kSection = sizeof(section) / sizeof(section[0]);
  constexpr float kLipZ = 91.0f;  // the stomion's depth the section's z values are given for
  constexpr int kSub = 3;                         // samples per control interval
  constexpr int kRing = (kSection + 1) * kSub + 1;  // rim .. rim
  const glm::vec3 centre{0.0f, kMouthY - 3.0f, 58.0f};
  std::vector<std::vector<int>> ring_of(slit.size());
  for (std::size_t c = 0; c < slit.size(); ++c) {
    const int up = info.up[slit[c]], down = info.down[slit[c]];
    const glm::vec3 rim = skin.pos[up];
    std::vector<glm::vec3> ctrl{rim};
    // Deeper, the cavity widens towards the cheeks and narrows again in the throat.
    for (int k = 0; k < kSection; ++k) {
      float depth = std::sin(kPi * float(k + 1) / float(kSection + 1));
      ctrl.push_back({rim.x * (1.0f + 0.25f * depth), kMouthY + section[k].x, rim.z + section[k].y - kLipZ});
    }
    ctrl.push_back(rim);
    for (int r = 0; r < kRing; ++r) {
      float t = float(r) / float(kSub);
      int seg = std::min(int(t), int(ctrl.size()) - 2);
      float f = t - float(seg);
      auto at = [&](int q) { return ctrl[std::size_t(std::clamp(q, 0, int(ctrl.size()) - 1))]; };
      glm::vec3 p0 = at(seg - 1), p1 = at(seg), p2 = at(seg + 1), p3 = at(seg + 2);
      glm::vec3 p = 0.5f * ((2.0f * p1) + (-p0 + p2) * f + (2.0f * p0 - 5.0f * p1 + 4.0f * p2 - p3) * f * f +
                            (-p0 + 3.0f * p1 - 3.0f * p2 + p3) * f * f * f);
      float phi = float(r) / float(kRing - 1);  // 0 upper rim, 1 lower rim
      bool upper = phi < 0.5f;
      ring_of[c].push_back(int(mouth.pos.size()));
      mouth.pos.push_back(r == 0 || r == kRing - 1 ? rim : p);
      float depth = 1.0f - std::abs(2.0f * phi - 1.0f);  // 0 at the rims, 1 in the throat
      mouth.uv.push_back({0.75f + 0.25f * float(c) / float(slit.size() - 1), 0.75f + 0.25f * depth});
      h.mouth_rim.push_back(upper ? up : down);
      // The wall near the lips moves with them; deeper it moves with the palate or the jaw.
      h.mouth_attach.push_back(1.0f - smoothstep(0.0f, 0.3f, depth));
    }
  }
  auto facing_in = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    glm::vec3 n = glm::cross(mouth.pos[b] - mouth.pos[a], mouth.pos[c] - mouth.pos[a]);
    return glm::dot(n, centre - (mouth.pos[a] + mouth.pos[b] + mouth.pos[c]) / 3.0f) >= 0.0f;
  };
  auto tri = [&](int a, int b, int c) {
    if (a == b || b == c || a == c) return;
    if (!facing_in(std::uint32_t(a), std::uint32_t(b), std::uint32_t(c))) std::swap(b, c);
    mouth.tri.insert(mouth.tri.end(), {std::uint32_t(a), std::uint32_t(b), std::uint32_t(c)});
  };
  for (std::size_t c = 0; c + 1 < slit.size(); ++c)
    for (int r = 0; r + 1 < kRing; ++r) {
      int a = ring_of[c][std::size_t(r)], b = ring_of[c + 1][std::size_t(r)];
      int cc = ring_of[c + 1][std::size_t(r + 1)], d = ring_of[c][std::size_t(r + 1)];
      tri(a, b, cc);
      tri(a, cc, d);
    }
  // Close the two corner cross-sections with fans about their centroids.
  for (std::size_t c : {std::size_t(0), slit.size() - 1}) {
    glm::vec3 mid{0.0f};
    for (int v : ring_of[c]) mid += mouth.pos[std::size_t(v)];
    mid /= float(ring_of[c].size());
    int m = int(mouth.pos.size());
    mouth.pos.push_back(mid);
    mouth.uv.push_back({0.75f + 0.25f * float(c) / float(slit.size() - 1), 1.0f});
    h.mouth_rim.push_back(info.up[slit[c]]);
    h.mouth_attach.push_back(0.0f);
    for (int r = 0; r + 1 < kRing; ++r) tri(m, ring_of[c][std::size_t(r)], ring_of[c][std::size_t(r + 1)]);
  }
}
}  // namespace

float lid_upper(float ax) {
  if (ax <= kEyeInner || ax >= kEyeOuter) return 0.0f;
  float t = (ax - kEyeInner) / (kEyeOuter - kEyeInner);
  t = std::pow(t, 0.85f);  // peak slightly towards the nose
  return kLidUp * std::pow(4.0f * t * (1.0f - t), 0.75f);
}
float lid_lower(float ax) {
  if (ax <= kEyeInner || ax >= kEyeOuter) return 0.0f;
  float t = (ax - kEyeInner) / (kEyeOuter - kEyeInner);
  t = std::pow(t, 1.15f);
  return kLidDown * std::pow(4.0f * t * (1.0f - t), 0.9f);
}

float jaw_mask(const glm::vec3& p, int lip_side) {
  // Signed distance below the jaw's boundary (mm): the mouth line between the corners; beyond them the
  // boundary rises smoothly onto the ray from the condyle through the lips, so that the skin beside
  // the corners stretches instead of shearing along one row.
  float dy = p.y - kCondyle.y, dz = p.z - kCondyle.z;
  float psi = std::atan2(dy, dz);
  const float psi_m = std::atan2(kMouthY - kCondyle.y, 90.0f - kCondyle.z);
  float s_ray = std::sqrt(dy * dy + dz * dz) * (psi_m - psi);
  float ax = std::abs(p.x);
  float out = smoothstep(kMouthX, kMouthX + 20.0f, ax);
  float s = (1.0f - out) * (kMouthY - p.y) + out * s_ray;
  float b = 3.0f + 0.45f * std::max(0.0f, ax - kMouthX);
  float w = 0.5f + 0.5f * (s >= 0 ? 1.0f : -1.0f) * smoothstep(0.0f, b, std::abs(s));
  // The lips move rigidly with their side in the middle and share the corner's half weight at the
  // corners: the opening is a lens that closes at the corners.
  if (lip_side != 0) {
    float lip = 1.0f - smoothstep(kMouthX - 10.0f, kMouthX - 1.0f, ax);
    w += lip * ((lip_side > 0 ? 1.0f : 0.0f) - w);
  }
  // The neck does not follow the jaw: the weight falls off on the underside of the chin, just across
  // the mandible's lower border, and is zero on the neck (a wider fade drags a ring of neck along).
  w *= 1.0f - smoothstep(-4.0f, 12.0f, mandible_y(ax) - p.y);
  w *= smoothstep(-14.0f, 4.0f, p.z);
  return std::clamp(w, 0.0f, 1.0f);
}

Head build_geometry() {
  Head h;
  Rows rows = make_rows();
  const int nc = 168;  // columns around; +1 duplicated seam column
  SkinInfo& info = h.info;
  info.cols = nc + 1;
  info.rows = int(rows.y.size());
  info.eye_row = rows.eye;
  info.mouth_row = rows.mouth;
  info.row_y = rows.y;
  info.up.assign(info.cols * info.rows, -1);
  info.down.assign(info.cols * info.rows, -1);
  Mesh& skin = h.parts[int(Part::skin)];
  skin.name = "skin";

  std::vector<glm::vec3> base(info.cols * info.rows);
  std::vector<float> frontness(info.cols * info.rows);
  for (int j = 0; j < info.rows; ++j) {
    for (int i = 0; i < info.cols; ++i) {
      float th = column_theta(i == nc ? 0 : i, nc);
      if (i == nc) th = kPi;
      float f;
      glm::vec3 p;
      if (j >= rows.eye && rows.y[j] > kDomeY) {
        // Dome: shrink the top section, keep its frontness.
        p = base_point(th, kDomeY, rows.scale[j], f);
        p.y = rows.y[j];
      } else {
        p = base_point(th, rows.y[j], 1.0f, f);
      }
      float wf = smoothstep(0.1f, 0.5f, f);
      if (rows.y[j] <= kDomeY + 20.0f) p.z += wf * relief(p.x, p.y);
      base[j * info.cols + i] = p;
      frontness[j * info.cols + i] = f;
    }
  }
  // Slit membership: the eye rows between the canthi and the mouth row between the corners.
  auto is_slit = [&](int i, int j) {
    const glm::vec3& p = base[j * info.cols + i];
    if (frontness[j * info.cols + i] < 0.3f) return false;
    float ax = std::abs(p.x);
    if (j == rows.eye) return ax > kEyeInner && ax < kEyeOuter;
    if (j == rows.mouth) return ax < kMouthX;
    return false;
  };
  for (int j = 0; j < info.rows; ++j) {
    for (int i = 0; i < info.cols; ++i) {
      int k = j * info.cols + i;
      int v = int(skin.pos.size());
      skin.pos.push_back(base[k]);
      info.param.push_back(base[k]);
      skin.uv.push_back({float(i) / float(nc), 0.75f * (1.0f - float(j) / float(info.rows - 1))});
      info.up[k] = v;
      info.down[k] = v;
      info.side.push_back(0);
      if (is_slit(i, j)) {
        info.side.back() = 1;
        info.down[k] = v + 1;
        skin.pos.push_back(base[k]);
        info.param.push_back(base[k]);
        skin.uv.push_back(skin.uv.back());
        info.side.push_back(-1);
      }
    }
  }
  // Row index of every vertex (for the eye wrap and the jaw mask).
  std::vector<int> vrow(skin.pos.size()), vcol(skin.pos.size());
  for (int j = 0; j < info.rows; ++j)
    for (int i = 0; i < info.cols; ++i) {
      int k = j * info.cols + i;
      vrow[info.up[k]] = vrow[info.down[k]] = j;
      vcol[info.up[k]] = vcol[info.down[k]] = i;
    }

  // Open the eye fissures: lift the upper side, lower the lower side, fading over ~1.5 cm.
  for (std::size_t v = 0; v < skin.pos.size(); ++v) {
    glm::vec3& p = skin.pos[v];
    if (frontness[vrow[v] * info.cols + vcol[v]] < 0.3f) continue;
    float ax = std::abs(p.x);
    int j = vrow[v];
    bool upper = j > rows.eye || (j == rows.eye && info.side[v] == 1);
    bool lower = j < rows.eye || (j == rows.eye && info.side[v] == -1);
    float d = p.y - kEyeY;
    if (upper) {
      float g = std::max(0.0f, 1.0f - d / 14.0f);
      p.y += lid_upper(ax) * g * g;
    } else if (lower) {
      float g = std::max(0.0f, 1.0f + d / 12.0f);
      p.y -= lid_lower(ax) * g * g;
    }
  }
  // Wrap the lids onto the eyeballs: the margins touch the eyeball, the lids thicken away from it.
  for (std::size_t v = 0; v < skin.pos.size(); ++v) {
    glm::vec3& p = skin.pos[v];
    if (frontness[vrow[v] * info.cols + vcol[v]] < 0.3f) continue;
    float ax = std::abs(p.x);
    glm::vec2 c{kEyeX, kEyeY};
    float dxy = glm::length(glm::vec2{ax, p.y} - c);
    float margin;
    int j = vrow[v];
    if (j == rows.eye && info.side[v] != 0) margin = 0.0f;
    else if (j >= rows.eye) margin = p.y - (kEyeY + lid_upper(ax));
    else margin = (kEyeY - lid_lower(ax)) - p.y;
    if (ax < kEyeInner) margin = std::max(margin, kEyeInner - ax);
    if (ax > kEyeOuter) margin = std::max(margin, ax - kEyeOuter);
    margin = std::max(margin, 0.0f);
    float rl = kEyeballR + 0.2f + 1.6f * smoothstep(0.0f, 3.0f, margin);
    if (dxy < rl) {
      float zs = kEyeballZ + std::sqrt(rl * rl - dxy * dxy);
      p.z = (margin == 0.0f) ? zs : smax(p.z, zs, 2.0f);
    }
  }

  // Triangles (CCW from outside); the crown's last band becomes a fan onto the pole row.
  for (int j = 0; j + 1 < info.rows; ++j) {
    for (int i = 0; i < nc; ++i) {
      int a = info.node(i, j, true), b = info.node(i + 1, j, true);
      int c = info.node(i + 1, j + 1, false), d = info.node(i, j + 1, false);
      if (j + 2 == info.rows) {
        skin.tri.insert(skin.tri.end(), {std::uint32_t(a), std::uint32_t(b), std::uint32_t(d)});
      } else {
        add_quad(skin.tri, a, b, c, d);
      }
    }
  }
  // Close the neck's bottom with a fan.
  {
    glm::vec3 c{0, 0, 0};
    for (int i = 0; i < nc; ++i) c += skin.pos[info.node(i, 0, false)];
    c /= float(nc);
    int cv = int(skin.pos.size());
    skin.pos.push_back(c);
    info.param.push_back(c);
    skin.uv.push_back({0.5f, 0.75f});
    info.side.push_back(0);
    for (int i = 0; i < nc; ++i) {
      int a = info.node(i, 0, false), b = info.node(i + 1, 0, false);
      skin.tri.insert(skin.tri.end(), {std::uint32_t(cv), std::uint32_t(b), std::uint32_t(a)});
    }
    vrow.push_back(0);
    vcol.push_back(0);
  }

  // Jaw mask of the skin: the lip side decides along the mouth slit.
  info.jaw.resize(skin.pos.size());
  for (std::size_t v = 0; v < skin.pos.size(); ++v) {
    const glm::vec3& p = skin.pos[v];
    int j = vrow[v];
    int hint = 0;
    if (std::abs(p.x) < kMouthX + 8.0f && std::abs(p.y - kMouthY) < 14.0f && p.z > 50.0f) {
      if (j < rows.mouth) hint = 1;
      else if (j > rows.mouth) hint = -1;
      else hint = -info.side[v];  // the lower copy of the slit (-1) goes with the jaw
    }
    info.jaw[v] = jaw_mask(p, hint);
  }

  info.row = vrow;

  // Eyes, teeth, tongue, mouth cavity.
  h.parts[int(Part::eye_left)] = make_eye({kEyeX, kEyeY, kEyeballZ}, "eye_L");
  h.parts[int(Part::eye_right)] = make_eye({-kEyeX, kEyeY, kEyeballZ}, "eye_R");
  Mesh& teeth = h.parts[int(Part::teeth)];
  teeth.name = "teeth";
  // The upper incisors reach 2 mm below the stomion, so that they show as soon as the lips part; the
  // lower edge stays below them (no overlap with the jaw closed).
  add_teeth_arch(teeth, kMouthY + 8.0f, kMouthY - 2.0f, 88.0f, 23.0f, 0.78f, 0.86f);
  std::size_t upper_teeth = teeth.pos.size();
  add_teeth_arch(teeth, kMouthY - 10.0f, kMouthY - 2.5f, 86.5f, 22.0f, 0.97f, 0.89f);
  Mesh& tongue = h.parts[int(Part::tongue)];
  tongue.name = "tongue";
  // Behind the lower incisors' inner face (82 mm) and below their edge.
  add_ellipsoid(tongue, {0, kMouthY - 10.0f, 58.0f}, {17.0f, 7.0f, 22.0f}, 0.0f, false, {0.5f, 0.75f}, {0.75f, 1.0f});
  build_mouth_cavity(h, rows.mouth, frontness);

  // Joints.
  h.joint_pos[kNeck] = {0, -150, -12};
  h.joint_pos[kHead] = {0, -30, -8};
  h.joint_pos[kJaw] = kCondyle;
  h.joint_pos[kEyeL] = {kEyeX, kEyeY, kEyeballZ};
  h.joint_pos[kEyeR] = {-kEyeX, kEyeY, kEyeballZ};
  h.joint_parent = {-1, kNeck, kHead, kHead, kHead};

  // Skin weights.
  auto neck_w = [](const glm::vec3& p) { return smoothstep(-115.0f, -165.0f, p.y); };
  for (int pi = 0; pi < kNumParts; ++pi) {
    Mesh& m = h.parts[pi];
    m.skin.assign(m.pos.size(), {});
    for (std::size_t v = 0; v < m.pos.size(); ++v) {
      auto& w = m.skin[v];
      const glm::vec3& p = m.pos[v];
      if (pi == int(Part::eye_left)) { w[kEyeL] = 1; continue; }
      if (pi == int(Part::eye_right)) { w[kEyeR] = 1; continue; }
      float jw = 0;
      if (pi == int(Part::skin)) jw = info.jaw[v];
      else if (pi == int(Part::teeth)) jw = v >= upper_teeth ? 1.0f : 0.0f;
      else if (pi == int(Part::tongue)) jw = 1.0f;
      else {
        const float a = h.mouth_attach[v];
        jw = a * info.jaw[std::size_t(h.mouth_rim[v])] + (1 - a) * smoothstep(kMouthY + 2.0f, kMouthY - 10.0f, p.y);
      }
      float nw = (1 - jw) * neck_w(p);
      w[kJaw] = jw;
      w[kNeck] = nw;
      w[kHead] = 1 - jw - nw;
    }
  }
  return h;
}

std::vector<glm::vec3> compute_normals(const Mesh& m) {
  // Area-weighted, welded by position so seams and the pole shade smoothly.
  std::map<std::tuple<int, int, int>, int> weld;
  std::vector<int> canon(m.pos.size());
  for (std::size_t v = 0; v < m.pos.size(); ++v) {
    auto key = std::make_tuple(int(std::lround(m.pos[v].x * 1000)), int(std::lround(m.pos[v].y * 1000)),
                               int(std::lround(m.pos[v].z * 1000)));
    auto it = weld.emplace(key, int(v)).first;
    canon[v] = it->second;
  }
  std::vector<glm::vec3> n(m.pos.size(), glm::vec3(0));
  for (std::size_t t = 0; t + 2 < m.tri.size(); t += 3) {
    glm::vec3 a = m.pos[m.tri[t]], b = m.pos[m.tri[t + 1]], c = m.pos[m.tri[t + 2]];
    glm::vec3 fn = glm::cross(b - a, c - a);
    for (int k = 0; k < 3; ++k) n[canon[m.tri[t + k]]] += fn;
  }
  std::vector<glm::vec3> out(m.pos.size());
  for (std::size_t v = 0; v < m.pos.size(); ++v) {
    glm::vec3 x = n[canon[v]];
    float l = glm::length(x);
    out[v] = l > 0 ? x / l : glm::vec3(0, 0, 1);
  }
  return out;
}

}  // namespace persona::head
