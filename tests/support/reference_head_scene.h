#pragma once
// The generated reference head (build/assets/reference_head.glb) on a Vulkan engine, loaded once per
// test process, and one render of it as the tracker tests take them: 640x480 on the grey-blue
// background, the head showing ARKit weights and turned by the orbit camera, Vulkan validation
// checked. Header-only; needs persona::engine and PERSONA_ASSETS_BUILD_DIR.
#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <string>

#include "persona/engine/engine.h"
#include "persona/engine/gltf_loader.h"
#include "persona/engine/retarget.h"

namespace persona::test {

struct ReferenceHeadScene {
  std::shared_ptr<AvatarAsset> asset;
  std::unique_ptr<Engine> engine;
  AvatarId id = 0;
  std::string error;  // why there is no scene (tests assert it is empty)
};

inline ReferenceHeadScene& reference_head_scene() {
  static ReferenceHeadScene s = [] {
    ReferenceHeadScene x;
    auto without = [&](std::string why) {
      x.error = std::move(why);
      return std::move(x);
    };
    auto a = load_gltf(std::string(PERSONA_ASSETS_BUILD_DIR) + "/reference_head.glb");
    if (!a) return without(a.error().describe());
    x.asset = *a;
    auto e = Engine::create();
    if (!e) return without("no Vulkan device: " + e.error().describe());
    x.engine = std::move(*e);
    auto id = x.engine->add_avatar(x.asset);
    if (!id) return without(id.error().describe());
    x.id = *id;
    return x;
  }();
  return s;
}

// The head at `pose` (its weights set from `weights`, ARKit names) seen from (yaw, pitch) degrees;
// failures are test failures and give an empty image.
inline RenderedImage render_reference_head(AvatarPose& pose, const std::map<std::string, float>& weights, float yaw,
                                           float pitch) {
  ReferenceHeadScene& s = reference_head_scene();
  pose = AvatarPose::rest(*s.asset);
  EXPECT_TRUE(set_weights_by_name(*s.asset, pose, weights).empty());
  EXPECT_TRUE(s.engine->set_pose(s.id, pose).ok());
  RenderView view;
  view.width = 640;
  view.height = 480;
  view.yaw_deg = yaw;
  view.pitch_deg = pitch;
  view.clear_color = {0.45f, 0.5f, 0.55f, 1.0f};
  auto image = s.engine->render_offscreen(s.id, view);
  EXPECT_TRUE(image.ok()) << image.error().describe();
  if (!image.ok()) return {};
  EXPECT_EQ(s.engine->validation_counts().total(), 0u) << "Vulkan validation messages (see the log)";
  return std::move(*image);
}

}  // namespace persona::test
