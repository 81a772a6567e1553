// Identity basis of the face model: smooth anthropometric variation fields (one standard deviation
// each, roughly the spread of adult norms), orthonormalised like PCA modes; and the face model file
// built from the skin, its 46 units (sums of the ARKit targets they drive) and the landmarks.
#include <cmath>
#include <functional>

#include <Eigen/Dense>

#include "head.h"

namespace persona::head {
namespace {

float front(const glm::vec3& p) { return smoothstep(20.0f, 50.0f, p.z); }
float sgn(float x) { return x >= 0 ? 1.0f : -1.0f; }
float mouth_area(const glm::vec3& p) {
  float ux = p.x / 26.0f, uy = (p.y - kMouthY) / 11.0f;
  return std::exp(-0.5f * ux * ux * ux * ux) * std::exp(-0.5f * uy * uy) * front(p);
}

}  // namespace

std::vector<IdentityMode> build_identity(const Head& h) {
  const Mesh& skin = h.parts[int(Part::skin)];
  const std::vector<float>& jaw = h.info.jaw;
  struct Def {
    const char* name;
    std::function<glm::vec3(const glm::vec3&, float)> f;  // (position, jaw mask) -> mm
  };
  const float ex = kEyeX;
  const std::vector<Def> defs = {
      {"face_width", [](const glm::vec3& p, float) { return glm::vec3(0.045f * p.x * smoothstep(-130.0f, -90.0f, p.y) * (1 - smoothstep(30.0f, 60.0f, p.y)), 0, 0); }},
      {"face_length", [](const glm::vec3& p, float) { return glm::vec3(0, std::min(0.0f, 0.05f * (p.y - kEyeY)) * smoothstep(-150.0f, -110.0f, p.y), 0); }},
      {"head_width", [](const glm::vec3& p, float) { return glm::vec3(0.04f * p.x * smoothstep(-10.0f, 30.0f, p.y), 0, 0); }},
      {"head_length", [](const glm::vec3& p, float) { return glm::vec3(0, 0, std::min(0.0f, 0.05f * p.z) * smoothstep(-90.0f, -40.0f, p.y)); }},
      {"jaw_width", [](const glm::vec3& p, float) { return glm::vec3(0.07f * p.x * gauss(0, p.y, 0, -80.0f, 1, 18.0f) * smoothstep(15.0f, 35.0f, std::abs(p.x)), 0, 0); }},
      {"chin_protrusion", [](const glm::vec3& p, float) { return glm::vec3(0, 0, 4.0f * gauss(p.x, p.y, 0, -92.0f, 18.0f, 12.0f) * front(p)); }},
      {"chin_height", [](const glm::vec3& p, float) { return glm::vec3(0, -4.0f * smoothstep(-70.0f, -95.0f, p.y) * smoothstep(-140.0f, -110.0f, p.y) * front(p), 0); }},
      {"nose_length", [](const glm::vec3& p, float) { return glm::vec3(0, -3.0f * gauss(p.x, p.y, 0, -28.0f, 12.0f, 9.0f), 0); }},
      {"nose_width", [](const glm::vec3& p, float) { return glm::vec3(0.15f * p.x * gauss(p.x, p.y, 0, -29.0f, 15.0f, 8.0f) * front(p), 0, 0); }},
      {"nose_protrusion", [](const glm::vec3& p, float) { return glm::vec3(0, 0, 3.0f * gauss(p.x, p.y, 0, -20.0f, 9.0f, 14.0f) * front(p)); }},
      {"nose_bridge", [](const glm::vec3& p, float) { return glm::vec3(0, 0, 2.0f * gauss(p.x, p.y, 0, 10.0f, 7.0f, 10.0f) * front(p)); }},
      {"eye_spacing", [ex](const glm::vec3& p, float) { return glm::vec3(sgn(p.x) * 2.0f * gauss(std::abs(p.x), p.y, ex, kEyeY, 14.0f, 11.0f) * front(p), 0, 0); }},
      {"eye_depth", [ex](const glm::vec3& p, float) { return glm::vec3(0, 0, -2.5f * gauss(std::abs(p.x), p.y, ex, kEyeY, 15.0f, 12.0f) * front(p)); }},
      {"eye_height", [ex](const glm::vec3& p, float) { return glm::vec3(0, 2.0f * gauss(std::abs(p.x), p.y, ex, kEyeY, 20.0f, 14.0f) * front(p), 0); }},
      {"brow_height", [](const glm::vec3& p, float) { return glm::vec3(0, 3.0f * gauss(std::abs(p.x), p.y, 30.0f, 28.0f, 20.0f, 7.0f) * smoothstep(kEyeY + 7.0f, kEyeY + 14.0f, p.y) * front(p), 0); }},
      {"brow_ridge", [](const glm::vec3& p, float) { return glm::vec3(0, 0, 2.5f * gauss(std::abs(p.x), p.y, 28.0f, 27.0f, 18.0f, 6.0f) * front(p)); }},
      {"cheekbones", [](const glm::vec3& p, float) { return gauss(std::abs(p.x), p.y, 48.0f, -8.0f, 12.0f, 10.0f) * front(p) * glm::vec3(sgn(p.x) * 2.0f, 0, 3.0f); }},
      {"cheek_fullness", [](const glm::vec3& p, float) { return gauss(std::abs(p.x), p.y, 45.0f, -48.0f, 13.0f, 14.0f) * front(p) * glm::vec3(sgn(p.x) * 3.0f, 0, 1.0f); }},
      // Lip fullness follows the lip rolls of the relief (smooth across the corners, equal on both
      // copies of the mouth slit, so the lips never cross).
      {"upper_lip", [](const glm::vec3& p, float) { return glm::vec3(0, 0, 2.0f * gauss(p.x, p.y, 0, kMouthY + 4.5f, 20.0f, 4.5f) * front(p)); }},
      {"lower_lip", [](const glm::vec3& p, float) { return glm::vec3(0, 0, 2.0f * gauss(p.x, p.y, 0, kMouthY - 5.0f, 20.0f, 5.0f) * front(p)); }},
      {"mouth_width", [](const glm::vec3& p, float) { return glm::vec3(0.1f * p.x * mouth_area(p), 0, 0); }},
      {"mouth_height", [](const glm::vec3& p, float) { return glm::vec3(0, -3.0f * gauss(p.x, p.y, 0, kMouthY, 25.0f, 14.0f) * front(p), 0); }},
      {"forehead_slope", [](const glm::vec3& p, float) { return glm::vec3(0, 0, -0.06f * std::max(0.0f, p.y - 30.0f) * front(p) * (1 - smoothstep(90.0f, 120.0f, p.y))); }},
      {"midface_depth", [](const glm::vec3& p, float) { return glm::vec3(0, 0, 3.0f * gauss(p.x, p.y, 0, -20.0f, 35.0f, 35.0f) * front(p)); }},
  };
  std::vector<IdentityMode> out;
  for (const auto& d : defs) {
    IdentityMode m;
    m.name = d.name;
    m.delta.resize(skin.pos.size());
    for (std::size_t v = 0; v < skin.pos.size(); ++v) m.delta[v] = d.f(skin.pos[v], jaw[v]);
    out.push_back(std::move(m));
  }
  return out;
}

FaceModel make_face_model(const Head& h) {
  const Mesh& skin = h.parts[int(Part::skin)];
  const Eigen::Index n3 = Eigen::Index(skin.pos.size() * 3);
  const float m = 0.001f;
  FaceModel fm;
  fm.neutral.resize(n3);
  for (std::size_t v = 0; v < skin.pos.size(); ++v)
    for (int k = 0; k < 3; ++k) fm.neutral[Eigen::Index(3 * v) + k] = skin.pos[v][k] * m;

  // Identity: Gram-Schmidt in the order of definition; the variance of a coefficient is the squared
  // norm of the remaining (orthogonal) part of its one-std-dev field.
  auto modes = build_identity(h);
  fm.identity.resize(n3, Eigen::Index(modes.size()));
  fm.identity_variance.resize(Eigen::Index(modes.size()));
  for (std::size_t k = 0; k < modes.size(); ++k) {
    Eigen::VectorXf x(n3);
    for (std::size_t v = 0; v < skin.pos.size(); ++v)
      for (int c = 0; c < 3; ++c) x[Eigen::Index(3 * v) + c] = modes[k].delta[v][c] * m;
    for (std::size_t q = 0; q < k; ++q) x -= fm.identity.col(Eigen::Index(q)).dot(x) * fm.identity.col(Eigen::Index(q));
    float norm = x.norm();
    fm.identity.col(Eigen::Index(k)) = x / norm;
    fm.identity_variance[Eigen::Index(k)] = norm * norm;
    fm.identity_names.push_back(modes[k].name);
  }
  // Units: the sum of the ARKit targets each unit drives.
  fm.units = Eigen::MatrixXf::Zero(n3, Eigen::Index(kNumUnits));
  for (std::size_t a = 0; a < kNumArkit; ++a) {
    auto u = arkit_source(Arkit(a));
    if (!u) continue;
    const auto& t = skin.targets[a];
    for (std::size_t v = 0; v < skin.pos.size(); ++v)
      for (int c = 0; c < 3; ++c) fm.units(Eigen::Index(3 * v) + c, Eigen::Index(*u)) += t[v][c] * m;
  }
  for (std::size_t t = 0; t + 2 < skin.tri.size(); t += 3) fm.triangles.push_back({skin.tri[t], skin.tri[t + 1], skin.tri[t + 2]});
  fm.landmarks = h.landmarks.vertex;
  fm.contour = h.landmarks.contour;
  return fm;
}

}  // namespace persona::head
