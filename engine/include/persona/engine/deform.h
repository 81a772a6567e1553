#pragma once
// The variable state of one avatar instance (morph weights, node transforms) and the CPU reference
// of the deformation the GPU compute pass performs. The GPU must match deform_cpu() to within 1e-5
// of the mesh size; this file defines the math:
//
//   active    = { t : |w_t| > kActiveWeightEpsilon }            (built on the CPU)
//   p_morph   = p + sum_{t in active} w_t * dp_t
//   n_morph   = n + sum_{t in active} w_t * dn_t
//   skinned:  M = sum_j weight_j * joint_matrix[joint_j]         (joint_matrix = world(joint) * IBM)
//             p' = M * p_morph ;  n' = normalize(mat3(M) * n_morph)   (space: world; model = identity)
//   else:     p' = p_morph     ;  n' = normalize(n_morph)             (space: mesh-local; model = node world)
#include <limits>
#include <vector>

#include "persona/engine/avatar_asset.h"

namespace persona {

inline constexpr float kActiveWeightEpsilon = 1e-4f;

// One drawn occurrence of a mesh: a node of the default scene that references it.
struct MeshInstance {
  int node = -1;
  int mesh = -1;
  int skin = -1;  // the node's skin, or -1
};

// Every node with a mesh reachable from the default scene's roots, in depth-first order.
std::vector<MeshInstance> mesh_instances(const AvatarAsset& asset);

struct AvatarPose {
  std::vector<std::vector<float>> weights;  // per mesh; size == mesh.target_names.size()
  std::vector<NodeTransform> local;         // per node

  // The asset's default weights and node transforms.
  static AvatarPose rest(const AvatarAsset& asset);
};

// World matrix of every node (parents before children; the asset is acyclic by validation).
std::vector<glm::mat4> world_matrices(const AvatarAsset& asset, const AvatarPose& pose);

// world(joint) * inverse_bind for each joint of `skin`.
std::vector<glm::mat4> joint_matrices(const AvatarAsset& asset, const std::vector<glm::mat4>& world, int skin);

// Indices of the active targets of `mesh` under `pose` (|w| > kActiveWeightEpsilon), ascending.
std::vector<int> active_targets(const AvatarPose& pose, int mesh);

struct DeformedPrimitive {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;
};

struct DeformedInstance {
  MeshInstance instance;
  glm::mat4 model{1.0f};  // maps the deformed positions to world space
  std::vector<DeformedPrimitive> primitives;
};

// The reference deformation of every mesh instance, in mesh_instances() order.
std::vector<DeformedInstance> deform_cpu(const AvatarAsset& asset, const AvatarPose& pose);

// An axis-aligned box; empty until a point is added.
struct Bounds {
  glm::vec3 min{std::numeric_limits<float>::max()};
  glm::vec3 max{-std::numeric_limits<float>::max()};
  bool empty() const { return !(min.x <= max.x); }
  void add(const glm::vec3& p) {
    min = glm::min(min, p);
    max = glm::max(max, p);
  }
};

// World-space bounds of the avatar deformed by `pose`. With `morphed_only`, only of the vertices
// that some morph target of their mesh moves: the face of a blendshape head, for framing it.
Bounds world_bounds(const AvatarAsset& asset, const AvatarPose& pose, bool morphed_only = false);

}  // namespace persona
