#pragma once
// The orbit camera that frames an avatar's bounds.
#include <glm/glm.hpp>

#include "persona/engine/engine.h"

namespace persona::gpu {

inline constexpr float kFovYDeg = 30.0f;

Camera orbit_camera(const glm::vec3& bounds_min, const glm::vec3& bounds_max, float yaw_deg, float pitch_deg,
                    float aspect);

}  // namespace persona::gpu
