#include <cmath>

#include "persona/engine/gltf_loader.h"

namespace persona {

std::vector<glm::vec3> compute_normals(std::span<const glm::vec3> positions,
                                       std::span<const std::uint32_t> indices) {
  std::vector<glm::vec3> n(positions.size(), glm::vec3(0.0f));
  for (std::size_t i = 0; i + 2 < indices.size(); i += 3) {
    const std::uint32_t a = indices[i], b = indices[i + 1], c = indices[i + 2];
    if (a >= positions.size() || b >= positions.size() || c >= positions.size()) continue;
    // The cross product's length is twice the area: an area-weighted sum.
    const glm::vec3 face = glm::cross(positions[b] - positions[a], positions[c] - positions[a]);
    n[a] += face;
    n[b] += face;
    n[c] += face;
  }
  for (auto& v : n) {
    const float len = glm::length(v);
    v = len > 1e-20f && std::isfinite(len) ? v / len : glm::vec3(0.0f, 0.0f, 1.0f);
  }
  return n;
}

}  // namespace persona
