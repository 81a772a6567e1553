#pragma once
// glTF 2.0 (.gltf, .glb) -> AvatarAsset. Every accessor read is bounds-checked and every number is
// checked to be finite; malformed input gives an Error naming the file and the object, e.g.
//   "Box.gltf: meshes[0].primitives[1].attributes.NORMAL: accessor 3 count 24 != POSITION count 36".
// Non-fatal problems (a missing texture, a skipped line primitive) become AvatarAsset::warnings.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "persona/core/error.h"
#include "persona/engine/avatar_asset.h"
#include "persona/engine/deform.h"

namespace persona {

// Loads a .gltf (external or data-URI buffers and images, relative to its folder) or a .glb.
Result<std::shared_ptr<AvatarAsset>> load_gltf(const std::filesystem::path& path);

// Loads from memory: `bytes` is a .glb (starts with "glTF") or .gltf JSON text. External files are
// resolved against `base_dir`; `source_name` names the input in messages.
Result<std::shared_ptr<AvatarAsset>> load_gltf_memory(std::span<const std::uint8_t> bytes,
                                                      const std::filesystem::path& base_dir,
                                                      const std::string& source_name);

// Checks the invariants avatar_asset.h promises (indices in range, attribute sizes, finite numbers,
// an acyclic single-parent node tree, valid references). The loader's output always passes;
// code that builds an AvatarAsset by hand can use it too.
Result<void> check_invariants(const AvatarAsset& asset);

// Area-weighted vertex normals of a triangle list (unit length; +Z where a vertex has no area).
std::vector<glm::vec3> compute_normals(std::span<const glm::vec3> positions,
                                       std::span<const std::uint32_t> indices);

// Sets the node transforms and morph weights that animation `index` drives to their values at
// `time_s` (clamped to the key range). LINEAR, STEP and CUBICSPLINE. Other pose entries are kept.
Result<void> sample_animation(const AvatarAsset& asset, int index, float time_s, AvatarPose& pose);

}  // namespace persona
