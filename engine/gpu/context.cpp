#include "context.h"

#include <cstdlib>
#include <cstring>
#include <vector>

#include "persona/core/log.h"
#include "vk_check.h"

namespace persona::gpu {
namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

VKAPI_ATTR VkBool32 VKAPI_CALL on_debug_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                 VkDebugUtilsMessageTypeFlagsEXT /*types*/,
                                                 const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                 void* user) {
  auto* log_counts = static_cast<ValidationLog*>(user);
  const char* msg = (data && data->pMessage) ? data->pMessage : "(no message)";
  if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) {
    ++log_counts->errors;
    log::error("vulkan validation: {}", msg);
  } else if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
    ++log_counts->warnings;
    log::warn("vulkan validation: {}", msg);
  } else {
    ++log_counts->infos;
    log::debug("vulkan: {}", msg);
  }
  return VK_FALSE;
}

bool has_layer(const char* name) {
  std::uint32_t n = 0;
  vkEnumerateInstanceLayerProperties(&n, nullptr);
  std::vector<VkLayerProperties> layers(n);
  vkEnumerateInstanceLayerProperties(&n, layers.data());
  for (const auto& l : layers)
    if (std::strcmp(l.layerName, name) == 0) return true;
  return false;
}

bool has_instance_extension(const char* layer, const char* name) {
  std::uint32_t n = 0;
  vkEnumerateInstanceExtensionProperties(layer, &n, nullptr);
  std::vector<VkExtensionProperties> exts(n);
  vkEnumerateInstanceExtensionProperties(layer, &n, exts.data());
  for (const auto& e : exts)
    if (std::strcmp(e.extensionName, name) == 0) return true;
  return false;
}

bool has_device_extension(VkPhysicalDevice pd, const char* name) {
  std::uint32_t n = 0;
  vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, nullptr);
  std::vector<VkExtensionProperties> exts(n);
  vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, exts.data());
  for (const auto& e : exts)
    if (std::strcmp(e.extensionName, name) == 0) return true;
  return false;
}

// A queue family with graphics and compute, or UINT32_MAX.
std::uint32_t pick_queue_family(VkPhysicalDevice pd) {
  std::uint32_t n = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, nullptr);
  std::vector<VkQueueFamilyProperties> families(n);
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, families.data());
  for (std::uint32_t i = 0; i < n; ++i) {
    const VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
    if ((families[i].queueFlags & need) == need) return i;
  }
  return UINT32_MAX;
}

// Vulkan 1.3 has dynamic rendering in core; 1.2 needs the KHR extension.
bool supports_dynamic_rendering(VkPhysicalDevice pd, std::uint32_t api) {
  if (api < VK_API_VERSION_1_2) return false;
  if (api < VK_API_VERSION_1_3 && !has_device_extension(pd, VK_KHR_DYNAMIC_RENDERING_EXTENSION_NAME)) return false;
  VkPhysicalDeviceDynamicRenderingFeatures dr{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DYNAMIC_RENDERING_FEATURES};
  VkPhysicalDeviceFeatures2 f2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
  f2.pNext = &dr;
  vkGetPhysicalDeviceFeatures2(pd, &f2);
  return dr.dynamicRendering == VK_TRUE;
}

int device_rank(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 0;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 1;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 3;
    default: return 4;
  }
}

}  // namespace

std::unique_ptr<Context> Context::create(const EngineConfig& config) {
  std::unique_ptr<Context> ctx(new Context());
  if (config.host)
    ctx->adopt(*config.host);
  else
    ctx->create_own(config);
  ctx->finish_setup();
  return ctx;
}

void Context::create_own(const EngineConfig& config) {
  owns_ = true;
  if (volkInitialize() != VK_SUCCESS)
    fail(ErrorCode::device, "the Vulkan loader (libvulkan.so.1) was not found; install a Vulkan driver "
                            "(for a CPU device: mesa-vulkan-drivers)");
  std::uint32_t loader_api = volkGetInstanceVersion();
  if (loader_api < VK_API_VERSION_1_2)
    fail(ErrorCode::device, "the Vulkan loader supports only Vulkan " + std::to_string(VK_API_VERSION_MAJOR(loader_api)) +
                                "." + std::to_string(VK_API_VERSION_MINOR(loader_api)) + "; persona needs 1.2");

  std::vector<const char*> layers;
  std::vector<const char*> extensions;
  bool debug_utils = false;
  bool sync_validation = false;
  if (config.validation) {
    if (!has_layer(kValidationLayer))
      fail(ErrorCode::not_found, std::string("validation was requested but ") + kValidationLayer +
                                     " is not installed (Debian: vulkan-validationlayers)");
    layers.push_back(kValidationLayer);
    debug_utils = has_instance_extension(nullptr, VK_EXT_DEBUG_UTILS_EXTENSION_NAME) ||
                  has_instance_extension(kValidationLayer, VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    if (!debug_utils) fail(ErrorCode::not_found, "validation needs VK_EXT_debug_utils, which is missing");
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    sync_validation = has_instance_extension(kValidationLayer, VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);
    if (sync_validation) extensions.push_back(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);
  }

  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "persona";
  app.pEngineName = "persona";
  app.apiVersion = loader_api >= VK_API_VERSION_1_3 ? VK_API_VERSION_1_3 : VK_API_VERSION_1_2;

  VkDebugUtilsMessengerCreateInfoEXT messenger_info{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  messenger_info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT |
                                   VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                                   VK_DEBUG_UTILS_MESSAGE_SEVERITY_INFO_BIT_EXT;
  messenger_info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                               VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                               VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  messenger_info.pfnUserCallback = on_debug_message;
  messenger_info.pUserData = log_.get();

  VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
  VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
  features.enabledValidationFeatureCount = 1;
  features.pEnabledValidationFeatures = enables;

  VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ici.pApplicationInfo = &app;
  ici.enabledLayerCount = static_cast<std::uint32_t>(layers.size());
  ici.ppEnabledLayerNames = layers.data();
  ici.enabledExtensionCount = static_cast<std::uint32_t>(extensions.size());
  ici.ppEnabledExtensionNames = extensions.data();
  if (debug_utils) {
    ici.pNext = &messenger_info;
    if (sync_validation) messenger_info.pNext = &features;
  }
  VkResult r = vkCreateInstance(&ici, nullptr, &instance_);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER || r == VK_ERROR_INITIALIZATION_FAILED)
    fail(ErrorCode::device, std::string("no Vulkan driver could be loaded (vkCreateInstance: ") + vk_result_name(r) +
                                "); check the Vulkan driver install or VK_ICD_FILENAMES");
  vk_check(r, "vkCreateInstance");
  volkLoadInstanceOnly(instance_);
  destroy_instance_ = vkDestroyInstance;
  destroy_messenger_ = vkDestroyDebugUtilsMessengerEXT;
  if (debug_utils) {
    messenger_info.pNext = nullptr;
    vk_check(vkCreateDebugUtilsMessengerEXT(instance_, &messenger_info, nullptr, &messenger_), "vkCreateDebugUtilsMessengerEXT");
  }

  std::uint32_t n = 0;
  vkEnumeratePhysicalDevices(instance_, &n, nullptr);
  std::vector<VkPhysicalDevice> devices(n);
  vkEnumeratePhysicalDevices(instance_, &n, devices.data());
  if (n == 0) fail(ErrorCode::device, "no Vulkan device found (VK_ICD_FILENAMES may point to a missing driver)");

  int best_rank = 1 << 30;
  std::string seen;
  for (VkPhysicalDevice pd : devices) {
    VkPhysicalDeviceProperties p{};
    vkGetPhysicalDeviceProperties(pd, &p);
    seen += seen.empty() ? "" : ", ";
    seen += p.deviceName;
    if (!config.device_name.empty() && std::string(p.deviceName).find(config.device_name) == std::string::npos) continue;
    if (pick_queue_family(pd) == UINT32_MAX || !supports_dynamic_rendering(pd, p.apiVersion)) continue;
    int rank = device_rank(p.deviceType);
    if (rank < best_rank) {
      best_rank = rank;
      physical_ = pd;
    }
  }
  if (physical_ == VK_NULL_HANDLE) {
    if (!config.device_name.empty())
      fail(ErrorCode::not_found, "no usable Vulkan device named like '" + config.device_name + "' (found: " + seen + ")");
    fail(ErrorCode::device, "no Vulkan device with Vulkan 1.2, dynamic rendering and a graphics+compute queue (found: " +
                                seen + ")");
  }
  queue_family_ = pick_queue_family(physical_);
  VkPhysicalDeviceProperties p{};
  vkGetPhysicalDeviceProperties(physical_, &p);

  float priority = 1.0f;
  VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  qci.queueFamilyIndex = queue_family_;
  qci.queueCount = 1;
  qci.pQueuePriorities = &priority;

  VkPhysicalDeviceDynamicRenderingFeatures dr{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DYNAMIC_RENDERING_FEATURES};
  dr.dynamicRendering = VK_TRUE;
  std::vector<const char*> dev_exts;
  if (p.apiVersion < VK_API_VERSION_1_3) dev_exts.push_back(VK_KHR_DYNAMIC_RENDERING_EXTENSION_NAME);
  VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  dci.pNext = &dr;
  dci.queueCreateInfoCount = 1;
  dci.pQueueCreateInfos = &qci;
  dci.enabledExtensionCount = static_cast<std::uint32_t>(dev_exts.size());
  dci.ppEnabledExtensionNames = dev_exts.data();
  vk_check(vkCreateDevice(physical_, &dci, nullptr, &device_), "vkCreateDevice");
  volkLoadDeviceTable(&table_, device_);
  table_.vkGetDeviceQueue(device_, queue_family_, 0, &queue_);
  log::info("vulkan: {} (Vulkan {}.{}.{}){}", p.deviceName, VK_API_VERSION_MAJOR(p.apiVersion),
            VK_API_VERSION_MINOR(p.apiVersion), VK_API_VERSION_PATCH(p.apiVersion),
            config.validation ? (sync_validation ? ", validation + sync validation on" : ", validation on") : "");
}

void Context::adopt(const HostDevice& host) {
  owns_ = false;
  if (!host.instance || !host.physical_device || !host.device || !host.queue || !host.get_instance_proc_addr ||
      !host.get_device_proc_addr)
    fail(ErrorCode::invalid_argument, "HostDevice needs instance, physical device, device, queue and both proc-addr functions");
  instance_ = host.instance;
  physical_ = host.physical_device;
  device_ = host.device;
  queue_family_ = host.queue_family;
  queue_ = host.queue;
  volkInitializeCustom(host.get_instance_proc_addr);
  volkLoadInstanceOnly(instance_);
  // volk fills the device table through this global; use the host's own entry point.
  vkGetDeviceProcAddr = host.get_device_proc_addr;
  volkLoadDeviceTable(&table_, device_);
  VkPhysicalDeviceProperties p{};
  vkGetPhysicalDeviceProperties(physical_, &p);
  log::info("vulkan: adopted the host's device {}", p.deviceName);
}

void Context::finish_setup() {
  vkGetPhysicalDeviceProperties(physical_, &properties_);
  std::uint32_t n = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(physical_, &n, nullptr);
  std::vector<VkQueueFamilyProperties> families(n);
  vkGetPhysicalDeviceQueueFamilyProperties(physical_, &n, families.data());
  if (queue_family_ >= n) fail(ErrorCode::invalid_argument, "HostDevice queue family index is out of range");
  timestamps_ = families[queue_family_].timestampValidBits > 0 && properties_.limits.timestampPeriod > 0.0f;
  begin_rendering = table_.vkCmdBeginRendering ? table_.vkCmdBeginRendering : table_.vkCmdBeginRenderingKHR;
  end_rendering = table_.vkCmdEndRendering ? table_.vkCmdEndRendering : table_.vkCmdEndRenderingKHR;
  if (!begin_rendering || !end_rendering)
    fail(ErrorCode::unsupported, "the device has no dynamic rendering (Vulkan 1.3 or VK_KHR_dynamic_rendering)");
}

Context::~Context() {
  if (!owns_) return;
  if (device_) {
    table_.vkDeviceWaitIdle(device_);
    table_.vkDestroyDevice(device_, nullptr);
  }
  if (messenger_ && destroy_messenger_) destroy_messenger_(instance_, messenger_, nullptr);
  if (instance_ && destroy_instance_) destroy_instance_(instance_, nullptr);
}

const char* vk_result_name(VkResult r) {
  switch (r) {
    case VK_SUCCESS: return "VK_SUCCESS";
    case VK_NOT_READY: return "VK_NOT_READY";
    case VK_TIMEOUT: return "VK_TIMEOUT";
    case VK_ERROR_OUT_OF_HOST_MEMORY: return "VK_ERROR_OUT_OF_HOST_MEMORY";
    case VK_ERROR_OUT_OF_DEVICE_MEMORY: return "VK_ERROR_OUT_OF_DEVICE_MEMORY";
    case VK_ERROR_INITIALIZATION_FAILED: return "VK_ERROR_INITIALIZATION_FAILED";
    case VK_ERROR_DEVICE_LOST: return "VK_ERROR_DEVICE_LOST";
    case VK_ERROR_MEMORY_MAP_FAILED: return "VK_ERROR_MEMORY_MAP_FAILED";
    case VK_ERROR_LAYER_NOT_PRESENT: return "VK_ERROR_LAYER_NOT_PRESENT";
    case VK_ERROR_EXTENSION_NOT_PRESENT: return "VK_ERROR_EXTENSION_NOT_PRESENT";
    case VK_ERROR_FEATURE_NOT_PRESENT: return "VK_ERROR_FEATURE_NOT_PRESENT";
    case VK_ERROR_INCOMPATIBLE_DRIVER: return "VK_ERROR_INCOMPATIBLE_DRIVER";
    case VK_ERROR_TOO_MANY_OBJECTS: return "VK_ERROR_TOO_MANY_OBJECTS";
    case VK_ERROR_FORMAT_NOT_SUPPORTED: return "VK_ERROR_FORMAT_NOT_SUPPORTED";
    case VK_ERROR_OUT_OF_POOL_MEMORY: return "VK_ERROR_OUT_OF_POOL_MEMORY";
    default: return "VkResult error";
  }
}

}  // namespace persona::gpu
