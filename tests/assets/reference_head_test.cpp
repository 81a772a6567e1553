// The generated reference head: structure, per-shape geometry in millimetres, the face model file
// and its identity basis.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "persona/assets/face_model.h"
#include "persona/core/blendshapes.h"
#include "persona/engine/gltf_loader.h"
#include "persona/engine/retarget.h"
#include "support/test_env.h"

namespace persona {
namespace {

const std::string kHead = std::string(PERSONA_ASSETS_BUILD_DIR) + "/reference_head.glb";
const std::string kModel = std::string(PERSONA_ASSETS_BUILD_DIR) + "/face_model.bin";

struct Loaded {
  std::shared_ptr<AvatarAsset> asset;
  FaceModel model;
};

const Loaded& loaded() {
  static Loaded l = [] {
    Loaded x;
    auto a = load_gltf(kHead);
    if (!a) throw std::runtime_error(a.error().describe());
    x.asset = *a;
    auto m = load_face_model(kModel);
    if (!m) throw std::runtime_error(m.error().describe());
    x.model = std::move(*m);
    return x;
  }();
  return l;
}

const Mesh& mesh() { return loaded().asset->meshes.at(0); }
const Primitive& skin() { return mesh().primitives.at(0); }
int target(Arkit a) { return int(a); }

// Skin positions (mm) with the given ARKit weights applied.
std::vector<glm::vec3> skin_mm(const std::vector<std::pair<Arkit, float>>& w, int prim = 0) {
  const Primitive& p = mesh().primitives.at(std::size_t(prim));
  std::vector<glm::vec3> out(p.positions.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    glm::vec3 x = p.positions[i];
    for (auto [a, v] : w) x += v * p.targets[std::size_t(target(a))].positions[i];
    out[i] = 1000.0f * x;
  }
  return out;
}
glm::vec3 lm(const std::vector<glm::vec3>& pos, int k) { return pos[std::size_t(loaded().model.landmarks[std::size_t(k)])]; }

TEST(ReferenceHead, StructureNamesJointsAndSize) {
  const auto& a = *loaded().asset;
  ASSERT_EQ(a.meshes.size(), 1u);
  ASSERT_EQ(mesh().primitives.size(), 6u);
  ASSERT_EQ(mesh().target_names.size(), kNumArkit);
  for (std::size_t t = 0; t < kNumArkit; ++t) EXPECT_EQ(mesh().target_names[t], arkit_names()[t]);
  std::size_t verts = a.vertex_count();
  EXPECT_GE(verts, 10000u);
  EXPECT_LE(verts, 30000u);
  ASSERT_EQ(a.skins.size(), 1u);
  std::vector<std::string> joints;
  for (int j : a.skins[0].joints) joints.push_back(a.nodes[std::size_t(j)].name);
  for (const char* want : {"neck", "head", "jaw", "eye_L", "eye_R"})
    EXPECT_NE(std::find(joints.begin(), joints.end(), want), joints.end()) << want;
  for (const auto& p : mesh().primitives) {
    EXPECT_FALSE(p.uv0.empty());
    EXPECT_EQ(p.joints.size(), p.positions.size());
    EXPECT_EQ(p.targets.size(), kNumArkit);
  }
  ASSERT_EQ(a.images.size(), 1u);
  EXPECT_EQ(a.images[0].width, 1024);
  ArkitBinding b = bind_arkit(a);
  EXPECT_TRUE(b.missing.empty());
  // The eyes are skinned to their joints only, so they rotate as parts.
  for (int prim : {1, 2}) {
    const auto& p = mesh().primitives[std::size_t(prim)];
    int joint = a.skins[0].joints[std::size_t(p.joints[0].x)];
    EXPECT_EQ(a.nodes[std::size_t(joint)].name, prim == 1 ? "eye_L" : "eye_R");
    EXPECT_FLOAT_EQ(p.weights[0].x, 1.0f);
  }
}

TEST(ReferenceHead, RealScale) {
  auto pos = skin_mm({});
  float x0 = 1e9f, x1 = -1e9f;
  for (const auto& p : pos) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
  }
  EXPECT_NEAR(x1 - x0, 150.0f, 10.0f);  // head width eu-eu
  float biocular = glm::length(lm(pos, 45) - lm(pos, 36));
  EXPECT_NEAR(biocular, 92.0f, 5.0f);
  float mouth = glm::length(lm(pos, 54) - lm(pos, 48));
  EXPECT_NEAR(mouth, 52.0f, 6.0f);
  // Subject's left is +x.
  EXPECT_GT(lm(pos, 45).x, 0.0f);
  EXPECT_LT(lm(pos, 36).x, 0.0f);
}

TEST(ReferenceHead, JawOpenOpensTheInnerLips) {
  auto rest = skin_mm({});
  auto open = skin_mm({{Arkit::jawOpen, 1.0f}});
  float gap0 = glm::length(lm(rest, 62) - lm(rest, 66));
  float gap1 = glm::length(lm(open, 62) - lm(open, 66));
  EXPECT_LT(gap0, 0.5f);
  EXPECT_GE(gap1 - gap0, 25.0f);
  EXPECT_LE(gap1 - gap0, 45.0f);
  // The chin goes down and back (a rotation about the condyles), the upper lip stays.
  EXPECT_GT(glm::length(lm(open, 8) - lm(rest, 8)), 20.0f);
  EXPECT_LT(lm(open, 8).y - lm(rest, 8).y, -10.0f);
  EXPECT_LT(glm::length(lm(open, 51) - lm(rest, 51)), 0.5f);
  // mouthClose at 1 with jawOpen at 1 brings the lips back together.
  auto closed = skin_mm({{Arkit::jawOpen, 1.0f}, {Arkit::mouthClose, 1.0f}});
  EXPECT_LT(glm::length(lm(closed, 62) - lm(closed, 66)), 1.0f);
  // The lower teeth follow the jaw.
  auto teeth0 = skin_mm({}, 3), teeth1 = skin_mm({{Arkit::jawOpen, 1.0f}}, 3);
  float moved = 0;
  for (std::size_t i = 0; i < teeth0.size(); ++i) moved = std::max(moved, glm::length(teeth1[i] - teeth0[i]));
  EXPECT_GT(moved, 25.0f);
}

// The mouth slit's vertex pairs (upper and lower lip copies of one rest position).
std::vector<std::pair<std::size_t, std::size_t>> mouth_slit_pairs() {
  auto rest = skin_mm({});
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < rest.size(); ++i) {
    if (std::abs(rest[i].y + 58.0f) > 1.0f || rest[i].z < 50.0f) continue;
    for (std::size_t k = i + 1; k < std::min(rest.size(), i + 3); ++k)
      if (glm::length(rest[k] - rest[i]) < 1e-3f) pairs.emplace_back(i, k);
  }
  return pairs;
}

TEST(ReferenceHead, MouthCloseWithJawOpenClosesTheWholeSlit) {
  const auto pairs = mouth_slit_pairs();
  ASSERT_GE(pairs.size(), 20u);
  for (float w : {0.3f, 0.6f, 1.0f}) {
    auto open = skin_mm({{Arkit::jawOpen, w}});
    auto closed = skin_mm({{Arkit::jawOpen, w}, {Arkit::mouthClose, w}});
    float widest_open = 0, widest_closed = 0;
    for (auto [a, b] : pairs) {
      widest_open = std::max(widest_open, glm::length(open[a] - open[b]));
      widest_closed = std::max(widest_closed, glm::length(closed[a] - closed[b]));
    }
    EXPECT_GT(widest_open, 20.0f * w) << w;
    // Corner to corner, not only in the middle.
    EXPECT_LT(widest_closed, 0.5f) << w;
  }
  // The closed lips stay in front of the upper teeth (the upper lip comes straight down).
  auto closed = skin_mm({{Arkit::jawOpen, 1.0f}, {Arkit::mouthClose, 1.0f}});
  auto teeth = skin_mm({}, 3);
  float teeth_front = -1e9f;
  for (const auto& p : teeth) teeth_front = std::max(teeth_front, p.z);
  EXPECT_GT(lm(closed, 51).z, teeth_front + 2.0f);
}

TEST(ReferenceHead, TeethAndTongueSitInTheMouth) {
  auto teeth = skin_mm({}, 3), tongue = skin_mm({}, 4);
  // The lower arch is skinned to the jaw, the upper one to the head.
  const auto& a = *loaded().asset;
  const auto& rest_teeth = mesh().primitives[3];
  auto on_jaw = [&](std::size_t i) {
    const glm::uvec4 j = rest_teeth.joints[i];
    const glm::vec4 w = rest_teeth.weights[i];
    float jaw = 0;
    for (int k = 0; k < 4; ++k)
      if (a.nodes[std::size_t(a.skins[0].joints[j[k]])].name == "jaw") jaw += w[k];
    return jaw > 0.5f;
  };
  float upper_edge = 1e9f, lower_edge = -1e9f, lower_inner = 1e9f;
  for (std::size_t i = 0; i < teeth.size(); ++i) {
    const bool lower = on_jaw(i);
    if (std::abs(teeth[i].x) > 5.0f) continue;
    if (lower) {
      lower_edge = std::max(lower_edge, teeth[i].y);
      lower_inner = std::min(lower_inner, teeth[i].z);
    } else {
      upper_edge = std::min(upper_edge, teeth[i].y);
    }
  }
  // The upper incisors show below the stomion (-58 mm) as soon as the lips part; the lower ones stay
  // below them.
  EXPECT_LT(upper_edge, -59.5f);
  EXPECT_LT(lower_edge, upper_edge);
  // The tongue lies behind the lower incisors.
  float tongue_front = -1e9f;
  for (const auto& p : tongue) tongue_front = std::max(tongue_front, p.z);
  EXPECT_LT(tongue_front, lower_inner);
}

TEST(ReferenceHead, JawOpenLeavesTheNeck) {
  auto rest = skin_mm({});
  auto open = skin_mm({{Arkit::jawOpen, 1.0f}});
  float neck = 0;
  for (std::size_t i = 0; i < rest.size(); ++i) {
    // The mandible's lower border seen from the front (the generator's mandible_y).
    const float t = std::min(std::abs(rest[i].x) / 48.0f, 1.0f);
    const float border = -105.0f + 30.0f * t * t * (1.2f - 0.2f * t);
    if (rest[i].y < border - 16.0f) neck = std::max(neck, glm::length(open[i] - rest[i]));
  }
  EXPECT_LT(neck, 0.1f) << "the neck moves with the jaw";
}

TEST(ReferenceHead, BlinkClosesTheLids) {
  for (auto [blink, up1, up2, lo1, lo2] :
       {std::tuple{Arkit::eyeBlinkRight, 37, 38, 41, 40}, std::tuple{Arkit::eyeBlinkLeft, 43, 44, 47, 46}}) {
    auto rest = skin_mm({});
    auto shut = skin_mm({{blink, 1.0f}});
    EXPECT_GT(glm::length(lm(rest, up1) - lm(rest, lo1)), 6.0f);
    EXPECT_LT(glm::length(lm(shut, up1) - lm(shut, lo1)), 1.0f) << name(blink);
    EXPECT_LT(glm::length(lm(shut, up2) - lm(shut, lo2)), 1.0f) << name(blink);
  }
}

TEST(ReferenceHead, SmileMovesTheCornersUpAndOut) {
  auto rest = skin_mm({});
  for (auto [shape, corner, sign] : {std::tuple{Arkit::mouthSmileLeft, 54, 1.0f}, std::tuple{Arkit::mouthSmileRight, 48, -1.0f}}) {
    auto s = skin_mm({{shape, 1.0f}});
    glm::vec3 d = lm(s, corner) - lm(rest, corner);
    EXPECT_GT(d.y, 3.0f) << name(shape);
    EXPECT_GT(sign * d.x, 3.0f) << name(shape);
  }
  auto pucker = skin_mm({{Arkit::mouthPucker, 1.0f}});
  EXPECT_LT(glm::length(lm(pucker, 54) - lm(pucker, 48)), glm::length(lm(rest, 54) - lm(rest, 48)) - 10.0f);
  EXPECT_GT(lm(pucker, 51).z - lm(rest, 51).z, 5.0f);
}

// Displacement on the subject's left (x > 5 mm) and right (x < -5 mm), summed over all parts.
std::pair<double, double> sides(Arkit a) {
  double l = 0, r = 0;
  for (const auto& p : mesh().primitives)
    for (std::size_t i = 0; i < p.positions.size(); ++i) {
      double d = glm::length(p.targets[std::size_t(target(a))].positions[i]);
      if (p.positions[i].x > 0.005f) l += d;
      if (p.positions[i].x < -0.005f) r += d;
    }
  return {l, r};
}

TEST(ReferenceHead, LeftShapesMoveTheSubjectsLeft) {
  int pairs = 0;
  for (std::size_t a = 0; a < kNumArkit; ++a) {
    std::string n(arkit_names()[a]);
    auto pos = n.find("Left");
    if (pos == std::string::npos || n == "jawLeft" || n == "mouthLeft") continue;
    auto right = find_arkit(n.substr(0, pos) + "Right");
    ASSERT_TRUE(right) << n;
    auto [ll, lr] = sides(Arkit(a));
    auto [rl, rr] = sides(*right);
    EXPECT_GT(ll, 5.0 * lr) << n;
    EXPECT_GT(rr, 5.0 * rl) << name(*right);
    ++pairs;
  }
  EXPECT_EQ(pairs, 18);
  // jawLeft / mouthLeft shift towards +x.
  for (Arkit a : {Arkit::jawLeft, Arkit::mouthLeft}) {
    double sx = 0;
    for (const auto& d : skin().targets[std::size_t(target(a))].positions) sx += d.x;
    EXPECT_GT(sx, 0.0) << name(a);
  }
}

// Where each shape may move vertices (mm, rest positions); everything else must stay within 0.3 mm.
bool in_region(std::string_view n, const glm::vec3& p, int prim) {
  bool eye_near = std::abs(std::abs(p.x) - 32.0f) < 30.0f && std::abs(p.y - 10.0f) < 30.0f;
  if (n == "tongueOut") return prim == 4 || p.y < 10.0f;  // the tongue, and the jaw opening a little for it
  if (n.starts_with("eyeLook") || n.starts_with("eyeBlink") || n.starts_with("eyeSquint") || n.starts_with("eyeWide"))
    return eye_near && p.z > 40.0f;
  if (n.starts_with("brow")) return p.y > 10.0f && p.y < 90.0f && p.z > 30.0f;
  if (n.starts_with("cheekSquint")) return p.y > -35.0f && p.y < 20.0f && p.z > 30.0f;
  if (n.starts_with("cheekPuff")) return p.y > -95.0f && p.y < -5.0f && p.z > 20.0f;
  if (n.starts_with("noseSneer")) return p.y > -75.0f && p.y < 15.0f && std::abs(p.x) < 45.0f && p.z > 40.0f;
  if (n.starts_with("jaw") || n == "mouthClose") return p.y < 10.0f;
  if (n.starts_with("mouth")) return p.y > -125.0f && p.y < 0.0f && std::abs(p.x) < 70.0f && p.z > 20.0f;
  return false;
}

TEST(ReferenceHead, EveryShapeMovesOnlyItsRegion) {
  for (std::size_t a = 0; a < kNumArkit; ++a) {
    std::string_view n = arkit_names()[a];
    float inside = 0, outside = 0;
    for (std::size_t pi = 0; pi < mesh().primitives.size(); ++pi) {
      const auto& p = mesh().primitives[pi];
      for (std::size_t i = 0; i < p.positions.size(); ++i) {
        float d = 1000.0f * glm::length(p.targets[a].positions[i]);
        ASSERT_TRUE(std::isfinite(d));
        if (in_region(n, 1000.0f * p.positions[i], int(pi))) inside = std::max(inside, d);
        else outside = std::max(outside, d);
      }
    }
    EXPECT_GT(inside, 1.5f) << n << " does not move";
    EXPECT_LT(outside, 0.3f) << n << " moves vertices outside its region";
  }
}

TEST(FaceModel, MatchesTheAvatar) {
  const FaceModel& m = loaded().model;
  ASSERT_EQ(m.vertex_count(), skin().positions.size());
  for (std::size_t v = 0; v < m.vertex_count(); ++v)
    for (int c = 0; c < 3; ++c) ASSERT_FLOAT_EQ(m.neutral[Eigen::Index(3 * v) + c], skin().positions[v][c]);
  // Units are exactly the sums of the ARKit targets that persona's mapping assigns to them.
  Eigen::MatrixXf expect = Eigen::MatrixXf::Zero(m.units.rows(), m.units.cols());
  for (std::size_t a = 0; a < kNumArkit; ++a) {
    auto u = arkit_source(Arkit(a));
    if (!u) continue;
    for (std::size_t v = 0; v < m.vertex_count(); ++v)
      for (int c = 0; c < 3; ++c) expect(Eigen::Index(3 * v) + c, Eigen::Index(*u)) += skin().targets[a].positions[v][c];
  }
  EXPECT_LT((expect - m.units).cwiseAbs().maxCoeff(), 1e-6f);
  // So 46 coefficients retarget exactly: the model's shape equals the avatar under units_to_arkit.
  std::array<float, kNumUnits> b{};
  for (std::size_t u = 0; u < kNumUnits; ++u) b[u] = float((u * 7) % 10) / 10.0f;
  auto w = units_to_arkit(b);
  Eigen::VectorXf beta = Eigen::Map<Eigen::VectorXf>(b.data(), kNumUnits);
  Eigen::VectorXf s = m.shape(Eigen::VectorXf::Zero(m.identity.cols()), beta);
  float err = 0;
  for (std::size_t v = 0; v < m.vertex_count(); ++v) {
    glm::vec3 x = skin().positions[v];
    for (std::size_t a = 0; a < kNumArkit; ++a) x += w[a] * skin().targets[a].positions[v];
    for (int c = 0; c < 3; ++c) err = std::max(err, std::abs(x[c] - s[Eigen::Index(3 * v) + c]));
  }
  EXPECT_LT(err, 1e-6f);
  // Identity: at least 20 orthonormal modes with positive variances.
  ASSERT_GE(m.identity.cols(), 20);
  Eigen::MatrixXf g = m.identity.transpose() * m.identity;
  EXPECT_LT((g - Eigen::MatrixXf::Identity(g.rows(), g.cols())).cwiseAbs().maxCoeff(), 1e-3f);
  for (Eigen::Index k = 0; k < m.identity_variance.size(); ++k) EXPECT_GT(m.identity_variance[k], 0.0f);
  // The landmark annotation is the glb's, and every contour line holds its default vertex.
  for (std::size_t k = 0; k < 17; ++k)
    EXPECT_NE(std::find(m.contour[k].begin(), m.contour[k].end(), m.landmarks[k]), m.contour[k].end()) << k;
}

// Neutral identities drawn from the variances: lids and lips do not cross, no triangle flips.
TEST(FaceModel, RandomIdentitiesStayFreeOfSelfIntersection) {
  const FaceModel& m = loaded().model;
  std::mt19937 rng(1234);
  std::normal_distribution<float> n01;
  const Eigen::Index k = m.identity.cols();
  std::vector<glm::vec3> rest(m.vertex_count());
  for (std::size_t v = 0; v < rest.size(); ++v) rest[v] = {m.neutral[Eigen::Index(3 * v)], m.neutral[Eigen::Index(3 * v + 1)], m.neutral[Eigen::Index(3 * v + 2)]};
  auto normal = [](const std::vector<glm::vec3>& p, const std::array<std::uint32_t, 3>& t) {
    return glm::cross(p[t[1]] - p[t[0]], p[t[2]] - p[t[0]]);
  };
  for (int trial = 0; trial < 30; ++trial) {
    Eigen::VectorXf alpha(k);
    for (Eigen::Index i = 0; i < k; ++i) alpha[i] = n01(rng) * std::sqrt(m.identity_variance[i]);
    Eigen::VectorXf s = m.shape(alpha, Eigen::VectorXf::Zero(kNumUnits));
    std::vector<glm::vec3> p(rest.size());
    for (std::size_t v = 0; v < p.size(); ++v) p[v] = {s[Eigen::Index(3 * v)], s[Eigen::Index(3 * v + 1)], s[Eigen::Index(3 * v + 2)]};
    auto L = [&](int i) { return p[std::size_t(m.landmarks[std::size_t(i)])]; };
    for (auto [u, l] : {std::pair{37, 41}, std::pair{38, 40}, std::pair{43, 47}, std::pair{44, 46}})
      EXPECT_GT(L(u).y - L(l).y, 0.005f) << "lids cross, trial " << trial;
    for (auto [u, l] : {std::pair{61, 67}, std::pair{62, 66}, std::pair{63, 65}})
      EXPECT_GE(L(u).y - L(l).y, -1e-5f) << "lips cross, trial " << trial;
    int flipped = 0;
    for (const auto& t : m.triangles) {
      glm::vec3 a = normal(rest, t), b = normal(p, t);
      if (glm::length(a) > 1e-12f && glm::dot(a, b) <= 0.0f) ++flipped;
    }
    EXPECT_EQ(flipped, 0) << "trial " << trial;
  }
}

TEST(FaceModel, AvatarCarriesTheSameAnnotation) {
  auto a = read_landmark_annotation(kHead);
  ASSERT_TRUE(a.ok()) << a.error().describe();
  EXPECT_EQ(a->mesh, 0);
  EXPECT_EQ(a->primitive, 0);
  EXPECT_EQ(a->landmarks, loaded().model.landmarks);
  EXPECT_EQ(a->contour, loaded().model.contour);
  // A glTF without one says so.
  const std::string plain = std::string(PERSONA_ASSIMP_MODELS_DIR) + "/glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf";
  if (std::ifstream(plain)) {
    EXPECT_EQ(read_landmark_annotation(plain).error().code, ErrorCode::not_found);
  }
}

TEST(FaceModel, LoaderRejectsBadFiles) {
  EXPECT_EQ(load_face_model("/nonexistent/face_model.bin").error().code, ErrorCode::not_found);
  std::ifstream in(kModel, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string tmp = (test::test_temp_dir() / "face_model_bad.bin").string();
  auto write = [&](std::size_t n, char first) {
    std::ofstream out(tmp, std::ios::binary);
    std::vector<char> b(bytes.begin(), bytes.begin() + std::ptrdiff_t(n));
    if (!b.empty()) b[0] = first;
    out.write(b.data(), std::streamsize(b.size()));
  };
  write(bytes.size() / 2, 'P');
  auto r = load_face_model(tmp);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::invalid_data);
  write(bytes.size(), 'X');
  EXPECT_EQ(load_face_model(tmp).error().code, ErrorCode::invalid_data);
  write(10, 'P');
  EXPECT_FALSE(load_face_model(tmp).ok());
  // A save/load round trip keeps everything.
  const std::string rt = (test::test_temp_dir() / "face_model_rt.bin").string();
  ASSERT_TRUE(save_face_model(loaded().model, rt).ok());
  auto back = load_face_model(rt);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->landmarks, loaded().model.landmarks);
  EXPECT_EQ(back->units, loaded().model.units);
}

TEST(FaceModel, ProjectsLandmarksAndWritesJson) {
  const FaceModel& m = loaded().model;
  std::vector<glm::vec3> pos(skin().positions.begin(), skin().positions.end());
  // An orthographic-like view: x, y scaled to the image, y flipped (Vulkan clip space is y down).
  glm::mat4 vp(1.0f);
  vp[0][0] = 10.0f;
  vp[1][1] = -10.0f;
  auto pts = project_landmarks(pos, m.landmarks, vp, 200, 100);
  ASSERT_EQ(pts.size(), 68u);
  EXPECT_LT(pts[36].x, pts[45].x);  // subject's right is image left
  EXPECT_LT(pts[27].y, pts[8].y);   // nasion above the chin
  EXPECT_NEAR(pts[30].x, 100.0f, 1.0f);
  const std::string path = (test::test_temp_dir() / "landmarks.json").string();
  ASSERT_TRUE(write_landmarks_json(path, pts).ok());
  std::ifstream f(path);
  auto j = nlohmann::json::parse(f);
  ASSERT_EQ(j.at("landmarks").size(), 68u);
  EXPECT_NEAR(j["landmarks"][30][0].get<float>(), pts[30].x, 1e-3f);
  // From the reference camera (frontal, 0.65 m) the contour update keeps the default annotation,
  // which was chosen on that view's outline.
  glm::mat4 proj = glm::perspectiveRH_ZO(glm::radians(25.0f), 640.0f / 480.0f, 0.05f, 5.0f);
  proj[1][1] *= -1.0f;
  glm::mat4 view = glm::lookAtRH(glm::vec3(0, -0.02f, 0.65f), glm::vec3(0, -0.02f, 0.0f), glm::vec3(0, 1, 0));
  auto v = landmarks_for_view(m, pos, proj * view);
  std::vector<int> chosen(v.begin(), v.end());
  auto a = project_landmarks(pos, m.landmarks, proj * view, 640, 480);
  auto b = project_landmarks(pos, chosen, proj * view, 640, 480);
  for (std::size_t k = 0; k < 17; ++k) EXPECT_LT(glm::length(a[k] - b[k]), 5.0f) << "jaw landmark " << k;
  for (std::size_t k = 17; k < 68; ++k) EXPECT_EQ(v[k], m.landmarks[k]);
}

}  // namespace
}  // namespace persona
