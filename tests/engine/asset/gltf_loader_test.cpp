// The glTF loader on Khronos samples, on the test avatar written to glTF, and on files with one
// precise defect each.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <regex>

#include <glm/gtc/matrix_transform.hpp>

#include "gltf_fixtures.h"
#include "persona/engine/gltf_loader.h"
#include "support/test_avatars.h"
#include "support/test_env.h"

namespace persona {
namespace {

namespace fs = std::filesystem;
using fixtures::Gltf;
using fixtures::json;

fs::path model(const std::string& rel) { return fs::path(PERSONA_ASSIMP_MODELS_DIR) / "glTF2" / rel; }

// Khronos samples from assimp-testmodels: a missing one is a broken set-up (support/test_env.h).
#define REQUIRE_FILE(p) ASSERT_TRUE(test::installed((p), "assimp-testmodels"))

std::shared_ptr<AvatarAsset> must_load(const fs::path& p) {
  auto r = load_gltf(p);
  EXPECT_TRUE(r.ok()) << r.error().describe();
  if (!r.ok()) return nullptr;
  auto inv = check_invariants(**r);
  EXPECT_TRUE(inv.ok()) << inv.error().describe();
  return *r;
}

std::string must_fail(const fs::path& p) {
  auto r = load_gltf(p);
  EXPECT_FALSE(r.ok()) << p << " loaded";
  if (r.ok()) return {};
  EXPECT_NE(r.error().code, ErrorCode::internal) << r.error().describe();
  const std::string msg = r.error().describe();
  EXPECT_NE(msg.find(p.filename().string()), std::string::npos) << "names no file: " << msg;
  return msg;
}

bool has_warning(const AvatarAsset& a, const std::string& text) {
  for (const auto& w : a.warnings) {
    if (w.find(text) != std::string::npos) return true;
  }
  return false;
}

TEST(GltfLoader, AnimatedMorphCube) {
  const fs::path p = model("glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf");
  REQUIRE_FILE(p);
  auto a = must_load(p);
  ASSERT_TRUE(a);
  ASSERT_EQ(a->meshes.size(), 1u);
  const Mesh& m = a->meshes[0];
  EXPECT_EQ(m.name, "Cube");
  EXPECT_EQ(m.target_names, (std::vector<std::string>{"target0", "target1"}));  // no extras.targetNames
  EXPECT_EQ(m.default_weights, (std::vector<float>{0.0f, 0.0f}));
  ASSERT_EQ(m.primitives.size(), 1u);
  const Primitive& prim = m.primitives[0];
  EXPECT_EQ(prim.positions.size(), 24u);
  EXPECT_EQ(prim.indices.size(), 36u);
  EXPECT_EQ(prim.tangents.size(), 24u);
  ASSERT_EQ(prim.targets.size(), 2u);
  for (const auto& t : prim.targets) {
    EXPECT_EQ(t.positions.size(), 24u);
    EXPECT_EQ(t.normals.size(), 24u);
  }
  EXPECT_EQ(a->vertex_count(), 24u);
  EXPECT_EQ(a->scene_roots, (std::vector<int>{0}));
  EXPECT_FLOAT_EQ(a->nodes[0].transform.scale.x, 100.0f);
  EXPECT_EQ(a->materials.size(), 1u);
  EXPECT_FLOAT_EQ(a->materials[0].metallic, 0.0f);
  EXPECT_FLOAT_EQ(a->materials[0].roughness, 0.5f);
  ASSERT_EQ(a->animations.size(), 1u);
  EXPECT_EQ(a->animations[0].channels[0].path, AnimationPath::weights);
  EXPECT_EQ(a->animations[0].samplers[0].input.size(), 127u);
  EXPECT_EQ(a->animations[0].samplers[0].components, 2);
}

TEST(GltfLoader, SimpleSkin) {
  const fs::path p = model("simple_skin/simple_skin.gltf");
  REQUIRE_FILE(p);
  auto a = must_load(p);
  ASSERT_TRUE(a);
  ASSERT_EQ(a->skins.size(), 1u);
  EXPECT_EQ(a->skins[0].joints, (std::vector<int>{1, 2}));
  const glm::mat4 ibm = glm::translate(glm::mat4(1.0f), glm::vec3(-0.5f, -1.0f, 0.0f));
  ASSERT_EQ(a->skins[0].inverse_bind.size(), 2u);
  EXPECT_EQ(a->skins[0].inverse_bind[0], ibm);
  EXPECT_EQ(a->skins[0].inverse_bind[1], ibm);
  EXPECT_EQ(a->nodes[0].skin, 0);
  EXPECT_EQ(a->nodes[2].parent, 1);
  const Primitive& prim = a->meshes[0].primitives[0];
  ASSERT_EQ(prim.positions.size(), 10u);
  ASSERT_EQ(prim.joints.size(), 10u);
  EXPECT_EQ(prim.joints[4], glm::uvec4(0, 1, 0, 0));
  EXPECT_EQ(prim.weights[4], glm::vec4(0.5f, 0.5f, 0, 0));
  EXPECT_EQ(prim.weights[9], glm::vec4(0, 1, 0, 0));
  EXPECT_EQ(prim.normals.size(), 10u);  // generated: the file has none
  const auto inst = mesh_instances(*a);
  ASSERT_EQ(inst.size(), 1u);
  EXPECT_EQ(inst[0].skin, 0);
}

TEST(GltfLoader, BoxTexturedDecodesPng) {
  const fs::path p = model("BoxTextured-glTF/BoxTextured.gltf");
  REQUIRE_FILE(p);
  auto a = must_load(p);
  ASSERT_TRUE(a);
  ASSERT_EQ(a->images.size(), 1u);
  EXPECT_GT(a->images[0].width, 0);
  EXPECT_EQ(a->images[0].rgba8.size(), static_cast<std::size_t>(a->images[0].width * a->images[0].height * 4));
  EXPECT_EQ(a->materials[0].base_color_texture.image, 0);
  EXPECT_EQ(a->meshes[0].primitives[0].uv0.size(), a->meshes[0].primitives[0].positions.size());
}

TEST(GltfLoader, RequiredExtensionIsUnsupported) {
  const fs::path p = model("draco/2CylinderEngine.gltf");
  REQUIRE_FILE(p);
  auto r = load_gltf(p);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::unsupported);
  EXPECT_NE(r.error().describe().find("KHR_draco_mesh_compression"), std::string::npos) << r.error().describe();
}

TEST(GltfLoader, UsedExtensionsAreIgnoredWithAWarning) {
  const fs::path p = model("textureTransform/TextureTransformTest.gltf");
  REQUIRE_FILE(p);
  auto a = must_load(p);
  ASSERT_TRUE(a);
  EXPECT_TRUE(has_warning(*a, "KHR_texture_transform"));
}

TEST(GltfLoader, MissingFileIsNotFound) {
  auto r = load_gltf("/nonexistent/dir/avatar.glb");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::not_found);
  EXPECT_NE(r.error().describe().find("avatar.glb"), std::string::npos);
}

void expect_same(const AvatarAsset& a, const AvatarAsset& b) {
  ASSERT_EQ(a.meshes.size(), b.meshes.size());
  for (std::size_t m = 0; m < a.meshes.size(); ++m) {
    EXPECT_EQ(a.meshes[m].target_names, b.meshes[m].target_names);
    EXPECT_EQ(a.meshes[m].default_weights, b.meshes[m].default_weights);
    ASSERT_EQ(a.meshes[m].primitives.size(), b.meshes[m].primitives.size());
    for (std::size_t p = 0; p < a.meshes[m].primitives.size(); ++p) {
      const Primitive& x = a.meshes[m].primitives[p];
      const Primitive& y = b.meshes[m].primitives[p];
      EXPECT_EQ(x.positions, y.positions);
      EXPECT_EQ(x.normals, y.normals);
      EXPECT_EQ(x.uv0, y.uv0);
      EXPECT_EQ(x.tangents, y.tangents);
      EXPECT_EQ(x.joints, y.joints);
      EXPECT_EQ(x.weights, y.weights);
      EXPECT_EQ(x.indices, y.indices);
      EXPECT_EQ(x.material, y.material);
      ASSERT_EQ(x.targets.size(), y.targets.size());
      for (std::size_t t = 0; t < x.targets.size(); ++t) {
        EXPECT_EQ(x.targets[t].positions, y.targets[t].positions);
        EXPECT_EQ(x.targets[t].normals, y.targets[t].normals);
      }
    }
  }
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (std::size_t n = 0; n < a.nodes.size(); ++n) {
    EXPECT_EQ(a.nodes[n].name, b.nodes[n].name);
    EXPECT_EQ(a.nodes[n].parent, b.nodes[n].parent);
    EXPECT_EQ(a.nodes[n].children, b.nodes[n].children);
    EXPECT_EQ(a.nodes[n].transform.local_matrix(), b.nodes[n].transform.local_matrix());
  }
  EXPECT_EQ(a.scene_roots, b.scene_roots);
  ASSERT_EQ(a.skins.size(), b.skins.size());
  for (std::size_t s = 0; s < a.skins.size(); ++s) {
    EXPECT_EQ(a.skins[s].joints, b.skins[s].joints);
    EXPECT_EQ(a.skins[s].inverse_bind, b.skins[s].inverse_bind);
  }
  ASSERT_EQ(a.images.size(), b.images.size());
  for (std::size_t i = 0; i < a.images.size(); ++i) EXPECT_EQ(a.images[i].rgba8, b.images[i].rgba8);
  ASSERT_EQ(a.materials.size(), b.materials.size());
  EXPECT_EQ(a.materials[0].base_color, b.materials[0].base_color);
  EXPECT_EQ(a.materials[0].base_color_texture.image, b.materials[0].base_color_texture.image);
  EXPECT_EQ(a.materials[0].double_sided, b.materials[0].double_sided);
}

TEST(GltfLoader, TestAvatarRoundTripsThroughGlbAndGltf) {
  const AvatarAsset src = test::make_test_avatar({.grid = 6, .skinned = true});
  auto glb = test::to_glb(src);
  ASSERT_TRUE(glb.ok()) << glb.error().describe();
  auto a = load_gltf_memory(*glb, ".", "avatar.glb");
  ASSERT_TRUE(a.ok()) << a.error().describe();
  EXPECT_TRUE((*a)->warnings.empty());
  expect_same(src, **a);

  const fs::path dir = fixtures::temp_dir();
  ASSERT_TRUE(test::write_gltf(src, dir / "avatar.gltf").ok());
  auto b = load_gltf(dir / "avatar.gltf");
  ASSERT_TRUE(b.ok()) << b.error().describe();
  expect_same(src, **b);
}

TEST(GltfLoader, BenchmarkAvatarRoundTrips) {
  const AvatarAsset src = test::make_benchmark_avatar();
  auto glb = test::to_glb(src);
  ASSERT_TRUE(glb.ok());
  auto a = load_gltf_memory(*glb, ".", "bench.glb");
  ASSERT_TRUE(a.ok()) << a.error().describe();
  EXPECT_EQ((*a)->vertex_count(), src.vertex_count());
  EXPECT_EQ((*a)->meshes[0].target_names, src.meshes[0].target_names);
  EXPECT_EQ((*a)->meshes[0].primitives[0].targets[51].positions, src.meshes[0].primitives[0].targets[51].positions);
}

TEST(GltfLoader, TruncatedGlbFailsClearly) {
  auto glb = test::to_glb(test::make_test_avatar());
  ASSERT_TRUE(glb.ok());
  const std::vector<std::uint8_t>& full = *glb;
  for (std::size_t len : {std::size_t{0}, std::size_t{3}, std::size_t{4}, std::size_t{12}, std::size_t{19},
                          std::size_t{20}, std::size_t{64}, full.size() / 2, full.size() - 1}) {
    std::vector<std::uint8_t> cut(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(len));
    auto r = load_gltf_memory(cut, ".", "cut.glb");
    ASSERT_FALSE(r.ok()) << "length " << len;
    EXPECT_EQ(r.error().code, ErrorCode::invalid_data) << len;
    const std::string msg = r.error().describe();
    EXPECT_NE(msg.find("cut.glb"), std::string::npos) << msg;
    if (len >= 4) {
      EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
    }
    // The same cut with a header that claims the cut length: the chunks no longer fit.
    if (len >= 20) {
      const auto n = static_cast<std::uint32_t>(len);
      std::memcpy(cut.data() + 8, &n, 4);
      auto r2 = load_gltf_memory(cut, ".", "cut.glb");
      ASSERT_FALSE(r2.ok()) << "patched length " << len;
      EXPECT_NE(r2.error().describe().find("truncated"), std::string::npos) << r2.error().describe();
    }
  }
}

TEST(GltfLoader, CorruptedGlbNeverCrashes) {
  auto glb = test::to_glb(test::make_test_avatar({.grid = 3, .skinned = true}));
  ASSERT_TRUE(glb.ok());
  std::uint32_t state = 12345;
  // persona's own checks name the object by its glTF path ("meshes[0].primitives[1]", "accessor 3");
  // the JSON parser's and tinygltf's messages do not.
  const std::regex persona_check(
      R"((meshes|nodes|skins|accessors|bufferViews)\[[0-9]+\]|accessor [0-9]+ index|mesh [0-9]+ out of range)");
  int loaded = 0, failed = 0, validated = 0;
  for (int iter = 0; iter < 300; ++iter) {
    std::vector<std::uint8_t> bytes = *glb;
    for (int k = 0; k < 1 + iter % 4; ++k) {
      state = state * 1664525u + 1013904223u;
      bytes[state % bytes.size()] ^= static_cast<std::uint8_t>(1u << ((state >> 24) % 8));
    }
    auto r = load_gltf_memory(bytes, ".", "fuzz.glb");
    if (r.ok()) {
      ++loaded;
      EXPECT_TRUE(check_invariants(**r).ok());
    } else {
      ++failed;
      EXPECT_FALSE(r.error().message.empty());
      EXPECT_NE(r.error().code, ErrorCode::internal) << r.error().describe();
      if (std::regex_search(r.error().message, persona_check))
        ++validated;
    }
  }
  std::printf("%d of 300 corrupted files loaded, %d refused, %d of them by persona's validation\n", loaded, failed,
              validated);
  // Measured (fixed seed): 64 loaded, 236 refused, 7 by persona's validation. A loader that refused
  // everything at the header, or whose checks stopped firing, fails here.
  EXPECT_GE(loaded, 20);
  EXPECT_GE(failed, 150);
  EXPECT_GE(validated, 4);
}

// Changing numbers in the JSON (indices, counts, offsets, strides, component types) must give
// either a valid asset or an Error, never a crash or an out-of-bounds read (run under ASan).
TEST(GltfLoader, MutatedJsonNumbersNeverCrash) {
  auto text = test::to_gltf_json(test::make_test_avatar({.grid = 3, .skinned = true, .textured = false}));
  ASSERT_TRUE(text.ok());
  const std::string base = *text;
  const std::size_t json_end = base.find("\"buffers\"");  // keep the base64 buffer intact
  ASSERT_NE(json_end, std::string::npos);
  std::vector<std::size_t> digits;
  for (std::size_t i = 0; i < json_end; ++i) {
    if (base[i] >= '0' && base[i] <= '9') digits.push_back(i);
  }
  ASSERT_FALSE(digits.empty());
  std::uint32_t state = 777;
  int failed = 0;
  for (int iter = 0; iter < 400; ++iter) {
    std::string t = base;
    for (int k = 0; k < 1 + iter % 3; ++k) {
      state = state * 1664525u + 1013904223u;
      t[digits[state % digits.size()]] = static_cast<char>('0' + (state >> 20) % 10);
    }
    const std::span<const std::uint8_t> bytes(reinterpret_cast<const std::uint8_t*>(t.data()), t.size());
    auto r = load_gltf_memory(bytes, ".", "mutated.gltf");
    if (r.ok()) {
      EXPECT_TRUE(check_invariants(**r).ok());
    } else {
      ++failed;
      EXPECT_NE(r.error().code, ErrorCode::internal) << r.error().describe();
    }
  }
  EXPECT_GT(failed, 0);  // the mutations do reach the validation
}

TEST(GltfLoader, MissingTextureIsAWarning) {
  auto text = test::to_gltf_json(test::make_test_avatar());
  ASSERT_TRUE(text.ok());
  json doc = json::parse(*text);
  doc["images"][0] = {{"uri", "missing.png"}};
  const fs::path dir = fixtures::temp_dir();
  fixtures::write_file(dir / "avatar.gltf", doc.dump());
  auto a = load_gltf(dir / "avatar.gltf");
  ASSERT_TRUE(a.ok()) << a.error().describe();
  EXPECT_TRUE((*a)->images.empty());
  EXPECT_EQ((*a)->materials[0].base_color_texture.image, -1);
  EXPECT_TRUE(has_warning(**a, "missing.png")) << ((*a)->warnings.empty() ? "" : (*a)->warnings[0]);
}

TEST(GltfLoader, UndecodableTextureIsAWarning) {
  auto text = test::to_gltf_json(test::make_test_avatar());
  ASSERT_TRUE(text.ok());
  json doc = json::parse(*text);
  doc["images"][0] = {{"uri", "garbage.png"}};
  const fs::path dir = fixtures::temp_dir();
  fixtures::write_file(dir / "avatar.gltf", doc.dump());
  fixtures::write_file(dir / "garbage.png", std::string("this is not a png"));
  auto a = load_gltf(dir / "avatar.gltf");
  ASSERT_TRUE(a.ok()) << a.error().describe();
  EXPECT_EQ((*a)->materials[0].base_color_texture.image, -1);
  EXPECT_TRUE(has_warning(**a, "garbage.png"));
}

TEST(GltfLoader, MissingBinNamesTheFile) {
  Gltf g;
  const int pos = g.floats(fixtures::triangle_positions(), "VEC3", 3);
  g.single_mesh({{"attributes", {{"POSITION", pos}}}});
  const fs::path dir = fixtures::temp_dir();
  const fs::path p = g.write(dir);
  fs::remove(dir / "data.bin");
  const std::string msg = must_fail(p);
  EXPECT_NE(msg.find("data.bin"), std::string::npos) << msg;
}

TEST(GltfLoader, MorphTargetCountMismatchNamesTheTarget) {
  auto text = test::to_gltf_json(test::make_test_avatar());
  ASSERT_TRUE(text.ok());
  json doc = json::parse(*text);
  // Point target 1's POSITION at the index accessor (96 elements, the mesh has 25 vertices).
  doc["meshes"][0]["primitives"][0]["targets"][1]["POSITION"] = doc["meshes"][0]["primitives"][0]["indices"];
  const fs::path dir = fixtures::temp_dir();
  fixtures::write_file(dir / "avatar.gltf", doc.dump());
  const std::string msg = must_fail(dir / "avatar.gltf");
  EXPECT_NE(msg.find("meshes[0].primitives[0].targets[1].POSITION"), std::string::npos) << msg;
  EXPECT_NE(msg.find("count 96 != POSITION count 25"), std::string::npos) << msg;
  EXPECT_NE(msg.find("mouthSmileLeft"), std::string::npos) << msg;
}

TEST(GltfLoader, AttributeCountMismatchNamesTheAttribute) {
  auto text = test::to_gltf_json(test::make_test_avatar());
  ASSERT_TRUE(text.ok());
  json doc = json::parse(*text);
  const int idx = doc["meshes"][0]["primitives"][0]["indices"];
  doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = idx;
  const fs::path dir = fixtures::temp_dir();
  fixtures::write_file(dir / "avatar.gltf", doc.dump());
  const std::string msg = must_fail(dir / "avatar.gltf");
  EXPECT_NE(msg.find("meshes[0].primitives[0].attributes.NORMAL: accessor " + std::to_string(idx) +
                     " count 96 != POSITION count 25"),
            std::string::npos)
      << msg;
}

TEST(GltfLoader, SparseAccessorsExpandToDense) {
  Gltf g;
  // Base positions: a dense triangle with a sparse override of vertex 1 -> (2, 0, 0).
  const int base_view = g.view(fixtures::triangle_positions());
  const int idx_view = g.view(std::vector<std::uint16_t>{1, 0});
  const int val_view = g.view(std::vector<float>{2, 0, 0});
  const int pos = g.accessor(base_view, 5126, 3, "VEC3");
  g.doc["accessors"][pos]["sparse"] = {{"count", 1},
                                       {"indices", {{"bufferView", idx_view}, {"componentType", 5123}}},
                                       {"values", {{"bufferView", val_view}}}};
  // Target: no bufferView (zeros) + sparse delta (0, 0, 1) at vertex 2.
  const int tidx_view = g.view(std::vector<std::uint32_t>{2});
  const int tval_view = g.view(std::vector<float>{0, 0, 1});
  const int target = g.accessor(-1, 5126, 3, "VEC3");
  g.doc["accessors"][target]["sparse"] = {{"count", 1},
                                          {"indices", {{"bufferView", tidx_view}, {"componentType", 5125}}},
                                          {"values", {{"bufferView", tval_view}}}};
  g.single_mesh({{"attributes", {{"POSITION", pos}}}, {"targets", json::array({json{{"POSITION", target}}})}},
                {{"extras", {{"targetNames", {"jawOpen"}}}}, {"weights", {0.25}}});
  auto a = must_load(g.write(fixtures::temp_dir()));
  ASSERT_TRUE(a);
  const Primitive& prim = a->meshes[0].primitives[0];
  EXPECT_EQ(prim.positions, (std::vector<glm::vec3>{{0, 0, 0}, {2, 0, 0}, {0, 1, 0}}));
  ASSERT_EQ(prim.targets.size(), 1u);
  EXPECT_EQ(prim.targets[0].positions, (std::vector<glm::vec3>{{0, 0, 0}, {0, 0, 0}, {0, 0, 1}}));
  EXPECT_TRUE(prim.targets[0].normals.empty());
  EXPECT_EQ(a->meshes[0].target_names, (std::vector<std::string>{"jawOpen"}));
  EXPECT_EQ(a->meshes[0].default_weights, (std::vector<float>{0.25f}));
}

TEST(GltfLoader, NodeWeightsOverrideMeshWeights) {
  auto text = test::to_gltf_json(test::make_test_avatar());
  ASSERT_TRUE(text.ok());
  json doc = json::parse(*text);
  doc["meshes"][0]["weights"] = {0.1, 0.2, 0.3};
  doc["nodes"][0]["weights"] = {1.0, 0.0, 0.5};
  const fs::path dir = fixtures::temp_dir();
  fixtures::write_file(dir / "avatar.gltf", doc.dump());
  auto a = must_load(dir / "avatar.gltf");
  ASSERT_TRUE(a);
  EXPECT_EQ(a->meshes[0].default_weights, (std::vector<float>{1.0f, 0.0f, 0.5f}));
  EXPECT_EQ(AvatarPose::rest(*a).weights[0], (std::vector<float>{1.0f, 0.0f, 0.5f}));
}

TEST(GltfLoader, SparseIndexOutOfRangeFails) {
  Gltf g;
  const int idx_view = g.view(std::vector<std::uint16_t>{7, 0});
  const int val_view = g.view(std::vector<float>{0, 0, 1});
  const int pos = g.floats(fixtures::triangle_positions(), "VEC3", 3);
  const int target = g.accessor(-1, 5126, 3, "VEC3");
  g.doc["accessors"][target]["sparse"] = {{"count", 1},
                                          {"indices", {{"bufferView", idx_view}, {"componentType", 5123}}},
                                          {"values", {{"bufferView", val_view}}}};
  g.single_mesh({{"attributes", {{"POSITION", pos}}}, {"targets", json::array({json{{"POSITION", target}}})}});
  const std::string msg = must_fail(g.write(fixtures::temp_dir()));
  EXPECT_NE(msg.find("sparse.indices"), std::string::npos) << msg;
  EXPECT_NE(msg.find("index 7"), std::string::npos) << msg;
}

TEST(GltfLoader, NonIndexedWithoutNormalsGetsGeneratedOnes) {
  Gltf g;
  const int pos = g.floats(fixtures::triangle_positions(), "VEC3", 3);
  g.single_mesh({{"attributes", {{"POSITION", pos}}}});
  auto a = must_load(g.write(fixtures::temp_dir()));
  ASSERT_TRUE(a);
  const Primitive& prim = a->meshes[0].primitives[0];
  EXPECT_EQ(prim.indices, (std::vector<std::uint32_t>{0, 1, 2}));
  ASSERT_EQ(prim.normals.size(), 3u);  // generated, one per vertex
  for (const auto& n : prim.normals) EXPECT_EQ(n, glm::vec3(0, 0, 1));
  EXPECT_EQ(a->meshes[0].target_names.size(), 0u);
}

TEST(GltfLoader, StripsAndFansAreTriangulatedLinesSkipped) {
  Gltf g;
  const int pos = g.floats({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}, "VEC3", 3);
  json strip = {{"attributes", {{"POSITION", pos}}}, {"mode", 5}};
  json fan = {{"attributes", {{"POSITION", pos}}}, {"mode", 6}};
  json lines = {{"attributes", {{"POSITION", pos}}}, {"mode", 1}};
  g.single_mesh(strip);
  g.doc["meshes"][0]["primitives"] = json::array({strip, fan, lines});
  auto a = must_load(g.write(fixtures::temp_dir()));
  ASSERT_TRUE(a);
  ASSERT_EQ(a->meshes[0].primitives.size(), 2u);
  EXPECT_EQ(a->meshes[0].primitives[0].indices, (std::vector<std::uint32_t>{0, 1, 2, 2, 1, 3}));
  EXPECT_EQ(a->meshes[0].primitives[1].indices, (std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3}));
  EXPECT_TRUE(has_warning(*a, "meshes[0].primitives[2]"));
}

TEST(GltfLoader, InterleavedStrideIsRespected) {
  Gltf g;
  // position, normal interleaved: stride 24.
  const std::vector<float> data = {0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 1, 0, 1, 0, 0, 0, 1};
  const int view = g.view(data, 24);
  const int pos = g.accessor(view, 5126, 3, "VEC3");
  const int nrm = g.accessor(view, 5126, 3, "VEC3", 12);
  g.single_mesh({{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}}}});
  auto a = must_load(g.write(fixtures::temp_dir()));
  ASSERT_TRUE(a);
  EXPECT_EQ(a->meshes[0].primitives[0].positions, (std::vector<glm::vec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}));
  for (const auto& n : a->meshes[0].primitives[0].normals) EXPECT_EQ(n, glm::vec3(0, 0, 1));
}

TEST(GltfLoader, AccessorPastItsViewFails) {
  Gltf g;
  const int view = g.view(fixtures::triangle_positions());
  const int pos = g.accessor(view, 5126, 4, "VEC3");  // 4 elements in a 3-element view
  g.single_mesh({{"attributes", {{"POSITION", pos}}}});
  const std::string msg = must_fail(g.write(fixtures::temp_dir()));
  EXPECT_NE(msg.find("attributes.POSITION"), std::string::npos) << msg;
  EXPECT_NE(msg.find("exceeds bufferViews[0]"), std::string::npos) << msg;
}

TEST(GltfLoader, WrongComponentTypeFails) {
  Gltf g;
  const int pos = g.accessor(g.view(std::vector<std::uint16_t>{0, 0, 0, 1, 0, 0, 0, 1, 0, 0}), 5123, 3, "VEC3");
  g.single_mesh({{"attributes", {{"POSITION", pos}}}});
  const std::string msg = must_fail(g.write(fixtures::temp_dir()));
  EXPECT_NE(msg.find("component type 5123 (UNSIGNED_SHORT) not allowed"), std::string::npos) << msg;
}

TEST(GltfLoader, NanPositionFails) {
  Gltf g;
  std::vector<float> p = fixtures::triangle_positions();
  p[4] = std::nanf("");
  const int pos = g.floats(p, "VEC3", 3);
  g.single_mesh({{"attributes", {{"POSITION", pos}}}});
  const std::string msg = must_fail(g.write(fixtures::temp_dir()));
  EXPECT_NE(msg.find("element 1 is not finite (NaN)"), std::string::npos) << msg;
}

TEST(GltfLoader, NodeWithTwoParentsFails) {
  Gltf g;
  const int pos = g.floats(fixtures::triangle_positions(), "VEC3", 3);
  g.single_mesh({{"attributes", {{"POSITION", pos}}}});
  g.doc["nodes"] = json::array({json{{"children", {2}}}, json{{"children", {2}}}, json{{"mesh", 0}}});
  g.doc["scenes"][0]["nodes"] = {0, 1};
  const std::string msg = must_fail(g.write(fixtures::temp_dir()));
  EXPECT_NE(msg.find("nodes[2] has two parents: nodes[0] and nodes[1]"), std::string::npos) << msg;
}

TEST(GltfLoader, SelfParentFails) {
  Gltf g;
  g.doc["nodes"] = json::array({json{{"children", {0}}}});
  const std::string msg = must_fail(g.write(fixtures::temp_dir()));
  EXPECT_NE(msg.find("cycle"), std::string::npos) << msg;
}

TEST(GltfLoader, LongerCycleIsNamed) {
  Gltf g;
  g.doc["nodes"] = json::array({json{{"children", {1}}}, json{{"children", {2}}}, json{{"children", {0}}}, json::object()});
  const std::string msg = must_fail(g.write(fixtures::temp_dir()));
  EXPECT_NE(msg.find("node cycle"), std::string::npos) << msg;
  EXPECT_NE(msg.find("nodes[0] -> nodes[1] -> nodes[2] -> nodes[0]"), std::string::npos) << msg;
}

TEST(GltfLoader, DeepNodeChainLoads) {
  // 20000 nested nodes with the mesh at the bottom: nothing recurses per level.
  Gltf g;
  const int pos = g.floats(fixtures::triangle_positions(), "VEC3", 3);
  g.single_mesh({{"attributes", {{"POSITION", pos}}}});
  const int depth = 20000;
  json nodes = json::array();
  for (int i = 0; i < depth; ++i) {
    json n = {{"translation", {0.0, 0.001, 0.0}}};
    if (i + 1 < depth) n["children"] = {i + 1};
    else n["mesh"] = 0;
    nodes.push_back(n);
  }
  g.doc["nodes"] = nodes;
  auto a = must_load(g.write(fixtures::temp_dir()));
  ASSERT_TRUE(a);
  const auto d = deform_cpu(*a, AvatarPose::rest(*a));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NEAR(d[0].model[3][1], 0.001f * depth, 1e-2f);
}

TEST(GltfLoader, NoSceneUsesAllRoots) {
  Gltf g;
  g.doc["nodes"] = json::array({json{{"children", {1}}}, json::object(), json::object()});
  auto a = must_load(g.write(fixtures::temp_dir()));
  ASSERT_TRUE(a);
  EXPECT_EQ(a->scene_roots, (std::vector<int>{0, 2}));
}

TEST(GltfLoader, NormalizedU8SkinAttributes) {
  Gltf g;
  const int pos = g.floats(fixtures::triangle_positions(), "VEC3", 3);
  const int joints = g.accessor(g.view(std::vector<std::uint8_t>{0, 1, 0, 0, 1, 0, 0, 0, 0, 9, 0, 0}), 5121, 3, "VEC4");
  const int weights = g.accessor(g.view(std::vector<std::uint8_t>{255, 0, 0, 0, 100, 100, 0, 0, 0, 0, 0, 0}), 5121, 3,
                                 "VEC4", 0, true);
  g.single_mesh({{"attributes", {{"POSITION", pos}, {"JOINTS_0", joints}, {"WEIGHTS_0", weights}}}});
  auto a = must_load(g.write(fixtures::temp_dir()));
  ASSERT_TRUE(a);
  const Primitive& prim = a->meshes[0].primitives[0];
  EXPECT_EQ(prim.weights[0], glm::vec4(1, 0, 0, 0));
  EXPECT_FLOAT_EQ(prim.weights[1].x, 0.5f);
  EXPECT_FLOAT_EQ(prim.weights[1].y, 0.5f);
  // An all-zero row becomes full weight on its first joint, with a warning; the zero-weight
  // joint 9 is cleared so nothing indexes past the skin.
  EXPECT_EQ(prim.weights[2], glm::vec4(1, 0, 0, 0));
  EXPECT_EQ(prim.joints[2], glm::uvec4(0, 0, 0, 0));
  EXPECT_TRUE(has_warning(*a, "WEIGHTS_0"));
}

TEST(GltfLoader, JointIndexPastTheSkinFails) {
  Gltf g;
  const int pos = g.floats(fixtures::triangle_positions(), "VEC3", 3);
  const int joints = g.accessor(g.view(std::vector<std::uint8_t>{0, 0, 0, 0, 3, 0, 0, 0, 0, 0, 0, 0}), 5121, 3, "VEC4");
  const int weights = g.floats({1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}, "VEC4", 4);
  g.single_mesh({{"attributes", {{"POSITION", pos}, {"JOINTS_0", joints}, {"WEIGHTS_0", weights}}}});
  g.doc["nodes"] = json::array({json{{"mesh", 0}, {"skin", 0}}, json::object()});
  g.doc["scenes"][0]["nodes"] = {0, 1};
  g.doc["skins"] = json::array({json{{"joints", {1}}}});
  const std::string msg = must_fail(g.write(fixtures::temp_dir()));
  EXPECT_NE(msg.find("uses joint 3 but skins[0] has 1 joints"), std::string::npos) << msg;
}

TEST(GltfLoader, MatrixNodesDecomposeWhenTRS) {
  Gltf g;
  const glm::mat4 trs = glm::translate(glm::mat4(1.0f), glm::vec3(1, 2, 3)) *
                        glm::rotate(glm::mat4(1.0f), glm::radians(30.0f), glm::vec3(0, 1, 0)) *
                        glm::scale(glm::mat4(1.0f), glm::vec3(2, 2, 2));
  glm::mat4 shear(1.0f);
  shear[1][0] = 0.5f;
  const auto to_json = [](const glm::mat4& m) {
    json a = json::array();
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) a.push_back(m[c][r]);
    }
    return a;
  };
  g.doc["nodes"] = json::array({json{{"matrix", to_json(trs)}}, json{{"matrix", to_json(shear)}}});
  auto a = must_load(g.write(fixtures::temp_dir()));
  ASSERT_TRUE(a);
  EXPECT_FALSE(a->nodes[0].transform.matrix.has_value());
  EXPECT_NEAR(a->nodes[0].transform.scale.x, 2.0f, 1e-5f);
  EXPECT_NEAR(a->nodes[0].transform.translation.z, 3.0f, 1e-6f);
  const glm::mat4 back = a->nodes[0].transform.local_matrix();
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(back[c][r], trs[c][r], 1e-5f);
  }
  ASSERT_TRUE(a->nodes[1].transform.matrix.has_value());
  EXPECT_EQ(a->nodes[1].transform.local_matrix(), shear);
}

}  // namespace
}  // namespace persona
