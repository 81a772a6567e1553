// The GPU deformation pass against the CPU reference (deform_cpu): positions within 1e-5 of the
// mesh size (its bounding-box diagonal), normals within 1e-5 absolute (they are unit length).
// Weights and joint rotations are random each run; the seed is printed (PERSONA_TEST_SEED).
#include <algorithm>
#include <filesystem>
#include <limits>
#include <random>

#include <glm/gtc/quaternion.hpp>
#include <gtest/gtest.h>

#include "device_test.h"
#include "persona/engine/gltf_loader.h"
#include "support/test_env.h"
#include "test_avatars.h"

namespace persona::test {
namespace {

using DeformTest = DeviceTest;

float diagonal(const std::vector<DeformedInstance>& d) {
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (const auto& inst : d)
    for (const auto& p : inst.primitives)
      for (const auto& v : p.positions) {
        lo = glm::min(lo, v);
        hi = glm::max(hi, v);
      }
  return glm::length(hi - lo);
}

void expect_match(Engine& engine, AvatarId id, const AvatarAsset& asset, const char* what) {
  const AvatarPose& pose = *engine.pose(id);
  const auto cpu = deform_cpu(asset, pose);
  auto gpu = engine.deform_on_gpu(id);
  ASSERT_TRUE(gpu.ok()) << gpu.error().describe();
  ASSERT_EQ(gpu->size(), cpu.size());
  const float tol = 1e-5f * diagonal(cpu);
  float worst_p = 0.0f, worst_n = 0.0f;
  std::size_t checked = 0;
  for (std::size_t i = 0; i < cpu.size(); ++i) {
    EXPECT_EQ((*gpu)[i].model, cpu[i].model);
    ASSERT_EQ((*gpu)[i].primitives.size(), cpu[i].primitives.size());
    for (std::size_t p = 0; p < cpu[i].primitives.size(); ++p) {
      const auto& c = cpu[i].primitives[p];
      const auto& g = (*gpu)[i].primitives[p];
      ASSERT_EQ(g.positions.size(), c.positions.size());
      for (std::size_t v = 0; v < c.positions.size(); ++v) {
        worst_p = std::max(worst_p, glm::length(g.positions[v] - c.positions[v]));
        worst_n = std::max(worst_n, glm::length(g.normals[v] - c.normals[v]));
        ++checked;
      }
    }
  }
  std::cerr << what << ": " << checked << " vertices, largest position error " << worst_p << " (tolerance " << tol
            << "), largest normal error " << worst_n << "\n";
  EXPECT_GT(checked, 0u);
  EXPECT_LE(worst_p, tol) << what;
  EXPECT_LE(worst_n, 1e-5f) << what;
}

std::vector<int> pick(std::mt19937& rng, int n, int k) {
  std::vector<int> all(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) all[static_cast<std::size_t>(i)] = i;
  std::shuffle(all.begin(), all.end(), rng);
  all.resize(static_cast<std::size_t>(k));
  return all;
}

TEST_F(DeformTest, BenchmarkAvatarMatchesCpu) {
  auto asset = std::make_shared<AvatarAsset>(make_benchmark_avatar(20000, 52));
  auto id = engine->add_avatar(asset);
  ASSERT_TRUE(id.ok()) << id.error().describe();
  std::mt19937 rng(test_seed());
  std::uniform_real_distribution<float> w(-0.5f, 1.5f);
  for (int active : {0, 8, 52}) {
    AvatarPose& pose = *engine->pose(*id);
    std::fill(pose.weights[0].begin(), pose.weights[0].end(), 0.0f);
    for (int t : pick(rng, 52, active)) pose.weights[0][static_cast<std::size_t>(t)] = w(rng);
    pose.weights[0][0] = active ? pose.weights[0][0] : 5e-5f;  // below the active threshold: ignored by both
    expect_match(*engine, *id, *asset, ("benchmark avatar, " + std::to_string(active) + " active").c_str());
  }
}

TEST_F(DeformTest, SkinnedTestAvatarMatchesCpu) {
  auto asset = std::make_shared<AvatarAsset>(make_test_avatar({7, true, true}));
  auto id = engine->add_avatar(asset);
  ASSERT_TRUE(id.ok()) << id.error().describe();
  std::mt19937 rng(test_seed() + 1);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  AvatarPose& pose = *engine->pose(*id);
  for (float& x : pose.weights[0]) x = u(rng);
  pose.local[2].rotation = glm::angleAxis(u(rng) * 1.5f, glm::normalize(glm::vec3(u(rng), u(rng), u(rng) + 2.0f)));
  pose.local[1].translation = glm::vec3(u(rng), u(rng), u(rng)) * 0.3f;
  expect_match(*engine, *id, *asset, "skinned test avatar");
}

TEST_F(DeformTest, PosedSimpleSkinMatchesCpu) {
  const auto path = std::filesystem::path(PERSONA_ASSIMP_MODELS_DIR) / "glTF2/simple_skin/simple_skin.gltf";
  ASSERT_TRUE(installed(path, "assimp-testmodels"));
  auto asset = load_gltf(path);
  ASSERT_TRUE(asset.ok()) << asset.error().describe();
  auto id = engine->add_avatar(*asset);
  ASSERT_TRUE(id.ok()) << id.error().describe();
  std::mt19937 rng(test_seed() + 2);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  AvatarPose& pose = *engine->pose(*id);
  for (std::size_t n = 0; n < pose.local.size(); ++n)
    pose.local[n].rotation = pose.local[n].rotation * glm::angleAxis(u(rng), glm::vec3(0.0f, 0.0f, 1.0f));
  expect_match(*engine, *id, **asset, "simple_skin, random joint rotations");
  if (!(*asset)->animations.empty()) {
    ASSERT_TRUE(sample_animation(**asset, 0, 0.5f * (*asset)->animations[0].duration, *engine->pose(*id)).ok());
    expect_match(*engine, *id, **asset, "simple_skin, animation at half time");
  }
}

}  // namespace
}  // namespace persona::test
