// The 68 iBUG landmarks on the skin (dlib order; "right" = the subject's right = -x = image left)
// and, for the 17 jaw-line landmarks, the vertex lines the contour update chooses from.
#include <algorithm>
#include <cmath>

#include "head.h"

namespace persona::head {
namespace {

glm::vec2 project(const glm::vec3& p) {
  float d = kRefCamera.z - p.z;
  return {p.x / d, -(p.y - kRefCamera.y) / d};  // image-like: y down
}

// The front skin vertex nearest to (x, y) in the frontal view (ties: the one in front).
int nearest_front(const Mesh& skin, float x, float y, float min_z = 40.0f) {
  int best = -1;
  float bd = 1e30f;
  for (std::size_t v = 0; v < skin.pos.size(); ++v) {
    const glm::vec3& p = skin.pos[v];
    if (p.z < min_z) continue;
    float d = (p.x - x) * (p.x - x) + (p.y - y) * (p.y - y) - 1e-3f * p.z;
    if (d < bd) {
      bd = d;
      best = int(v);
    }
  }
  return best;
}

}  // namespace

void annotate_landmarks(Head& h) {
  const Mesh& skin = h.parts[int(Part::skin)];
  const SkinInfo& info = h.info;
  auto& L = h.landmarks.vertex;

  // Eye-row columns ordered by x, to find the slit copies and the canthi.
  auto row_vertex = [&](int j, float x, int side) {
    int best = -1;
    float bd = 1e30f;
    for (int i = 0; i < info.cols - 1; ++i) {
      int k = j * info.cols + i;
      int v = side >= 0 ? info.up[k] : info.down[k];
      const glm::vec3& p = skin.pos[v];
      if (p.z < 40.0f) continue;
      if (side != 0 && info.side[v] == 0) continue;
      float d = std::abs(p.x - x);
      if (d < bd) {
        bd = d;
        best = v;
      }
    }
    return best;
  };
  auto corner = [&](int j, float x) {  // the shared (uncut) vertex of row j nearest to x
    return row_vertex(j, x, 0);
  };
  for (int s : {-1, 1}) {
    const float in = kEyeInner, out = kEyeOuter;
    auto at = [&](float t) { return float(s) * (in + (out - in) * t); };
    int inner = corner(info.eye_row, float(s) * in), outer = corner(info.eye_row, float(s) * out);
    int u1 = row_vertex(info.eye_row, at(0.33f), 1), u2 = row_vertex(info.eye_row, at(0.67f), 1);
    int l1 = row_vertex(info.eye_row, at(0.33f), -1), l2 = row_vertex(info.eye_row, at(0.67f), -1);
    if (s < 0) {
      L[36] = outer; L[37] = u2; L[38] = u1; L[39] = inner; L[40] = l1; L[41] = l2;
    } else {
      L[42] = inner; L[43] = u1; L[44] = u2; L[45] = outer; L[46] = l2; L[47] = l1;
    }
  }
  // Brows: along the upper half of the painted brow, outer to inner on the right, inner to outer on the left.
  for (int k = 0; k < 5; ++k) {
    float ax = 56.0f - 41.0f * float(k) / 4.0f;
    float y = brow_center_y(ax) + 0.5f * brow_half_thickness(ax);
    L[17 + k] = nearest_front(skin, -ax, y);
    L[26 - k] = nearest_front(skin, ax, y);
  }
  // Nose: bridge from the nasion to the tip (the most protruding midline vertex), nostril base.
  {
    int tip = -1;
    for (std::size_t v = 0; v < skin.pos.size(); ++v) {
      const glm::vec3& p = skin.pos[v];
      if (std::abs(p.x) < 0.8f && p.y < 0 && p.y > -40 && (tip < 0 || p.z > skin.pos[tip].z)) tip = int(v);
    }
    float ty = skin.pos[tip].y;
    // dlib's tip sits just below the most protruding point, its nasion near the upper-lid line.
    ty -= 2.5f;
    const float top = kEyeY + 2.0f;
    L[27] = nearest_front(skin, 0, top);
    L[28] = nearest_front(skin, 0, top + (ty - top) / 3.0f);
    L[29] = nearest_front(skin, 0, top + 2.0f * (ty - top) / 3.0f);
    L[30] = nearest_front(skin, 0, ty);
    const float nx[5] = {-12.0f, -6.0f, 0.0f, 6.0f, 12.0f}, ny[5] = {-36.0f, -38.0f, -39.0f, -38.0f, -36.0f};
    for (int k = 0; k < 5; ++k) L[31 + k] = nearest_front(skin, nx[k], ny[k], 85.0f);
  }
  // Mouth: outer outline on the painted vermilion border, inner outline on the slit.
  {
    const float ux[5] = {-16.0f, -5.5f, 0.0f, 5.5f, 16.0f};
    L[48] = nearest_front(skin, -(kMouthX + 1.0f), kMouthY);
    for (int k = 0; k < 5; ++k) L[49 + k] = nearest_front(skin, ux[k], kMouthY + lip_upper_height(std::abs(ux[k])));
    L[54] = nearest_front(skin, kMouthX + 1.0f, kMouthY);
    const float lx[5] = {16.0f, 7.5f, 0.0f, -7.5f, -16.0f};
    // The lower outline is traced where the lower lip's roll turns away from the light.
    const float ld[5] = {1.8f, 3.5f, 4.2f, 3.5f, 1.8f};
    for (int k = 0; k < 5; ++k) L[55 + k] = nearest_front(skin, lx[k], kMouthY - lip_lower_height(std::abs(lx[k])) - ld[k]);
    // The inner corners sit a little inside the slit's ends.
    L[60] = row_vertex(info.mouth_row, -(kMouthX - 5.0f), 1);
    L[61] = row_vertex(info.mouth_row, -9.0f, 1);
    L[62] = row_vertex(info.mouth_row, 0.0f, 1);
    L[63] = row_vertex(info.mouth_row, 9.0f, 1);
    L[64] = row_vertex(info.mouth_row, kMouthX - 5.0f, 1);
    L[65] = row_vertex(info.mouth_row, 9.0f, -1);
    L[66] = row_vertex(info.mouth_row, 0.0f, -1);
    L[67] = row_vertex(info.mouth_row, -9.0f, -1);
  }

  // Jaw line: the frontal outline from eye height round the chin, sampled evenly by arc length.
  // Side samples take their grid row as candidate line, chin samples their grid column.
  struct Cand {
    glm::vec2 q;
    int i, j;
  };
  std::vector<Cand> cands;
  int top_row = info.eye_row + 7;
  for (int j = 0; j <= top_row; ++j) {
    if (info.row_y[j] < -75.0f) continue;  // below the gonion the neck is not the jaw line
    for (int s : {-1, 1}) {
      int bi = -1;
      float bx = -1;
      for (int i = 0; i < info.cols - 1; ++i) {
        const glm::vec3& p = skin.pos[info.node(i, j, true)];
        if (p.z < -10.0f || float(s) * p.x <= 0) continue;
        float ox = std::abs(project(p).x);
        if (ox > bx) { bx = ox; bi = i; }
      }
      if (bi >= 0) cands.push_back({project(skin.pos[info.node(bi, j, true)]), bi, j});
    }
  }
  // Below the gonion the outline is the mandible's lower border (its shadow edge), one per column.
  std::vector<int> border_row(info.cols, -1);
  for (int i = 0; i < info.cols - 1; ++i) {
    const glm::vec3& p0 = skin.pos[info.node(i, info.mouth_row, false)];
    if (p0.z < 40.0f || std::abs(p0.x) > 47.0f) continue;
    int bj = -1;
    float bd = 1e30f;
    for (int j = 1; j < info.mouth_row; ++j) {
      const glm::vec3& p = skin.pos[info.node(i, j, true)];
      float d = std::abs(p.y - mandible_y(std::abs(p.x)));
      if (d < bd) { bd = d; bj = j; }
    }
    border_row[i] = bj;
    cands.push_back({project(skin.pos[info.node(i, bj, true)]), i, bj});
  }
  // Outline by angle around the face centre (0 = straight down, +pi/2 = image right): the
  // outermost candidate per bin, walked from the image-left top round the chin to the right top.
  glm::vec2 c = project({0, kEyeY - 35.0f, 90.0f});
  const int nb = 240;
  const float pi = 3.14159265f;
  std::vector<int> bin(nb, -1);
  for (std::size_t k = 0; k < cands.size(); ++k) {
    glm::vec2 d = cands[k].q - c;
    float a = std::atan2(d.x, d.y);
    int b = std::clamp(int((a + pi) / (2 * pi) * float(nb)), 0, nb - 1);
    if (bin[b] < 0 || glm::length(d) > glm::length(cands[std::size_t(bin[b])].q - c)) bin[b] = int(k);
  }
  std::vector<int> poly;
  for (int b = 0; b < nb; ++b)
    if (bin[b] >= 0) poly.push_back(bin[b]);
  std::vector<float> acc(poly.size(), 0.0f);
  for (std::size_t k = 1; k < poly.size(); ++k) acc[k] = acc[k - 1] + glm::length(cands[poly[k]].q - cands[poly[k - 1]].q);
  for (int l = 0; l < 17; ++l) {
    float target = acc.back() * float(l) / 16.0f;
    std::size_t k = 0;
    while (k + 1 < acc.size() && acc[k + 1] < target) ++k;
    const Cand& cd = cands[poly[std::min(k + (target - acc[k] > 0.5f * (acc[std::min(k + 1, acc.size() - 1)] - acc[k]) ? 1 : 0), poly.size() - 1)]];
    std::vector<int> line;
    glm::vec2 d = cd.q - c;
    bool side = std::abs(d.x) > 0.6f * std::abs(d.y);
    if (side) {
      // The row, from the cheek (|x| 20 mm) back to the ear (the jaw ends there), on the sample's side.
      std::vector<std::pair<float, int>> row;
      for (int i = 0; i < info.cols - 1; ++i) {
        int v = info.node(i, cd.j, true);
        const glm::vec3& p = skin.pos[v];
        if (p.z < 2.0f || std::abs(p.x) < 20.0f || (p.x > 0) != (skin.pos[info.node(cd.i, cd.j, true)].x > 0)) continue;
        row.push_back({std::atan2(std::abs(p.x), p.z), v});
      }
      std::sort(row.begin(), row.end());
      for (auto& r : row) line.push_back(r.second);
    } else {
      for (int j = info.mouth_row - 6; j >= std::max(1, border_row[cd.i]); --j) line.push_back(info.node(cd.i, j, true));
    }
    h.landmarks.contour[l] = line;
    L[l] = info.node(cd.i, cd.j, true);
  }
}

}  // namespace persona::head
