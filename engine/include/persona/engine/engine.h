#pragma once
// persona's Vulkan engine: uploads avatars, deforms them on the GPU (one compute dispatch per avatar
// per frame: morph over the active targets, then skin) and rasterises them with metallic-roughness
// shading. Two ways to run it:
//   own device   Engine::create({}) creates an instance and device, render_offscreen() submits and
//                waits, and returns the image.
//   host device  EngineConfig::host adopts the host's instance/device/queue and its loader entry
//                points; record() writes into the host's command buffer and persona never submits.
// An Engine is used from one thread at a time.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <vulkan/vulkan.h>

#include "persona/core/error.h"
#include "persona/engine/avatar_asset.h"
#include "persona/engine/deform.h"
#include "persona/engine/gpu_allocator.h"

namespace persona {

// A device the host owns. The queue must support graphics and compute; the device must have been
// created with Vulkan 1.3's dynamicRendering feature (or VK_KHR_dynamic_rendering) enabled.
struct HostDevice {
  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice physical_device = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  std::uint32_t queue_family = 0;
  VkQueue queue = VK_NULL_HANDLE;
  PFN_vkGetInstanceProcAddr get_instance_proc_addr = nullptr;
  PFN_vkGetDeviceProcAddr get_device_proc_addr = nullptr;
};

// True when the environment variable PERSONA_VALIDATION is "1".
bool validation_requested_by_env();

struct EngineConfig {
  // Own-device mode: enable VK_LAYER_KHRONOS_validation (with synchronization validation) and log
  // every message; validation_counts() counts them. Host mode: the host decides about layers.
  bool validation = validation_requested_by_env();
  std::optional<HostDevice> host;
  // Own-device mode: use the first device whose name contains this; empty: prefer discrete, then
  // integrated, then any (lavapipe).
  std::string device_name;
  std::shared_ptr<Allocator> allocator;  // null: make_default_allocator()
};

// Camera matrices in persona's convention: right-handed world, `projection` maps to Vulkan clip
// space (x right, y DOWN, depth 0 near .. 1 far).
struct Camera {
  glm::mat4 view{1.0f};
  glm::mat4 projection{1.0f};
  glm::vec3 position() const;
};

struct RenderView {
  std::uint32_t width = 256;
  std::uint32_t height = 256;
  // Orbit around the centre of the avatar's rest bounds: yaw about +Y (positive turns the camera
  // towards +X), pitch about the camera's right axis (positive looks from above). yaw = pitch = 0
  // looks at the avatar's front (glTF +Z) from +Z.
  float yaw_deg = 0.0f;
  float pitch_deg = 0.0f;
  // World-space box the orbit camera frames instead of the avatar's rest bounds (e.g. the face:
  // world_bounds(asset, pose, true)).
  std::optional<Bounds> frame;
  std::optional<Camera> camera;              // overrides the orbit camera
  glm::vec4 clear_color{0.05f, 0.05f, 0.06f, 1.0f};  // linear RGB, alpha
};

struct RenderedImage {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::vector<std::uint8_t> rgba8;  // width*height*4, top row first, sRGB-encoded colour
  glm::mat4 view{1.0f};
  glm::mat4 projection{1.0f};
  // Pixel coordinates of a world-space point: x right, y down, pixel (i, j) covers [i, i+1) x
  // [j, j+1) so its centre is (i + 0.5, j + 0.5); z is the depth in [0, 1].
  glm::vec3 project(const glm::vec3& world) const;
};

// Where record() draws (host mode). Colour in COLOR_ATTACHMENT_OPTIMAL and depth in
// DEPTH_ATTACHMENT_OPTIMAL on entry; they stay in those layouts. The caller orders earlier and later
// uses of the two images; record() orders its own buffer writes against earlier record() calls.
struct RecordTarget {
  VkImageView color_view = VK_NULL_HANDLE;
  VkFormat color_format = VK_FORMAT_R8G8B8A8_SRGB;
  VkImageView depth_view = VK_NULL_HANDLE;
  VkFormat depth_format = VK_FORMAT_D32_SFLOAT;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  bool clear = true;  // clear colour and depth first; false: draw over what is there
  glm::vec4 clear_color{0.05f, 0.05f, 0.06f, 1.0f};
};

struct ValidationCounts {
  std::uint32_t warnings = 0;
  std::uint32_t errors = 0;
  std::uint32_t total() const { return warnings + errors; }
};

// GPU time of the last render_offscreen() from timestamps (negative when unsupported). On lavapipe
// timestamps are written when the rasteriser threads run, so compute_ms does not cover the dispatch
// there (use measure_deform_ms) and raster_ms covers rasterisation, not vertex work.
struct FrameTimings {
  double compute_ms = -1.0;  // the deformation dispatch alone (its inputs already uploaded)
  double raster_ms = -1.0;   // from the end of the dispatch to the end of drawing
};

using AvatarId = std::uint32_t;

class Engine {
 public:
  static Result<std::unique_ptr<Engine>> create(const EngineConfig& config = {});
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  // Uploads the asset (vertex data, morph deltas, textures). The engine keeps the shared pointer.
  Result<AvatarId> add_avatar(std::shared_ptr<const AvatarAsset> asset);
  void remove_avatar(AvatarId id);

  // The avatar's variable state (starts as AvatarPose::rest); null for an unknown id. Changes take
  // effect in the next render_offscreen()/record().
  AvatarPose* pose(AvatarId id);
  Result<void> set_pose(AvatarId id, const AvatarPose& pose);

  // The orbit camera render_offscreen() uses for `view` (or view.camera when set).
  Result<Camera> camera_for(AvatarId id, const RenderView& view) const;

  // Own-device mode: deform, draw, read back, wait. Bit-identical for identical input on one driver.
  Result<RenderedImage> render_offscreen(AvatarId id, const RenderView& view);

  // Both modes: records the deformation dispatch and the draws into `cmd` (recording state, outside
  // a render pass). Never submits.
  Result<void> record(VkCommandBuffer cmd, AvatarId id, const RecordTarget& target, const Camera& camera);

  // Own-device mode: runs only the deformation pass and reads its result back, in deform_cpu()'s
  // layout (for tests and tools).
  Result<std::vector<DeformedInstance>> deform_on_gpu(AvatarId id);

  // Own-device mode, for benchmarks: uploads this frame's inputs once, then records `dispatches`
  // deformation dispatches (ordered by barriers) in one submission and returns the wall-clock
  // milliseconds per dispatch (the fastest of three such submissions, less the cost of one dispatch). Needed where timestamps do not bracket compute work (lavapipe
  // takes them when its rasteriser runs).
  Result<double> measure_deform_ms(AvatarId id, int dispatches);

  ValidationCounts validation_counts() const;
  FrameTimings last_timings() const;
  std::string device_name() const;
  bool owns_device() const;

  struct Impl;

 private:
  explicit Engine(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Writes the image as an 8-bit RGBA PNG.
Result<void> write_png(const std::string& path, const RenderedImage& image);

}  // namespace persona
