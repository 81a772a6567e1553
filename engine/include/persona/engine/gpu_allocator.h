#pragma once
// Device memory behind one small interface, so a host engine can hand persona its own allocator.
// The default (make_default_allocator) gives every resource its own VkDeviceMemory: avatars own a
// handful of buffers and images, far below any allocation-count limit.
#include <memory>

#include <vulkan/vulkan.h>

#include "persona/core/error.h"

struct VolkDeviceTable;  // volk.h

namespace persona {

enum class MemoryUsage {
  device_local,  // written by transfers or shaders, never mapped
  upload,        // host-visible + coherent, written by the CPU (staging, per-frame data)
  readback,      // host-visible, preferably cached, read by the CPU
};

struct Allocation {
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkDeviceSize offset = 0;
  VkDeviceSize size = 0;
  void* mapped = nullptr;  // the mapped address of `offset` for upload/readback, else null
  bool coherent = true;    // false: the caller invalidates before reading mapped memory
  void* user = nullptr;    // for the allocator's own bookkeeping
};

class Allocator {
 public:
  virtual ~Allocator() = default;
  virtual Result<Allocation> allocate(const VkMemoryRequirements& requirements, MemoryUsage usage) = 0;
  virtual void free(const Allocation& allocation) = 0;
};

// One VkDeviceMemory per allocation. `device_table` must stay alive as long as the allocator.
std::unique_ptr<Allocator> make_default_allocator(VkPhysicalDevice physical_device, VkDevice device,
                                                  const VolkDeviceTable& device_table);

}  // namespace persona
