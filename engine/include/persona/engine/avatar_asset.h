#pragma once
// AvatarAsset: an avatar as the CPU holds it after loading, independent of Vulkan. The glTF loader
// fills it (engine/asset), the CPU reference deformer reads it (engine/asset), and the GPU
// uploads it (engine/gpu). Everything is validated at load time: indices are in range, every
// attribute array of a primitive has the primitive's vertex count, every number is finite.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace persona {

// Local transform of a node: TRS (a glTF 'matrix' is decomposed at load time when it is TRS-like;
// otherwise kept as `matrix`).
struct NodeTransform {
  glm::vec3 translation{0.0f};
  glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};  // glm order: w, x, y, z
  glm::vec3 scale{1.0f};
  std::optional<glm::mat4> matrix;  // when set, overrides TRS
  glm::mat4 local_matrix() const;
};

struct Node {
  std::string name;
  int parent = -1;                 // -1 for roots
  std::vector<int> children;
  NodeTransform transform;
  int mesh = -1;
  int skin = -1;
};

// One morph target of a primitive: dense deltas, one per vertex (sparse accessors are expanded).
// `normals` is empty when the target has no NORMAL deltas.
struct MorphTargetDeltas {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;
};

struct Primitive {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;    // generated (flat-weighted) when the file has none
  std::vector<glm::vec2> uv0;        // empty when absent
  std::vector<glm::vec4> tangents;   // empty when absent
  std::vector<glm::uvec4> joints;    // empty when not skinned
  std::vector<glm::vec4> weights;    // empty when not skinned; rows sum to 1
  std::vector<std::uint32_t> indices;  // triangle list; generated 0..n-1 for non-indexed primitives
  int material = -1;                 // -1: the default material
  // One entry per target of the owning mesh (same order as Mesh::target_names).
  std::vector<MorphTargetDeltas> targets;
};

struct Mesh {
  std::string name;
  std::vector<Primitive> primitives;
  std::vector<std::string> target_names;  // from mesh.extras.targetNames; "target<i>" when absent
  std::vector<float> default_weights;     // size == target_names.size()
};

struct Skin {
  std::string name;
  std::vector<int> joints;                  // node indices
  std::vector<glm::mat4> inverse_bind;      // one per joint (identity when absent)
  int skeleton = -1;
};

struct TextureRef {
  int image = -1;       // index into AvatarAsset::images; -1: none
  int texcoord = 0;
  float scale = 1.0f;   // normalTexture.scale
};

enum class AlphaMode { opaque, mask, blend };

struct Material {
  std::string name;
  glm::vec4 base_color{1.0f};
  float metallic = 1.0f;
  float roughness = 1.0f;
  glm::vec3 emissive{0.0f};
  TextureRef base_color_texture;          // sRGB
  TextureRef metallic_roughness_texture;  // linear; G = roughness, B = metallic
  TextureRef normal_texture;              // linear, tangent space
  AlphaMode alpha_mode = AlphaMode::opaque;
  float alpha_cutoff = 0.5f;
  bool double_sided = false;
};

struct Image {
  std::string name;
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba8;  // width * height * 4, decoded from PNG/JPEG
};

// A glTF animation (keyframes validated at load: times finite and non-decreasing, outputs sized
// to match). Sampled by sample_animation() in gltf_loader.h.
enum class AnimationPath { translation, rotation, scale, weights };
enum class Interpolation { linear, step, cubic_spline };

struct AnimationSampler {
  std::vector<float> input;   // key times, seconds
  std::vector<float> output;  // flat: keys * (3 for cubic_spline, else 1) * components
  Interpolation interpolation = Interpolation::linear;
  int components = 0;         // 3 (T, S), 4 (R: x, y, z, w as in glTF), or the mesh's target count (W)
};

struct AnimationChannel {
  int sampler = -1;
  int node = -1;
  AnimationPath path = AnimationPath::translation;
};

struct Animation {
  std::string name;
  std::vector<AnimationSampler> samplers;
  std::vector<AnimationChannel> channels;
  float duration = 0.0f;  // the last key time over all samplers
};

struct AvatarAsset {
  std::string source;               // the file it came from (for messages)
  std::vector<Node> nodes;
  std::vector<int> scene_roots;     // nodes of the default scene
  std::vector<Mesh> meshes;
  std::vector<Skin> skins;
  std::vector<Material> materials;
  std::vector<Image> images;
  std::vector<Animation> animations;
  std::vector<std::string> warnings;  // non-fatal problems found while loading (also logged)

  std::size_t vertex_count() const;   // over all primitives of all meshes
};

}  // namespace persona
