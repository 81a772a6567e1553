// sample_animation: known answers on simple_skin and AnimatedMorphCube, and each interpolation mode
// on hand-built samplers.
#include <gtest/gtest.h>

#include <cmath>

#include "gltf_fixtures.h"
#include "persona/engine/gltf_loader.h"
#include "support/test_avatars.h"

namespace persona {
namespace {

namespace fs = std::filesystem;

fs::path model(const std::string& rel) { return fs::path(PERSONA_ASSIMP_MODELS_DIR) / "glTF2" / rel; }

void expect_near(glm::vec3 a, glm::vec3 b, float tol, const std::string& what) {
  EXPECT_NEAR(a.x, b.x, tol) << what;
  EXPECT_NEAR(a.y, b.y, tol) << what;
  EXPECT_NEAR(a.z, b.z, tol) << what;
}

TEST(Animation, SimpleSkinPosedAtTwoTimes) {
  const fs::path p = model("simple_skin/simple_skin.gltf");
  ASSERT_TRUE(test::installed(p, "assimp-testmodels"));
  auto r = load_gltf(p);
  ASSERT_TRUE(r.ok()) << r.error().describe();
  const AvatarAsset& a = **r;
  ASSERT_EQ(a.animations.size(), 1u);
  EXPECT_FLOAT_EQ(a.animations[0].duration, 5.5f);
  AvatarPose pose = AvatarPose::rest(a);

  // Both inverse binds are translate(-0.5, -1, 0); joint 0 sits at (0, 1, 0) and joint 1 (its child)
  // rotates about +Z. Vertex 8 = (0, 2, 0) is bound to joint 1, vertex 4 = (0, 1, 0) half-half.
  ASSERT_TRUE(sample_animation(a, 0, 0.0f, pose).ok());
  auto d = deform_cpu(a, pose);
  expect_near(d[0].primitives[0].positions[8], {-0.5f, 2.0f, 0.0f}, 1e-5f, "t=0 v8");

  ASSERT_TRUE(sample_animation(a, 0, 1.0f, pose).ok());  // key 2: 90 degrees
  d = deform_cpu(a, pose);
  expect_near(d[0].primitives[0].positions[8], {-1.0f, 0.5f, 0.0f}, 1e-4f, "t=1 v8");
  expect_near(d[0].primitives[0].positions[4], {-0.25f, 0.75f, 0.0f}, 1e-4f, "t=1 v4");
  expect_near(d[0].primitives[0].positions[0], {-0.5f, 0.0f, 0.0f}, 1e-6f, "t=1 v0");

  ASSERT_TRUE(sample_animation(a, 0, 0.25f, pose).ok());  // halfway to 45 degrees: 22.5 (slerp)
  d = deform_cpu(a, pose);
  const float c = std::cos(glm::radians(22.5f)), s = std::sin(glm::radians(22.5f));
  expect_near(d[0].primitives[0].positions[8], {-0.5f * c - s, -0.5f * s + c + 1.0f, 0.0f}, 2e-3f, "t=0.25 v8");
}

TEST(Animation, MorphCubeWeightsFollowTheKeys) {
  const fs::path p = model("glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf");
  ASSERT_TRUE(test::installed(p, "assimp-testmodels"));
  auto r = load_gltf(p);
  ASSERT_TRUE(r.ok()) << r.error().describe();
  const AvatarAsset& a = **r;
  const AnimationSampler& s = a.animations[0].samplers[0];
  AvatarPose pose = AvatarPose::rest(a);
  for (std::size_t k : {std::size_t{0}, std::size_t{30}, std::size_t{126}}) {
    ASSERT_TRUE(sample_animation(a, 0, s.input[k], pose).ok());
    EXPECT_FLOAT_EQ(pose.weights[0][0], s.output[2 * k]);
    EXPECT_FLOAT_EQ(pose.weights[0][1], s.output[2 * k + 1]);
  }
  const float mid = 0.5f * (s.input[40] + s.input[41]);
  ASSERT_TRUE(sample_animation(a, 0, mid, pose).ok());
  EXPECT_NEAR(pose.weights[0][1], 0.5f * (s.output[81] + s.output[83]), 1e-5f);
}

// The test avatar with one hand-built animation on node 0.
AvatarAsset animated(Interpolation mode, AnimationPath path, std::vector<float> output, int components) {
  AvatarAsset a = test::make_test_avatar();
  Animation anim;
  AnimationSampler s;
  s.input = {1.0f, 3.0f};
  s.output = std::move(output);
  s.interpolation = mode;
  s.components = components;
  anim.samplers.push_back(s);
  anim.channels.push_back(AnimationChannel{0, 0, path});
  anim.duration = 3.0f;
  a.animations.push_back(anim);
  return a;
}

TEST(Animation, LinearStepAndClamp) {
  const AvatarAsset a = animated(Interpolation::linear, AnimationPath::translation, {0, 0, 0, 2, 4, 6}, 3);
  ASSERT_TRUE(check_invariants(a).ok());
  AvatarPose pose = AvatarPose::rest(a);
  ASSERT_TRUE(sample_animation(a, 0, 2.5f, pose).ok());
  expect_near(pose.local[0].translation, {1.5f, 3.0f, 4.5f}, 1e-6f, "linear");
  ASSERT_TRUE(sample_animation(a, 0, -5.0f, pose).ok());
  expect_near(pose.local[0].translation, {0, 0, 0}, 0.0f, "before");
  ASSERT_TRUE(sample_animation(a, 0, 50.0f, pose).ok());
  expect_near(pose.local[0].translation, {2, 4, 6}, 0.0f, "after");

  const AvatarAsset b = animated(Interpolation::step, AnimationPath::scale, {1, 1, 1, 3, 3, 3}, 3);
  ASSERT_TRUE(sample_animation(b, 0, 2.9f, pose).ok());
  expect_near(pose.local[0].scale, {1, 1, 1}, 0.0f, "step holds");
}

TEST(Animation, CubicSplineUsesTangents) {
  // Keys (in, value, out) per key, 3 components; value 0 -> 2 over dt = 2, out-tangent 1, in-tangent 0.
  const AvatarAsset a = animated(Interpolation::cubic_spline, AnimationPath::translation,
                                 {0, 0, 0, 0, 0, 0, 1, 1, 1, 0, 0, 0, 2, 2, 2, 0, 0, 0}, 3);
  ASSERT_TRUE(check_invariants(a).ok());
  AvatarPose pose = AvatarPose::rest(a);
  ASSERT_TRUE(sample_animation(a, 0, 2.0f, pose).ok());
  // u = 0.5: h00 v0 + h10 dt b0 + h01 v1 + h11 dt a1 = 0 + 0.125 * 2 * 1 + 0.5 * 2 + 0 = 1.25
  expect_near(pose.local[0].translation, {1.25f, 1.25f, 1.25f}, 1e-6f, "cubic");
}

TEST(Animation, WeightsChannelAndBadArguments) {
  const AvatarAsset a = animated(Interpolation::linear, AnimationPath::weights, {0, 0, 0, 1, 0.5f, -1}, 3);
  ASSERT_TRUE(check_invariants(a).ok());
  AvatarPose pose = AvatarPose::rest(a);
  ASSERT_TRUE(sample_animation(a, 0, 2.0f, pose).ok());
  EXPECT_EQ(pose.weights[0], (std::vector<float>{0.5f, 0.25f, -0.5f}));
  EXPECT_FALSE(sample_animation(a, 1, 0.0f, pose).ok());
  EXPECT_FALSE(sample_animation(a, 0, std::nanf(""), pose).ok());
  AvatarPose wrong;
  EXPECT_FALSE(sample_animation(a, 0, 0.0f, wrong).ok());
}

TEST(Animation, LoadedFromGltfAndBrokenOnesDropped) {
  auto text = test::to_gltf_json(test::make_test_avatar());
  ASSERT_TRUE(text.ok());
  fixtures::json doc = fixtures::json::parse(*text);
  fixtures::Gltf g;
  g.doc = doc;
  // Re-home the data-URI buffer as buffer 0 is already embedded; add the keys as a second buffer.
  const std::vector<float> keys = {0.0f, 1.0f};
  const std::vector<float> values = {0, 0, 0, 1, 2, 3};
  std::string bin(reinterpret_cast<const char*>(keys.data()), 8);
  bin.append(reinterpret_cast<const char*>(values.data()), 24);
  const fs::path dir = fixtures::temp_dir();
  fixtures::write_file(dir / "anim.bin", bin);
  const int buf = static_cast<int>(doc["buffers"].size());
  doc["buffers"].push_back({{"uri", "anim.bin"}, {"byteLength", 32}});
  const int v0 = static_cast<int>(doc["bufferViews"].size());
  doc["bufferViews"].push_back({{"buffer", buf}, {"byteOffset", 0}, {"byteLength", 8}});
  doc["bufferViews"].push_back({{"buffer", buf}, {"byteOffset", 8}, {"byteLength", 24}});
  const int a0 = static_cast<int>(doc["accessors"].size());
  doc["accessors"].push_back({{"bufferView", v0}, {"componentType", 5126}, {"count", 2}, {"type", "SCALAR"}});
  doc["accessors"].push_back({{"bufferView", v0 + 1}, {"componentType", 5126}, {"count", 2}, {"type", "VEC3"}});
  doc["animations"] = fixtures::json::array(
      {{{"name", "good"},
        {"samplers", {{{"input", a0}, {"output", a0 + 1}, {"interpolation", "STEP"}}}},
        {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}}}}},
       {{"name", "bad"},  // 2 keys but the output has 2 values of 1 component for a 3-target weights channel
        {"samplers", {{{"input", a0}, {"output", a0}}}},
        {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}}}}}});
  fixtures::write_file(dir / "anim.gltf", doc.dump());
  auto r = load_gltf(dir / "anim.gltf");
  ASSERT_TRUE(r.ok()) << r.error().describe();
  const AvatarAsset& a = **r;
  ASSERT_EQ(a.animations.size(), 1u);
  EXPECT_EQ(a.animations[0].name, "good");
  EXPECT_EQ(a.animations[0].samplers[0].interpolation, Interpolation::step);
  bool warned = false;
  for (const auto& w : a.warnings) warned = warned || w.find("animations[1]") != std::string::npos;
  EXPECT_TRUE(warned);
  AvatarPose pose = AvatarPose::rest(a);
  ASSERT_TRUE(sample_animation(a, 0, 1.0f, pose).ok());
  expect_near(pose.local[0].translation, {1, 2, 3}, 0.0f, "loaded step");
}

}  // namespace
}  // namespace persona
