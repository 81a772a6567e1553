#include <algorithm>
#include <cmath>
#include <string>

#include "persona/core/blendshapes.h"
#include "persona/engine/gltf_loader.h"
#include "test_avatars.h"

namespace persona::test {

AvatarAsset make_benchmark_avatar(std::size_t vertices, std::size_t targets) {
  // (rings + 1) * (2 rings + 1) ~= vertices; seam and pole vertices are duplicated as in a UV sphere.
  std::size_t rings = 2;
  while ((rings + 2) * (2 * (rings + 1) + 1) <= vertices) ++rings;
  const std::size_t segs = 2 * rings;
  const float pi = 3.14159265358979f;

  Primitive prim;
  for (std::size_t r = 0; r <= rings; ++r) {
    const float theta = pi * static_cast<float>(r) / static_cast<float>(rings);
    for (std::size_t s = 0; s <= segs; ++s) {
      const float phi = 2.0f * pi * static_cast<float>(s) / static_cast<float>(segs);
      const glm::vec3 n(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
      prim.positions.push_back(n);
      prim.normals.push_back(n);
      prim.uv0.emplace_back(static_cast<float>(s) / static_cast<float>(segs),
                            static_cast<float>(r) / static_cast<float>(rings));
    }
  }
  const auto at = [segs](std::size_t r, std::size_t s) { return static_cast<std::uint32_t>(r * (segs + 1) + s); };
  for (std::size_t r = 0; r < rings; ++r) {
    for (std::size_t s = 0; s < segs; ++s) {
      // Counter-clockwise seen from outside.
      prim.indices.insert(prim.indices.end(), {at(r, s), at(r, s + 1), at(r + 1, s)});
      prim.indices.insert(prim.indices.end(), {at(r, s + 1), at(r + 1, s + 1), at(r + 1, s)});
    }
  }
  const std::vector<glm::vec3> base_normals = compute_normals(prim.positions, prim.indices);

  Mesh mesh;
  mesh.name = "benchmark_sphere";
  const float golden = pi * (3.0f - std::sqrt(5.0f));
  for (std::size_t t = 0; t < targets; ++t) {
    // Fibonacci-sphere centre; cap size cycles through 10..25% of the sphere's area.
    const float y = 1.0f - 2.0f * (static_cast<float>(t) + 0.5f) / static_cast<float>(targets);
    const float rad = std::sqrt(std::max(0.0f, 1.0f - y * y));
    const float ang = golden * static_cast<float>(t);
    const glm::vec3 centre(rad * std::cos(ang), y, rad * std::sin(ang));
    const float fraction = 0.1f + 0.15f * static_cast<float>(t % 7) / 6.0f;
    const float cos0 = 1.0f - 2.0f * fraction;
    const float amplitude = (t % 2 == 0 ? 1.0f : -1.0f) * (0.04f + 0.02f * static_cast<float>(t % 3));

    MorphTargetDeltas d;
    d.positions.assign(prim.positions.size(), glm::vec3(0.0f));
    std::vector<glm::vec3> moved = prim.positions;
    for (std::size_t v = 0; v < prim.positions.size(); ++v) {
      const glm::vec3 p = prim.positions[v];
      const float c = glm::dot(p, centre);
      if (c <= cos0) continue;
      const float u = (c - cos0) / (1.0f - cos0);
      const float f = u * u;  // zero value and slope at the cap's edge
      d.positions[v] = f * (amplitude * p + 0.02f * (centre - p));
      moved[v] = p + d.positions[v];
    }
    const std::vector<glm::vec3> moved_normals = compute_normals(moved, prim.indices);
    d.normals.resize(prim.positions.size());
    for (std::size_t v = 0; v < prim.positions.size(); ++v) d.normals[v] = moved_normals[v] - base_normals[v];
    prim.targets.push_back(std::move(d));

    mesh.target_names.push_back(t < kNumArkit ? std::string(arkit_names()[t]) : "target" + std::to_string(t));
    mesh.default_weights.push_back(0.0f);
  }
  prim.material = 0;
  mesh.primitives.push_back(std::move(prim));

  AvatarAsset asset;
  asset.source = "benchmark_avatar";
  asset.meshes.push_back(std::move(mesh));
  Material mat;
  mat.name = "skin";
  mat.base_color = glm::vec4(0.8f, 0.6f, 0.5f, 1.0f);
  mat.metallic = 0.0f;
  mat.roughness = 0.6f;
  asset.materials.push_back(mat);
  Node node;
  node.name = "head";
  node.mesh = 0;
  asset.nodes.push_back(node);
  asset.scene_roots = {0};
  return asset;
}

}  // namespace persona::test
