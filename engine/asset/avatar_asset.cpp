#include "persona/engine/avatar_asset.h"

#include <glm/gtc/matrix_transform.hpp>

namespace persona {

glm::mat4 NodeTransform::local_matrix() const {
  if (matrix) return *matrix;
  // T * R * S, the glTF order.
  glm::mat4 m = glm::mat4_cast(rotation);
  m[0] *= scale.x;
  m[1] *= scale.y;
  m[2] *= scale.z;
  m[3] = glm::vec4(translation, 1.0f);
  return m;
}

std::size_t AvatarAsset::vertex_count() const {
  std::size_t n = 0;
  for (const auto& mesh : meshes) {
    for (const auto& prim : mesh.primitives) n += prim.positions.size();
  }
  return n;
}

}  // namespace persona
