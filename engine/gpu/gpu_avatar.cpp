#include "gpu_avatar.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "persona/core/log.h"
#include "vk_check.h"

namespace persona::gpu {
namespace {

template <class T>
std::uint32_t to_u32(T v) {
  if (v > static_cast<T>(std::numeric_limits<std::uint32_t>::max() / 8))
    fail(ErrorCode::unsupported, "the avatar is too large for the GPU layout");
  return static_cast<std::uint32_t>(v);
}

}  // namespace

GpuAvatar::~GpuAvatar() {
  for (VkBufferView v : {base_view, deltas_view, skin_view, statics_view, frame_view})
    if (v) ctx->vk().vkDestroyBufferView(ctx->device(), v, nullptr);
  if (pool) ctx->vk().vkDestroyDescriptorPool(ctx->device(), pool, nullptr);
}

const GpuMaterial& GpuAvatar::material_of(const Segment& s) const {
  int m = asset->meshes[static_cast<std::size_t>(s.mesh)].primitives[static_cast<std::size_t>(s.primitive)].material;
  if (m < 0 || static_cast<std::size_t>(m) >= materials.size() - 1) return materials.back();
  return materials[static_cast<std::size_t>(m)];
}

std::unique_ptr<GpuAvatar> upload_avatar(const Context& ctx, Allocator& alloc, std::shared_ptr<const AvatarAsset> asset_ptr) {
  if (!asset_ptr) fail(ErrorCode::invalid_argument, "add_avatar: null asset");
  auto av = std::make_unique<GpuAvatar>(ctx);
  av->asset = std::move(asset_ptr);
  const AvatarAsset& asset = *av->asset;
  av->pose = AvatarPose::rest(asset);
  av->instances = mesh_instances(asset);
  if (av->instances.empty()) fail(ErrorCode::invalid_data, "the avatar's default scene has no mesh", asset.source);

  // Static per-primitive data, shared by every instance of a mesh.
  std::vector<glm::vec4> base, deltas;
  std::vector<glm::uvec4> skin;
  std::vector<glm::vec2> uv;
  std::vector<std::uint32_t> indices;
  av->layouts.resize(asset.meshes.size());
  for (std::size_t m = 0; m < asset.meshes.size(); ++m) {
    for (const Primitive& prim : asset.meshes[m].primitives) {
      PrimitiveLayout L;
      L.base_first = to_u32(base.size() / 2);
      L.vertex_count = to_u32(prim.positions.size());
      for (std::size_t v = 0; v < prim.positions.size(); ++v) {
        const glm::vec3 p = prim.positions[v];
        const glm::vec3 n = v < prim.normals.size() ? prim.normals[v] : glm::vec3(0.0f, 0.0f, 1.0f);
        base.insert(base.end(), {glm::vec4(p, 0.0f), glm::vec4(n, 0.0f)});
        uv.push_back(v < prim.uv0.size() ? prim.uv0[v] : glm::vec2(0.0f));
      }
      if (!prim.joints.empty()) {
        L.skin_first = to_u32(skin.size() / 2);
        for (std::size_t v = 0; v < prim.positions.size(); ++v) {
          skin.push_back(prim.joints[v]);
          glm::uvec4 wbits;
          std::memcpy(&wbits, &prim.weights[v], sizeof wbits);
          skin.push_back(wbits);
        }
      }
      L.index_first = to_u32(indices.size());
      L.index_count = to_u32(prim.indices.size());
      indices.insert(indices.end(), prim.indices.begin(), prim.indices.end());
      const std::size_t nv = prim.positions.size();
      for (const MorphTargetDeltas& t : prim.targets) {
        auto put = [&](const std::vector<glm::vec3>& d) {
          std::vector<std::uint32_t> chunks;
          for (std::size_t first = 0; first < nv; first += kDeformGroupSize) {
            const std::size_t end = std::min(nv, first + kDeformGroupSize);
            const bool zero = d.size() < end ||
                   std::all_of(d.begin() + static_cast<std::ptrdiff_t>(first), d.begin() + static_cast<std::ptrdiff_t>(end),
                               [](const glm::vec3& x) { return x.x == 0.0f && x.y == 0.0f && x.z == 0.0f; });
            if (zero) {
              chunks.push_back(kNone);
              continue;
            }
            chunks.push_back(to_u32(deltas.size()));
            for (std::size_t v = first; v < end; ++v) deltas.emplace_back(d[v], 0.0f);
          }
          return chunks;
        };
        L.position_offset.push_back(put(t.positions));
        L.normal_offset.push_back(put(t.normals));
      }
      av->layouts[m].push_back(std::move(L));
    }
  }

  // Joint matrices: each skin's joints in one run of the frame buffer.
  for (const Skin& s : asset.skins) {
    av->skin_joint_first.push_back(av->joint_total);
    av->joint_total += to_u32(s.joints.size());
  }

  // Segments and workgroups.
  std::vector<glm::uvec4> statics;
  std::vector<glm::uvec4> groups;
  std::uint32_t max_entries = 0;
  for (std::size_t i = 0; i < av->instances.size(); ++i) {
    const MeshInstance& inst = av->instances[i];
    const Mesh& mesh = asset.meshes[static_cast<std::size_t>(inst.mesh)];
    for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
      const PrimitiveLayout& L = av->layouts[static_cast<std::size_t>(inst.mesh)][p];
      Segment s{static_cast<int>(i), inst.mesh, static_cast<int>(p), av->output_vertices};
      const bool skinned = inst.skin >= 0 && L.skin_first != kNone;
      const std::uint32_t seg = to_u32(av->segments.size());
      statics.push_back({L.base_first, s.out_first, L.vertex_count, skinned ? L.skin_first : 0u});
      statics.push_back({skinned ? av->skin_joint_first[static_cast<std::size_t>(inst.skin)] : 0u, skinned ? 1u : 0u, 0u, 0u});
      for (std::uint32_t first = 0; first < L.vertex_count; first += kDeformGroupSize) {
        groups.push_back({seg, first, 0u, 0u});
        av->groups.emplace_back(seg, first);
        const std::size_t chunk = first / kDeformGroupSize;
        for (std::size_t t = 0; t < L.position_offset.size(); ++t)
          if (L.position_offset[t][chunk] != kNone || L.normal_offset[t][chunk] != kNone) ++max_entries;
      }
      av->output_vertices += L.vertex_count;
      av->segments.push_back(s);
    }
  }
  av->groups_first = to_u32(statics.size());
  statics.insert(statics.end(), groups.begin(), groups.end());
  av->group_count = to_u32(groups.size());
  if (av->group_count > ctx.properties().limits.maxComputeWorkGroupCount[0])
    fail(ErrorCode::unsupported, "the avatar has more vertices than one dispatch covers", asset.source);
  av->active_first = av->group_count;
  av->joints_first = av->group_count + max_entries;
  av->frame_capacity = av->joints_first + 4 * av->joint_total;
  av->delta_bytes = deltas.size() * sizeof(glm::vec4);

  // Rest bounds in world space, for the orbit camera.
  const Bounds rest = world_bounds(asset, av->pose);
  if (rest.empty()) fail(ErrorCode::invalid_data, "the avatar has no vertices", asset.source);
  av->bounds_min = rest.min;
  av->bounds_max = rest.max;

  // Buffers. Device-local; lavapipe's only heap is host memory anyway.
  const VkBufferUsageFlags texel = VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  const VkPipelineStageFlags cs = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
  const VkPipelineStageFlags vi = VK_PIPELINE_STAGE_VERTEX_INPUT_BIT;
  auto sz = [](std::size_t n, std::size_t elem) { return static_cast<VkDeviceSize>(std::max<std::size_t>(n * elem, 16)); };
  if (std::max({base.size(), deltas.size(), skin.size(), statics.size(), std::size_t{av->frame_capacity}}) >
      ctx.properties().limits.maxTexelBufferElements)
    fail(ErrorCode::unsupported, "the avatar's morph data exceeds the device's texel-buffer size", asset.source);
  av->uploads = std::make_unique<Uploader>(ctx, alloc);
  Uploader& up = *av->uploads;
  auto texel_buffer = [&](Buffer& buf, VkBufferView& view, const void* data, std::size_t count, VkFormat format) {
    buf = Buffer(ctx, alloc, sz(count, 16), texel, MemoryUsage::device_local);
    if (data) up.buffer(buf, data, count * 16, cs, VK_ACCESS_SHADER_READ_BIT);
    VkBufferViewCreateInfo vi_info{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
    vi_info.buffer = buf.get();
    vi_info.format = format;
    vi_info.range = VK_WHOLE_SIZE;
    vk_check(ctx.vk().vkCreateBufferView(ctx.device(), &vi_info, nullptr, &view), "vkCreateBufferView");
  };
  texel_buffer(av->base, av->base_view, base.data(), base.size(), VK_FORMAT_R32G32B32A32_SFLOAT);
  texel_buffer(av->deltas, av->deltas_view, deltas.data(), deltas.size(), VK_FORMAT_R32G32B32A32_SFLOAT);
  texel_buffer(av->skin, av->skin_view, skin.data(), skin.size(), VK_FORMAT_R32G32B32A32_UINT);
  texel_buffer(av->statics, av->statics_view, statics.data(), statics.size(), VK_FORMAT_R32G32B32A32_UINT);
  texel_buffer(av->frame, av->frame_view, nullptr, av->frame_capacity, VK_FORMAT_R32G32B32A32_UINT);
  av->output = Buffer(ctx, alloc, sz(av->output_vertices, kOutputStride),
                      VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                      MemoryUsage::device_local);
  av->uv = Buffer(ctx, alloc, sz(uv.size(), 8), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                  MemoryUsage::device_local);
  up.buffer(av->uv, uv.data(), uv.size() * 8, vi, VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT);
  av->indices = Buffer(ctx, alloc, sz(indices.size(), 4), VK_BUFFER_USAGE_INDEX_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                       MemoryUsage::device_local);
  up.buffer(av->indices, indices.data(), indices.size() * 4, vi, VK_ACCESS_INDEX_READ_BIT);
  log::debug("avatar {}: {} segments, {} output vertices, {} KiB of deltas, {} joints", asset.source,
             av->segments.size(), av->output_vertices, av->delta_bytes / 1024, av->joint_total);
  return av;
}

FrameInputs build_frame_inputs(const GpuAvatar& av) {
  const AvatarAsset& asset = *av.asset;
  FrameInputs in;
  in.frame.assign(av.frame_capacity, glm::uvec4(0u));
  const std::vector<glm::mat4> world = world_matrices(asset, av.pose);

  for (std::size_t s = 0; s < asset.skins.size(); ++s) {
    const std::vector<glm::mat4> joints = joint_matrices(asset, world, static_cast<int>(s));
    std::uint32_t at = av.joints_first + 4 * av.skin_joint_first[s];
    for (const glm::mat4& j : joints)
      for (int c = 0; c < 4; ++c) std::memcpy(&in.frame[at++], &j[c], sizeof(glm::vec4));
  }

  std::vector<std::vector<int>> active(asset.meshes.size());
  for (std::size_t m = 0; m < asset.meshes.size(); ++m) active[m] = active_targets(av.pose, static_cast<int>(m));

  std::uint32_t next = av.active_first;
  for (std::size_t g = 0; g < av.groups.size(); ++g) {
    const Segment& seg = av.segments[av.groups[g].x];
    const std::size_t chunk = av.groups[g].y / kDeformGroupSize;
    const PrimitiveLayout& L = av.layouts[static_cast<std::size_t>(seg.mesh)][static_cast<std::size_t>(seg.primitive)];
    const std::uint32_t first = next;
    for (int t : active[static_cast<std::size_t>(seg.mesh)]) {
      const auto ti = static_cast<std::size_t>(t);
      if (ti >= L.position_offset.size()) continue;
      const std::uint32_t po = L.position_offset[ti][chunk], no = L.normal_offset[ti][chunk];
      if (po == kNone && no == kNone) continue;
      float w = av.pose.weights[static_cast<std::size_t>(seg.mesh)][ti];
      glm::uvec4 e{po, no, 0u, 0u};
      std::memcpy(&e.z, &w, sizeof w);
      in.frame[next++] = e;
    }
    in.frame[g] = {first, next - first, 0u, 0u};
  }
  in.active_total = next - av.active_first;

  in.models.reserve(av.instances.size());
  for (const MeshInstance& inst : av.instances)
    in.models.push_back(inst.skin >= 0 ? glm::mat4(1.0f) : world[static_cast<std::size_t>(inst.node)]);
  return in;
}

}  // namespace persona::gpu
