// Renders compared with PNG goldens in golden/ (tolerance in image_compare.h; re-bless with
// PERSONA_BLESS=1, see README.md). Every golden was looked at when it was blessed.
#include <filesystem>

#include <gtest/gtest.h>

#include "device_test.h"
#include "image_compare.h"
#include "persona/engine/gltf_loader.h"
#include "support/test_env.h"
#include "test_avatars.h"

namespace persona::test {
namespace {

using ImageTest = DeviceTest;

std::shared_ptr<AvatarAsset> load_model(const char* relative) {
  const auto path = std::filesystem::path(PERSONA_ASSIMP_MODELS_DIR) / relative;
  EXPECT_TRUE(installed(path, "assimp-testmodels"));
  auto a = load_gltf(path);
  EXPECT_TRUE(a.ok()) << a.error().describe();
  return a.ok() ? *a : nullptr;
}

void expect_golden(Engine& engine, AvatarId id, const RenderView& view, const std::string& name) {
  auto img = engine.render_offscreen(id, view);
  ASSERT_TRUE(img.ok()) << img.error().describe();
  const Comparison c = compare_with_golden(*img, name);
  EXPECT_TRUE(c.pass) << c.message;
  std::cerr << c.message << (c.exact ? " (exact)" : "") << "\n";
}

TEST_F(ImageTest, AnimatedMorphCubeAtSeveralWeights) {
  auto asset = load_model("glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf");
  ASSERT_TRUE(asset);
  auto id = engine->add_avatar(asset);
  ASSERT_TRUE(id.ok()) << id.error().describe();
  ASSERT_EQ(asset->meshes[0].target_names.size(), 2u);
  RenderView v;
  v.yaw_deg = 30.0f;
  v.pitch_deg = 20.0f;
  const float weights[][2] = {{0.0f, 0.0f}, {1.0f, 0.0f}, {0.0f, 1.0f}, {0.5f, 0.5f}};
  for (const auto& w : weights) {
    engine->pose(*id)->weights[0] = {w[0], w[1]};
    expect_golden(*engine, *id, v,
                  "morph_cube_" + std::to_string(int(w[0] * 10)) + "_" + std::to_string(int(w[1] * 10)));
  }
}

TEST_F(ImageTest, SimpleSkinAtTwoPoses) {
  auto asset = load_model("glTF2/simple_skin/simple_skin.gltf");
  ASSERT_TRUE(asset);
  ASSERT_FALSE(asset->animations.empty());
  auto id = engine->add_avatar(asset);
  ASSERT_TRUE(id.ok()) << id.error().describe();
  RenderView v;
  for (float t : {0.0f, 1.5f}) {
    ASSERT_TRUE(sample_animation(*asset, 0, t, *engine->pose(*id)).ok());
    expect_golden(*engine, *id, v, "simple_skin_t" + std::to_string(int(t * 10)));
  }
}

// Base-colour texture, sampler and UV orientation (the glTF logo reads the right way round).
TEST_F(ImageTest, BoxTextured) {
  auto asset = load_model("glTF2/BoxTextured-glTF/BoxTextured.gltf");
  ASSERT_TRUE(asset);
  auto id = engine->add_avatar(asset);
  ASSERT_TRUE(id.ok()) << id.error().describe();
  RenderView v;
  v.yaw_deg = 30.0f;
  v.pitch_deg = 25.0f;
  expect_golden(*engine, *id, v, "box_textured");
}

TEST_F(ImageTest, TestAvatarKnownTargets) {
  auto id = engine->add_avatar(std::make_shared<AvatarAsset>(make_test_avatar({9, false, true})));
  ASSERT_TRUE(id.ok()) << id.error().describe();
  RenderView v;
  v.yaw_deg = -25.0f;
  v.pitch_deg = 15.0f;
  expect_golden(*engine, *id, v, "test_avatar_rest");
  engine->pose(*id)->weights[0] = {0.6f, 0.4f, 1.0f};
  expect_golden(*engine, *id, v, "test_avatar_posed");
}

}  // namespace
}  // namespace persona::test
