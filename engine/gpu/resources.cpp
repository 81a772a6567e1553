#include "resources.h"

#include "vk_check.h"

namespace persona::gpu {

Buffer::Buffer(const Context& ctx, Allocator& alloc, VkDeviceSize size, VkBufferUsageFlags usage, MemoryUsage memory)
    : ctx_(&ctx), alloc_(&alloc), size_(size) {
  VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  info.size = size > 0 ? size : 16;
  info.usage = usage;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  const auto& vk = ctx.vk();
  vk_check(vk.vkCreateBuffer(ctx.device(), &info, nullptr, &buffer_), "vkCreateBuffer");
  VkMemoryRequirements req{};
  vk.vkGetBufferMemoryRequirements(ctx.device(), buffer_, &req);
  Result<Allocation> a = alloc.allocate(req, memory);
  if (!a) {
    vk.vkDestroyBuffer(ctx.device(), buffer_, nullptr);
    buffer_ = VK_NULL_HANDLE;
    throw Exception(a.error());
  }
  allocation_ = a.value();
  vk_check(vk.vkBindBufferMemory(ctx.device(), buffer_, allocation_.memory, allocation_.offset), "vkBindBufferMemory");
}

Buffer& Buffer::operator=(Buffer&& o) noexcept {
  if (this != &o) {
    reset();
    ctx_ = o.ctx_;
    alloc_ = o.alloc_;
    buffer_ = std::exchange(o.buffer_, VK_NULL_HANDLE);
    size_ = o.size_;
    allocation_ = std::exchange(o.allocation_, Allocation{});
  }
  return *this;
}

void Buffer::invalidate() const {
  if (allocation_.coherent || !allocation_.mapped) return;
  VkMappedMemoryRange range{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE};
  range.memory = allocation_.memory;
  range.offset = allocation_.offset;
  range.size = VK_WHOLE_SIZE;
  ctx_->vk().vkInvalidateMappedMemoryRanges(ctx_->device(), 1, &range);
}

void Buffer::reset() {
  if (buffer_) ctx_->vk().vkDestroyBuffer(ctx_->device(), buffer_, nullptr);
  if (allocation_.memory) alloc_->free(allocation_);
  buffer_ = VK_NULL_HANDLE;
  allocation_ = {};
}

Image::Image(const Context& ctx, Allocator& alloc, const ImageDesc& desc) : ctx_(&ctx), alloc_(&alloc), desc_(desc) {
  const auto& vk = ctx.vk();
  VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  info.imageType = VK_IMAGE_TYPE_2D;
  info.format = desc.format;
  info.extent = {desc.width, desc.height, 1};
  info.mipLevels = desc.mip_levels;
  info.arrayLayers = 1;
  info.samples = VK_SAMPLE_COUNT_1_BIT;
  info.tiling = VK_IMAGE_TILING_OPTIMAL;
  info.usage = desc.usage;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  vk_check(vk.vkCreateImage(ctx.device(), &info, nullptr, &image_), "vkCreateImage");
  VkMemoryRequirements req{};
  vk.vkGetImageMemoryRequirements(ctx.device(), image_, &req);
  Result<Allocation> a = alloc.allocate(req, MemoryUsage::device_local);
  if (!a) {
    vk.vkDestroyImage(ctx.device(), image_, nullptr);
    image_ = VK_NULL_HANDLE;
    throw Exception(a.error());
  }
  allocation_ = a.value();
  vk_check(vk.vkBindImageMemory(ctx.device(), image_, allocation_.memory, allocation_.offset), "vkBindImageMemory");
  VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  vi.image = image_;
  vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
  vi.format = desc.format;
  vi.subresourceRange = {desc.aspect, 0, desc.mip_levels, 0, 1};
  vk_check(vk.vkCreateImageView(ctx.device(), &vi, nullptr, &view_), "vkCreateImageView");
}

Image& Image::operator=(Image&& o) noexcept {
  if (this != &o) {
    reset();
    ctx_ = o.ctx_;
    alloc_ = o.alloc_;
    image_ = std::exchange(o.image_, VK_NULL_HANDLE);
    view_ = std::exchange(o.view_, VK_NULL_HANDLE);
    desc_ = o.desc_;
    allocation_ = std::exchange(o.allocation_, Allocation{});
  }
  return *this;
}

void Image::reset() {
  if (view_) ctx_->vk().vkDestroyImageView(ctx_->device(), view_, nullptr);
  if (image_) ctx_->vk().vkDestroyImage(ctx_->device(), image_, nullptr);
  if (allocation_.memory) alloc_->free(allocation_);
  view_ = VK_NULL_HANDLE;
  image_ = VK_NULL_HANDLE;
  allocation_ = {};
}

void buffer_barrier(const Context& ctx, VkCommandBuffer cmd, VkBuffer buffer, VkPipelineStageFlags src_stage,
                    VkAccessFlags src_access, VkPipelineStageFlags dst_stage, VkAccessFlags dst_access) {
  VkBufferMemoryBarrier b{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER};
  b.srcAccessMask = src_access;
  b.dstAccessMask = dst_access;
  b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.buffer = buffer;
  b.offset = 0;
  b.size = VK_WHOLE_SIZE;
  ctx.vk().vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 0, nullptr, 1, &b, 0, nullptr);
}

void image_barrier(const Context& ctx, VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect,
                   VkImageLayout from, VkImageLayout to, VkPipelineStageFlags src_stage, VkAccessFlags src_access,
                   VkPipelineStageFlags dst_stage, VkAccessFlags dst_access, std::uint32_t base_mip,
                   std::uint32_t mip_count) {
  VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  b.srcAccessMask = src_access;
  b.dstAccessMask = dst_access;
  b.oldLayout = from;
  b.newLayout = to;
  b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {aspect, base_mip, mip_count, 0, 1};
  ctx.vk().vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 0, nullptr, 0, nullptr, 1, &b);
}

}  // namespace persona::gpu
