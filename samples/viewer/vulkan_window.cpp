#include "vulkan_window.h"

#include <algorithm>
#include <cstring>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include "persona/core/log.h"

namespace persona::viewer {
namespace {

Error vk_error(const char* what, VkResult r) {
  return Error{ErrorCode::device, std::string(what) + " failed (VkResult " + std::to_string(int(r)) + ")", "viewer"};
}

#define VK_TRY(call)                                    \
  do {                                                  \
    if (VkResult r_ = (call); r_ != VK_SUCCESS) return vk_error(#call, r_); \
  } while (0)

void image_barrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect, VkImageLayout from,
                   VkImageLayout to, VkPipelineStageFlags src, VkAccessFlags src_access, VkPipelineStageFlags dst,
                   VkAccessFlags dst_access) {
  VkImageMemoryBarrier b{};
  b.sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER;
  b.srcAccessMask = src_access;
  b.dstAccessMask = dst_access;
  b.oldLayout = from;
  b.newLayout = to;
  b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {aspect, 0, 1, 0, 1};
  vkCmdPipelineBarrier(cmd, src, dst, 0, 0, nullptr, 0, nullptr, 1, &b);
}

}  // namespace

VKAPI_ATTR VkBool32 VKAPI_CALL VulkanWindow::on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                        VkDebugUtilsMessageTypeFlagsEXT,
                                                        const VkDebugUtilsMessengerCallbackDataEXT* data, void* self) {
  if (severity < VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) return VK_FALSE;
  static_cast<VulkanWindow*>(self)->messages_++;
  log::error("validation: {}", data && data->pMessage ? data->pMessage : "(no message)");
  return VK_FALSE;
}

Result<std::unique_ptr<VulkanWindow>> VulkanWindow::open(int width, int height, const std::string& title,
                                                         bool validation) {
  std::unique_ptr<VulkanWindow> w(new VulkanWindow);
  if (!glfwInit()) return Error{ErrorCode::device, "GLFW could not start (no display?)", "viewer"};
  if (!glfwVulkanSupported()) return Error{ErrorCode::device, "GLFW finds no Vulkan loader", "viewer"};
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  w->window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!w->window_) return Error{ErrorCode::device, "GLFW could not open a window", "viewer"};

  VK_TRY(volkInitialize());
  std::uint32_t n_ext = 0;
  const char** glfw_ext = glfwGetRequiredInstanceExtensions(&n_ext);
  std::vector<const char*> extensions(glfw_ext, glfw_ext + n_ext);
  std::vector<const char*> layers;
  if (validation) {
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    layers.push_back("VK_LAYER_KHRONOS_validation");
  }
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO, nullptr, "persona viewer", 1, "persona", 1,
                        VK_API_VERSION_1_3};
  VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ici.pApplicationInfo = &app;
  ici.enabledLayerCount = std::uint32_t(layers.size());
  ici.ppEnabledLayerNames = layers.data();
  ici.enabledExtensionCount = std::uint32_t(extensions.size());
  ici.ppEnabledExtensionNames = extensions.data();
  VK_TRY(vkCreateInstance(&ici, nullptr, &w->instance_));
  volkLoadInstance(w->instance_);
  if (validation) {
    VkDebugUtilsMessengerCreateInfoEXT mi{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    mi.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    mi.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    mi.pfnUserCallback = &VulkanWindow::on_message;
    mi.pUserData = w.get();
    VK_TRY(vkCreateDebugUtilsMessengerEXT(w->instance_, &mi, nullptr, &w->messenger_));
  }
  VK_TRY(glfwCreateWindowSurface(w->instance_, w->window_, nullptr, &w->surface_));

  // The first device with a queue that draws, computes and presents to the window.
  std::uint32_t n_dev = 0;
  vkEnumeratePhysicalDevices(w->instance_, &n_dev, nullptr);
  std::vector<VkPhysicalDevice> devices(n_dev);
  vkEnumeratePhysicalDevices(w->instance_, &n_dev, devices.data());
  for (VkPhysicalDevice d : devices) {
    std::uint32_t n_q = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(d, &n_q, nullptr);
    std::vector<VkQueueFamilyProperties> families(n_q);
    vkGetPhysicalDeviceQueueFamilyProperties(d, &n_q, families.data());
    for (std::uint32_t q = 0; q < n_q && !w->physical_; ++q) {
      VkBool32 present = VK_FALSE;
      vkGetPhysicalDeviceSurfaceSupportKHR(d, q, w->surface_, &present);
      const VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
      if (present && (families[q].queueFlags & need) == need) {
        w->physical_ = d;
        w->queue_family_ = q;
      }
    }
    if (w->physical_) break;
  }
  if (!w->physical_) return Error{ErrorCode::device, "no Vulkan device draws and presents to this window", "viewer"};
  vkGetPhysicalDeviceMemoryProperties(w->physical_, &w->memory_);

  float priority = 1.0f;
  VkDeviceQueueCreateInfo qi{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO, nullptr, 0, w->queue_family_, 1, &priority};
  VkPhysicalDeviceVulkan13Features f13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
  f13.dynamicRendering = VK_TRUE;  // persona's record() draws with dynamic rendering
  const char* device_ext[] = {VK_KHR_SWAPCHAIN_EXTENSION_NAME};
  VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  dci.pNext = &f13;
  dci.queueCreateInfoCount = 1;
  dci.pQueueCreateInfos = &qi;
  dci.enabledExtensionCount = 1;
  dci.ppEnabledExtensionNames = device_ext;
  VK_TRY(vkCreateDevice(w->physical_, &dci, nullptr, &w->device_));
  volkLoadDevice(w->device_);
  vkGetDeviceQueue(w->device_, w->queue_family_, 0, &w->queue_);

  VkCommandPoolCreateInfo pi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO, nullptr,
                             VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT, w->queue_family_};
  VK_TRY(vkCreateCommandPool(w->device_, &pi, nullptr, &w->pool_));
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO, nullptr, w->pool_,
                                 VK_COMMAND_BUFFER_LEVEL_PRIMARY, 1};
  VK_TRY(vkAllocateCommandBuffers(w->device_, &ai, &w->cmd_));
  VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO, nullptr, VK_FENCE_CREATE_SIGNALED_BIT};
  VK_TRY(vkCreateFence(w->device_, &fi, nullptr, &w->fence_));
  VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  VK_TRY(vkCreateSemaphore(w->device_, &si, nullptr, &w->acquired_));
  // ImGui's descriptors: its font atlas.
  VkDescriptorPoolSize sizes{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 16};
  VkDescriptorPoolCreateInfo dpi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO, nullptr,
                                 VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT, 16, 1, &sizes};
  VK_TRY(vkCreateDescriptorPool(w->device_, &dpi, nullptr, &w->descriptor_pool_));
  if (auto ok = w->create_swapchain(); !ok) return ok.error();
  return w;
}

Result<void> VulkanWindow::create_swapchain() {
  VkSurfaceCapabilitiesKHR caps{};
  VK_TRY(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(physical_, surface_, &caps));
  std::uint32_t n = 0;
  vkGetPhysicalDeviceSurfaceFormatsKHR(physical_, surface_, &n, nullptr);
  std::vector<VkSurfaceFormatKHR> formats(n);
  vkGetPhysicalDeviceSurfaceFormatsKHR(physical_, surface_, &n, formats.data());
  // An sRGB format: persona's shading writes linear colour for the hardware to encode.
  auto srgb = std::find_if(formats.begin(), formats.end(), [](const VkSurfaceFormatKHR& f) {
    return f.format == VK_FORMAT_B8G8R8A8_SRGB || f.format == VK_FORMAT_R8G8B8A8_SRGB;
  });
  if (srgb == formats.end()) return Error{ErrorCode::unsupported, "the window offers no 8-bit sRGB format", "viewer"};
  format_ = srgb->format;
  int fb_w = 0, fb_h = 0;
  glfwGetFramebufferSize(window_, &fb_w, &fb_h);
  extent_ = caps.currentExtent.width != UINT32_MAX
                ? caps.currentExtent
                : VkExtent2D{std::clamp(std::uint32_t(fb_w), caps.minImageExtent.width, caps.maxImageExtent.width),
                             std::clamp(std::uint32_t(fb_h), caps.minImageExtent.height, caps.maxImageExtent.height)};
  if (extent_.width == 0 || extent_.height == 0) return {};
  VkSwapchainCreateInfoKHR ci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
  ci.surface = surface_;
  ci.minImageCount = std::max(2u, caps.minImageCount);
  if (caps.maxImageCount) ci.minImageCount = std::min(ci.minImageCount, caps.maxImageCount);
  ci.imageFormat = format_;
  ci.imageColorSpace = srgb->colorSpace;
  ci.imageExtent = extent_;
  ci.imageArrayLayers = 1;
  ci.imageUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;  // screenshots read it back
  ci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
  ci.preTransform = caps.currentTransform;
  ci.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
  ci.presentMode = VK_PRESENT_MODE_FIFO_KHR;  // always there; paces the viewer to the display
  ci.clipped = VK_TRUE;
  VK_TRY(vkCreateSwapchainKHR(device_, &ci, nullptr, &swapchain_));
  vkGetSwapchainImagesKHR(device_, swapchain_, &n, nullptr);
  images_.resize(n);
  vkGetSwapchainImagesKHR(device_, swapchain_, &n, images_.data());
  VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  while (rendered_.size() < images_.size()) {
    VkSemaphore s = VK_NULL_HANDLE;
    VK_TRY(vkCreateSemaphore(device_, &si, nullptr, &s));
    rendered_.push_back(s);
  }

  if (!overlay_pass_) {
    VkAttachmentDescription color{};
    color.format = format_;
    color.samples = VK_SAMPLE_COUNT_1_BIT;
    color.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;  // over what persona drew
    color.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    color.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    color.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    color.initialLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    color.finalLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    VkSubpassDescription sub{};
    sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    sub.colorAttachmentCount = 1;
    sub.pColorAttachments = &ref;
    // persona's draw wrote the image before the pass; the overlay blends over it.
    VkSubpassDependency dep{VK_SUBPASS_EXTERNAL, 0, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                            VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                            VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, 0};
    VkRenderPassCreateInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    rp.attachmentCount = 1;
    rp.pAttachments = &color;
    rp.subpassCount = 1;
    rp.pSubpasses = &sub;
    rp.dependencyCount = 1;
    rp.pDependencies = &dep;
    VK_TRY(vkCreateRenderPass(device_, &rp, nullptr, &overlay_pass_));
  }
  for (VkImage image : images_) {
    VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vi.image = image;
    vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vi.format = format_;
    vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    VkImageView view = VK_NULL_HANDLE;
    VK_TRY(vkCreateImageView(device_, &vi, nullptr, &view));
    views_.push_back(view);
    VkFramebufferCreateInfo fb{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
    fb.renderPass = overlay_pass_;
    fb.attachmentCount = 1;
    fb.pAttachments = &view;
    fb.width = extent_.width;
    fb.height = extent_.height;
    fb.layers = 1;
    VkFramebuffer framebuffer = VK_NULL_HANDLE;
    VK_TRY(vkCreateFramebuffer(device_, &fb, nullptr, &framebuffer));
    framebuffers_.push_back(framebuffer);
  }

  VkImageCreateInfo di{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  di.imageType = VK_IMAGE_TYPE_2D;
  di.format = VK_FORMAT_D32_SFLOAT;
  di.extent = {extent_.width, extent_.height, 1};
  di.mipLevels = di.arrayLayers = 1;
  di.samples = VK_SAMPLE_COUNT_1_BIT;
  di.tiling = VK_IMAGE_TILING_OPTIMAL;
  di.usage = VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT;
  VK_TRY(vkCreateImage(device_, &di, nullptr, &depth_));
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(device_, depth_, &req);
  std::uint32_t type = 0;
  while (type < memory_.memoryTypeCount && !(req.memoryTypeBits & (1u << type))) ++type;
  VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO, nullptr, req.size, type};
  VK_TRY(vkAllocateMemory(device_, &mai, nullptr, &depth_memory_));
  VK_TRY(vkBindImageMemory(device_, depth_, depth_memory_, 0));
  VkImageViewCreateInfo dvi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  dvi.image = depth_;
  dvi.viewType = VK_IMAGE_VIEW_TYPE_2D;
  dvi.format = VK_FORMAT_D32_SFLOAT;
  dvi.subresourceRange = {VK_IMAGE_ASPECT_DEPTH_BIT, 0, 1, 0, 1};
  VK_TRY(vkCreateImageView(device_, &dvi, nullptr, &depth_view_));
  return {};
}

void VulkanWindow::destroy_swapchain() {
  if (!device_) return;
  vkDeviceWaitIdle(device_);
  for (VkFramebuffer f : framebuffers_) vkDestroyFramebuffer(device_, f, nullptr);
  for (VkImageView v : views_) vkDestroyImageView(device_, v, nullptr);
  framebuffers_.clear();
  views_.clear();
  images_.clear();
  if (depth_view_) vkDestroyImageView(device_, depth_view_, nullptr);
  if (depth_) vkDestroyImage(device_, depth_, nullptr);
  if (depth_memory_) vkFreeMemory(device_, depth_memory_, nullptr);
  depth_view_ = VK_NULL_HANDLE;
  depth_ = VK_NULL_HANDLE;
  depth_memory_ = VK_NULL_HANDLE;
  if (swapchain_) vkDestroySwapchainKHR(device_, swapchain_, nullptr);
  swapchain_ = VK_NULL_HANDLE;
}

VulkanWindow::~VulkanWindow() {
  destroy_swapchain();
  if (device_) {
    vkDestroyRenderPass(device_, overlay_pass_, nullptr);
    vkDestroyDescriptorPool(device_, descriptor_pool_, nullptr);
    vkDestroySemaphore(device_, acquired_, nullptr);
    for (VkSemaphore s : rendered_) vkDestroySemaphore(device_, s, nullptr);
    vkDestroyFence(device_, fence_, nullptr);
    vkDestroyCommandPool(device_, pool_, nullptr);
    vkDestroyDevice(device_, nullptr);
  }
  if (surface_) vkDestroySurfaceKHR(instance_, surface_, nullptr);
  if (messenger_) vkDestroyDebugUtilsMessengerEXT(instance_, messenger_, nullptr);
  if (instance_) vkDestroyInstance(instance_, nullptr);
  if (window_) glfwDestroyWindow(window_);
  glfwTerminate();
}

HostDevice VulkanWindow::host_device() const {
  return HostDevice{instance_, physical_, device_, queue_family_, queue_, vkGetInstanceProcAddr, vkGetDeviceProcAddr};
}

void VulkanWindow::wait_idle() const {
  if (device_) vkDeviceWaitIdle(device_);
}

Result<bool> VulkanWindow::begin_frame() {
  VK_TRY(vkWaitForFences(device_, 1, &fence_, VK_TRUE, UINT64_MAX));
  if (!swapchain_) {
    destroy_swapchain();
    if (auto ok = create_swapchain(); !ok) return ok.error();
    if (!swapchain_) return false;  // minimised
  }
  VkResult r = vkAcquireNextImageKHR(device_, swapchain_, UINT64_MAX, acquired_, VK_NULL_HANDLE, &image_);
  if (r == VK_ERROR_OUT_OF_DATE_KHR) {
    destroy_swapchain();
    return false;
  }
  if (r != VK_SUCCESS && r != VK_SUBOPTIMAL_KHR) return vk_error("vkAcquireNextImageKHR", r);
  VK_TRY(vkResetFences(device_, 1, &fence_));
  VK_TRY(vkResetCommandBuffer(cmd_, 0));
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO, nullptr,
                              VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT, nullptr};
  VK_TRY(vkBeginCommandBuffer(cmd_, &bi));
  image_barrier(cmd_, images_[image_], VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, 0,
                VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT);
  image_barrier(cmd_, depth_, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
                VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT, 0,
                VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT,
                VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT);
  return true;
}

RecordTarget VulkanWindow::record_target() const {
  RecordTarget t;
  t.color_view = views_[image_];
  t.color_format = format_;
  t.depth_view = depth_view_;
  t.depth_format = VK_FORMAT_D32_SFLOAT;
  t.width = extent_.width;
  t.height = extent_.height;
  t.clear = true;
  t.clear_color = {0.16f, 0.17f, 0.19f, 1.0f};
  return t;
}

void VulkanWindow::begin_overlay() {
  VkRenderPassBeginInfo rb{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  rb.renderPass = overlay_pass_;
  rb.framebuffer = framebuffers_[image_];
  rb.renderArea = {{0, 0}, extent_};
  vkCmdBeginRenderPass(cmd_, &rb, VK_SUBPASS_CONTENTS_INLINE);
}

Result<void> VulkanWindow::end_frame(std::vector<std::uint8_t>* screenshot) {
  vkCmdEndRenderPass(cmd_);
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  const VkDeviceSize bytes = VkDeviceSize(extent_.width) * extent_.height * 4;
  if (screenshot) {
    VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    bi.size = bytes;
    bi.usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    VK_TRY(vkCreateBuffer(device_, &bi, nullptr, &buffer));
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(device_, buffer, &req);
    const VkMemoryPropertyFlags want = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    std::uint32_t type = 0;
    while (type < memory_.memoryTypeCount &&
           !((req.memoryTypeBits & (1u << type)) && (memory_.memoryTypes[type].propertyFlags & want) == want))
      ++type;
    VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO, nullptr, req.size, type};
    VK_TRY(vkAllocateMemory(device_, &mai, nullptr, &memory));
    VK_TRY(vkBindBufferMemory(device_, buffer, memory, 0));
    image_barrier(cmd_, images_[image_], VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR,
                  VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                  VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {extent_.width, extent_.height, 1};
    vkCmdCopyImageToBuffer(cmd_, images_[image_], VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buffer, 1, &copy);
    image_barrier(cmd_, images_[image_], VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                  VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT,
                  VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 0);
  }
  VK_TRY(vkEndCommandBuffer(cmd_));
  const VkPipelineStageFlags wait_stage = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.waitSemaphoreCount = 1;
  si.pWaitSemaphores = &acquired_;
  si.pWaitDstStageMask = &wait_stage;
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd_;
  si.signalSemaphoreCount = 1;
  si.pSignalSemaphores = &rendered_[image_];
  VK_TRY(vkQueueSubmit(queue_, 1, &si, fence_));
  VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
  pi.waitSemaphoreCount = 1;
  pi.pWaitSemaphores = &rendered_[image_];
  pi.swapchainCount = 1;
  pi.pSwapchains = &swapchain_;
  pi.pImageIndices = &image_;
  const VkResult r = vkQueuePresentKHR(queue_, &pi);
  if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR) {
    destroy_swapchain();
  } else if (r != VK_SUCCESS) {
    return vk_error("vkQueuePresentKHR", r);
  }
  if (screenshot) {
    VK_TRY(vkWaitForFences(device_, 1, &fence_, VK_TRUE, UINT64_MAX));
    void* mapped = nullptr;
    VK_TRY(vkMapMemory(device_, memory, 0, bytes, 0, &mapped));
    screenshot->resize(bytes);
    std::memcpy(screenshot->data(), mapped, bytes);
    vkUnmapMemory(device_, memory);
    vkDestroyBuffer(device_, buffer, nullptr);
    vkFreeMemory(device_, memory, nullptr);
    if (format_ == VK_FORMAT_B8G8R8A8_SRGB)
      for (std::size_t i = 0; i < screenshot->size(); i += 4) std::swap((*screenshot)[i], (*screenshot)[i + 2]);
  }
  return {};
}

Result<VkCommandBuffer> VulkanWindow::begin_once() {
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO, nullptr, pool_,
                                 VK_COMMAND_BUFFER_LEVEL_PRIMARY, 1};
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  VK_TRY(vkAllocateCommandBuffers(device_, &ai, &cmd));
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO, nullptr,
                              VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT, nullptr};
  VK_TRY(vkBeginCommandBuffer(cmd, &bi));
  return cmd;
}

Result<void> VulkanWindow::end_once(VkCommandBuffer cmd) {
  VK_TRY(vkEndCommandBuffer(cmd));
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  VK_TRY(vkQueueSubmit(queue_, 1, &si, VK_NULL_HANDLE));
  VK_TRY(vkQueueWaitIdle(queue_));
  vkFreeCommandBuffers(device_, pool_, 1, &cmd);
  return {};
}

}  // namespace persona::viewer
