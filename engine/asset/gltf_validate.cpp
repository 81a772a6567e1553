// check_invariants(): what avatar_asset.h promises about a loaded asset, checked in one place.
#include <cmath>
#include <algorithm>
#include <string>

#include "persona/engine/gltf_loader.h"

namespace persona {
namespace {

bool finite(float v) { return std::isfinite(v); }
template <int N, class T, glm::qualifier Q>
bool finite(const glm::vec<N, T, Q>& v) {
  for (int i = 0; i < N; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}
bool finite(const glm::mat4& m) { return finite(m[0]) && finite(m[1]) && finite(m[2]) && finite(m[3]); }
bool finite(const glm::quat& q) { return finite(glm::vec4(q.x, q.y, q.z, q.w)); }

template <class T>
bool all_finite(const std::vector<T>& v) {
  for (const auto& x : v) {
    if (!finite(x)) return false;
  }
  return true;
}

bool in_range(int i, std::size_t n) { return i >= 0 && static_cast<std::size_t>(i) < n; }

class Checker {
 public:
  explicit Checker(const AvatarAsset& a) : a_(a) {}

  void require(bool ok, const std::string& where, const std::string& what) {
    if (!ok) fail(ErrorCode::invalid_data, what, a_.source + ": " + where);
  }

  void nodes() {
    const std::size_t n = a_.nodes.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Node& node = a_.nodes[i];
      const std::string w = "nodes[" + std::to_string(i) + "]";
      require(node.parent == -1 || in_range(node.parent, n), w, "parent out of range");
      for (int c : node.children) {
        require(in_range(c, n), w, "child " + std::to_string(c) + " out of range");
        require(a_.nodes[static_cast<std::size_t>(c)].parent == static_cast<int>(i), w,
                "child " + std::to_string(c) + " does not name this node as its parent");
      }
      if (node.parent >= 0) {
        const auto& siblings = a_.nodes[static_cast<std::size_t>(node.parent)].children;
        require(std::count(siblings.begin(), siblings.end(), static_cast<int>(i)) == 1, w,
                "not listed exactly once among its parent's children");
      }
      require(node.mesh == -1 || in_range(node.mesh, a_.meshes.size()), w, "mesh out of range");
      require(node.skin == -1 || in_range(node.skin, a_.skins.size()), w, "skin out of range");
      const NodeTransform& t = node.transform;
      require(finite(t.translation) && finite(t.rotation) && finite(t.scale) && (!t.matrix || finite(*t.matrix)), w,
              "non-finite transform");
      if (node.skin >= 0 && node.mesh >= 0) {
        const std::size_t joints = a_.skins[static_cast<std::size_t>(node.skin)].joints.size();
        for (const auto& prim : a_.meshes[static_cast<std::size_t>(node.mesh)].primitives) {
          require(!prim.joints.empty(), w, "skinned node's mesh has a primitive without JOINTS_0");
          for (const auto& j : prim.joints) {
            require(j.x < joints && j.y < joints && j.z < joints && j.w < joints, w, "joint index out of the skin's range");
          }
        }
      }
    }
    // Acyclic: walk each parent chain once (state 1: on the current chain, 2: reaches a root).
    std::vector<char> state(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
      std::vector<std::size_t> chain;
      int p = static_cast<int>(i);
      while (p >= 0 && state[static_cast<std::size_t>(p)] == 0) {
        state[static_cast<std::size_t>(p)] = 1;
        chain.push_back(static_cast<std::size_t>(p));
        p = a_.nodes[static_cast<std::size_t>(p)].parent;
      }
      require(p < 0 || state[static_cast<std::size_t>(p)] == 2, "nodes[" + std::to_string(i) + "]",
              "node cycle through its parents");
      for (std::size_t c : chain) state[c] = 2;
    }
    for (std::size_t r = 0; r < a_.scene_roots.size(); ++r) {
      const int root = a_.scene_roots[r];
      const std::string w = "scene_roots[" + std::to_string(r) + "]";
      require(in_range(root, n), w, "out of range");
      require(a_.nodes[static_cast<std::size_t>(root)].parent == -1, w, "not a root node");
      for (std::size_t q = 0; q < r; ++q) require(a_.scene_roots[q] != root, w, "listed twice");
    }
  }

  void meshes() {
    for (std::size_t m = 0; m < a_.meshes.size(); ++m) {
      const Mesh& mesh = a_.meshes[m];
      const std::string wm = "meshes[" + std::to_string(m) + "]";
      const std::size_t nt = mesh.target_names.size();
      require(mesh.default_weights.size() == nt, wm, "default_weights size != target count");
      require(all_finite(mesh.default_weights), wm, "non-finite default weight");
      for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
        const Primitive& prim = mesh.primitives[p];
        const std::string w = wm + ".primitives[" + std::to_string(p) + "]";
        const std::size_t nv = prim.positions.size();
        require(nv > 0, w, "no vertices");
        require(prim.normals.size() == nv, w, "normals size != vertex count");
        require(prim.uv0.empty() || prim.uv0.size() == nv, w, "uv0 size != vertex count");
        require(prim.tangents.empty() || prim.tangents.size() == nv, w, "tangents size != vertex count");
        require(prim.joints.size() == prim.weights.size() && (prim.joints.empty() || prim.joints.size() == nv), w,
                "joints/weights sizes != vertex count");
        require(all_finite(prim.positions) && all_finite(prim.normals) && all_finite(prim.uv0) &&
                    all_finite(prim.tangents) && all_finite(prim.weights),
                w, "non-finite vertex data");
        for (const auto& wt : prim.weights) {
          const float sum = wt.x + wt.y + wt.z + wt.w;
          require(wt.x >= 0 && wt.y >= 0 && wt.z >= 0 && wt.w >= 0 && std::fabs(sum - 1.0f) < 1e-3f, w,
                  "a skin weight row is negative or does not sum to 1");
        }
        require(prim.indices.size() % 3 == 0, w, "index count not a multiple of 3");
        for (std::uint32_t i : prim.indices) require(i < nv, w, "index " + std::to_string(i) + " out of range");
        require(prim.material == -1 || in_range(prim.material, a_.materials.size()), w, "material out of range");
        require(prim.targets.size() == nt, w, "target count != mesh target_names count");
        for (std::size_t t = 0; t < prim.targets.size(); ++t) {
          const MorphTargetDeltas& d = prim.targets[t];
          const std::string wt = w + ".targets[" + std::to_string(t) + "]";
          require(d.positions.size() == nv, wt, "positions size != vertex count");
          require(d.normals.empty() || d.normals.size() == nv, wt, "normals size != vertex count");
          require(all_finite(d.positions) && all_finite(d.normals), wt, "non-finite delta");
        }
      }
    }
  }

  void skins() {
    for (std::size_t s = 0; s < a_.skins.size(); ++s) {
      const Skin& skin = a_.skins[s];
      const std::string w = "skins[" + std::to_string(s) + "]";
      for (int j : skin.joints) require(in_range(j, a_.nodes.size()), w, "joint node out of range");
      require(skin.inverse_bind.size() == skin.joints.size(), w, "inverse_bind size != joint count");
      require(all_finite(skin.inverse_bind), w, "non-finite inverse bind matrix");
      require(skin.skeleton == -1 || in_range(skin.skeleton, a_.nodes.size()), w, "skeleton out of range");
    }
  }

  void materials() {
    for (std::size_t m = 0; m < a_.materials.size(); ++m) {
      const Material& mat = a_.materials[m];
      const std::string w = "materials[" + std::to_string(m) + "]";
      for (const TextureRef* t : {&mat.base_color_texture, &mat.metallic_roughness_texture, &mat.normal_texture}) {
        require(t->image == -1 || in_range(t->image, a_.images.size()), w, "texture image out of range");
        require(finite(t->scale), w, "non-finite texture scale");
      }
      require(finite(mat.base_color) && finite(mat.metallic) && finite(mat.roughness) && finite(mat.emissive) &&
                  finite(mat.alpha_cutoff),
              w, "non-finite factor");
    }
    for (std::size_t i = 0; i < a_.images.size(); ++i) {
      const Image& img = a_.images[i];
      require(img.width > 0 && img.height > 0 &&
                  img.rgba8.size() == static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height) * 4,
              "images[" + std::to_string(i) + "]", "pixel data size != width * height * 4");
    }
  }

  void animations() {
    for (std::size_t a = 0; a < a_.animations.size(); ++a) {
      const Animation& anim = a_.animations[a];
      const std::string wa = "animations[" + std::to_string(a) + "]";
      for (std::size_t s = 0; s < anim.samplers.size(); ++s) {
        const AnimationSampler& smp = anim.samplers[s];
        const std::string w = wa + ".samplers[" + std::to_string(s) + "]";
        require(!smp.input.empty() && all_finite(smp.input) && all_finite(smp.output), w, "empty or non-finite keys");
        for (std::size_t k = 1; k < smp.input.size(); ++k) require(smp.input[k] >= smp.input[k - 1], w, "key times decrease");
        const std::size_t per_key = (smp.interpolation == Interpolation::cubic_spline ? 3u : 1u) *
                                    static_cast<std::size_t>(smp.components);
        require(smp.components > 0 && smp.output.size() == smp.input.size() * per_key, w, "output size != keys * components");
      }
      for (std::size_t c = 0; c < anim.channels.size(); ++c) {
        const AnimationChannel& ch = anim.channels[c];
        const std::string w = wa + ".channels[" + std::to_string(c) + "]";
        require(in_range(ch.sampler, anim.samplers.size()) && in_range(ch.node, a_.nodes.size()), w,
                "sampler or node out of range");
        const int comps = anim.samplers[static_cast<std::size_t>(ch.sampler)].components;
        int want = ch.path == AnimationPath::rotation ? 4 : 3;
        if (ch.path == AnimationPath::weights) {
          const int mesh = a_.nodes[static_cast<std::size_t>(ch.node)].mesh;
          require(mesh >= 0, w, "weights channel on a node without a mesh");
          want = static_cast<int>(a_.meshes[static_cast<std::size_t>(mesh)].target_names.size());
        }
        require(comps == want, w, "sampler component count does not fit the path");
      }
    }
  }

 private:
  const AvatarAsset& a_;
};

}  // namespace

Result<void> check_invariants(const AvatarAsset& asset) {
  return capture([&] {
    Checker c(asset);
    c.nodes();
    c.meshes();
    c.skins();
    c.materials();
    c.animations();
  });
}

}  // namespace persona
