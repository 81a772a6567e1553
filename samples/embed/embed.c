/* embed: the smallest host that embeds persona the way a game engine does.
 *
 * The host owns everything Vulkan: the instance, the device, the queue, the images, the command
 * buffer. persona borrows the device (PERSONA_RENDER_HOST_DEVICE) and only records commands into the
 * host's command buffer; it never submits. Speech goes in from a second thread, the way a game's
 * audio thread hands over what it plays; the main thread renders and writes each frame as a PNG.
 *
 *   embed <speech.wav> <out_dir> [--script TEXT] [--frames N] [--width W --height H] ...
 *
 * Read top to bottom: options, WAV reader, instance, device, images, runtime, audio thread, camera,
 * frame loop (record, submit, read back, PNG), teardown. */
#define _POSIX_C_SOURCE 200809L /* clock_nanosleep, mkdir */

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include <persona/persona.h> /* includes vulkan/vulkan.h */
/* Debian's libstb already contains the implementation: include the declarations only. */
#include <stb/stb_image_write.h>

#define FRAME_RATE 30.0  /* rendered frames (and face states) per second of audio */
#define CHUNK_MS 10      /* the audio thread's buffer: what a game's mixer hands over at a time */

/* ---------------------------------------------------------------------------------------------- */
/* Errors: every call is checked; a failure says which call and why, and the program exits 1.      */

static const char* vk_result_name(VkResult r) {
  switch (r) {
    case VK_SUCCESS: return "VK_SUCCESS";
    case VK_NOT_READY: return "VK_NOT_READY";
    case VK_TIMEOUT: return "VK_TIMEOUT";
    case VK_INCOMPLETE: return "VK_INCOMPLETE";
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
    default: return "VkResult error";
  }
}

static void vk_check(VkResult r, const char* what) {
  if (r == VK_SUCCESS) return;
  fprintf(stderr, "embed: %s failed: %s (%d)\n", what, vk_result_name(r), (int)r);
  exit(1);
}

/* persona_last_error() is per thread: call this on the thread that made the call. */
static void persona_check(persona_status s, const char* what) {
  if (s == PERSONA_OK) return;
  fprintf(stderr, "embed: %s failed: %s: %s\n", what, persona_status_name(s), persona_last_error());
  exit(1);
}

static void fail(const char* message) {
  fprintf(stderr, "embed: %s\n", message);
  exit(1);
}

/* ---------------------------------------------------------------------------------------------- */
/* Options.                                                                                         */

typedef struct options {
  const char* wav_path;
  const char* out_dir;
  const char* script;  /* the line being spoken; NULL: persona recognises the words */
  int frames;          /* 0: the audio's length at FRAME_RATE, plus half a second for the rest */
  uint32_t width, height;
  float eye[3], target[3], fov_y_deg; /* the camera, in the avatar's frame (metres, y up, +Z front) */
  bool unpaced;        /* push the audio as fast as possible instead of in real time */
} options;

static void usage(FILE* to) {
  fprintf(to,
          "usage: embed <speech.wav> <out_dir> [options]\n"
          "  Animates persona's avatar from 16-bit PCM speech (any rate, 1-2 channels) on a Vulkan\n"
          "  device this program creates, and writes out_dir/frame_NNNN.png.\n"
          "options:\n"
          "  --script TEXT       the words being spoken (better timing than recognition)\n"
          "  --frames N          frames to render at 30 per second of audio (default: the audio's\n"
          "                      length plus half a second)\n"
          "  --width W, --height H   image size in pixels (default 512 x 512)\n"
          "  --eye X,Y,Z         camera position in metres (default 0,-0.02,0.7: in front of the face;\n"
          "                      the reference head's origin is between the ear canals, +Z its front)\n"
          "  --target X,Y,Z      the point the camera looks at (default 0,-0.02,0)\n"
          "  --fov DEGREES       vertical field of view (default 30)\n"
          "  --unpaced           push the audio as fast as it can be read, not in real time; each\n"
          "                      frame then waits for the face state of its time\n"
          "  --help              this text\n"
          "environment:\n"
          "  PERSONA_EMBED_VALIDATION=1   enable VK_LAYER_KHRONOS_validation with a debug messenger;\n"
          "                               any warning or error makes the exit status 1\n");
}

static bool parse_vec3(const char* text, float out[3]) {
  char tail;
  return sscanf(text, "%f,%f,%f%c", &out[0], &out[1], &out[2], &tail) == 3;
}

static bool parse_positive(const char* text, long max, long* out) {
  char* end = NULL;
  errno = 0;
  long v = strtol(text, &end, 10);
  if (errno || end == text || *end || v < 1 || v > max) return false;
  *out = v;
  return true;
}

static options parse_options(int argc, char** argv) {
  options o = {.width = 512, .height = 512, .eye = {0.0f, -0.02f, 0.7f}, .target = {0.0f, -0.02f, 0.0f},
               .fov_y_deg = 30.0f};
  int positional = 0;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const char* value = i + 1 < argc ? argv[i + 1] : NULL;
    long n = 0;
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      usage(stdout);
      exit(0);
    } else if (!strcmp(a, "--unpaced")) {
      o.unpaced = true;
      continue;
    } else if (a[0] == '-' && a[1] == '-' && !value) {
      fprintf(stderr, "embed: %s needs a value\n", a);
      exit(2);
    }
    if (!strcmp(a, "--script")) {
      o.script = value;
    } else if (!strcmp(a, "--frames") && parse_positive(value, 1000000, &n)) {
      o.frames = (int)n;
    } else if (!strcmp(a, "--width") && parse_positive(value, 8192, &n)) {
      o.width = (uint32_t)n;
    } else if (!strcmp(a, "--height") && parse_positive(value, 8192, &n)) {
      o.height = (uint32_t)n;
    } else if (!strcmp(a, "--eye") && parse_vec3(value, o.eye)) {
    } else if (!strcmp(a, "--target") && parse_vec3(value, o.target)) {
    } else if (!strcmp(a, "--fov") && sscanf(value, "%f", &o.fov_y_deg) == 1 && o.fov_y_deg > 1.0f &&
               o.fov_y_deg < 170.0f) {
    } else if (a[0] == '-' && a[1] == '-') {
      fprintf(stderr, "embed: bad option or value: %s %s (see --help)\n", a, value);
      exit(2);
    } else {
      if (positional == 0) o.wav_path = a;
      else if (positional == 1) o.out_dir = a;
      else {
        fprintf(stderr, "embed: unexpected argument '%s' (see --help)\n", a);
        exit(2);
      }
      ++positional;
      continue;
    }
    ++i; /* the option's value */
  }
  if (positional != 2) {
    usage(stderr);
    exit(2);
  }
  return o;
}

/* ---------------------------------------------------------------------------------------------- */
/* WAV: a RIFF file is a list of chunks; only "fmt " and "data" matter here, everything else (LIST,  */
/* fact, cue ...) is skipped by its size. Only what persona_push_audio_s16 takes is accepted.       */

typedef struct wav_audio {
  int16_t* samples; /* interleaved */
  size_t frames;
  int rate;
  int channels;
} wav_audio;

static uint32_t le16(const uint8_t* p) { return (uint32_t)p[0] | (uint32_t)p[1] << 8; }
static uint32_t le32(const uint8_t* p) { return le16(p) | le16(p + 2) << 16; }

static bool wav_refuse(const char* path, const char* why) {
  fprintf(stderr, "embed: %s: %s\n", path, why);
  return false;
}

static bool read_wav(const char* path, wav_audio* out) {
  FILE* f = fopen(path, "rb");
  if (!f) return wav_refuse(path, strerror(errno));
  uint8_t* bytes = NULL;
  size_t size = 0, cap = 0, n = 0;
  do { /* read it all: speech lines are small */
    if (size == cap) {
      cap = cap ? cap * 2 : 1 << 16;
      uint8_t* grown = realloc(bytes, cap);
      if (!grown) {
        free(bytes);
        fclose(f);
        return wav_refuse(path, "out of memory");
      }
      bytes = grown;
    }
    n = fread(bytes + size, 1, cap - size, f);
    size += n;
  } while (n > 0);
  bool read_error = ferror(f);
  fclose(f);
  if (read_error) {
    free(bytes);
    return wav_refuse(path, "read error");
  }

  bool ok = false;
  const uint8_t* fmt = NULL;
  const uint8_t* data = NULL;
  uint32_t fmt_size = 0, data_size = 0;
  if (size < 12 || memcmp(bytes, "RIFF", 4) || memcmp(bytes + 8, "WAVE", 4)) {
    wav_refuse(path, "not a RIFF/WAVE file");
    goto done;
  }
  for (size_t at = 12; at + 8 <= size;) {
    const uint8_t* id = bytes + at;
    uint32_t chunk = le32(bytes + at + 4);
    if (chunk > size - at - 8) {
      wav_refuse(path, "a chunk runs past the end of the file (truncated?)");
      goto done;
    }
    if (!memcmp(id, "fmt ", 4)) fmt = bytes + at + 8, fmt_size = chunk;
    if (!memcmp(id, "data", 4)) data = bytes + at + 8, data_size = chunk;
    at += 8 + (size_t)chunk + (chunk & 1u); /* chunks are padded to even sizes */
  }
  if (!fmt || fmt_size < 16 || !data) {
    wav_refuse(path, "no 'fmt ' or no 'data' chunk");
    goto done;
  }
  uint32_t tag = le16(fmt), channels = le16(fmt + 2), rate = le32(fmt + 4), align = le16(fmt + 12),
           bits = le16(fmt + 14);
  if (tag == 0xFFFEu && fmt_size >= 26) tag = le16(fmt + 24); /* WAVE_FORMAT_EXTENSIBLE: the sub-format */
  if (tag != 1u) {
    wav_refuse(path, "not integer PCM (float, A-law, ADPCM ... are not read here)");
    goto done;
  }
  if (bits != 16u) {
    wav_refuse(path, "not 16-bit samples (convert it, e.g. sox in.wav -b 16 out.wav)");
    goto done;
  }
  if (channels < 1u || channels > 2u || align != channels * 2u || rate < 1000u || rate > 384000u) {
    wav_refuse(path, "needs 1 or 2 channels at 1 kHz to 384 kHz");
    goto done;
  }
  out->channels = (int)channels;
  out->rate = (int)rate;
  out->frames = data_size / align;
  if (out->frames == 0) {
    wav_refuse(path, "the data chunk is empty");
    goto done;
  }
  out->samples = malloc(out->frames * channels * sizeof(int16_t));
  if (!out->samples) {
    wav_refuse(path, "out of memory");
    goto done;
  }
  for (size_t i = 0; i < out->frames * channels; ++i) /* little-endian on every host */
    out->samples[i] = (int16_t)le16(data + 2 * i);
  ok = true;
done:
  free(bytes);
  return ok;
}

/* ---------------------------------------------------------------------------------------------- */
/* Instance. With PERSONA_EMBED_VALIDATION=1 the validation layer (with synchronization validation)  */
/* and a debug messenger that counts every warning and error: a host's mistakes and persona's alike. */

static atomic_uint validation_messages;

static VKAPI_ATTR VkBool32 VKAPI_CALL on_debug_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                      VkDebugUtilsMessageTypeFlagsEXT type,
                                                      const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                      void* user) {
  (void)user;
  const bool error = severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  /* General warnings are the loader's notes (e.g. that VK_INSTANCE_LAYERS added a layer): shown, not
   * counted. Everything the layer finds (validation, performance) and every error is counted. */
  const bool counted = error || (type & ~VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT);
  if (counted) atomic_fetch_add(&validation_messages, 1u);
  fprintf(stderr, "vulkan %s: %s\n", error ? "error" : counted ? "warning" : "note", data->pMessage);
  return VK_FALSE; /* never abort the call */
}

static const VkDebugUtilsMessengerCreateInfoEXT messenger_info = {
    .sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT,
    .messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT,
    .messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                   VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT,
    .pfnUserCallback = on_debug_message,
};

static bool layer_has_extension(const char* layer, const char* extension) {
  uint32_t n = 0;
  vk_check(vkEnumerateInstanceExtensionProperties(layer, &n, NULL), "vkEnumerateInstanceExtensionProperties");
  VkExtensionProperties* all = calloc(n ? n : 1, sizeof *all);
  if (!all) fail("out of memory");
  vk_check(vkEnumerateInstanceExtensionProperties(layer, &n, all), "vkEnumerateInstanceExtensionProperties");
  bool found = false;
  for (uint32_t i = 0; i < n && !found; ++i) found = !strcmp(all[i].extensionName, extension);
  free(all);
  return found;
}

static VkInstance create_instance(bool validation, VkDebugUtilsMessengerEXT* messenger) {
  uint32_t loader = 0;
  vk_check(vkEnumerateInstanceVersion(&loader), "vkEnumerateInstanceVersion");
  if (loader < VK_API_VERSION_1_3) fail("the Vulkan loader is older than 1.3");

  const char* layers[] = {"VK_LAYER_KHRONOS_validation"};
  const char* extensions[2] = {VK_EXT_DEBUG_UTILS_EXTENSION_NAME, VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME};
  uint32_t extension_count = 0;
  VkValidationFeatureEnableEXT sync = VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT;
  VkValidationFeaturesEXT features = {.sType = VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT,
                                      .enabledValidationFeatureCount = 1,
                                      .pEnabledValidationFeatures = &sync};
  VkDebugUtilsMessengerCreateInfoEXT chained = messenger_info; /* also covers create/destroy itself */
  if (validation) {
    uint32_t n = 0;
    vk_check(vkEnumerateInstanceLayerProperties(&n, NULL), "vkEnumerateInstanceLayerProperties");
    VkLayerProperties* all = calloc(n ? n : 1, sizeof *all);
    if (!all) fail("out of memory");
    vk_check(vkEnumerateInstanceLayerProperties(&n, all), "vkEnumerateInstanceLayerProperties");
    bool found = false;
    for (uint32_t i = 0; i < n && !found; ++i) found = !strcmp(all[i].layerName, layers[0]);
    free(all);
    if (!found) fail("PERSONA_EMBED_VALIDATION=1 but VK_LAYER_KHRONOS_validation is not installed");
    extension_count = 1;
    if (layer_has_extension(layers[0], VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME)) {
      extension_count = 2;
      chained.pNext = &features;
    }
  }

  VkApplicationInfo app = {.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO,
                           .pApplicationName = "persona embed",
                           .apiVersion = VK_API_VERSION_1_3};
  VkInstanceCreateInfo info = {.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO,
                               .pNext = validation ? &chained : NULL,
                               .pApplicationInfo = &app,
                               .enabledLayerCount = validation ? 1u : 0u,
                               .ppEnabledLayerNames = layers,
                               .enabledExtensionCount = extension_count,
                               .ppEnabledExtensionNames = extensions};
  VkInstance instance = VK_NULL_HANDLE;
  vk_check(vkCreateInstance(&info, NULL, &instance), "vkCreateInstance (is a Vulkan driver installed?)");

  *messenger = VK_NULL_HANDLE;
  if (validation) {
    PFN_vkCreateDebugUtilsMessengerEXT create =
        (PFN_vkCreateDebugUtilsMessengerEXT)vkGetInstanceProcAddr(instance, "vkCreateDebugUtilsMessengerEXT");
    if (!create) fail("vkCreateDebugUtilsMessengerEXT is missing");
    vk_check(create(instance, &messenger_info, NULL, messenger), "vkCreateDebugUtilsMessengerEXT");
  }
  return instance;
}

/* ---------------------------------------------------------------------------------------------- */
/* Physical device: persona needs one queue with graphics and compute (it deforms with a compute    */
/* dispatch, then draws) and Vulkan 1.3's dynamic rendering. Discrete GPUs first, the CPU (lavapipe) */
/* last.                                                                                             */

#define COLOR_FORMAT VK_FORMAT_R8G8B8A8_SRGB
#define DEPTH_FORMAT VK_FORMAT_D32_SFLOAT

static uint32_t graphics_compute_family(VkPhysicalDevice pd) {
  uint32_t n = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, NULL);
  VkQueueFamilyProperties families[32];
  if (n > 32) n = 32;
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, families);
  const VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
  for (uint32_t i = 0; i < n; ++i)
    if ((families[i].queueFlags & need) == need) return i;
  return UINT32_MAX;
}

static bool usable(VkPhysicalDevice pd) {
  VkPhysicalDeviceProperties p;
  vkGetPhysicalDeviceProperties(pd, &p);
  if (p.apiVersion < VK_API_VERSION_1_3 || graphics_compute_family(pd) == UINT32_MAX) return false;
  VkPhysicalDeviceVulkan13Features v13 = {.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
  VkPhysicalDeviceFeatures2 f2 = {.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, .pNext = &v13};
  vkGetPhysicalDeviceFeatures2(pd, &f2);
  VkFormatProperties color, depth;
  vkGetPhysicalDeviceFormatProperties(pd, COLOR_FORMAT, &color);
  vkGetPhysicalDeviceFormatProperties(pd, DEPTH_FORMAT, &depth);
  const VkFormatFeatureFlags color_need = VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BIT | VK_FORMAT_FEATURE_TRANSFER_SRC_BIT;
  return v13.dynamicRendering && (color.optimalTilingFeatures & color_need) == color_need &&
         (depth.optimalTilingFeatures & VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT);
}

static VkPhysicalDevice pick_physical_device(VkInstance instance) {
  uint32_t n = 0;
  vk_check(vkEnumeratePhysicalDevices(instance, &n, NULL), "vkEnumeratePhysicalDevices");
  VkPhysicalDevice devices[16];
  if (n > 16) n = 16;
  VkResult r = vkEnumeratePhysicalDevices(instance, &n, devices);
  if (r != VK_INCOMPLETE) vk_check(r, "vkEnumeratePhysicalDevices");
  static const VkPhysicalDeviceType preference[] = {VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU,
                                                    VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU,
                                                    VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU, VK_PHYSICAL_DEVICE_TYPE_CPU,
                                                    VK_PHYSICAL_DEVICE_TYPE_OTHER};
  for (size_t k = 0; k < sizeof preference / sizeof preference[0]; ++k)
    for (uint32_t i = 0; i < n; ++i) {
      VkPhysicalDeviceProperties p;
      vkGetPhysicalDeviceProperties(devices[i], &p);
      if (p.deviceType == preference[k] && usable(devices[i])) {
        printf("embed: Vulkan device %s\n", p.deviceName);
        return devices[i];
      }
    }
  fail("no Vulkan 1.3 device with dynamic rendering and a graphics+compute queue");
  return VK_NULL_HANDLE;
}

/* Device: one queue, dynamicRendering on. persona needs nothing more. */
static VkDevice create_device(VkPhysicalDevice pd, uint32_t family, VkQueue* queue) {
  const float priority = 1.0f;
  VkDeviceQueueCreateInfo queue_info = {.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO,
                                        .queueFamilyIndex = family,
                                        .queueCount = 1,
                                        .pQueuePriorities = &priority};
  VkPhysicalDeviceVulkan13Features v13 = {.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES,
                                          .dynamicRendering = VK_TRUE};
  VkDeviceCreateInfo info = {.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO,
                             .pNext = &v13,
                             .queueCreateInfoCount = 1,
                             .pQueueCreateInfos = &queue_info};
  VkDevice device = VK_NULL_HANDLE;
  vk_check(vkCreateDevice(pd, &info, NULL, &device), "vkCreateDevice");
  vkGetDeviceQueue(device, family, 0, queue);
  return device;
}

/* ---------------------------------------------------------------------------------------------- */
/* Images the host owns: the colour and depth attachments persona draws into, and a host-visible    */
/* buffer the colour image is copied into for the PNG.                                              */

typedef struct render_targets {
  VkImage color, depth;
  VkDeviceMemory color_memory, depth_memory, readback_memory;
  VkImageView color_view, depth_view;
  VkBuffer readback;
  void* mapped;
  uint32_t width, height;
} render_targets;

static uint32_t memory_type(VkPhysicalDevice pd, uint32_t allowed, VkMemoryPropertyFlags want) {
  VkPhysicalDeviceMemoryProperties mp;
  vkGetPhysicalDeviceMemoryProperties(pd, &mp);
  for (uint32_t i = 0; i < mp.memoryTypeCount; ++i)
    if ((allowed & (1u << i)) && (mp.memoryTypes[i].propertyFlags & want) == want) return i;
  fail("no suitable Vulkan memory type");
  return 0;
}

static void create_image(VkPhysicalDevice pd, VkDevice device, VkFormat format, VkImageUsageFlags usage,
                         VkImageAspectFlags aspect, uint32_t width, uint32_t height, VkImage* image,
                         VkDeviceMemory* memory, VkImageView* view) {
  VkImageCreateInfo info = {.sType = VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO,
                            .imageType = VK_IMAGE_TYPE_2D,
                            .format = format,
                            .extent = {width, height, 1},
                            .mipLevels = 1,
                            .arrayLayers = 1,
                            .samples = VK_SAMPLE_COUNT_1_BIT,
                            .tiling = VK_IMAGE_TILING_OPTIMAL,
                            .usage = usage,
                            .sharingMode = VK_SHARING_MODE_EXCLUSIVE,
                            .initialLayout = VK_IMAGE_LAYOUT_UNDEFINED};
  vk_check(vkCreateImage(device, &info, NULL, image), "vkCreateImage");
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(device, *image, &req);
  VkMemoryAllocateInfo alloc = {.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO,
                                .allocationSize = req.size,
                                .memoryTypeIndex =
                                    memory_type(pd, req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT)};
  vk_check(vkAllocateMemory(device, &alloc, NULL, memory), "vkAllocateMemory (image)");
  vk_check(vkBindImageMemory(device, *image, *memory, 0), "vkBindImageMemory");
  VkImageViewCreateInfo view_info = {.sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO,
                                     .image = *image,
                                     .viewType = VK_IMAGE_VIEW_TYPE_2D,
                                     .format = format,
                                     .subresourceRange = {aspect, 0, 1, 0, 1}};
  vk_check(vkCreateImageView(device, &view_info, NULL, view), "vkCreateImageView");
}

static render_targets create_targets(VkPhysicalDevice pd, VkDevice device, uint32_t width, uint32_t height) {
  render_targets t = {.width = width, .height = height};
  create_image(pd, device, COLOR_FORMAT, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
               VK_IMAGE_ASPECT_COLOR_BIT, width, height, &t.color, &t.color_memory, &t.color_view);
  create_image(pd, device, DEPTH_FORMAT, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, VK_IMAGE_ASPECT_DEPTH_BIT,
               width, height, &t.depth, &t.depth_memory, &t.depth_view);

  VkBufferCreateInfo info = {.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO,
                             .size = (VkDeviceSize)width * height * 4,
                             .usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                             .sharingMode = VK_SHARING_MODE_EXCLUSIVE};
  vk_check(vkCreateBuffer(device, &info, NULL, &t.readback), "vkCreateBuffer");
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(device, t.readback, &req);
  VkMemoryAllocateInfo alloc = {.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO,
                                .allocationSize = req.size,
                                .memoryTypeIndex = memory_type(pd, req.memoryTypeBits,
                                                               VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                                                   VK_MEMORY_PROPERTY_HOST_COHERENT_BIT)};
  vk_check(vkAllocateMemory(device, &alloc, NULL, &t.readback_memory), "vkAllocateMemory (readback)");
  vk_check(vkBindBufferMemory(device, t.readback, t.readback_memory, 0), "vkBindBufferMemory");
  vk_check(vkMapMemory(device, t.readback_memory, 0, VK_WHOLE_SIZE, 0, &t.mapped), "vkMapMemory");
  return t;
}

static void destroy_targets(VkDevice device, render_targets* t) {
  vkUnmapMemory(device, t->readback_memory);
  vkDestroyBuffer(device, t->readback, NULL);
  vkFreeMemory(device, t->readback_memory, NULL);
  vkDestroyImageView(device, t->depth_view, NULL);
  vkDestroyImage(device, t->depth, NULL);
  vkFreeMemory(device, t->depth_memory, NULL);
  vkDestroyImageView(device, t->color_view, NULL);
  vkDestroyImage(device, t->color, NULL);
  vkFreeMemory(device, t->color_memory, NULL);
}

/* ---------------------------------------------------------------------------------------------- */
/* The runtime on the host's device. persona copies the struct; the handles stay the host's, and    */
/* persona loads its Vulkan functions through the two proc-addr entry points it is given.           */

static persona_runtime* create_runtime(const persona_host_device* host, const char* script) {
  persona_config config;
  persona_config_init(&config);
  config.mode = PERSONA_MODE_AUDIO;
  config.fps = FRAME_RATE;
  config.script = script;
  config.rendering = PERSONA_RENDER_HOST_DEVICE;
  config.host = host;
  persona_runtime* rt = NULL;
  persona_check(persona_create(&config, &rt), "persona_create");
  return rt;
}

/* ---------------------------------------------------------------------------------------------- */
/* The audio thread: hands persona CHUNK_MS of samples at a time, each stamped with the time its    */
/* first sample plays. Here the clock is the stream's own (0 at its start); a game would use the    */
/* clock it renders with. Paced, a chunk goes in once it has "played"; unpaced, all at once.        */

typedef struct audio_feed {
  persona_runtime* rt;
  const wav_audio* wav;
  bool paced;
  struct timespec start; /* CLOCK_MONOTONIC at the stream's time 0, shared with the frame loop */
  atomic_bool done;      /* everything pushed and persona_finish called (or a failure) */
  atomic_bool stop;      /* the frame loop is over: stop pushing */
  persona_status status; /* the first failure, read after the thread is joined */
  char error[512];
} audio_feed;

static void sleep_until(const struct timespec* start, double seconds) {
  struct timespec t = *start;
  double whole = floor(seconds);
  t.tv_sec += (time_t)whole;
  t.tv_nsec += (long)((seconds - whole) * 1e9);
  if (t.tv_nsec >= 1000000000L) t.tv_sec += 1, t.tv_nsec -= 1000000000L;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, NULL) == EINTR) {
  }
}

static double seconds_since(const struct timespec* start) {
  struct timespec now;
  clock_gettime(CLOCK_MONOTONIC, &now);
  return (double)(now.tv_sec - start->tv_sec) + (double)(now.tv_nsec - start->tv_nsec) * 1e-9;
}

static void* audio_thread(void* arg) {
  audio_feed* feed = arg;
  const wav_audio* wav = feed->wav;
  const size_t chunk = (size_t)wav->rate * CHUNK_MS / 1000;
  persona_status s = PERSONA_OK;
  for (size_t at = 0; at < wav->frames && s == PERSONA_OK && !atomic_load(&feed->stop); at += chunk) {
    size_t n = wav->frames - at < chunk ? wav->frames - at : chunk;
    if (feed->paced) sleep_until(&feed->start, (double)(at + n) / wav->rate);
    s = persona_push_audio_s16(feed->rt, wav->samples + at * (size_t)wav->channels, n, wav->rate, wav->channels,
                               (double)at / wav->rate);
  }
  /* The end of the line: persona makes its last states and brings the mouth to rest. */
  if (s == PERSONA_OK) s = persona_finish(feed->rt);
  if (s != PERSONA_OK) { /* the message belongs to this thread: copy it for the main thread */
    feed->status = s;
    snprintf(feed->error, sizeof feed->error, "%s", persona_last_error());
  }
  atomic_store(&feed->done, true);
  return NULL;
}

/* ---------------------------------------------------------------------------------------------- */
/* Camera: column-major 4x4 like persona expects, right-handed, Vulkan clip space (y down, depth    */
/* 0..1): the same as glm::lookAtRH and glm::perspectiveRH_ZO with the y axis flipped.              */

static void look_at(const float eye[3], const float target[3], float m[16]) {
  float f[3] = {target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]};
  float fl = sqrtf(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
  if (fl < 1e-6f) fail("--eye and --target are the same point");
  for (int i = 0; i < 3; ++i) f[i] /= fl;
  /* side = forward x up (0, 1, 0); up' = side x forward */
  float s[3] = {-f[2], 0.0f, f[0]};
  float sl = sqrtf(s[0] * s[0] + s[2] * s[2]);
  if (sl < 1e-6f) fail("the camera looks straight up or down: choose another --eye or --target");
  s[0] /= sl, s[2] /= sl;
  float u[3] = {s[1] * f[2] - s[2] * f[1], s[2] * f[0] - s[0] * f[2], s[0] * f[1] - s[1] * f[0]};
  const float out[16] = {s[0], u[0], -f[0], 0.0f,  s[1], u[1], -f[1], 0.0f,  s[2], u[2], -f[2], 0.0f,
                         -(s[0] * eye[0] + s[1] * eye[1] + s[2] * eye[2]),
                         -(u[0] * eye[0] + u[1] * eye[1] + u[2] * eye[2]),
                         f[0] * eye[0] + f[1] * eye[1] + f[2] * eye[2], 1.0f};
  memcpy(m, out, sizeof out);
}

static void perspective(float fov_y_deg, float aspect, float near_plane, float far_plane, float m[16]) {
  const float t = tanf(fov_y_deg * 3.14159265f / 360.0f);
  memset(m, 0, 16 * sizeof(float));
  m[0] = 1.0f / (aspect * t);
  m[5] = -1.0f / t; /* Vulkan: clip y points down */
  m[10] = far_plane / (near_plane - far_plane);
  m[11] = -1.0f;
  m[14] = -(far_plane * near_plane) / (far_plane - near_plane);
}

/* ---------------------------------------------------------------------------------------------- */
/* One frame: the host's command buffer, persona's commands in the middle. The host moves its images */
/* into the layouts persona_record expects and orders everything before and after it.               */

static void image_barrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect, VkImageLayout from,
                          VkImageLayout to, VkPipelineStageFlags src_stage, VkAccessFlags src_access,
                          VkPipelineStageFlags dst_stage, VkAccessFlags dst_access) {
  VkImageMemoryBarrier b = {.sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER,
                            .srcAccessMask = src_access,
                            .dstAccessMask = dst_access,
                            .oldLayout = from,
                            .newLayout = to,
                            .srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
                            .dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
                            .image = image,
                            .subresourceRange = {aspect, 0, 1, 0, 1}};
  vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 0, NULL, 0, NULL, 1, &b);
}

static void record_frame(VkCommandBuffer cmd, persona_runtime* rt, const render_targets* t, const float view[16],
                         const float projection[16]) {
  VkCommandBufferBeginInfo begin = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO,
                                    .flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT};
  vk_check(vkBeginCommandBuffer(cmd, &begin), "vkBeginCommandBuffer");
  /* Last frame's contents are not needed (persona clears): UNDEFINED discards them. The colour image
   * was last read by the previous frame's copy, the depth image written by its depth tests. */
  image_barrier(cmd, t->color, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT, 0,
                VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT);
  const VkPipelineStageFlags depth_stages =
      VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
  image_barrier(cmd, t->depth, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, depth_stages, VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
                depth_stages,
                VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT);

  persona_record_target target = {.color_view = t->color_view,
                                  .color_format = COLOR_FORMAT,
                                  .depth_view = t->depth_view,
                                  .depth_format = DEPTH_FORMAT,
                                  .width = t->width,
                                  .height = t->height,
                                  .clear = 1,
                                  .clear_color = {0.05f, 0.05f, 0.06f, 1.0f}};
  persona_check(persona_record(rt, cmd, &target, view, projection), "persona_record");

  /* persona leaves colour in COLOR_ATTACHMENT_OPTIMAL; the host takes it from there. */
  image_barrier(cmd, t->color, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
  VkBufferImageCopy region = {.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1},
                              .imageExtent = {t->width, t->height, 1}};
  vkCmdCopyImageToBuffer(cmd, t->color, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, t->readback, 1, &region);
  VkBufferMemoryBarrier to_host = {.sType = VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER,
                                   .srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT,
                                   .dstAccessMask = VK_ACCESS_HOST_READ_BIT,
                                   .srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
                                   .dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
                                   .buffer = t->readback,
                                   .size = VK_WHOLE_SIZE};
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0, NULL, 1, &to_host, 0,
                       NULL);
  vk_check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");
}

static void submit_and_wait(VkDevice device, VkQueue queue, VkCommandBuffer cmd, VkFence fence) {
  VkSubmitInfo submit = {.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO, .commandBufferCount = 1, .pCommandBuffers = &cmd};
  vk_check(vkQueueSubmit(queue, 1, &submit, fence), "vkQueueSubmit");
  vk_check(vkWaitForFences(device, 1, &fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
  vk_check(vkResetFences(device, 1, &fence), "vkResetFences");
}

/* The readback buffer holds the image top row first, tightly packed, sRGB-encoded: a PNG as is. */
static void write_png(const char* out_dir, int index, const render_targets* t) {
  char path[4096];
  snprintf(path, sizeof path, "%s/frame_%04d.png", out_dir, index);
  if (!stbi_write_png(path, (int)t->width, (int)t->height, 4, t->mapped, (int)t->width * 4)) {
    fprintf(stderr, "embed: cannot write %s\n", path);
    exit(1);
  }
}

/* The newest face state, or none yet (time -1). */
static persona_face_state newest_face(persona_runtime* rt) {
  persona_face_state face;
  persona_status s = persona_get_face(rt, &face);
  if (s == PERSONA_NOT_READY) {
    memset(&face, 0, sizeof face);
    face.time_s = -1.0;
    return face;
  }
  persona_check(s, "persona_get_face");
  return face;
}

/* Unpaced, the frame at `time_s` waits until the tracker has reached it (or has finished). A game
 * never waits: it draws whatever is newest, as the paced mode does. */
static void wait_for_state(persona_runtime* rt, audio_feed* feed, double time_s) {
  struct timespec since;
  clock_gettime(CLOCK_MONOTONIC, &since);
  while (newest_face(rt).time_s < time_s) {
    if (atomic_load(&feed->done)) {
      persona_status s = persona_wait_idle(rt, 30.0); /* everything pushed is consumed: no newer state comes */
      if (s != PERSONA_NOT_READY) persona_check(s, "persona_wait_idle");
      return;
    }
    if (seconds_since(&since) > 30.0) fail("no face state for 30 s: the tracker is stuck");
    struct timespec ms = {0, 1000000L};
    nanosleep(&ms, NULL);
  }
}

/* ---------------------------------------------------------------------------------------------- */

int main(int argc, char** argv) {
  const options o = parse_options(argc, argv);
  const char* env = getenv("PERSONA_EMBED_VALIDATION");
  const bool validation = env && !strcmp(env, "1");

  wav_audio wav = {0};
  if (!read_wav(o.wav_path, &wav)) return 1;
  const double seconds = (double)wav.frames / wav.rate;
  const int frames = o.frames ? o.frames : (int)ceil((seconds + 0.5) * FRAME_RATE);
  printf("embed: %s: %.2f s at %d Hz, %d channel(s); %d frames of %ux%u\n", o.wav_path, seconds, wav.rate,
         wav.channels, frames, o.width, o.height);
  if (mkdir(o.out_dir, 0777) != 0 && errno != EEXIST) {
    fprintf(stderr, "embed: cannot create %s: %s\n", o.out_dir, strerror(errno));
    return 1;
  }

  /* The host's Vulkan: instance, device, queue, images, one command buffer and its fence. */
  VkDebugUtilsMessengerEXT messenger;
  VkInstance instance = create_instance(validation, &messenger);
  VkPhysicalDevice physical = pick_physical_device(instance);
  const uint32_t family = graphics_compute_family(physical);
  VkQueue queue = VK_NULL_HANDLE;
  VkDevice device = create_device(physical, family, &queue);
  render_targets targets = create_targets(physical, device, o.width, o.height);
  VkCommandPoolCreateInfo pool_info = {.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO,
                                       .flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT,
                                       .queueFamilyIndex = family};
  VkCommandPool pool = VK_NULL_HANDLE;
  vk_check(vkCreateCommandPool(device, &pool_info, NULL, &pool), "vkCreateCommandPool");
  VkCommandBufferAllocateInfo cmd_info = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO,
                                          .commandPool = pool,
                                          .level = VK_COMMAND_BUFFER_LEVEL_PRIMARY,
                                          .commandBufferCount = 1};
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  vk_check(vkAllocateCommandBuffers(device, &cmd_info, &cmd), "vkAllocateCommandBuffers");
  VkFenceCreateInfo fence_info = {.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VkFence fence = VK_NULL_HANDLE;
  vk_check(vkCreateFence(device, &fence_info, NULL, &fence), "vkCreateFence");

  /* persona on that device: the ten lines a host needs are here and in record_frame. */
  const persona_host_device host = {.instance = instance,
                                    .physical_device = physical,
                                    .device = device,
                                    .queue_family = family,
                                    .queue = queue,
                                    .get_instance_proc_addr = vkGetInstanceProcAddr,
                                    .get_device_proc_addr = vkGetDeviceProcAddr};
  persona_runtime* rt = create_runtime(&host, o.script);

  float view[16], projection[16];
  look_at(o.eye, o.target, view);
  perspective(o.fov_y_deg, (float)o.width / (float)o.height, 0.05f, 10.0f, projection);

  audio_feed feed = {.rt = rt, .wav = &wav, .paced = !o.unpaced};
  atomic_init(&feed.done, false);
  atomic_init(&feed.stop, false);
  clock_gettime(CLOCK_MONOTONIC, &feed.start);
  pthread_t audio;
  if (pthread_create(&audio, NULL, audio_thread, &feed) != 0) fail("cannot start the audio thread");

  /* The render loop: frame k shows the stream at k / 30 s. Paced, it is drawn when the wall clock
   * gets there, with whatever state is newest, as a game would. */
  int jaw = -1;
  for (int i = 0; i < PERSONA_NUM_ARKIT; ++i)
    if (persona_arkit_name(i) && !strcmp(persona_arkit_name(i), "jawOpen")) jaw = i;
  for (int k = 0; k < frames; ++k) {
    const double t = k / FRAME_RATE;
    if (o.unpaced)
      wait_for_state(rt, &feed, t);
    else
      sleep_until(&feed.start, t);
    const persona_face_state face = newest_face(rt);
    record_frame(cmd, rt, &targets, view, projection);
    submit_and_wait(device, queue, cmd, fence);
    write_png(o.out_dir, k, &targets);
    printf("frame %04d  t %.3f s  state %.3f s  jawOpen %.2f\n", k, t, face.time_s,
           jaw >= 0 && face.time_s >= 0.0 ? (double)face.arkit[jaw] : 0.0);
  }

  /* Teardown, in reverse: the audio thread, persona (it frees its resources on the host's device, so
   * it goes before the device), then the host's own objects, the device, the instance. */
  atomic_store(&feed.stop, true);
  pthread_join(audio, NULL);
  int status = 0;
  if (feed.status != PERSONA_OK) {
    fprintf(stderr, "embed: the audio thread failed: %s: %s\n", persona_status_name(feed.status), feed.error);
    status = 1;
  }
  persona_status tracker = PERSONA_OK;
  char message[512];
  persona_check(persona_get_tracker_error(rt, &tracker, message, sizeof message), "persona_get_tracker_error");
  if (tracker != PERSONA_OK) {
    fprintf(stderr, "embed: tracking failed: %s: %s\n", persona_status_name(tracker), message);
    status = 1;
  }
  vk_check(vkDeviceWaitIdle(device), "vkDeviceWaitIdle");
  persona_check(persona_destroy(rt), "persona_destroy");
  vkDestroyFence(device, fence, NULL);
  vkDestroyCommandPool(device, pool, NULL);
  destroy_targets(device, &targets);
  vkDestroyDevice(device, NULL);
  if (messenger) {
    PFN_vkDestroyDebugUtilsMessengerEXT destroy =
        (PFN_vkDestroyDebugUtilsMessengerEXT)vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT");
    if (destroy) destroy(instance, messenger, NULL);
  }
  vkDestroyInstance(instance, NULL);
  free(wav.samples);

  const unsigned messages = atomic_load(&validation_messages);
  if (validation) printf("embed: %u validation message(s)\n", messages);
  if (messages) status = 1;
  if (status == 0) printf("embed: wrote %d frames to %s\n", frames, o.out_dir);
  return status;
}
