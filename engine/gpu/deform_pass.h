#pragma once
// The deformation compute pass (shaders/morph_skin.comp): one dispatch per avatar per frame.
#include <volk.h>

#include "context.h"
#include "gpu_avatar.h"

namespace persona::gpu {

class DeformPass {
 public:
  explicit DeformPass(const Context& ctx);
  ~DeformPass();
  DeformPass(const DeformPass&) = delete;
  DeformPass& operator=(const DeformPass&) = delete;

  VkDescriptorSetLayout set_layout() const { return set_layout_; }
  // Writes the avatar's descriptor set (allocated by the caller from the avatar's pool).
  void write_set(const GpuAvatar& avatar) const;
  // Copies this frame's inputs into the avatar's frame buffer (inline in the command buffer), ordered
  // after earlier frames' reads of it and of the output.
  void upload(VkCommandBuffer cmd, const GpuAvatar& avatar, const FrameInputs& in) const;
  // The one dispatch. The caller orders the output before drawing.
  void dispatch(VkCommandBuffer cmd, const GpuAvatar& avatar) const;

 private:
  const Context& ctx_;
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
};

// vkCmdUpdateBuffer in the 64 KiB pieces it allows.
void update_buffer(const Context& ctx, VkCommandBuffer cmd, VkBuffer buffer, VkDeviceSize offset, const void* data,
                   VkDeviceSize bytes);

}  // namespace persona::gpu
