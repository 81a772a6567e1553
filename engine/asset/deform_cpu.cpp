// The CPU reference of the GPU deformation pass; the math is specified in deform.h.
#include "persona/engine/deform.h"

#include <cmath>
#include <cstddef>

namespace persona {
namespace {

// normalize() that leaves a zero vector zero instead of producing NaN.
glm::vec3 safe_normalize(const glm::vec3& v) {
  const float len2 = glm::dot(v, v);
  return len2 > 0.0f ? v / std::sqrt(len2) : v;
}

const NodeTransform& local_of(const AvatarAsset& asset, const AvatarPose& pose, std::size_t i) {
  return i < pose.local.size() ? pose.local[i] : asset.nodes[i].transform;
}

}  // namespace

std::vector<MeshInstance> mesh_instances(const AvatarAsset& asset) {
  std::vector<MeshInstance> out;
  const std::size_t n = asset.nodes.size();
  // Depth-first, pre-order, children in order; an explicit stack so a deep chain cannot overflow.
  std::vector<int> stack(asset.scene_roots.rbegin(), asset.scene_roots.rend());
  std::size_t visits = 0;
  while (!stack.empty() && visits++ <= n) {
    const int i = stack.back();
    stack.pop_back();
    if (i < 0 || static_cast<std::size_t>(i) >= n) continue;
    const Node& node = asset.nodes[static_cast<std::size_t>(i)];
    if (node.mesh >= 0 && static_cast<std::size_t>(node.mesh) < asset.meshes.size()) {
      const bool skin_ok = node.skin >= 0 && static_cast<std::size_t>(node.skin) < asset.skins.size();
      out.push_back(MeshInstance{i, node.mesh, skin_ok ? node.skin : -1});
    }
    stack.insert(stack.end(), node.children.rbegin(), node.children.rend());
  }
  return out;
}

AvatarPose AvatarPose::rest(const AvatarAsset& asset) {
  AvatarPose pose;
  pose.weights.reserve(asset.meshes.size());
  for (const auto& mesh : asset.meshes) {
    std::vector<float> w = mesh.default_weights;
    w.resize(mesh.target_names.size(), 0.0f);
    pose.weights.push_back(std::move(w));
  }
  pose.local.reserve(asset.nodes.size());
  for (const auto& node : asset.nodes) pose.local.push_back(node.transform);
  return pose;
}

std::vector<glm::mat4> world_matrices(const AvatarAsset& asset, const AvatarPose& pose) {
  const std::size_t n = asset.nodes.size();
  std::vector<glm::mat4> world(n, glm::mat4(1.0f));
  std::vector<char> done(n, 0);
  // Roots first, then children breadth-first: every parent is computed before its children.
  std::vector<std::size_t> queue;
  queue.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (asset.nodes[i].parent < 0) queue.push_back(i);
  }
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const std::size_t i = queue[q];
    if (done[i]) continue;
    done[i] = 1;
    const int parent = asset.nodes[i].parent;
    const glm::mat4 local = local_of(asset, pose, i).local_matrix();
    world[i] = parent >= 0 ? world[static_cast<std::size_t>(parent)] * local : local;
    for (int c : asset.nodes[i].children) {
      if (c >= 0 && static_cast<std::size_t>(c) < n && !done[static_cast<std::size_t>(c)]) {
        queue.push_back(static_cast<std::size_t>(c));
      }
    }
  }
  return world;
}

std::vector<glm::mat4> joint_matrices(const AvatarAsset& asset, const std::vector<glm::mat4>& world, int skin) {
  std::vector<glm::mat4> out;
  if (skin < 0 || static_cast<std::size_t>(skin) >= asset.skins.size()) return out;
  const Skin& s = asset.skins[static_cast<std::size_t>(skin)];
  out.reserve(s.joints.size());
  for (std::size_t j = 0; j < s.joints.size(); ++j) {
    const int node = s.joints[j];
    const glm::mat4 w = node >= 0 && static_cast<std::size_t>(node) < world.size()
                            ? world[static_cast<std::size_t>(node)] : glm::mat4(1.0f);
    const glm::mat4 ibm = j < s.inverse_bind.size() ? s.inverse_bind[j] : glm::mat4(1.0f);
    out.push_back(w * ibm);
  }
  return out;
}

std::vector<int> active_targets(const AvatarPose& pose, int mesh) {
  std::vector<int> out;
  if (mesh < 0 || static_cast<std::size_t>(mesh) >= pose.weights.size()) return out;
  const auto& w = pose.weights[static_cast<std::size_t>(mesh)];
  for (std::size_t t = 0; t < w.size(); ++t) {
    if (std::fabs(w[t]) > kActiveWeightEpsilon) out.push_back(static_cast<int>(t));
  }
  return out;
}

std::vector<DeformedInstance> deform_cpu(const AvatarAsset& asset, const AvatarPose& pose) {
  const std::vector<glm::mat4> world = world_matrices(asset, pose);
  std::vector<DeformedInstance> out;
  for (const MeshInstance& inst : mesh_instances(asset)) {
    const Mesh& mesh = asset.meshes[static_cast<std::size_t>(inst.mesh)];
    const std::vector<int> active = active_targets(pose, inst.mesh);
    static const std::vector<float> kNoWeights;
    const auto& weights = static_cast<std::size_t>(inst.mesh) < pose.weights.size()
                              ? pose.weights[static_cast<std::size_t>(inst.mesh)] : kNoWeights;
    const std::vector<glm::mat4> joints = joint_matrices(asset, world, inst.skin);

    DeformedInstance d;
    d.instance = inst;
    d.model = inst.skin >= 0 ? glm::mat4(1.0f) : world[static_cast<std::size_t>(inst.node)];
    d.primitives.reserve(mesh.primitives.size());
    for (const Primitive& prim : mesh.primitives) {
      const std::size_t nv = prim.positions.size();
      DeformedPrimitive dp;
      dp.positions = prim.positions;
      dp.normals = prim.normals;
      dp.normals.resize(nv, glm::vec3(0.0f));
      for (int t : active) {
        if (static_cast<std::size_t>(t) >= prim.targets.size() || static_cast<std::size_t>(t) >= weights.size()) continue;
        const MorphTargetDeltas& target = prim.targets[static_cast<std::size_t>(t)];
        const float w = weights[static_cast<std::size_t>(t)];
        for (std::size_t v = 0; v < nv && v < target.positions.size(); ++v) dp.positions[v] += w * target.positions[v];
        for (std::size_t v = 0; v < nv && v < target.normals.size(); ++v) dp.normals[v] += w * target.normals[v];
      }
      const bool skinned = inst.skin >= 0 && prim.joints.size() == nv && prim.weights.size() == nv;
      for (std::size_t v = 0; v < nv; ++v) {
        if (skinned) {
          glm::mat4 m(0.0f);
          for (int k = 0; k < 4; ++k) {
            const std::size_t j = prim.joints[v][k];
            if (j < joints.size()) m += prim.weights[v][k] * joints[j];
          }
          dp.positions[v] = glm::vec3(m * glm::vec4(dp.positions[v], 1.0f));
          dp.normals[v] = safe_normalize(glm::mat3(m) * dp.normals[v]);
        } else {
          dp.normals[v] = safe_normalize(dp.normals[v]);
        }
      }
      d.primitives.push_back(std::move(dp));
    }
    out.push_back(std::move(d));
  }
  return out;
}

Bounds world_bounds(const AvatarAsset& asset, const AvatarPose& pose, bool morphed_only) {
  Bounds b;
  for (const DeformedInstance& d : deform_cpu(asset, pose)) {
    const Mesh& mesh = asset.meshes[static_cast<std::size_t>(d.instance.mesh)];
    for (std::size_t pi = 0; pi < d.primitives.size(); ++pi) {
      const Primitive& prim = mesh.primitives[pi];
      const auto& positions = d.primitives[pi].positions;
      for (std::size_t v = 0; v < positions.size(); ++v) {
        if (morphed_only) {
          bool moved = false;
          for (const MorphTargetDeltas& t : prim.targets) {
            if (v < t.positions.size() && glm::dot(t.positions[v], t.positions[v]) > 0.0f) {
              moved = true;
              break;
            }
          }
          if (!moved) continue;
        }
        b.add(glm::vec3(d.model * glm::vec4(positions[v], 1.0f)));
      }
    }
  }
  return b;
}

}  // namespace persona
