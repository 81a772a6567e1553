// Known answers of the CPU reference deformation (deform.h) on the analytic test avatar.
#include <gtest/gtest.h>

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "persona/engine/deform.h"
#include "support/test_avatars.h"

namespace persona {
namespace {

void expect_near(glm::vec3 a, glm::vec3 b, float tol, const std::string& what) {
  EXPECT_NEAR(a.x, b.x, tol) << what;
  EXPECT_NEAR(a.y, b.y, tol) << what;
  EXPECT_NEAR(a.z, b.z, tol) << what;
}

TEST(DeformCpu, RestPoseIsTheMesh) {
  const AvatarAsset a = test::make_test_avatar();
  const auto d = deform_cpu(a, AvatarPose::rest(a));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].instance.node, 0);
  EXPECT_EQ(d[0].model, glm::mat4(1.0f));
  EXPECT_EQ(d[0].primitives[0].positions, a.meshes[0].primitives[0].positions);
}

TEST(DeformCpu, WeightsGiveExactPositions) {
  const AvatarAsset a = test::make_test_avatar({.grid = 7});
  AvatarPose pose = AvatarPose::rest(a);
  pose.weights[0] = {0.5f, -0.25f, 1.0f};
  const auto d = deform_cpu(a, pose);
  const Primitive& p = a.meshes[0].primitives[0];
  for (std::size_t v = 0; v < p.positions.size(); ++v) {
    const glm::vec3 r = p.positions[v];
    const glm::vec3 want = r + 0.5f * glm::vec3(0, 0, r.x) - 0.25f * glm::vec3(0.5f * r.y, 0, 0) +
                           (r.y > 0 ? glm::vec3(0, 0.25f, 0) : glm::vec3(0));
    expect_near(d[0].primitives[0].positions[v], want, 1e-6f, "vertex " + std::to_string(v));
    // Only target 0 has normal deltas: n = normalize((0,0,1) + 0.5 * (-1/sqrt2, 0, 1/sqrt2 - 1)).
    const float s = 1.0f / std::sqrt(2.0f);
    expect_near(d[0].primitives[0].normals[v], glm::normalize(glm::vec3(-0.5f * s, 0, 1 + 0.5f * (s - 1))), 1e-6f, "normal");
  }
}

TEST(DeformCpu, ActiveTargetsSkipTinyWeights) {
  const AvatarAsset a = test::make_test_avatar();
  AvatarPose pose = AvatarPose::rest(a);
  pose.weights[0] = {kActiveWeightEpsilon * 0.5f, -0.3f, 0.0f};
  EXPECT_EQ(active_targets(pose, 0), (std::vector<int>{1}));
  EXPECT_TRUE(active_targets(pose, 5).empty());
}

TEST(DeformCpu, SkinRotatesTheBoundVertices) {
  const AvatarAsset a = test::make_test_avatar({.grid = 5, .skinned = true});
  AvatarPose pose = AvatarPose::rest(a);
  // Rest: joint matrices are identity, so the mesh is unchanged.
  {
    const auto world = world_matrices(a, pose);
    for (const auto& m : joint_matrices(a, world, 0)) EXPECT_EQ(m, glm::mat4(1.0f));
  }
  // Rotate joint_tip (pivot at x = 0.5) by 90 degrees about +Z.
  pose.local[2].rotation = glm::angleAxis(glm::radians(90.0f), glm::vec3(0, 0, 1));
  const auto d = deform_cpu(a, pose);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].instance.skin, 0);
  EXPECT_EQ(d[0].model, glm::mat4(1.0f));
  const glm::mat4 tip = glm::translate(glm::mat4(1.0f), glm::vec3(0.5f, 0, 0)) *
                        glm::mat4_cast(pose.local[2].rotation) * glm::translate(glm::mat4(1.0f), glm::vec3(-0.5f, 0, 0));
  const Primitive& p = a.meshes[0].primitives[0];
  for (std::size_t v = 0; v < p.positions.size(); ++v) {
    const glm::vec3 r = p.positions[v];
    const float w1 = r.x > 0 ? 1.0f : (r.x < 0 ? 0.0f : 0.5f);
    const glm::mat4 m = (1.0f - w1) * glm::mat4(1.0f) + w1 * tip;
    expect_near(d[0].primitives[0].positions[v], glm::vec3(m * glm::vec4(r, 1)), 1e-5f, "vertex " + std::to_string(v));
    if (r.x > 0) {
      // Fully bound: rotated about (0.5, 0, 0): (x, y) -> (0.5 - y, x - 0.5).
      expect_near(d[0].primitives[0].positions[v], glm::vec3(0.5f - r.y, r.x - 0.5f, 0), 1e-5f, "rotated");
    }
    expect_near(d[0].primitives[0].normals[v], glm::vec3(0, 0, 1), 1e-5f, "normal");
  }
}

TEST(DeformCpu, MorphThenSkin) {
  const AvatarAsset a = test::make_test_avatar({.grid = 3, .skinned = true});
  AvatarPose pose = AvatarPose::rest(a);
  pose.weights[0] = {1.0f, 0.0f, 0.0f};
  pose.local[1].translation = glm::vec3(0, 0, 2);  // moves the whole skeleton up by 2 in z
  const auto d = deform_cpu(a, pose);
  const Primitive& p = a.meshes[0].primitives[0];
  for (std::size_t v = 0; v < p.positions.size(); ++v) {
    const glm::vec3 r = p.positions[v];
    expect_near(d[0].primitives[0].positions[v], glm::vec3(r.x, r.y, r.x + 2.0f), 1e-6f, "vertex " + std::to_string(v));
  }
}

TEST(DeformCpu, UnskinnedUsesTheNodeWorldAsModel) {
  AvatarAsset a = test::make_test_avatar();
  a.nodes[0].transform.translation = glm::vec3(1, 2, 3);
  const auto d = deform_cpu(a, AvatarPose::rest(a));
  EXPECT_EQ(d[0].model, glm::translate(glm::mat4(1.0f), glm::vec3(1, 2, 3)));
  EXPECT_EQ(d[0].primitives[0].positions, a.meshes[0].primitives[0].positions);  // mesh-local
}

TEST(DeformCpu, WorldMatricesComposeParentsFirst) {
  AvatarAsset a = test::make_test_avatar({.skinned = true});
  a.nodes[1].transform.scale = glm::vec3(2.0f);
  const auto w = world_matrices(a, AvatarPose::rest(a));
  // tip world = root (scale 2) * translate(0.5, 0, 0): origin maps to (1, 0, 0).
  expect_near(glm::vec3(w[2] * glm::vec4(0, 0, 0, 1)), glm::vec3(1, 0, 0), 1e-6f, "tip origin");
}

TEST(WorldBounds, WholeAvatarAndTheMorphedPart) {
  AvatarAsset a = test::make_test_avatar();  // 5x5 grid over [-1, 1]^2 at z = 0
  const Bounds all = world_bounds(a, AvatarPose::rest(a));
  expect_near(all.min, glm::vec3(-1, -1, 0), 1e-6f, "min");
  expect_near(all.max, glm::vec3(1, 1, 0), 1e-6f, "max");
  // Keep only eyeBlinkRight, which moves the rows with y > 0 (0.5 and 1).
  for (int t : {0, 1})
    for (auto& d : a.meshes[0].primitives[0].targets[static_cast<std::size_t>(t)].positions) d = glm::vec3(0);
  const Bounds face = world_bounds(a, AvatarPose::rest(a), true);
  expect_near(face.min, glm::vec3(-1, 0.5f, 0), 1e-6f, "morphed min");
  expect_near(face.max, glm::vec3(1, 1, 0), 1e-6f, "morphed max");
  // No target moves anything: empty.
  for (auto& d : a.meshes[0].primitives[0].targets[2].positions) d = glm::vec3(0);
  EXPECT_TRUE(world_bounds(a, AvatarPose::rest(a), true).empty());
}

TEST(NodeTransform, LocalMatrixIsTRS) {
  NodeTransform t;
  t.translation = glm::vec3(1, 2, 3);
  t.rotation = glm::angleAxis(glm::radians(90.0f), glm::vec3(0, 1, 0));
  t.scale = glm::vec3(2, 3, 4);
  const glm::mat4 want = glm::translate(glm::mat4(1.0f), t.translation) * glm::mat4_cast(t.rotation) *
                         glm::scale(glm::mat4(1.0f), t.scale);
  const glm::mat4 got = t.local_matrix();
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(got[c][r], want[c][r], 1e-6f);
  }
  t.matrix = glm::mat4(5.0f);
  EXPECT_EQ(t.local_matrix(), glm::mat4(5.0f));
}

}  // namespace
}  // namespace persona
