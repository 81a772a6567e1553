#pragma once
// Own-device mode's render target: colour (sRGB) + depth images and a buffer to read colour back.
#include <cstdint>
#include <vector>

#include "resources.h"

namespace persona::gpu {

inline constexpr VkFormat kColorFormat = VK_FORMAT_R8G8B8A8_SRGB;
inline constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;

struct OffscreenTarget {
  OffscreenTarget(const Context& ctx, Allocator& alloc, std::uint32_t width, std::uint32_t height);
  std::uint32_t width, height;
  Image color, depth;
  Buffer readback;

  // Images from UNDEFINED to attachment layouts (contents are cleared by the pass).
  void begin(const Context& ctx, VkCommandBuffer cmd) const;
  // Colour into the readback buffer, visible to the host after the submission's fence.
  void copy_out(const Context& ctx, VkCommandBuffer cmd) const;
  std::vector<std::uint8_t> pixels() const;
};

}  // namespace persona::gpu
