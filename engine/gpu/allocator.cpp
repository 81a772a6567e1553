// The default Allocator: one VkDeviceMemory per resource, host-visible memory mapped for its lifetime.
#include <volk.h>

#include "persona/engine/gpu_allocator.h"
#include "vk_check.h"

namespace persona {
namespace {

class DedicatedAllocator final : public Allocator {
 public:
  DedicatedAllocator(VkPhysicalDevice pd, VkDevice device, const VolkDeviceTable& vk) : device_(device), vk_(vk) {
    vkGetPhysicalDeviceMemoryProperties(pd, &props_);
  }

  Result<Allocation> allocate(const VkMemoryRequirements& req, MemoryUsage usage) override {
    const VkMemoryPropertyFlags host = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT;
    const VkMemoryPropertyFlags coherent = VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    std::uint32_t type = UINT32_MAX;
    switch (usage) {
      case MemoryUsage::device_local:
        type = find(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
        if (type == UINT32_MAX) type = find(req.memoryTypeBits, 0);
        break;
      case MemoryUsage::upload:
        type = find(req.memoryTypeBits, host | coherent);
        break;
      case MemoryUsage::readback:
        type = find(req.memoryTypeBits, host | VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
        if (type == UINT32_MAX) type = find(req.memoryTypeBits, host | coherent);
        break;
    }
    if (type == UINT32_MAX) return Error{ErrorCode::device, "no memory type fits the resource", {}};
    VkMemoryAllocateInfo info{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    info.allocationSize = req.size;
    info.memoryTypeIndex = type;
    Allocation a;
    VkResult r = vk_.vkAllocateMemory(device_, &info, nullptr, &a.memory);
    if (r != VK_SUCCESS) return Error{ErrorCode::device, std::string("vkAllocateMemory failed: ") + gpu::vk_result_name(r), {}};
    a.size = req.size;
    const VkMemoryPropertyFlags flags = props_.memoryTypes[type].propertyFlags;
    a.coherent = (flags & coherent) != 0;
    if (usage != MemoryUsage::device_local) {
      r = vk_.vkMapMemory(device_, a.memory, 0, VK_WHOLE_SIZE, 0, &a.mapped);
      if (r != VK_SUCCESS) {
        vk_.vkFreeMemory(device_, a.memory, nullptr);
        return Error{ErrorCode::device, std::string("vkMapMemory failed: ") + gpu::vk_result_name(r), {}};
      }
    }
    return a;
  }

  void free(const Allocation& a) override {
    if (a.memory) vk_.vkFreeMemory(device_, a.memory, nullptr);  // unmaps implicitly
  }

 private:
  std::uint32_t find(std::uint32_t bits, VkMemoryPropertyFlags want) const {
    for (std::uint32_t i = 0; i < props_.memoryTypeCount; ++i)
      if ((bits & (1u << i)) && (props_.memoryTypes[i].propertyFlags & want) == want) return i;
    return UINT32_MAX;
  }

  VkDevice device_;
  const VolkDeviceTable& vk_;
  VkPhysicalDeviceMemoryProperties props_{};
};

}  // namespace

std::unique_ptr<Allocator> make_default_allocator(VkPhysicalDevice physical_device, VkDevice device,
                                                  const VolkDeviceTable& device_table) {
  return std::make_unique<DedicatedAllocator>(physical_device, device, device_table);
}

}  // namespace persona
