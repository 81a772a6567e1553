#pragma once
// Buffers and images that free themselves (RAII over the Context's device and an Allocator).
#include <cstdint>
#include <utility>

#include <volk.h>

#include "context.h"
#include "persona/engine/gpu_allocator.h"

namespace persona::gpu {

class Buffer {
 public:
  Buffer() = default;
  Buffer(const Context& ctx, Allocator& alloc, VkDeviceSize size, VkBufferUsageFlags usage, MemoryUsage memory);
  ~Buffer() { reset(); }
  Buffer(Buffer&& o) noexcept { *this = std::move(o); }
  Buffer& operator=(Buffer&& o) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;

  VkBuffer get() const { return buffer_; }
  VkDeviceSize size() const { return size_; }
  void* mapped() const { return allocation_.mapped; }
  // Makes device writes visible to the CPU when the memory is not coherent.
  void invalidate() const;
  void reset();

 private:
  const Context* ctx_ = nullptr;
  Allocator* alloc_ = nullptr;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  VkDeviceSize size_ = 0;
  Allocation allocation_;
};

struct ImageDesc {
  std::uint32_t width = 1;
  std::uint32_t height = 1;
  std::uint32_t mip_levels = 1;
  VkFormat format = VK_FORMAT_R8G8B8A8_UNORM;
  VkImageUsageFlags usage = 0;
  VkImageAspectFlags aspect = VK_IMAGE_ASPECT_COLOR_BIT;
};

class Image {
 public:
  Image() = default;
  Image(const Context& ctx, Allocator& alloc, const ImageDesc& desc);
  ~Image() { reset(); }
  Image(Image&& o) noexcept { *this = std::move(o); }
  Image& operator=(Image&& o) noexcept;
  Image(const Image&) = delete;
  Image& operator=(const Image&) = delete;

  VkImage get() const { return image_; }
  VkImageView view() const { return view_; }
  const ImageDesc& desc() const { return desc_; }
  void reset();

 private:
  const Context* ctx_ = nullptr;
  Allocator* alloc_ = nullptr;
  VkImage image_ = VK_NULL_HANDLE;
  VkImageView view_ = VK_NULL_HANDLE;
  ImageDesc desc_;
  Allocation allocation_;
};

// A whole-resource barrier in the classic (non-synchronization2) form.
void buffer_barrier(const Context& ctx, VkCommandBuffer cmd, VkBuffer buffer, VkPipelineStageFlags src_stage,
                    VkAccessFlags src_access, VkPipelineStageFlags dst_stage, VkAccessFlags dst_access);
void image_barrier(const Context& ctx, VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect,
                   VkImageLayout from, VkImageLayout to, VkPipelineStageFlags src_stage, VkAccessFlags src_access,
                   VkPipelineStageFlags dst_stage, VkAccessFlags dst_access, std::uint32_t base_mip = 0,
                   std::uint32_t mip_count = VK_REMAINING_MIP_LEVELS);

}  // namespace persona::gpu
