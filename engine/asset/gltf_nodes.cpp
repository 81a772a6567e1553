// Nodes, the node tree (one parent per node, no cycles), the default scene, and skins.
#include <algorithm>
#include <cmath>
#include <string>

#include <glm/gtc/type_ptr.hpp>

#include "gltf_internal.h"

namespace persona::gltf {
namespace {

std::string node_name(std::size_t i) { return "nodes[" + std::to_string(i) + "]"; }

bool all_finite(const std::vector<double>& v) {
  for (double d : v) {
    if (!std::isfinite(d)) return false;
  }
  return true;
}

// A glTF matrix that is T * R * S with positive-or-mirrored orthogonal R becomes TRS; a sheared
// or projective matrix stays a matrix.
NodeTransform from_matrix(const glm::mat4& m) {
  NodeTransform t;
  const bool affine = m[0][3] == 0.0f && m[1][3] == 0.0f && m[2][3] == 0.0f && m[3][3] == 1.0f;
  glm::vec3 s(glm::length(glm::vec3(m[0])), glm::length(glm::vec3(m[1])), glm::length(glm::vec3(m[2])));
  if (!affine || s.x < 1e-8f || s.y < 1e-8f || s.z < 1e-8f) {
    t.matrix = m;
    return t;
  }
  glm::mat3 r{glm::vec3(m[0]) / s.x, glm::vec3(m[1]) / s.y, glm::vec3(m[2]) / s.z};
  if (glm::determinant(r) < 0.0f) {
    s.x = -s.x;
    r[0] = -r[0];
  }
  const glm::mat3 rtr = glm::transpose(r) * r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (std::fabs(rtr[i][j] - (i == j ? 1.0f : 0.0f)) > 1e-4f) {
        t.matrix = m;
        return t;
      }
    }
  }
  t.translation = glm::vec3(m[3]);
  t.rotation = glm::normalize(glm::quat_cast(r));
  t.scale = s;
  return t;
}

NodeTransform read_transform(Context& ctx, const tinygltf::Node& n, std::size_t i) {
  const std::string w = node_name(i);
  for (const auto* v : {&n.matrix, &n.translation, &n.rotation, &n.scale}) {
    if (!all_finite(*v)) ctx.error(w, "non-finite transform value");
  }
  if (!n.matrix.empty()) {
    if (n.matrix.size() != 16) ctx.error(w + ".matrix", "has " + std::to_string(n.matrix.size()) + " numbers, expected 16");
    glm::mat4 m;
    for (int k = 0; k < 16; ++k) glm::value_ptr(m)[k] = static_cast<float>(n.matrix[static_cast<std::size_t>(k)]);
    return from_matrix(m);
  }
  NodeTransform t;
  if (!n.translation.empty()) {
    if (n.translation.size() != 3) ctx.error(w + ".translation", "expected 3 numbers");
    t.translation = glm::vec3(n.translation[0], n.translation[1], n.translation[2]);
  }
  if (!n.rotation.empty()) {
    if (n.rotation.size() != 4) ctx.error(w + ".rotation", "expected 4 numbers");
    const glm::quat q(static_cast<float>(n.rotation[3]), static_cast<float>(n.rotation[0]),
                      static_cast<float>(n.rotation[1]), static_cast<float>(n.rotation[2]));
    const float len = glm::length(q);
    if (len < 1e-6f) {
      ctx.warn(w + ".rotation", "zero quaternion, using identity");
    } else {
      t.rotation = q / len;
    }
  }
  if (!n.scale.empty()) {
    if (n.scale.size() != 3) ctx.error(w + ".scale", "expected 3 numbers");
    t.scale = glm::vec3(n.scale[0], n.scale[1], n.scale[2]);
  }
  return t;
}

// Fails naming the first node cycle found (each node has at most one parent by now).
void check_acyclic(Context& ctx) {
  const auto& nodes = ctx.asset.nodes;
  std::vector<int> state(nodes.size(), 0);  // 0 unvisited, 1 on the current chain, 2 known to reach a root
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    std::vector<int> chain;
    int p = static_cast<int>(i);
    while (p >= 0 && state[static_cast<std::size_t>(p)] == 0) {
      state[static_cast<std::size_t>(p)] = 1;
      chain.push_back(p);
      p = nodes[static_cast<std::size_t>(p)].parent;
    }
    if (p >= 0 && state[static_cast<std::size_t>(p)] == 1) {
      // `p` is on the current chain: the chain from p on is the cycle (child -> parent order).
      // Print it parent -> child, starting at its lowest index.
      std::vector<int> cyc(std::find(chain.begin(), chain.end(), p), chain.end());
      std::reverse(cyc.begin(), cyc.end());
      std::rotate(cyc.begin(), std::min_element(cyc.begin(), cyc.end()), cyc.end());
      std::string cycle;
      for (int c : cyc) cycle += node_name(static_cast<std::size_t>(c)) + " -> ";
      cycle += node_name(static_cast<std::size_t>(cyc.front()));
      ctx.error("nodes", "node cycle (parent -> child): " + cycle);
    }
    for (int c : chain) state[static_cast<std::size_t>(c)] = 2;
  }
}

}  // namespace

void load_nodes(Context& ctx) {
  const auto& m = ctx.model;
  auto& nodes = ctx.asset.nodes;
  nodes.resize(m.nodes.size());
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    const tinygltf::Node& n = m.nodes[i];
    Node& out = nodes[i];
    const std::string w = node_name(i);
    out.name = n.name;
    out.transform = read_transform(ctx, n, i);
    if (n.mesh < -1 || n.mesh >= static_cast<int>(m.meshes.size())) ctx.error(w, "mesh " + std::to_string(n.mesh) + " out of range");
    if (n.skin < -1 || n.skin >= static_cast<int>(m.skins.size())) ctx.error(w, "skin " + std::to_string(n.skin) + " out of range");
    out.mesh = n.mesh;
    out.skin = n.skin;
  }
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    for (int c : m.nodes[i].children) {
      const std::string w = node_name(i) + ".children";
      if (c < 0 || static_cast<std::size_t>(c) >= nodes.size()) ctx.error(w, "child " + std::to_string(c) + " out of range");
      if (static_cast<std::size_t>(c) == i) ctx.error(w, "node is its own child (a node cycle)");
      Node& child = nodes[static_cast<std::size_t>(c)];
      if (child.parent >= 0) {
        ctx.error(w, node_name(static_cast<std::size_t>(c)) + " has two parents: " +
                         node_name(static_cast<std::size_t>(child.parent)) + " and " + node_name(i));
      }
      child.parent = static_cast<int>(i);
      nodes[i].children.push_back(c);
    }
  }
  check_acyclic(ctx);

  // The default scene, else scene 0, else (no scenes) every root node.
  int scene = m.defaultScene;
  if (scene >= static_cast<int>(m.scenes.size())) {
    ctx.warn("scene", "default scene " + std::to_string(scene) + " out of range (" + std::to_string(m.scenes.size()) +
                          " scenes); ignored");
    scene = -1;
  }
  if (scene < 0 && !m.scenes.empty()) scene = 0;
  if (scene < 0) {
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      if (nodes[i].parent < 0) ctx.asset.scene_roots.push_back(static_cast<int>(i));
    }
    return;
  }
  const std::string w = "scenes[" + std::to_string(scene) + "].nodes";
  for (int r : m.scenes[static_cast<std::size_t>(scene)].nodes) {
    if (r < 0 || static_cast<std::size_t>(r) >= nodes.size()) ctx.error(w, "node " + std::to_string(r) + " out of range");
    if (nodes[static_cast<std::size_t>(r)].parent >= 0) {
      ctx.warn(w, node_name(static_cast<std::size_t>(r)) + " is not a root node; ignored as a scene root");
      continue;
    }
    if (std::find(ctx.asset.scene_roots.begin(), ctx.asset.scene_roots.end(), r) != ctx.asset.scene_roots.end()) {
      ctx.warn(w, node_name(static_cast<std::size_t>(r)) + " listed twice");
      continue;
    }
    ctx.asset.scene_roots.push_back(r);
  }
}

void load_skins(Context& ctx) {
  const auto& m = ctx.model;
  auto& asset = ctx.asset;
  for (std::size_t s = 0; s < m.skins.size(); ++s) {
    const tinygltf::Skin& gs = m.skins[s];
    const std::string w = "skins[" + std::to_string(s) + "]";
    Skin skin;
    skin.name = gs.name;
    for (int j : gs.joints) {
      if (j < 0 || static_cast<std::size_t>(j) >= asset.nodes.size()) ctx.error(w + ".joints", "node " + std::to_string(j) + " out of range");
      skin.joints.push_back(j);
    }
    if (gs.skeleton >= static_cast<int>(asset.nodes.size())) {
      ctx.warn(w + ".skeleton", "node " + std::to_string(gs.skeleton) + " out of range; ignored");
    } else {
      skin.skeleton = gs.skeleton;
    }
    if (gs.inverseBindMatrices >= 0) {
      const std::string wi = w + ".inverseBindMatrices";
      const std::size_t n = accessor_count(ctx, gs.inverseBindMatrices, wi);
      if (n < skin.joints.size()) {
        ctx.error(wi, "accessor " + std::to_string(gs.inverseBindMatrices) + " count " + std::to_string(n) + " < joint count " +
                          std::to_string(skin.joints.size()));
      }
      const std::vector<float> f = read_floats(ctx, gs.inverseBindMatrices, TINYGLTF_TYPE_MAT4, kFloat, wi);
      for (std::size_t j = 0; j < skin.joints.size(); ++j) {
        glm::mat4 ibm;
        std::copy(f.begin() + static_cast<std::ptrdiff_t>(16 * j), f.begin() + static_cast<std::ptrdiff_t>(16 * j + 16), glm::value_ptr(ibm));
        skin.inverse_bind.push_back(ibm);
      }
    } else {
      skin.inverse_bind.assign(skin.joints.size(), glm::mat4(1.0f));
    }
    asset.skins.push_back(std::move(skin));
  }

  // A skinned node's mesh must be skinned throughout, with joint indices inside the skin.
  for (std::size_t i = 0; i < asset.nodes.size(); ++i) {
    Node& node = asset.nodes[i];
    if (node.skin < 0 || node.mesh < 0) continue;
    const std::string w = node_name(i);
    const Mesh& mesh = asset.meshes[static_cast<std::size_t>(node.mesh)];
    const std::size_t nj = asset.skins[static_cast<std::size_t>(node.skin)].joints.size();
    bool all_skinned = !mesh.primitives.empty();
    for (const auto& prim : mesh.primitives) all_skinned = all_skinned && !prim.joints.empty();
    if (!all_skinned) {
      ctx.warn(w, "has skin " + std::to_string(node.skin) + " but mesh " + std::to_string(node.mesh) +
                      " has a primitive without JOINTS_0/WEIGHTS_0; drawn unskinned");
      node.skin = -1;
      continue;
    }
    for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
      const auto& joints = mesh.primitives[p].joints;
      for (std::size_t v = 0; v < joints.size(); ++v) {
        for (int k = 0; k < 4; ++k) {
          if (joints[v][k] >= nj) {
            ctx.error(w, "meshes[" + std::to_string(node.mesh) + "].primitives[" + std::to_string(p) + "] vertex " +
                             std::to_string(v) + " uses joint " + std::to_string(joints[v][k]) + " but skins[" +
                             std::to_string(node.skin) + "] has " + std::to_string(nj) + " joints");
          }
        }
      }
    }
  }
}

}  // namespace persona::gltf
