#pragma once
// Per-frame face states -> a glTF animation inside a copy of the avatar (.glb), for Blender, three.js
// and game engines. The avatar's nodes, meshes, skins, materials and images are kept as they are; one
// animation is added, with LINEAR samplers keyed at the frames' times:
//   * "weights" on every node whose mesh has ARKit-named morph targets (bound as retarget.h binds
//     them; the mesh's other targets keep their default weights);
//   * "rotation" on the head node (head_node()) when any frame has a pose: the head turned by the
//     pose's rotation in the avatar's world frame (glTF faces +Z, as FaceState's camera frame does);
//     frames without a pose keep the head's rest rotation.
// It lives beside the loader because it needs the avatar's node and mesh structure and tinygltf, and
// nothing of Vulkan or the tracker.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "persona/core/error.h"
#include "persona/core/face_state.h"
#include "persona/engine/avatar_asset.h"

namespace persona {

inline constexpr const char* kExportedAnimationName = "persona";

// The node the head rotation drives: a node named "head" (any case, after a "rig:" or "rig." prefix,
// '_', '-' and ' ' ignored; a skin joint first), else the node of the mesh with the most ARKit targets
// when that mesh is not skinned (a skinned mesh's own node does not move it). -1: none.
int head_node(const AvatarAsset& asset);

// The .glb bytes. Errors: invalid_argument when there are no frames or their times are not finite
// and strictly increasing; invalid_data when the avatar has no ARKit-named morph targets, or frames
// have a pose and the avatar no head node; the loader's errors for the avatar.
Result<std::vector<std::uint8_t>> export_gltf_animation(const std::filesystem::path& avatar,
                                                        std::span<const FaceState> frames);
// The same, written to `out` (io when writing fails).
Result<void> write_gltf_animation(const std::filesystem::path& out, const std::filesystem::path& avatar,
                                  std::span<const FaceState> frames);

}  // namespace persona
