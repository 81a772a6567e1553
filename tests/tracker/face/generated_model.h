#pragma once
// The face model generated at build time (assets/reference_head), loaded once per test process.
#include <stdexcept>
#include <string>

#include "persona/assets/face_model.h"
#include "persona/tracker/face.h"

namespace persona::face {

// The landmark error of these tests' synthetic landmarks (face.h's unit of E_landmark): exact projections,
// or 1 px of added noise, at about 90 px between the eye corners (640x480, 55 cm): 1% of that distance.
inline constexpr double kSyntheticLandmarkError = 0.01;

inline const FaceModel& model() {
  static const FaceModel m = [] {
    auto r = load_face_model(std::string(PERSONA_ASSETS_BUILD_DIR) + "/face_model.bin");
    if (!r) throw std::runtime_error(r.error().describe());
    return std::move(r.value());
  }();
  return m;
}

}  // namespace persona::face
