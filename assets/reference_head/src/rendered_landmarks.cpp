#include "persona/assets/rendered_landmarks.h"

namespace persona {

Result<std::vector<glm::vec2>> rendered_landmarks(const LandmarkAnnotation& annotation, const AvatarAsset& asset,
                                                  const AvatarPose& pose, const glm::mat4& view,
                                                  const glm::mat4& projection, int width, int height) {
  return capture([&] {
    for (const auto& inst : deform_cpu(asset, pose)) {
      if (inst.instance.mesh != annotation.mesh) continue;
      if (annotation.primitive < 0 || std::size_t(annotation.primitive) >= inst.primitives.size()) break;
      const auto& local = inst.primitives[std::size_t(annotation.primitive)].positions;
      std::vector<glm::vec3> world(local.size());
      for (std::size_t v = 0; v < local.size(); ++v) world[v] = glm::vec3(inst.model * glm::vec4(local[v], 1.0f));
      for (int v : annotation.landmarks)
        if (v < 0 || std::size_t(v) >= world.size()) fail(ErrorCode::invalid_data, "landmark vertex out of range", asset.source);
      const glm::mat4 vp = projection * view;
      auto vertices = landmarks_for_view(annotation.landmarks, annotation.contour, world, vp);
      return project_landmarks(world, std::vector<int>(vertices.begin(), vertices.end()), vp, width, height);
    }
    fail(ErrorCode::invalid_data, "the landmark annotation names a mesh or primitive the avatar does not draw", asset.source);
  });
}

}  // namespace persona
