// Engine: owns the context, the two passes and the avatars. record_frame() is a frame, top to bottom.
#include "persona/engine/engine.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <map>
#include <optional>

#include "camera.h"
#include "commands.h"
#include "context.h"
#include "deform_pass.h"
#include "gpu_avatar.h"
#include "offscreen.h"
#include "persona/core/log.h"
#include "raster_pass.h"
#include "vk_check.h"

namespace persona {

bool validation_requested_by_env() {
  const char* v = std::getenv("PERSONA_VALIDATION");
  return v && std::strcmp(v, "1") == 0;
}

using namespace gpu;

struct Engine::Impl {
  // Declaration order is destruction order reversed: avatars and passes go before the context.
  std::unique_ptr<Context> ctx;
  std::shared_ptr<Allocator> allocator;
  std::unique_ptr<DeformPass> deform;
  std::unique_ptr<RasterPass> raster;
  std::unique_ptr<ImmediateCommands> immediate;  // own-device mode only
  VkQueryPool queries = VK_NULL_HANDLE;          // own-device mode, when timestamps work
  std::optional<OffscreenTarget> target;
  std::map<AvatarId, std::unique_ptr<GpuAvatar>> avatars;
  AvatarId next_id = 1;
  FrameTimings timings;

  ~Impl() {
    if (ctx && ctx->device()) ctx->vk().vkDeviceWaitIdle(ctx->device());
    avatars.clear();
    target.reset();
    if (queries) ctx->vk().vkDestroyQueryPool(ctx->device(), queries, nullptr);
    immediate.reset();
    raster.reset();
    deform.reset();
    allocator.reset();
  }

  GpuAvatar& avatar(AvatarId id) {
    auto it = avatars.find(id);
    if (it == avatars.end()) fail(ErrorCode::invalid_argument, "unknown avatar id " + std::to_string(id));
    return *it->second;
  }

  void require_own_device(const char* what) const {
    if (!ctx->owns_device())
      fail(ErrorCode::unsupported, std::string(what) + " submits work, which persona never does on a host's device; use record()");
  }

  // One frame of one avatar, recorded into `cmd`:
  void record_frame(VkCommandBuffer cmd, GpuAvatar& av, const RecordTarget& rt, const Camera& camera, bool timed) {
    // 1. CPU: node transforms -> joint matrices, weights -> active targets (deform.h).
    check_pose(av);
    const FrameInputs in = build_frame_inputs(av);
    // 2. Static data still waiting for its first command buffer (host mode).
    if (av.uploads->pending()) av.uploads->record(cmd);
    if (timed) ctx->vk().vkCmdResetQueryPool(cmd, queries, 0, 3);
    // 3. GPU deformation: this frame's weights and joints in, then one dispatch morphs and skins
    //    every vertex of the avatar (timed alone).
    deform->upload(cmd, av, in);
    if (timed) ctx->vk().vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, queries, 0);
    deform->dispatch(cmd, av);
    if (timed) ctx->vk().vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, queries, 1);
    // 4. Its output becomes the draws' vertex positions and normals.
    buffer_barrier(*ctx, cmd, av.output.get(), VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                   VK_PIPELINE_STAGE_VERTEX_INPUT_BIT, VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT);
    // 5. Raster: shaded, depth-tested draws into the target.
    raster->record(cmd, av, in, rt, camera);
    if (timed) ctx->vk().vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries, 2);
  }

  void check_pose(const GpuAvatar& av) const {
    const AvatarAsset& a = *av.asset;
    bool ok = av.pose.weights.size() == a.meshes.size() && av.pose.local.size() == a.nodes.size();
    for (std::size_t m = 0; ok && m < a.meshes.size(); ++m) ok = av.pose.weights[m].size() == a.meshes[m].target_names.size();
    if (!ok) fail(ErrorCode::invalid_argument, "the avatar's pose does not match its asset (weights per mesh target, one transform per node)");
  }

  void read_timings() {
    timings = {};
    if (!queries) return;
    std::uint64_t t[3] = {};
    if (ctx->vk().vkGetQueryPoolResults(ctx->device(), queries, 0, 3, sizeof t, t, sizeof(std::uint64_t),
                                         VK_QUERY_RESULT_64_BIT) != VK_SUCCESS)
      return;
    const double ns = ctx->properties().limits.timestampPeriod;
    timings.compute_ms = static_cast<double>(t[1] - t[0]) * ns * 1e-6;
    timings.raster_ms = static_cast<double>(t[2] - t[1]) * ns * 1e-6;
  }
};

Engine::Engine(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Engine::~Engine() = default;

Result<std::unique_ptr<Engine>> Engine::create(const EngineConfig& config) {
  return capture([&]() -> std::unique_ptr<Engine> {
    auto impl = std::make_unique<Impl>();
    impl->ctx = Context::create(config);
    impl->allocator = config.allocator ? config.allocator
                                       : std::shared_ptr<Allocator>(make_default_allocator(
                                             impl->ctx->physical_device(), impl->ctx->device(), impl->ctx->vk()));
    impl->deform = std::make_unique<DeformPass>(*impl->ctx);
    impl->raster = std::make_unique<RasterPass>(*impl->ctx);
    if (impl->ctx->owns_device()) {
      impl->immediate = std::make_unique<ImmediateCommands>(*impl->ctx);
      if (impl->ctx->timestamps_supported()) {
        VkQueryPoolCreateInfo qi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
        qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
        qi.queryCount = 3;
        vk_check(impl->ctx->vk().vkCreateQueryPool(impl->ctx->device(), &qi, nullptr, &impl->queries), "vkCreateQueryPool");
      }
    }
    return std::unique_ptr<Engine>(new Engine(std::move(impl)));
  });
}

Result<AvatarId> Engine::add_avatar(std::shared_ptr<const AvatarAsset> asset) {
  return capture([&]() -> AvatarId {
    Impl& I = *impl_;
    const Context& ctx = *I.ctx;
    std::unique_ptr<GpuAvatar> av = upload_avatar(ctx, *I.allocator, std::move(asset));
    const PoolSizes ps = pool_sizes(*av->asset);
    VkDescriptorPoolSize sizes[4] = {{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, ps.storage},
                                     {VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, ps.texel},
                                     {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, ps.uniform},
                                     {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, ps.samplers}};
    VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pi.maxSets = ps.sets;
    pi.poolSizeCount = 4;
    pi.pPoolSizes = sizes;
    vk_check(ctx.vk().vkCreateDescriptorPool(ctx.device(), &pi, nullptr, &av->pool), "vkCreateDescriptorPool");
    VkDescriptorSetLayout dl = I.deform->set_layout();
    VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    ai.descriptorPool = av->pool;
    ai.descriptorSetCount = 1;
    ai.pSetLayouts = &dl;
    vk_check(ctx.vk().vkAllocateDescriptorSets(ctx.device(), &ai, &av->deform_set), "vkAllocateDescriptorSets");
    I.deform->write_set(*av);
    I.raster->create_materials(ctx, *I.allocator, *av);
    if (ctx.owns_device()) {
      I.immediate->run([&](VkCommandBuffer cmd) { av->uploads->record(cmd); });
      av->uploads->release();
    }
    const AvatarId id = I.next_id++;
    I.avatars[id] = std::move(av);
    return id;
  });
}

void Engine::remove_avatar(AvatarId id) {
  auto it = impl_->avatars.find(id);
  if (it == impl_->avatars.end()) return;
  const Context& ctx = *impl_->ctx;
  // Host mode: the host's command buffers may still use it; the caller must have waited for them.
  if (ctx.owns_device()) ctx.vk().vkQueueWaitIdle(ctx.queue());
  impl_->avatars.erase(it);
}

AvatarPose* Engine::pose(AvatarId id) {
  auto it = impl_->avatars.find(id);
  return it == impl_->avatars.end() ? nullptr : &it->second->pose;
}

Result<void> Engine::set_pose(AvatarId id, const AvatarPose& pose) {
  return capture([&] {
    GpuAvatar& av = impl_->avatar(id);
    AvatarPose old = std::move(av.pose);
    av.pose = pose;
    try {
      impl_->check_pose(av);
    } catch (...) {
      av.pose = std::move(old);
      throw;
    }
  });
}

Result<Camera> Engine::camera_for(AvatarId id, const RenderView& view) const {
  return capture([&]() -> Camera {
    if (view.camera) return *view.camera;
    if (view.width == 0 || view.height == 0) fail(ErrorCode::invalid_argument, "the view has no pixels");
    const GpuAvatar& av = impl_->avatar(id);
    if (view.frame && view.frame->empty()) fail(ErrorCode::invalid_argument, "the view's frame box is empty");
    const glm::vec3 lo = view.frame ? view.frame->min : av.bounds_min;
    const glm::vec3 hi = view.frame ? view.frame->max : av.bounds_max;
    return orbit_camera(lo, hi, view.yaw_deg, view.pitch_deg, static_cast<float>(view.width) / static_cast<float>(view.height));
  });
}

Result<RenderedImage> Engine::render_offscreen(AvatarId id, const RenderView& view) {
  return capture([&]() -> RenderedImage {
    Impl& I = *impl_;
    I.require_own_device("render_offscreen");
    GpuAvatar& av = I.avatar(id);
    const std::uint32_t max_dim = I.ctx->properties().limits.maxImageDimension2D;
    if (view.width == 0 || view.height == 0 || view.width > max_dim || view.height > max_dim)
      fail(ErrorCode::invalid_argument, "image size " + std::to_string(view.width) + "x" + std::to_string(view.height) +
                                            " is outside 1.." + std::to_string(max_dim));
    Result<Camera> camera = camera_for(id, view);
    if (!camera) throw Exception(camera.error());
    if (!I.target || I.target->width != view.width || I.target->height != view.height) {
      I.target.reset();
      I.target.emplace(*I.ctx, *I.allocator, view.width, view.height);
    }
    RecordTarget rt;
    rt.color_view = I.target->color.view();
    rt.color_format = kColorFormat;
    rt.depth_view = I.target->depth.view();
    rt.depth_format = kDepthFormat;
    rt.width = view.width;
    rt.height = view.height;
    rt.clear_color = view.clear_color;
    I.immediate->run([&](VkCommandBuffer cmd) {
      I.target->begin(*I.ctx, cmd);
      I.record_frame(cmd, av, rt, *camera, I.queries != VK_NULL_HANDLE);
      I.target->copy_out(*I.ctx, cmd);
    });
    I.read_timings();
    RenderedImage img;
    img.width = view.width;
    img.height = view.height;
    img.rgba8 = I.target->pixels();
    img.view = camera->view;
    img.projection = camera->projection;
    return img;
  });
}

Result<void> Engine::record(VkCommandBuffer cmd, AvatarId id, const RecordTarget& target, const Camera& camera) {
  return capture([&] {
    if (!cmd || !target.color_view || !target.depth_view || target.width == 0 || target.height == 0)
      fail(ErrorCode::invalid_argument, "record: needs a command buffer, colour and depth views and a size");
    impl_->record_frame(cmd, impl_->avatar(id), target, camera, false);
  });
}

Result<std::vector<DeformedInstance>> Engine::deform_on_gpu(AvatarId id) {
  return capture([&]() -> std::vector<DeformedInstance> {
    Impl& I = *impl_;
    I.require_own_device("deform_on_gpu");
    GpuAvatar& av = I.avatar(id);
    I.check_pose(av);
    const FrameInputs in = build_frame_inputs(av);
    Buffer readback(*I.ctx, *I.allocator, av.output.size(), VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUsage::readback);
    I.immediate->run([&](VkCommandBuffer cmd) {
      I.deform->upload(cmd, av, in);
      I.deform->dispatch(cmd, av);
      buffer_barrier(*I.ctx, cmd, av.output.get(), VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                     VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
      VkBufferCopy region{0, 0, av.output.size()};
      I.ctx->vk().vkCmdCopyBuffer(cmd, av.output.get(), readback.get(), 1, &region);
      buffer_barrier(*I.ctx, cmd, readback.get(), VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                     VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
    });
    readback.invalidate();
    const auto* out = static_cast<const float*>(readback.mapped());
    std::vector<DeformedInstance> result(av.instances.size());
    for (std::size_t i = 0; i < av.instances.size(); ++i) {
      result[i].instance = av.instances[i];
      result[i].model = in.models[i];
    }
    for (const Segment& s : av.segments) {
      const PrimitiveLayout& L = av.layouts[static_cast<std::size_t>(s.mesh)][static_cast<std::size_t>(s.primitive)];
      DeformedPrimitive dp;
      dp.positions.resize(L.vertex_count);
      dp.normals.resize(L.vertex_count);
      for (std::uint32_t v = 0; v < L.vertex_count; ++v) {
        const float* f = out + (kOutputStride / sizeof(float)) * (std::size_t{s.out_first} + v);
        dp.positions[v] = {f[0], f[1], f[2]};
        dp.normals[v] = {f[3], f[4], f[5]};
      }
      result[static_cast<std::size_t>(s.instance)].primitives.push_back(std::move(dp));
    }
    return result;
  });
}

Result<double> Engine::measure_deform_ms(AvatarId id, int dispatches) {
  return capture([&]() -> double {
    Impl& I = *impl_;
    I.require_own_device("measure_deform_ms");
    if (dispatches < 1) fail(ErrorCode::invalid_argument, "measure_deform_ms: dispatches must be >= 1");
    GpuAvatar& av = I.avatar(id);
    I.check_pose(av);
    const FrameInputs in = build_frame_inputs(av);
    auto run = [&](int n) {
      const auto t0 = std::chrono::steady_clock::now();
      I.immediate->run([&](VkCommandBuffer cmd) {
        I.deform->upload(cmd, av, in);
        for (int i = 0; i < n; ++i) {
          if (i > 0)
            buffer_barrier(*I.ctx, cmd, av.output.get(), VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                           VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT);
          I.deform->dispatch(cmd, av);
        }
      });
      return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    };
    // The difference between n+1 dispatches and one removes the submission's fixed cost; the
    // fastest of three of each resists other processes on the machine.
    const double one = std::min({run(1), run(1), run(1)});
    const double many = std::min({run(dispatches + 1), run(dispatches + 1), run(dispatches + 1)});
    return std::max(0.0, (many - one) / dispatches);
  });
}

ValidationCounts Engine::validation_counts() const {
  const ValidationLog& v = impl_->ctx->validation();
  return {v.warnings.load(), v.errors.load()};
}

FrameTimings Engine::last_timings() const { return impl_->timings; }
std::string Engine::device_name() const { return impl_->ctx->device_name(); }
bool Engine::owns_device() const { return impl_->ctx->owns_device(); }

}  // namespace persona
