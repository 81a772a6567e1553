#include "test_avatars.h"

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace persona::test {

glm::vec3 test_avatar_delta(int target, glm::vec3 p) {
  switch (target) {
    case 0: return {0.0f, 0.0f, p.x};
    case 1: return {0.5f * p.y, 0.0f, 0.0f};
    case 2: return p.y > 0.0f ? glm::vec3(0.0f, 0.25f, 0.0f) : glm::vec3(0.0f);
    default: return glm::vec3(0.0f);
  }
}

AvatarAsset make_test_avatar(const TestAvatarOptions& options) {
  const int n = options.grid < 2 ? 2 : options.grid;
  AvatarAsset asset;
  asset.source = "test_avatar";

  Primitive prim;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const float x = -1.0f + 2.0f * static_cast<float>(i) / static_cast<float>(n - 1);
      const float y = -1.0f + 2.0f * static_cast<float>(j) / static_cast<float>(n - 1);
      prim.positions.emplace_back(x, y, 0.0f);
      prim.normals.emplace_back(0.0f, 0.0f, 1.0f);
      prim.uv0.emplace_back((x + 1.0f) * 0.5f, (1.0f - y) * 0.5f);
      prim.tangents.emplace_back(1.0f, 0.0f, 0.0f, 1.0f);
    }
  }
  const auto at = [n](int i, int j) { return static_cast<std::uint32_t>(j * n + i); };
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      prim.indices.insert(prim.indices.end(), {at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      prim.indices.insert(prim.indices.end(), {at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  }
  const float r = 1.0f / std::sqrt(2.0f);
  for (int t = 0; t < 3; ++t) {
    MorphTargetDeltas d;
    for (const auto& p : prim.positions) d.positions.push_back(test_avatar_delta(t, p));
    if (t == 0) d.normals.assign(prim.positions.size(), glm::vec3(-r, 0.0f, r - 1.0f));
    prim.targets.push_back(std::move(d));
  }
  if (options.skinned) {
    for (const auto& p : prim.positions) {
      const float w1 = p.x > 0.0f ? 1.0f : (p.x < 0.0f ? 0.0f : 0.5f);
      // Zero-weight slots name joint 0, as the loader normalises them.
      prim.joints.emplace_back(0u, w1 > 0.0f ? 1u : 0u, 0u, 0u);
      prim.weights.emplace_back(1.0f - w1, w1, 0.0f, 0.0f);
    }
  }
  prim.material = 0;

  Mesh mesh;
  mesh.name = "grid";
  mesh.target_names = {"jawOpen", "mouthSmileLeft", "eyeBlinkRight"};
  mesh.default_weights = {0.0f, 0.0f, 0.0f};
  mesh.primitives.push_back(std::move(prim));
  asset.meshes.push_back(std::move(mesh));

  Material mat;
  mat.name = "skin";
  mat.base_color = glm::vec4(0.8f, 0.6f, 0.5f, 1.0f);
  mat.metallic = 0.0f;
  mat.roughness = 0.5f;
  mat.double_sided = true;
  if (options.textured) {
    Image img;
    img.name = "checker";
    img.width = 4;
    img.height = 4;
    for (int y = 0; y < 4; ++y) {
      for (int x = 0; x < 4; ++x) {
        const std::uint8_t v = ((x + y) % 2) != 0 ? 255 : 64;
        img.rgba8.insert(img.rgba8.end(), {v, v, v, 255});
      }
    }
    asset.images.push_back(std::move(img));
    mat.base_color_texture.image = 0;
  }
  asset.materials.push_back(mat);

  Node avatar;
  avatar.name = "avatar";
  avatar.mesh = 0;
  asset.nodes.push_back(avatar);
  if (options.skinned) {
    asset.nodes[0].skin = 0;
    Node root;
    root.name = "joint_root";
    root.children = {2};
    Node tip;
    tip.name = "joint_tip";
    tip.parent = 1;
    tip.transform.translation = glm::vec3(0.5f, 0.0f, 0.0f);
    asset.nodes.push_back(root);
    asset.nodes.push_back(tip);
    Skin skin;
    skin.name = "skin";
    skin.joints = {1, 2};
    skin.inverse_bind = {glm::mat4(1.0f), glm::translate(glm::mat4(1.0f), glm::vec3(-0.5f, 0.0f, 0.0f))};
    skin.skeleton = 1;
    asset.skins.push_back(skin);
  }
  for (std::size_t i = 0; i < asset.nodes.size(); ++i) {
    if (asset.nodes[i].parent < 0) asset.scene_roots.push_back(static_cast<int>(i));
  }
  return asset;
}

}  // namespace persona::test
