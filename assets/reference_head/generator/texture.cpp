// The albedo atlas, painted from each texel's position on the head: skin with baked occlusion
// (so the nose and orbits read under flat light), hair, dark brows, lash lines, lips and a dark
// mouth line, nostrils; eyeballs (sclera, iris, pupil), teeth, tongue and the mouth cavity.
#include <algorithm>
#include <cmath>

#include "head.h"

namespace persona::head {
namespace {

// Deterministic value noise in [0, 1).
float hash(int x, int y) {
  std::uint32_t h = std::uint32_t(x) * 374761393u + std::uint32_t(y) * 668265263u;
  h = (h ^ (h >> 13)) * 1274126177u;
  return float((h ^ (h >> 16)) & 0xffffu) / 65536.0f;
}
glm::vec3 mix3(glm::vec3 a, glm::vec3 b, float t) { return a + (b - a) * std::clamp(t, 0.0f, 1.0f); }
glm::vec3 rgb(int r, int g, int b) { return glm::vec3(float(r), float(g), float(b)) / 255.0f; }

// Brow centre line and half thickness at |x| (mm); thickness 0 outside.
void brow_curve(float ax, float& yc, float& half) {
  half = 0;
  yc = 0;
  if (ax < 13.0f || ax > 57.0f) return;
  float t = (ax - 13.0f) / 44.0f;
  yc = 25.5f + 12.0f * t * (1.0f - t) * 1.25f - 1.5f * t;
  half = 3.6f * (1.0f - t) + 1.6f * t;
  half *= smoothstep(0.0f, 0.06f, t) * (1.0f - smoothstep(0.9f, 1.0f, t)) * 0.5f + 0.5f;
  if (t < 0.04f || t > 0.97f) half *= 0.5f;
}

}  // namespace

// Vermilion outline relative to the mouth line (mm above / below).
float lip_upper_height(float ax) {
  const float xm = kMouthX + 0.5f;
  if (ax >= xm) return 0;
  float base = 7.0f * std::pow(1.0f - (ax / xm) * (ax / xm), 0.55f);
  return base + 0.9f * gauss(ax, 0, 5.0f, 0, 2.5f, 1) - 0.9f * gauss(ax, 0, 0, 0, 2.2f, 1);
}
float lip_lower_height(float ax) {
  const float xm = kMouthX + 0.5f;
  if (ax >= xm) return 0;
  return 9.5f * std::pow(1.0f - (ax / xm) * (ax / xm), 0.65f);
}
float brow_center_y(float ax) {
  float y, h;
  brow_curve(ax, y, h);
  return y;
}
float brow_half_thickness(float ax) {
  float y, h;
  brow_curve(ax, y, h);
  return h;
}

void paint_texture(Head& h) {
  const int T = h.tex_size;
  h.texture.assign(std::size_t(T) * T * 4, 255);
  const SkinInfo& info = h.info;
  const Mesh& skin = h.parts[int(Part::skin)];

  // Occlusion proxy per grid node: height above the local mean of its neighbourhood (final shape).
  std::vector<float> ao(info.cols * info.rows, 1.0f);
  for (int j = 0; j < info.rows; ++j) {
    for (int i = 0; i < info.cols; ++i) {
      const glm::vec3 p = skin.pos[info.node(i, j, true)];
      glm::vec3 n = glm::normalize(glm::vec3(p.x, 0.0f, p.z - 5.0f) + glm::vec3(0, 1e-3f, 0));
      float sum = 0;
      int cnt = 0;
      for (int dj = -5; dj <= 5; ++dj)
        for (int di = -5; di <= 5; ++di) {
          int jj = std::clamp(j + dj, 0, info.rows - 1), ii = std::clamp(i + di, 0, info.cols - 1);
          sum += glm::dot(skin.pos[info.node(ii, jj, true)] - p, n);
          ++cnt;
        }
      float rel = -sum / float(cnt);  // > 0 where the node stands out
      ao[j * info.cols + i] = std::clamp(1.0f + 0.05f * rel, 0.72f, 1.08f);
    }
  }
  auto grid = [&](float fi, float fj, auto get) {
    int i0 = std::clamp(int(fi), 0, info.cols - 2), j0 = std::clamp(int(fj), 0, info.rows - 2);
    float a = std::clamp(fi - float(i0), 0.0f, 1.0f), b = std::clamp(fj - float(j0), 0.0f, 1.0f);
    return (get(i0, j0) * (1 - a) + get(i0 + 1, j0) * a) * (1 - b) + (get(i0, j0 + 1) * (1 - a) + get(i0 + 1, j0 + 1) * a) * b;
  };

  const glm::vec3 skin_c = rgb(222, 170, 138), hair_c = rgb(48, 34, 26), brow_c = rgb(58, 40, 30);
  const glm::vec3 lip_c = rgb(172, 92, 88), line_c = rgb(70, 30, 30), lash_c = rgb(30, 22, 20);
  for (int py = 0; py < T; ++py) {
    for (int px = 0; px < T; ++px) {
      float u = (float(px) + 0.5f) / float(T), v = (float(py) + 0.5f) / float(T);
      glm::vec3 c;
      if (v < 0.75f) {
        float fi = u * float(info.cols - 1), fj = (1.0f - v / 0.75f) * float(info.rows - 1);
        glm::vec3 p = grid(fi, fj, [&](int i, int j) { return info.param[info.node(i, j, true)]; });
        float occl = grid(fi, fj, [&](int i, int j) { return ao[j * info.cols + i]; });
        // The lids are deep only because they wrap the eyeball; closed they must not read as a hole.
        if (std::abs(p.y - kEyeY) < 12.0f && std::abs(std::abs(p.x) - kEyeX) < 17.0f) occl = std::max(occl, 0.92f);
        float ax = std::abs(p.x);
        bool front = p.z > 20.0f;
        c = skin_c * (0.97f + 0.06f * hash(px, py));
        // Cheeks warmer, nose tip slightly red.
        c = mix3(c, rgb(214, 140, 120), 0.35f * gauss(ax, p.y, 40, -25, 12, 12) + 0.25f * gauss(ax, p.y, 0, -26, 8, 6));
        // Hair: above the hairline at the front, lower at the sides and back.
        float theta = std::atan2(p.x, p.z - 5.0f);
        float at = std::abs(theta);
        float hairline = 76.0f - 18.0f * smoothstep(0.3f, 0.9f, at) - 75.0f * smoothstep(1.1f, 1.9f, at);
        hairline += 3.0f * std::sin(7.0f * theta);
        float hair = smoothstep(hairline - 1.5f, hairline + 1.5f, p.y);
        // No hair over the face below the temples.
        if (at < 1.15f && p.y < 40.0f) hair = 0;
        // Brows.
        float yc, half;
        brow_curve(ax, yc, half);
        float brow = 0;
        if (front && half > 0) brow = (1.0f - smoothstep(half - 0.7f, half + 0.7f, std::abs(p.y - yc)));
        brow *= 0.85f + 0.15f * hash(px / 2, py);
        // Eyes: lash lines along the fissure, shadow in the orbit and the upper-lid crease.
        float lash = 0;
        if (front && ax > kEyeInner - 1.0f && ax < kEyeOuter + 2.5f) {
          float d = p.y - kEyeY;
          float th = (d > 0) ? 1.1f : 0.55f;
          if (ax > kEyeOuter) th *= 1.0f - (ax - kEyeOuter) / 2.5f;
          lash = 1.0f - smoothstep(th * 0.7f, th, std::abs(d));
        }
        float shade = 1.0f;
        if (front) {
          shade -= 0.14f * gauss(ax, p.y, kEyeX, kEyeY + 5.0f, 13.0f, 6.0f);
          shade -= 0.12f * gauss(ax, p.y, kEyeX + 2.0f, kEyeY - 7.0f, 11.0f, 3.5f);
          shade -= 0.10f * gauss(ax, p.y, 18.0f, -45.0f, 5.0f, 10.0f);   // nasolabial folds
          shade -= 0.15f * gauss(ax, p.y, 0.0f, -75.0f, 14.0f, 3.0f);    // under the lower lip
        }
        if (p.z > -40.0f && ax < 70.0f) {
          // The neck lies in the jaw's shadow: this edge is the jaw line a detector traces. It fades
          // towards the back so that the shadow has no edge of its own on the side of the neck.
          float d = mandible_y(ax) - p.y;
          float s = smoothstep(-0.5f, 2.5f, d) * (1.0f - 0.45f * smoothstep(8.0f, 45.0f, d));
          shade -= 0.42f * s * (1.0f - smoothstep(48.0f, 68.0f, ax)) * smoothstep(-35.0f, 15.0f, p.z);
        }
        // Lips and the mouth line.
        float lip = 0, mline = 0;
        if (front) {
          float d = p.y - kMouthY;
          float hu = lip_upper_height(ax), hl = lip_lower_height(ax);
          if (d >= 0) lip = 1.0f - smoothstep(hu - 0.6f, hu + 0.6f, d);
          else lip = 1.0f - smoothstep(hl - 0.8f, hl + 0.8f, -d);
          if (hu <= 0) lip = 0;
          mline = (1.0f - smoothstep(0.5f, 1.1f, std::abs(d))) * (1.0f - smoothstep(kMouthX - 2.0f, kMouthX + 1.5f, ax));
        }
        // Nostrils (underside of the nose).
        float nost = 0;
        if (p.z > 88.0f) nost = smoothstep(0.45f, 0.7f, gauss(ax, p.y, 6.5f, -35.5f, 3.0f, 1.5f));
        c = mix3(c, lip_c, lip);
        c *= shade * occl;
        c = mix3(c, brow_c, brow);
        c = mix3(c, hair_c * (0.9f + 0.2f * hash(px, py / 3)), hair);
        c = mix3(c, lash_c, lash);
        c = mix3(c, line_c, mline);
        c = mix3(c, rgb(50, 28, 26), nost);
      } else if (u < 0.25f) {
        // Eyeball: v encodes the angle from the optical axis.
        float g = (v - 0.75f) / 0.25f * kPi;
        float r = kEyeballR * std::sin(std::min(g, kPi / 2));
        float ang = u / 0.25f * 2 * kPi;
        glm::vec3 sclera = mix3(rgb(238, 236, 232), rgb(222, 196, 190), smoothstep(0.8f, 1.6f, g));
        glm::vec3 iris = mix3(rgb(96, 66, 44), rgb(60, 40, 28), 0.5f + 0.5f * std::sin(ang * 24.0f) * 0.6f);
        iris = mix3(iris, rgb(40, 28, 22), smoothstep(kIrisR - 1.2f, kIrisR, r));
        c = mix3(iris, sclera, smoothstep(kIrisR - 0.15f, kIrisR + 0.15f, r));
        c = mix3(rgb(12, 10, 10), c, smoothstep(kPupilR - 0.2f, kPupilR + 0.2f, r));
      } else if (u < 0.5f) {
        // Teeth with gums and dark gaps.
        float gap = std::abs(std::sin((u - 0.25f) / 0.25f * 40.0f * kPi * 0.5f));
        c = rgb(236, 230, 214) * (0.75f + 0.25f * smoothstep(0.0f, 0.25f, gap));
        if (v < 0.795f || v > 0.955f) c = rgb(196, 110, 112);
      } else if (u < 0.75f) {
        c = rgb(186, 92, 96) * (0.9f + 0.1f * hash(px, py));
      } else {
        // The cavity: v runs from the lips' inner edge (mucosa) to the throat (dark).
        const float depth = (v - 0.75f) * 4.0f;
        c = mix3(mix3(rgb(140, 62, 66), rgb(80, 30, 34), smoothstep(0.0f, 0.2f, depth)), rgb(45, 16, 20),
                 smoothstep(0.2f, 0.7f, depth));
      }
      std::uint8_t* o = &h.texture[(std::size_t(py) * T + px) * 4];
      for (int k = 0; k < 3; ++k) o[k] = std::uint8_t(std::clamp(c[k], 0.0f, 1.0f) * 255.0f + 0.5f);
      o[3] = 255;
    }
  }
}

}  // namespace persona::head
