#pragma once
// The face model generated at build time (assets/reference_head), loaded once per test process.
#include <stdexcept>
#include <string>

#include "persona/assets/face_model.h"

namespace persona::face {

inline const FaceModel& model() {
  static const FaceModel m = [] {
    auto r = load_face_model(std::string(PERSONA_ASSETS_BUILD_DIR) + "/face_model.bin");
    if (!r) throw std::runtime_error(r.error().describe());
    return std::move(r.value());
  }();
  return m;
}

}  // namespace persona::face
