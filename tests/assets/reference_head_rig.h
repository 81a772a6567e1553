#pragma once
// The reference head loaded into an engine for the rendering tests of tests/assets: the asset, its
// landmark annotation and an avatar in a fresh engine. Without a Vulkan device `broken` says why
// (a broken machine, which fails every test that needs it).
#include <memory>
#include <stdexcept>
#include <string>

#include "persona/assets/face_model.h"
#include "persona/engine/engine.h"
#include "persona/engine/gltf_loader.h"

namespace persona::test {

inline const std::string kReferenceHead = std::string(PERSONA_ASSETS_BUILD_DIR) + "/reference_head.glb";

struct HeadRig {
  std::shared_ptr<AvatarAsset> asset;
  LandmarkAnnotation annotation;
  std::unique_ptr<Engine> engine;
  AvatarId id = 0;
  std::string broken;
};

inline void load_head_rig(HeadRig& x) {
  auto a = load_gltf(kReferenceHead);
  if (!a) throw std::runtime_error(a.error().describe());
  x.asset = *a;
  auto an = read_landmark_annotation(kReferenceHead);
  if (!an) throw std::runtime_error(an.error().describe());
  x.annotation = *an;
  auto e = Engine::create();
  if (!e) {
    x.broken = "no Vulkan device (mesa-vulkan-drivers installs lavapipe): " + e.error().describe();
    return;
  }
  x.engine = std::move(*e);
  auto id = x.engine->add_avatar(x.asset);
  if (!id) throw std::runtime_error(id.error().describe());
  x.id = *id;
}

}  // namespace persona::test
