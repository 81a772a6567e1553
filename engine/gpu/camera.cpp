#include "camera.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace persona {

glm::vec3 Camera::position() const { return glm::vec3(glm::inverse(view)[3]); }

glm::vec3 RenderedImage::project(const glm::vec3& world) const {
  const glm::vec4 clip = projection * view * glm::vec4(world, 1.0f);
  const glm::vec3 ndc = glm::vec3(clip) / clip.w;
  // NDC -1 is the left/top edge of the image, +1 the right/bottom edge (Vulkan's viewport rule).
  return {(ndc.x * 0.5f + 0.5f) * static_cast<float>(width), (ndc.y * 0.5f + 0.5f) * static_cast<float>(height), ndc.z};
}

namespace gpu {

Camera orbit_camera(const glm::vec3& lo, const glm::vec3& hi, float yaw_deg, float pitch_deg, float aspect) {
  const glm::vec3 centre = 0.5f * (lo + hi);
  const float radius = std::max(0.5f * glm::length(hi - lo), 1e-6f);
  const float pitch = glm::radians(std::clamp(pitch_deg, -89.0f, 89.0f));
  const float yaw = glm::radians(yaw_deg);
  const glm::vec3 dir(std::sin(yaw) * std::cos(pitch), std::sin(pitch), std::cos(yaw) * std::cos(pitch));
  const float fov_y = glm::radians(kFovYDeg);
  const float fov_x = 2.0f * std::atan(std::tan(fov_y * 0.5f) * aspect);
  // The bounding sphere fits the narrower field of view with a small margin.
  const float distance = 1.05f * radius / std::sin(0.5f * std::min(fov_x, fov_y));
  Camera c;
  c.view = glm::lookAtRH(centre + dir * distance, centre, glm::vec3(0.0f, 1.0f, 0.0f));
  const float near_plane = std::max(distance - 1.5f * radius, 0.01f * distance);
  const float far_plane = distance + 1.5f * radius;
  c.projection = glm::perspectiveRH_ZO(fov_y, aspect, near_plane, far_plane);
  c.projection[1][1] *= -1.0f;  // Vulkan: y down
  return c;
}

}  // namespace gpu
}  // namespace persona
