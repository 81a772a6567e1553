#include "persona/assets/face_model.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>

namespace persona {
namespace {

constexpr char kMagic[4] = {'P', 'F', 'M', '1'};
constexpr std::uint32_t kVersion = 1;

[[noreturn]] void bad(const std::string& path, const std::string& what) { fail(ErrorCode::invalid_data, what, path); }

}  // namespace

Eigen::VectorXf FaceModel::shape(const Eigen::VectorXf& alpha, const Eigen::VectorXf& beta) const {
  Eigen::VectorXf s = neutral;
  if (alpha.size() == identity.cols()) s += identity * alpha;
  if (beta.size() == units.cols()) s += units * beta;
  return s;
}

Result<void> save_face_model(const FaceModel& m, const std::string& path) {
  return capture([&] {
    const std::size_t n3 = std::size_t(m.neutral.size());
    if (std::size_t(m.identity.rows()) != n3 || std::size_t(m.units.rows()) != n3 ||
        m.identity_variance.size() != m.identity.cols() || m.units.cols() != Eigen::Index(kNumUnits))
      fail(ErrorCode::invalid_argument, "inconsistent face model sizes", path);
    nlohmann::json h;
    h["length_unit"] = "m";
    h["vertex_count"] = n3 / 3;
    h["identity_count"] = m.identity.cols();
    h["unit_count"] = kNumUnits;
    h["triangle_count"] = m.triangles.size();
    h["identity_names"] = m.identity_names;
    nlohmann::json units = nlohmann::json::array();
    for (std::size_t u = 0; u < kNumUnits; ++u) {
      nlohmann::json arkit = nlohmann::json::array();
      for (std::size_t a = 0; a < kNumArkit; ++a)
        if (arkit_source(Arkit(a)) == Unit(u)) arkit.push_back(std::string(name(Arkit(a))));
      units.push_back({{"name", std::string(name(Unit(u)))}, {"arkit", arkit}});
    }
    h["units"] = units;
    h["landmarks"] = m.landmarks;
    h["contour"] = m.contour;
    std::string js = h.dump();
    while ((js.size() + 12) % 4) js.push_back(' ');
    std::ofstream f(path, std::ios::binary);
    if (!f) fail(ErrorCode::io, "cannot open for writing", path);
    auto u32 = [&](std::uint32_t v) { f.write(reinterpret_cast<const char*>(&v), 4); };
    f.write(kMagic, 4);
    u32(kVersion);
    u32(std::uint32_t(js.size()));
    f.write(js.data(), std::streamsize(js.size()));
    auto floats = [&](const float* p, std::size_t n) { f.write(reinterpret_cast<const char*>(p), std::streamsize(n * 4)); };
    floats(m.neutral.data(), n3);
    floats(m.identity.data(), std::size_t(m.identity.size()));
    floats(m.identity_variance.data(), std::size_t(m.identity_variance.size()));
    floats(m.units.data(), std::size_t(m.units.size()));
    f.write(reinterpret_cast<const char*>(m.triangles.data()), std::streamsize(m.triangles.size() * 12));
    if (!f) fail(ErrorCode::io, "write failed", path);
  });
}

Result<FaceModel> load_face_model(const std::string& path) {
  return capture([&] {
    std::ifstream f(path, std::ios::binary);
    if (!f) fail(ErrorCode::not_found, "cannot open face model", path);
    std::vector<char> data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    std::size_t at = 0;
    auto need = [&](std::size_t n) {
      if (data.size() - at < n) bad(path, "truncated file");
    };
    auto u32 = [&] {
      need(4);
      std::uint32_t v;
      std::memcpy(&v, data.data() + at, 4);
      at += 4;
      return v;
    };
    need(4);
    if (std::memcmp(data.data(), kMagic, 4) != 0) bad(path, "not a persona face model (bad magic)");
    at = 4;
    if (u32() != kVersion) fail(ErrorCode::unsupported, "unsupported face model version", path);
    std::uint32_t jlen = u32();
    need(jlen);
    nlohmann::json h = nlohmann::json::parse(data.begin() + std::ptrdiff_t(at), data.begin() + std::ptrdiff_t(at + jlen),
                                             nullptr, false);
    at += jlen;
    if (h.is_discarded() || !h.is_object()) bad(path, "header is not valid JSON");
    FaceModel m;
    std::size_t nv, nk, nu, nt;
    try {
      nv = h.at("vertex_count").get<std::size_t>();
      nk = h.at("identity_count").get<std::size_t>();
      nu = h.at("unit_count").get<std::size_t>();
      nt = h.at("triangle_count").get<std::size_t>();
      m.identity_names = h.at("identity_names").get<std::vector<std::string>>();
      m.landmarks = h.at("landmarks").get<std::array<int, 68>>();
      m.contour = h.at("contour").get<std::array<std::vector<int>, 17>>();
      const auto& units = h.at("units");
      if (!units.is_array() || units.size() != kNumUnits) bad(path, "expected 46 units");
      for (std::size_t u = 0; u < kNumUnits; ++u)
        if (units[u].at("name").get<std::string>() != name(Unit(u))) bad(path, "unit order differs from persona's");
    } catch (const nlohmann::json::exception& e) {
      bad(path, std::string("bad header: ") + e.what());
    }
    if (nu != kNumUnits) bad(path, "expected 46 units");
    if (nv == 0 || nv > 10'000'000 || nk > 1000 || nt > 100'000'000 || m.identity_names.size() != nk)
      bad(path, "implausible sizes in header");
    auto floats = [&](float* dst, std::size_t n) {
      need(n * 4);
      std::memcpy(dst, data.data() + at, n * 4);
      at += n * 4;
      for (std::size_t i = 0; i < n; ++i)
        if (!std::isfinite(dst[i])) bad(path, "non-finite value");
    };
    m.neutral.resize(Eigen::Index(3 * nv));
    floats(m.neutral.data(), 3 * nv);
    m.identity.resize(Eigen::Index(3 * nv), Eigen::Index(nk));
    floats(m.identity.data(), 3 * nv * nk);
    m.identity_variance.resize(Eigen::Index(nk));
    floats(m.identity_variance.data(), nk);
    m.units.resize(Eigen::Index(3 * nv), Eigen::Index(nu));
    floats(m.units.data(), 3 * nv * nu);
    need(nt * 12);
    m.triangles.resize(nt);
    std::memcpy(m.triangles.data(), data.data() + at, nt * 12);
    at += nt * 12;
    if (at != data.size()) bad(path, "trailing bytes after the triangles");
    for (const auto& t : m.triangles)
      for (auto v : t)
        if (v >= nv) bad(path, "triangle index out of range");
    for (int v : m.landmarks)
      if (v < 0 || std::size_t(v) >= nv) bad(path, "landmark index out of range");
    for (const auto& line : m.contour) {
      if (line.empty()) bad(path, "empty contour line");
      for (int v : line)
        if (v < 0 || std::size_t(v) >= nv) bad(path, "contour index out of range");
    }
    return m;
  });
}

std::vector<glm::vec2> project_landmarks(std::span<const glm::vec3> positions, std::span<const int> vertices,
                                         const glm::mat4& view_proj, int width, int height) {
  std::vector<glm::vec2> out;
  out.reserve(vertices.size());
  for (int v : vertices) {
    if (v < 0 || std::size_t(v) >= positions.size()) {
      out.emplace_back(NAN, NAN);
      continue;
    }
    glm::vec4 c = view_proj * glm::vec4(positions[std::size_t(v)], 1.0f);
    glm::vec2 ndc{c.x / c.w, c.y / c.w};
    out.emplace_back((ndc.x * 0.5f + 0.5f) * float(width), (ndc.y * 0.5f + 0.5f) * float(height));
  }
  return out;
}

std::array<int, 68> landmarks_for_view(const std::array<int, 68>& landmarks,
                                       const std::array<std::vector<int>, 17>& contour,
                                       std::span<const glm::vec3> positions, const glm::mat4& view_proj) {
  std::array<int, 68> out = landmarks;
  auto proj = [&](int v) {
    glm::vec4 c = view_proj * glm::vec4(positions[std::size_t(v)], 1.0f);
    return glm::vec2(c.x / c.w, c.y / c.w);
  };
  auto valid = [&](int v) { return v >= 0 && std::size_t(v) < positions.size(); };
  glm::vec2 centre(0.0f);
  int n = 0;
  for (int k = 27; k <= 35; ++k)
    if (valid(landmarks[std::size_t(k)])) {
      centre += proj(landmarks[std::size_t(k)]);
      ++n;
    }
  if (n == 0) return out;
  centre /= float(n);
  for (std::size_t k = 0; k < 17; ++k) {
    const auto& line = contour[k];
    if (!valid(landmarks[k])) continue;
    glm::vec2 u = proj(landmarks[k]) - centre;
    if (glm::dot(u, u) <= 0.0f) continue;
    u = glm::normalize(u);
    float best = -1e30f;
    for (int v : line) {
      if (!valid(v)) continue;
      float d = glm::dot(proj(v) - centre, u);
      if (d > best) {
        best = d;
        out[k] = v;
      }
    }
  }
  return out;
}

Result<LandmarkAnnotation> read_landmark_annotation(const std::string& path) {
  return capture([&] {
    std::ifstream f(path, std::ios::binary);
    if (!f) fail(ErrorCode::not_found, "cannot open avatar", path);
    std::vector<char> data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    std::string json_text;
    if (data.size() >= 20 && std::memcmp(data.data(), "glTF", 4) == 0) {
      std::uint32_t len, type;
      std::memcpy(&len, data.data() + 12, 4);
      std::memcpy(&type, data.data() + 16, 4);
      if (type != 0x4E4F534Au || len > data.size() - 20) bad(path, "malformed GLB header");
      json_text.assign(data.data() + 20, len);
    } else {
      json_text.assign(data.begin(), data.end());
    }
    nlohmann::json j = nlohmann::json::parse(json_text, nullptr, false);
    if (j.is_discarded()) bad(path, "glTF JSON does not parse");
    LandmarkAnnotation a;
    if (!j.contains("meshes") || !j["meshes"].is_array()) fail(ErrorCode::not_found, "no landmark annotation", path);
    for (std::size_t m = 0; m < j["meshes"].size(); ++m) {
      const auto& mesh = j["meshes"][m];
      if (!mesh.contains("extras") || !mesh["extras"].contains("landmarks68")) continue;
      try {
        a.mesh = int(m);
        a.landmarks = mesh["extras"]["landmarks68"].get<std::array<int, 68>>();
        if (mesh["extras"].contains("contour17"))
          a.contour = mesh["extras"]["contour17"].get<std::array<std::vector<int>, 17>>();
      } catch (const nlohmann::json::exception& e) {
        bad(path, std::string("bad landmark annotation: ") + e.what());
      }
      return a;
    }
    fail(ErrorCode::not_found, "no landmark annotation", path);
  });
}

Result<void> write_landmarks_json(const std::string& path, std::span<const glm::vec2> points) {
  return capture([&] {
    nlohmann::json j;
    j["landmarks"] = nlohmann::json::array();
    for (const auto& p : points) j["landmarks"].push_back({p.x, p.y});
    std::ofstream f(path);
    if (!f) fail(ErrorCode::io, "cannot open for writing", path);
    f << j.dump() << "\n";
    if (!f) fail(ErrorCode::io, "write failed", path);
  });
}

}  // namespace persona
