#pragma once
// Avatars built in code for tests and benchmarks, with analytically known morph targets, and a
// writer that turns any AvatarAsset into glTF so the same mesh can go through the loader.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "persona/core/error.h"
#include "persona/engine/avatar_asset.h"

namespace persona::test {

struct TestAvatarOptions {
  int grid = 5;          // vertices per side (>= 2)
  bool skinned = false;  // add the 2-joint skin described below
  bool textured = true;  // a 4x4 checker base-colour texture on the material
};

// A flat grid on z = 0 over [-1, 1]^2: grid*grid vertices, one primitive, normals (0, 0, 1),
// tangents (1, 0, 0, 1), uv = ((x + 1) / 2, (1 - y) / 2), counter-clockwise seen from +Z.
// Three targets, default weights all 0, deltas at vertex (x, y):
//   0 "jawOpen":        dp = (0, 0, x)                     dn = (-1/sqrt2, 0, 1/sqrt2 - 1)
//   1 "mouthSmileLeft": dp = (0.5 y, 0, 0)                 no normal deltas
//   2 "eyeBlinkRight":  dp = (0, 0.25, 0) where y > 0, else 0   no normal deltas
// Nodes: 0 "avatar" (mesh 0, a root). Skinned: also 1 "joint_root" (root, at the origin) and its
// child 2 "joint_tip" at translation (0.5, 0, 0); skin 0 = joints [1, 2], inverse bind matrices
// identity and translate(-0.5, 0, 0); vertex weights: x < 0 -> joint 0, x > 0 -> joint 1,
// x == 0 -> 0.5 each (joints (0, 1, 0, 0), or (0, 0, 0, 0) where joint 1 has no weight). Scene roots: the nodes without parent, ascending.
AvatarAsset make_test_avatar(const TestAvatarOptions& options = {});

// The analytic deltas above (for known-answer checks).
glm::vec3 test_avatar_delta(int target, glm::vec3 rest_position);

// A deterministic UV sphere of radius 1 with about `vertices` vertices and `targets` morph targets
// named after the ARKit shapes (persona::arkit_names(); "target<i>" beyond 52). Target t is a smooth
// bump along the normal (with a small pull toward its centre) on a spherical cap around a
// Fibonacci-sphere point, covering 10-30% of the vertices; zero elsewhere. Dense position and
// normal deltas (the normal delta is the change of the recomputed vertex normal).
AvatarAsset make_benchmark_avatar(std::size_t vertices = 20000, std::size_t targets = 52);

// AvatarAsset -> glTF (one buffer, images as embedded PNG, mesh.extras.targetNames, default weights,
// skins, materials; animations are not written).
// .glb bytes, or .gltf JSON text with a data-URI buffer.
Result<std::vector<std::uint8_t>> to_glb(const AvatarAsset& asset);
Result<std::string> to_gltf_json(const AvatarAsset& asset);
// Writes .glb or .gltf (chosen by the extension) to `path`.
Result<void> write_gltf(const AvatarAsset& asset, const std::filesystem::path& path);

}  // namespace persona::test
