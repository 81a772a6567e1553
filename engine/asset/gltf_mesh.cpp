// Meshes: primitives (triangulated, indexed, with normals), their attributes and morph targets.
#include <cmath>
#include <string>

#include "gltf_internal.h"
#include "persona/engine/gltf_loader.h"

namespace persona::gltf {
namespace {

template <class V>
std::vector<V> to_vec(const std::vector<float>& f) {
  constexpr std::size_t n = sizeof(V) / sizeof(float);
  std::vector<V> out(f.size() / n);
  for (std::size_t i = 0; i < out.size(); ++i) {
    for (std::size_t c = 0; c < n; ++c) out[i][static_cast<int>(c)] = f[i * n + c];
  }
  return out;
}

// The attribute's accessor after checking its count equals the primitive's vertex count.
int checked_attribute(const Context& ctx, const tinygltf::Primitive& gp, const std::string& name, std::size_t count,
                      const std::string& w) {
  const auto it = gp.attributes.find(name);
  if (it == gp.attributes.end()) return -1;
  const std::size_t n = accessor_count(ctx, it->second, w + ".attributes." + name);
  if (n != count) {
    ctx.error(w + ".attributes." + name, "accessor " + std::to_string(it->second) + " count " + std::to_string(n) +
                                             " != POSITION count " + std::to_string(count));
  }
  return it->second;
}

// Triangle list from the primitive's indices (or 0..n-1) for TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN.
std::vector<std::uint32_t> triangles(Context& ctx, const tinygltf::Primitive& gp, std::size_t nv, const std::string& w) {
  std::vector<std::uint32_t> idx;
  if (gp.indices >= 0) {
    const std::string wi = w + ".indices";
    idx = read_uints(ctx, gp.indices, TINYGLTF_TYPE_SCALAR, kU8 | kU16 | kU32, wi);
    for (std::size_t k = 0; k < idx.size(); ++k) {
      if (idx[k] >= nv) {
        ctx.error(wi, "accessor " + std::to_string(gp.indices) + " index " + std::to_string(idx[k]) + " at position " +
                          std::to_string(k) + " >= vertex count " + std::to_string(nv));
      }
    }
  } else {
    idx.resize(nv);
    for (std::size_t k = 0; k < nv; ++k) idx[k] = static_cast<std::uint32_t>(k);
  }
  std::vector<std::uint32_t> tri;
  if (gp.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (std::size_t k = 0; k + 2 < idx.size(); ++k) {
      // Every second triangle swaps its first two corners to keep the winding.
      if (k % 2 == 0) tri.insert(tri.end(), {idx[k], idx[k + 1], idx[k + 2]});
      else tri.insert(tri.end(), {idx[k + 1], idx[k], idx[k + 2]});
    }
  } else if (gp.mode == TINYGLTF_MODE_TRIANGLE_FAN) {
    for (std::size_t k = 1; k + 1 < idx.size(); ++k) tri.insert(tri.end(), {idx[0], idx[k], idx[k + 1]});
  } else {
    if (idx.size() % 3 != 0) {
      ctx.warn(w, std::to_string(idx.size()) + " indices is not a multiple of 3; the last " +
                      std::to_string(idx.size() % 3) + " dropped");
      idx.resize(idx.size() - idx.size() % 3);
    }
    tri = std::move(idx);
  }
  return tri;
}

void read_normals(Context& ctx, int acc, Primitive& prim, const std::string& w) {
  prim.normals = to_vec<glm::vec3>(read_floats(ctx, acc, TINYGLTF_TYPE_VEC3, kFloat, w + ".attributes.NORMAL"));
  // Documented repair: zero-length normals get the generated normal; others are renormalized.
  std::vector<glm::vec3> generated;
  std::size_t repaired = 0;
  for (std::size_t v = 0; v < prim.normals.size(); ++v) {
    const float len = glm::length(prim.normals[v]);
    if (len > 1e-12f && std::isfinite(len)) {
      prim.normals[v] /= len;
      continue;
    }
    if (generated.empty()) generated = compute_normals(prim.positions, prim.indices);
    prim.normals[v] = generated[v];
    ++repaired;
  }
  if (repaired > 0) {
    ctx.warn(w + ".attributes.NORMAL", std::to_string(repaired) + " zero-length normals replaced by generated ones");
  }
}

void read_skin_attributes(Context& ctx, const tinygltf::Primitive& gp, Primitive& prim, std::size_t nv, const std::string& w) {
  const int ja = checked_attribute(ctx, gp, "JOINTS_0", nv, w);
  const int wa = checked_attribute(ctx, gp, "WEIGHTS_0", nv, w);
  if ((ja >= 0) != (wa >= 0)) {
    ctx.warn(w, "has only one of JOINTS_0 and WEIGHTS_0; drawn unskinned");
    return;
  }
  if (ja < 0) return;
  const auto j = read_uints(ctx, ja, TINYGLTF_TYPE_VEC4, kU8 | kU16, w + ".attributes.JOINTS_0");
  prim.weights = to_vec<glm::vec4>(read_floats(ctx, wa, TINYGLTF_TYPE_VEC4, kFloat | kU8 | kU16, w + ".attributes.WEIGHTS_0"));
  prim.joints.resize(nv);
  std::size_t repaired = 0;
  for (std::size_t v = 0; v < nv; ++v) {
    glm::vec4& wt = prim.weights[v];
    float sum = 0.0f;
    bool bad = false;
    for (int k = 0; k < 4; ++k) {
      if (wt[k] < 0.0f) {
        wt[k] = 0.0f;
        bad = true;
      }
      sum += wt[k];
      // A zero-weight slot may hold any index; make it 0 so no reader indexes past the skin.
      prim.joints[v][k] = wt[k] > 0.0f ? j[v * 4 + static_cast<std::size_t>(k)] : 0u;
    }
    if (sum <= 1e-8f) {
      wt = glm::vec4(1.0f, 0.0f, 0.0f, 0.0f);
      prim.joints[v] = glm::uvec4(j[v * 4], 0u, 0u, 0u);
      bad = true;
    } else {
      if (std::fabs(sum - 1.0f) > 1e-2f) bad = true;
      wt /= sum;
    }
    repaired += bad ? 1 : 0;
  }
  if (repaired > 0) {
    ctx.warn(w + ".attributes.WEIGHTS_0", std::to_string(repaired) +
                                              " weight rows negative, all zero or far from summing to 1; renormalized");
  }
}

void read_targets(Context& ctx, const tinygltf::Primitive& gp, Primitive& prim, const Mesh& mesh, const std::string& w) {
  const std::size_t nv = prim.positions.size();
  for (std::size_t t = 0; t < gp.targets.size(); ++t) {
    const std::string wt = w + ".targets[" + std::to_string(t) + "]";
    const std::string label = t < mesh.target_names.size() ? " (target '" + mesh.target_names[t] + "')" : "";
    MorphTargetDeltas d;
    for (const auto& [attr, acc] : gp.targets[t]) {
      if (attr != "POSITION" && attr != "NORMAL") continue;  // TANGENT deltas are not used
      const std::string wa = wt + "." + attr;
      const std::size_t n = accessor_count(ctx, acc, wa);
      if (n != nv) {
        ctx.error(wa, "accessor " + std::to_string(acc) + " count " + std::to_string(n) + " != POSITION count " +
                          std::to_string(nv) + label);
      }
      auto v = to_vec<glm::vec3>(read_floats(ctx, acc, TINYGLTF_TYPE_VEC3, kFloat | kI8 | kI16, wa));
      (attr == "POSITION" ? d.positions : d.normals) = std::move(v);
    }
    if (d.positions.empty()) d.positions.assign(nv, glm::vec3(0.0f));
    prim.targets.push_back(std::move(d));
  }
}

std::optional<Primitive> read_primitive(Context& ctx, const tinygltf::Primitive& gp, const Mesh& mesh, const std::string& w) {
  if (gp.mode != TINYGLTF_MODE_TRIANGLES && gp.mode != TINYGLTF_MODE_TRIANGLE_STRIP && gp.mode != TINYGLTF_MODE_TRIANGLE_FAN) {
    ctx.warn(w, "mode " + std::to_string(gp.mode) + " (points or lines) is not drawn; primitive skipped");
    return std::nullopt;
  }
  const auto pos = gp.attributes.find("POSITION");
  if (pos == gp.attributes.end()) {
    ctx.warn(w, "has no POSITION; primitive skipped");
    return std::nullopt;
  }
  Primitive prim;
  prim.positions = to_vec<glm::vec3>(read_floats(ctx, pos->second, TINYGLTF_TYPE_VEC3, kFloat, w + ".attributes.POSITION"));
  const std::size_t nv = prim.positions.size();
  // Every attribute of a primitive has the same count, including the ones persona ignores.
  for (const auto& [name, acc] : gp.attributes) checked_attribute(ctx, gp, name, nv, w);

  prim.indices = triangles(ctx, gp, nv, w);
  if (prim.indices.empty()) {
    ctx.warn(w, "has no complete triangle; primitive skipped");
    return std::nullopt;
  }
  if (const int a = checked_attribute(ctx, gp, "NORMAL", nv, w); a >= 0) {
    read_normals(ctx, a, prim, w);
  } else {
    prim.normals = compute_normals(prim.positions, prim.indices);
  }
  if (const int a = checked_attribute(ctx, gp, "TEXCOORD_0", nv, w); a >= 0) {
    prim.uv0 = to_vec<glm::vec2>(read_floats(ctx, a, TINYGLTF_TYPE_VEC2, kFloat | kU8 | kU16, w + ".attributes.TEXCOORD_0"));
  }
  if (const int a = checked_attribute(ctx, gp, "TANGENT", nv, w); a >= 0) {
    prim.tangents = to_vec<glm::vec4>(read_floats(ctx, a, TINYGLTF_TYPE_VEC4, kFloat | kI8 | kI16, w + ".attributes.TANGENT"));
    for (auto& t : prim.tangents) t.w = t.w < 0.0f ? -1.0f : 1.0f;  // handedness is a sign
  }
  read_skin_attributes(ctx, gp, prim, nv, w);
  if (gp.attributes.count("JOINTS_1") != 0) ctx.warn(w, "JOINTS_1/WEIGHTS_1 ignored (at most 4 joints per vertex)");
  read_targets(ctx, gp, prim, mesh, w);

  if (gp.material >= static_cast<int>(ctx.model.materials.size()) || gp.material < -1) {
    ctx.warn(w + ".material", "material " + std::to_string(gp.material) + " out of range; default material used");
  } else {
    prim.material = gp.material;
  }
  return prim;
}

std::vector<std::string> target_names(Context& ctx, const tinygltf::Mesh& gm, std::size_t count, const std::string& w) {
  std::vector<std::string> names(count);
  std::size_t found = 0;
  if (gm.extras.IsObject() && gm.extras.Has("targetNames")) {
    const tinygltf::Value& list = gm.extras.Get("targetNames");
    if (list.IsArray()) {
      found = list.ArrayLen();
      for (std::size_t t = 0; t < count && t < list.ArrayLen(); ++t) {
        if (list.Get(static_cast<int>(t)).IsString()) names[t] = list.Get(static_cast<int>(t)).Get<std::string>();
      }
      if (found != count) {
        ctx.warn(w + ".extras.targetNames", std::to_string(found) + " names for " + std::to_string(count) + " targets");
      }
    } else {
      ctx.warn(w + ".extras.targetNames", "not an array; ignored");
    }
  }
  for (std::size_t t = 0; t < count; ++t) {
    if (names[t].empty()) names[t] = "target" + std::to_string(t);
  }
  return names;
}

}  // namespace

void load_meshes(Context& ctx) {
  const auto& m = ctx.model;
  for (std::size_t i = 0; i < m.meshes.size(); ++i) {
    const tinygltf::Mesh& gm = m.meshes[i];
    const std::string w = "meshes[" + std::to_string(i) + "]";
    Mesh mesh;
    mesh.name = gm.name;
    const std::size_t nt = gm.primitives.empty() ? 0 : gm.primitives[0].targets.size();
    for (std::size_t p = 1; p < gm.primitives.size(); ++p) {
      if (gm.primitives[p].targets.size() != nt) {
        ctx.error(w + ".primitives[" + std::to_string(p) + "]", "has " + std::to_string(gm.primitives[p].targets.size()) +
                                                                    " morph targets, primitives[0] has " + std::to_string(nt));
      }
    }
    mesh.target_names = target_names(ctx, gm, nt, w);
    mesh.default_weights.assign(nt, 0.0f);
    if (!gm.weights.empty()) {
      if (gm.weights.size() != nt) {
        ctx.warn(w + ".weights", std::to_string(gm.weights.size()) + " weights for " + std::to_string(nt) + " targets; using 0");
      } else {
        for (std::size_t t = 0; t < nt; ++t) {
          if (!std::isfinite(gm.weights[t])) ctx.error(w + ".weights", "weight " + std::to_string(t) + " is not finite");
          mesh.default_weights[t] = static_cast<float>(gm.weights[t]);
        }
      }
    }
    for (std::size_t p = 0; p < gm.primitives.size(); ++p) {
      auto prim = read_primitive(ctx, gm.primitives[p], mesh, w + ".primitives[" + std::to_string(p) + "]");
      if (prim) mesh.primitives.push_back(std::move(*prim));
    }
    if (mesh.primitives.empty()) ctx.warn(w, "has no drawable primitive");
    ctx.asset.meshes.push_back(std::move(mesh));
  }
  // node.weights overrides its mesh's default weights; poses are per mesh, so it becomes the mesh's.
  for (std::size_t n = 0; n < m.nodes.size(); ++n) {
    const tinygltf::Node& node = m.nodes[n];
    if (node.weights.empty() || node.mesh < 0 || static_cast<std::size_t>(node.mesh) >= ctx.asset.meshes.size()) continue;
    Mesh& mesh = ctx.asset.meshes[static_cast<std::size_t>(node.mesh)];
    const std::string w = "nodes[" + std::to_string(n) + "].weights";
    if (node.weights.size() != mesh.default_weights.size()) {
      ctx.warn(w, std::to_string(node.weights.size()) + " weights for " + std::to_string(mesh.default_weights.size()) +
                      " targets; ignored");
      continue;
    }
    for (std::size_t t = 0; t < node.weights.size(); ++t) {
      if (!std::isfinite(node.weights[t])) ctx.error(w, "weight " + std::to_string(t) + " is not finite");
      mesh.default_weights[t] = static_cast<float>(node.weights[t]);
    }
  }
}

}  // namespace persona::gltf
