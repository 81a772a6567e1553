#pragma once
// The viewer's side of Vulkan, as a game engine would have it: a GLFW window, the instance, device,
// swapchain and depth buffer it owns, and one frame's flow (acquire, record, submit, present). persona
// is handed the device (host_device()) and records into the frame's command buffer; Dear ImGui draws on
// top in a render pass of its own.
#include <cstdint>
#include <string>
#include <vector>

#include <volk.h>

#include "persona/core/error.h"
#include "persona/engine/engine.h"

struct GLFWwindow;

namespace persona::viewer {

class VulkanWindow {
 public:
  // validation: VK_LAYER_KHRONOS_validation with a messenger that counts what it reports.
  static Result<std::unique_ptr<VulkanWindow>> open(int width, int height, const std::string& title, bool validation);
  ~VulkanWindow();
  VulkanWindow(const VulkanWindow&) = delete;
  VulkanWindow& operator=(const VulkanWindow&) = delete;

  GLFWwindow* window() const { return window_; }
  VkInstance instance() const { return instance_; }
  HostDevice host_device() const;
  VkRenderPass overlay_pass() const { return overlay_pass_; }  // colour LOAD, ends in PRESENT_SRC
  std::uint32_t image_count() const { return std::uint32_t(images_.size()); }
  VkExtent2D extent() const { return extent_; }
  VkFormat color_format() const { return format_; }
  VkDescriptorPool descriptor_pool() const { return descriptor_pool_; }
  std::uint32_t validation_messages() const { return messages_; }

  // Begins a frame: waits for the last one, acquires an image, begins the command buffer with the colour
  // and depth images in attachment layouts. False when the window is minimised or the swapchain had to be
  // made again (skip the frame).
  Result<bool> begin_frame();
  VkCommandBuffer command_buffer() const { return cmd_; }
  RecordTarget record_target() const;  // the swapchain image and the depth buffer, cleared
  // Starts the overlay pass on the frame's image (after persona recorded).
  void begin_overlay();
  // Ends the overlay pass and the command buffer, submits, presents; with `screenshot` the image is also
  // read back as RGBA into it (waits for the GPU).
  Result<void> end_frame(std::vector<std::uint8_t>* screenshot = nullptr);
  // Runs `record` in a one-time command buffer and waits (ImGui's font upload).
  template <class F>
  Result<void> submit_once(F&& record) {
    auto cmd = begin_once();
    if (!cmd) return cmd.error();
    record(*cmd);
    return end_once(*cmd);
  }
  void wait_idle() const;

 private:
  VulkanWindow() = default;
  Result<void> create_swapchain();
  void destroy_swapchain();
  Result<VkCommandBuffer> begin_once();
  Result<void> end_once(VkCommandBuffer cmd);
  static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                   VkDebugUtilsMessageTypeFlagsEXT type,
                                                   const VkDebugUtilsMessengerCallbackDataEXT* data, void* self);

  GLFWwindow* window_ = nullptr;
  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkSurfaceKHR surface_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  std::uint32_t queue_family_ = 0;
  VkQueue queue_ = VK_NULL_HANDLE;
  VkPhysicalDeviceMemoryProperties memory_{};
  VkSwapchainKHR swapchain_ = VK_NULL_HANDLE;
  VkFormat format_ = VK_FORMAT_B8G8R8A8_SRGB;
  VkExtent2D extent_{};
  std::vector<VkImage> images_;
  std::vector<VkImageView> views_;
  std::vector<VkFramebuffer> framebuffers_;
  VkImage depth_ = VK_NULL_HANDLE;
  VkDeviceMemory depth_memory_ = VK_NULL_HANDLE;
  VkImageView depth_view_ = VK_NULL_HANDLE;
  VkRenderPass overlay_pass_ = VK_NULL_HANDLE;
  VkDescriptorPool descriptor_pool_ = VK_NULL_HANDLE;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  VkSemaphore acquired_ = VK_NULL_HANDLE;
  std::vector<VkSemaphore> rendered_;  // per swapchain image: its present waits on it
  std::uint32_t image_ = 0;
  std::uint32_t messages_ = 0;
};

}  // namespace persona::viewer
