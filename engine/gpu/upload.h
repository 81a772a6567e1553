#pragma once
// Staged uploads recorded into a command buffer: own-device mode records them into a one-off
// submission at add_avatar(); host mode records them into the first record() of the avatar. The
// staging buffers live until release() (host mode: until the avatar is removed, since persona does
// not know when the host's command buffer completes).
#include <cstdint>
#include <vector>

#include "resources.h"

namespace persona::gpu {

class Uploader {
 public:
  Uploader(const Context& ctx, Allocator& alloc) : ctx_(ctx), alloc_(alloc) {}

  // Copies `bytes` into `dst` at offset 0; later reads happen in `dst_stages` with `dst_access`.
  void buffer(const Buffer& dst, const void* data, std::size_t bytes, VkPipelineStageFlags dst_stages,
              VkAccessFlags dst_access);
  // Uploads RGBA8 texels into mip 0, fills the other mips by linear blits, leaves the image in
  // SHADER_READ_ONLY_OPTIMAL for fragment shaders.
  void image(const Image& dst, const std::vector<std::uint8_t>& rgba8);

  bool pending() const { return !buffers_.empty() || !images_.empty(); }
  void record(VkCommandBuffer cmd);
  void release() { staging_.clear(); }

 private:
  struct BufferCopy {
    VkBuffer dst;
    std::size_t staging;
    VkDeviceSize bytes;
    VkPipelineStageFlags stages;
    VkAccessFlags access;
  };
  struct ImageCopy {
    VkImage dst;
    std::size_t staging;
    ImageDesc desc;
  };
  std::size_t stage(const void* data, std::size_t bytes);

  const Context& ctx_;
  Allocator& alloc_;
  std::vector<Buffer> staging_;
  std::vector<BufferCopy> buffers_;
  std::vector<ImageCopy> images_;
};

}  // namespace persona::gpu
