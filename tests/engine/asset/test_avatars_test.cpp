// The generated test meshes (tests/support) are what they claim to be.
#include <gtest/gtest.h>

#include <cmath>

#include "persona/core/blendshapes.h"
#include "persona/engine/gltf_loader.h"
#include "support/test_avatars.h"

namespace persona {
namespace {

TEST(TestAvatar, GridHasAnalyticTargets) {
  const AvatarAsset a = test::make_test_avatar({.grid = 5, .skinned = true});
  ASSERT_EQ(a.meshes.size(), 1u);
  const Primitive& p = a.meshes[0].primitives[0];
  EXPECT_EQ(p.positions.size(), 25u);
  EXPECT_EQ(p.indices.size(), 4u * 4u * 6u);
  ASSERT_EQ(p.targets.size(), 3u);
  for (std::size_t v = 0; v < p.positions.size(); ++v) {
    EXPECT_EQ(p.targets[0].positions[v].z, p.positions[v].x);
    EXPECT_FLOAT_EQ(p.weights[v].x + p.weights[v].y, 1.0f);
  }
  EXPECT_EQ(a.skins.size(), 1u);
  EXPECT_EQ(a.nodes.size(), 3u);
  EXPECT_EQ(a.scene_roots, (std::vector<int>{0, 1}));
  EXPECT_TRUE(check_invariants(a).ok()) << check_invariants(a).error().describe();
}

TEST(TestAvatar, BenchmarkAvatarHasLocalArkitTargets) {
  const AvatarAsset a = test::make_benchmark_avatar(20000, 52);
  const Mesh& m = a.meshes[0];
  const Primitive& p = m.primitives[0];
  EXPECT_GT(p.positions.size(), 19000u);
  EXPECT_LE(p.positions.size(), 20000u);
  ASSERT_EQ(m.target_names.size(), 52u);
  for (std::size_t t = 0; t < 52; ++t) {
    EXPECT_EQ(m.target_names[t], arkit_names()[t]);
    std::size_t nonzero = 0;
    for (const auto& d : p.targets[t].positions) nonzero += glm::length(d) > 0.0f ? 1 : 0;
    const double frac = static_cast<double>(nonzero) / static_cast<double>(p.positions.size());
    EXPECT_GT(frac, 0.05) << m.target_names[t];
    EXPECT_LT(frac, 0.35) << m.target_names[t];
    EXPECT_EQ(p.targets[t].normals.size(), p.positions.size());
  }
  EXPECT_TRUE(check_invariants(a).ok()) << check_invariants(a).error().describe();
  // Deterministic.
  const AvatarAsset b = test::make_benchmark_avatar(20000, 52);
  EXPECT_EQ(b.meshes[0].primitives[0].targets[17].positions, p.targets[17].positions);
}

TEST(TestAvatar, WritesGlb) {
  auto glb = test::to_glb(test::make_test_avatar());
  ASSERT_TRUE(glb.ok()) << glb.error().describe();
  ASSERT_GT(glb->size(), 12u);
  EXPECT_EQ(std::string(glb->begin(), glb->begin() + 4), "glTF");
}

}  // namespace
}  // namespace persona
