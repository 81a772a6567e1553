#pragma once
// An avatar on the GPU: its static buffers laid out for the deformation pass and the draws, its
// textures and materials, and the per-frame buffers that record() fills.
//
// Segments: one per primitive of each mesh instance (a mesh drawn by two nodes has two). Each has
// its own range in the output buffer; instances of one mesh share base data and deltas.
// Deltas: one texel buffer (RGBA32F), target-major and chunked: for primitive p, target t and each
// run of 64 vertices (one workgroup's chunk) its position deltas (one texel per vertex) then its
// normal deltas; chunks whose deltas are all zero are not stored. Face targets move small regions,
// so most chunks of most targets are absent and the pass reads only what moves.
#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "persona/engine/avatar_asset.h"
#include "persona/engine/deform.h"
#include "resources.h"
#include "upload.h"

namespace persona::gpu {

inline constexpr std::uint32_t kNone = 0xFFFFFFFFu;
inline constexpr std::uint32_t kDeformGroupSize = 64;  // morph_skin.comp's local_size_x
inline constexpr std::uint32_t kOutputStride = 32;     // bytes per output vertex (2 vec4)

struct PrimitiveLayout {
  std::uint32_t base_first = 0;   // vertex index into the base/uv arrays
  std::uint32_t vertex_count = 0;
  std::uint32_t skin_first = kNone;  // vertex index into the skin array
  std::uint32_t index_first = 0;
  std::uint32_t index_count = 0;
  // [target][chunk]: texel of the chunk's first vertex in the deltas; kNone: all zero (not stored)
  std::vector<std::vector<std::uint32_t>> position_offset;
  std::vector<std::vector<std::uint32_t>> normal_offset;
};

struct Segment {
  int instance = 0;  // into GpuAvatar::instances
  int mesh = 0;
  int primitive = 0;
  std::uint32_t out_first = 0;  // vertex index into the output buffer
};

struct GpuMaterial {
  Buffer ubo;
  VkDescriptorSet set = VK_NULL_HANDLE;
  AlphaMode alpha_mode = AlphaMode::opaque;
  bool double_sided = false;
  std::uint32_t textures = 0;  // pbr.frag's kTextures: bit 0 base colour, 1 metallic-roughness, 2 normal, 3 mask
};

// What the CPU computes per frame: the deformation pass's frame buffer contents, and per instance
// the matrix that takes its deformed positions to world space.
struct FrameInputs {
  std::vector<glm::uvec4> frame;  // segment ranges, active entries, joint matrices (morph_skin.comp)
  std::vector<glm::mat4> models;  // per instance
  std::uint32_t active_total = 0;
};

struct GpuAvatar {
  explicit GpuAvatar(const Context& c) : ctx(&c) {}
  ~GpuAvatar();
  GpuAvatar(const GpuAvatar&) = delete;
  GpuAvatar& operator=(const GpuAvatar&) = delete;

  const Context* ctx;
  std::shared_ptr<const AvatarAsset> asset;
  AvatarPose pose;
  std::vector<MeshInstance> instances;
  std::vector<std::vector<PrimitiveLayout>> layouts;  // [mesh][primitive]
  std::vector<Segment> segments;
  std::vector<std::uint32_t> skin_joint_first;  // per skin, index of its first joint matrix
  std::uint32_t joint_total = 0;
  std::uint32_t output_vertices = 0;
  std::uint32_t group_count = 0;      // workgroups of the deformation dispatch
  std::vector<glm::uvec2> groups;     // per workgroup: segment, first vertex in the segment
  std::uint32_t groups_first = 0;     // in statics (uvec4 units)
  std::uint32_t active_first = 0;     // in frame (uvec4 units)
  std::uint32_t joints_first = 0;     // in frame (uvec4 units)
  std::uint32_t frame_capacity = 0;   // uvec4 units
  VkDeviceSize delta_bytes = 0;
  glm::vec3 bounds_min{0.0f}, bounds_max{0.0f};  // world space, rest pose

  Buffer base, skin, deltas, statics, frame, output, uv, indices, raster_frame;
  VkBufferView base_view = VK_NULL_HANDLE, deltas_view = VK_NULL_HANDLE, skin_view = VK_NULL_HANDLE,
               statics_view = VK_NULL_HANDLE, frame_view = VK_NULL_HANDLE;
  std::map<std::pair<int, bool>, Image> textures;  // (image, sRGB)
  std::vector<GpuMaterial> materials;  // asset materials, then the default one
  VkDescriptorPool pool = VK_NULL_HANDLE;  // owned; its sets go with it
  VkDescriptorSet deform_set = VK_NULL_HANDLE;
  VkDescriptorSet raster_set = VK_NULL_HANDLE;
  std::unique_ptr<Uploader> uploads;  // pending or retained staging

  const GpuMaterial& material_of(const Segment& s) const;
};

// Builds the layout and buffers and queues the uploads (descriptor sets are the passes' job).
std::unique_ptr<GpuAvatar> upload_avatar(const Context& ctx, Allocator& alloc, std::shared_ptr<const AvatarAsset> asset);

// The per-frame CPU work of deform.h: node transforms -> world and joint matrices, weights -> the
// active target list per segment.
FrameInputs build_frame_inputs(const GpuAvatar& avatar);

}  // namespace persona::gpu
