#pragma once
// The 68 landmarks of an annotated avatar (LandmarkAnnotation) as an image shows them: the avatar is
// deformed on the CPU exactly as the engine deforms it (deform_cpu), the jaw line goes through the
// contour update for this view, and the points are projected with the image's own matrices.
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "persona/assets/face_model.h"
#include "persona/engine/avatar_asset.h"
#include "persona/engine/deform.h"

namespace persona {

// Pixel positions (x right, y down, pixel centres at +0.5) in dlib order. Fails when the annotation
// does not fit the asset (no such mesh instance or primitive, an index out of range).
Result<std::vector<glm::vec2>> rendered_landmarks(const LandmarkAnnotation& annotation, const AvatarAsset& asset,
                                                  const AvatarPose& pose, const glm::mat4& view,
                                                  const glm::mat4& projection, int width, int height);

}  // namespace persona
