#pragma once
// Drawing the deformed avatar: depth-tested, metallic-roughness shaded (shaders/mesh.vert,
// shaders/pbr.frag) into a colour + depth target with dynamic rendering. Opaque and masked
// primitives first, blended ones after them without depth writes.
#include <map>
#include <tuple>

#include <volk.h>

#include "context.h"
#include "gpu_avatar.h"
#include "persona/engine/engine.h"

namespace persona::gpu {

class RasterPass {
 public:
  explicit RasterPass(const Context& ctx);
  ~RasterPass();
  RasterPass(const RasterPass&) = delete;
  RasterPass& operator=(const RasterPass&) = delete;

  VkDescriptorSetLayout frame_layout() const { return frame_layout_; }
  VkDescriptorSetLayout material_layout() const { return material_layout_; }
  // Textures, material buffers and descriptor sets of the avatar (queued on its uploader).
  void create_materials(const Context& ctx, Allocator& alloc, GpuAvatar& avatar) const;
  // Uploads the camera and light, then draws every segment inside one dynamic-rendering pass.
  void record(VkCommandBuffer cmd, const GpuAvatar& avatar, const FrameInputs& in, const RecordTarget& target,
              const Camera& camera);

 private:
  VkPipeline pipeline(VkFormat color, VkFormat depth, bool double_sided, bool blend, std::uint32_t textures);

  const Context& ctx_;
  VkDescriptorSetLayout frame_layout_ = VK_NULL_HANDLE;
  VkDescriptorSetLayout material_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkSampler sampler_ = VK_NULL_HANDLE;
  VkShaderModule vert_ = VK_NULL_HANDLE;
  VkShaderModule frag_ = VK_NULL_HANDLE;
  std::map<std::tuple<VkFormat, VkFormat, bool, bool, std::uint32_t>, VkPipeline> pipelines_;
};

// How many descriptors of each kind an avatar's pool needs.
struct PoolSizes {
  std::uint32_t sets = 0, uniform = 0, storage = 0, texel = 0, samplers = 0;
};
PoolSizes pool_sizes(const AvatarAsset& asset);

}  // namespace persona::gpu
