#pragma once
// The Vulkan context: instance, physical device, device and one graphics+compute queue, created
// here (own-device mode) or adopted from a host (HostDevice). Device functions go through a
// per-context volk table, so engines on different devices can live side by side. Instance-level
// entry points are volk's process-wide ones (the loader's trampolines dispatch on the handle).
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include <volk.h>

#include "persona/engine/engine.h"

namespace persona::gpu {

// Counts what the validation layer reports; lives on the heap because the messenger keeps a pointer.
struct ValidationLog {
  std::atomic<std::uint32_t> warnings{0};
  std::atomic<std::uint32_t> errors{0};
  std::atomic<std::uint32_t> infos{0};
};

class Context {
 public:
  // Throws persona::Exception (ErrorCode::device / not_found) when no usable device exists.
  static std::unique_ptr<Context> create(const EngineConfig& config);
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  bool owns_device() const { return owns_; }
  VkInstance instance() const { return instance_; }
  VkPhysicalDevice physical_device() const { return physical_; }
  VkDevice device() const { return device_; }
  std::uint32_t queue_family() const { return queue_family_; }
  VkQueue queue() const { return queue_; }
  const VolkDeviceTable& vk() const { return table_; }
  const VkPhysicalDeviceProperties& properties() const { return properties_; }
  bool timestamps_supported() const { return timestamps_; }
  const ValidationLog& validation() const { return *log_; }
  std::string device_name() const { return properties_.deviceName; }

  // vkCmdBeginRendering or its KHR alias, whichever the device has.
  PFN_vkCmdBeginRendering begin_rendering = nullptr;
  PFN_vkCmdEndRendering end_rendering = nullptr;

 private:
  Context() = default;
  void create_own(const EngineConfig& config);
  void adopt(const HostDevice& host);
  void finish_setup();

  bool owns_ = false;
  VkInstance instance_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  std::uint32_t queue_family_ = 0;
  VkQueue queue_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  // Teardown entry points of our own instance: volk's globals may meanwhile belong to another one.
  PFN_vkDestroyDebugUtilsMessengerEXT destroy_messenger_ = nullptr;
  PFN_vkDestroyInstance destroy_instance_ = nullptr;
  VolkDeviceTable table_{};
  VkPhysicalDeviceProperties properties_{};
  bool timestamps_ = false;
  std::unique_ptr<ValidationLog> log_ = std::make_unique<ValidationLog>();
};

}  // namespace persona::gpu
