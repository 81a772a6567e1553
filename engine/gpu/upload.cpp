#include "upload.h"

#include <algorithm>
#include <cstring>

namespace persona::gpu {

std::size_t Uploader::stage(const void* data, std::size_t bytes) {
  staging_.emplace_back(ctx_, alloc_, std::max<std::size_t>(bytes, 4), VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                        MemoryUsage::upload);
  if (bytes) std::memcpy(staging_.back().mapped(), data, bytes);
  return staging_.size() - 1;
}

void Uploader::buffer(const Buffer& dst, const void* data, std::size_t bytes, VkPipelineStageFlags dst_stages,
                      VkAccessFlags dst_access) {
  if (bytes == 0) return;
  buffers_.push_back({dst.get(), stage(data, bytes), bytes, dst_stages, dst_access});
}

void Uploader::image(const Image& dst, const std::vector<std::uint8_t>& rgba8) {
  images_.push_back({dst.get(), stage(rgba8.data(), rgba8.size()), dst.desc()});
}

void Uploader::record(VkCommandBuffer cmd) {
  const auto& vk = ctx_.vk();
  VkPipelineStageFlags stages = 0;
  VkAccessFlags access = 0;
  for (const auto& c : buffers_) {
    VkBufferCopy region{0, 0, c.bytes};
    vk.vkCmdCopyBuffer(cmd, staging_[c.staging].get(), c.dst, 1, &region);
    stages |= c.stages;
    access |= c.access;
  }
  if (!buffers_.empty()) {
    VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    mb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    mb.dstAccessMask = access;
    vk.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, stages, 0, 1, &mb, 0, nullptr, 0, nullptr);
  }
  for (const auto& c : images_) {
    const ImageDesc& d = c.desc;
    image_barrier(ctx_, cmd, c.dst, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                  VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0,
                  VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {d.width, d.height, 1};
    vk.vkCmdCopyBufferToImage(cmd, staging_[c.staging].get(), c.dst, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
    std::int32_t w = static_cast<std::int32_t>(d.width), h = static_cast<std::int32_t>(d.height);
    for (std::uint32_t mip = 1; mip < d.mip_levels; ++mip) {
      image_barrier(ctx_, cmd, c.dst, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                    VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                    VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT, mip - 1, 1);
      VkImageBlit blit{};
      blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, mip - 1, 0, 1};
      blit.srcOffsets[1] = {w, h, 1};
      w = std::max(w / 2, 1);
      h = std::max(h / 2, 1);
      blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, mip, 0, 1};
      blit.dstOffsets[1] = {w, h, 1};
      vk.vkCmdBlitImage(cmd, c.dst, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, c.dst, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                        &blit, VK_FILTER_LINEAR);
      image_barrier(ctx_, cmd, c.dst, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                    VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT,
                    VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT, mip - 1, 1);
    }
    image_barrier(ctx_, cmd, c.dst, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                  VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                  VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT, d.mip_levels - 1, 1);
  }
  buffers_.clear();
  images_.clear();
}

}  // namespace persona::gpu
