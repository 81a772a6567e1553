#include "raster_pass.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <glm/gtc/matrix_inverse.hpp>
#include <persona_shaders/mesh_vert.spv.h>
#include <persona_shaders/pbr_frag.spv.h>

#include "deform_pass.h"
#include "vk_check.h"

namespace persona::gpu {
namespace {

struct FrameUbo {
  glm::mat4 view_proj;
  glm::vec4 camera_pos;
  glm::vec4 light_dir;
  glm::vec4 light_color;
  glm::vec4 sky;
  glm::vec4 ground;
};

struct MaterialUbo {
  glm::vec4 base_color;
  glm::vec4 emissive_cutoff;
  glm::vec4 params;
  glm::uvec4 flags;
};

struct DrawPush {
  glm::mat4 model;
  glm::mat4 normal_matrix;
};
static_assert(sizeof(DrawPush) == 128, "the push-constant size every device supports");

VkShaderModule make_module(const Context& ctx, const std::uint32_t* code, std::size_t bytes) {
  VkShaderModuleCreateInfo mi{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  mi.codeSize = bytes;
  mi.pCode = code;
  VkShaderModule m = VK_NULL_HANDLE;
  vk_check(ctx.vk().vkCreateShaderModule(ctx.device(), &mi, nullptr, &m), "vkCreateShaderModule");
  return m;
}

std::uint32_t mip_count(std::uint32_t w, std::uint32_t h) {
  std::uint32_t n = 1;
  while ((w | h) >> n) ++n;
  return n;
}

}  // namespace

PoolSizes pool_sizes(const AvatarAsset& asset) {
  PoolSizes p;
  const auto materials = static_cast<std::uint32_t>(asset.materials.size() + 1);
  p.sets = 2 + materials;          // deform, frame, one per material
  p.storage = 1;
  p.texel = 5;
  p.uniform = 1 + materials;
  p.samplers = 3 * materials;
  return p;
}

RasterPass::RasterPass(const Context& ctx) : ctx_(ctx) {
  const auto& vk = ctx.vk();
  VkDescriptorSetLayoutBinding fb{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1,
                                  VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  VkDescriptorSetLayoutCreateInfo li{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  li.bindingCount = 1;
  li.pBindings = &fb;
  vk_check(vk.vkCreateDescriptorSetLayout(ctx.device(), &li, nullptr, &frame_layout_), "vkCreateDescriptorSetLayout");
  std::array<VkDescriptorSetLayoutBinding, 4> mb{};
  mb[0] = {0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  for (std::uint32_t i = 1; i < 4; ++i)
    mb[i] = {i, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  li.bindingCount = 4;
  li.pBindings = mb.data();
  vk_check(vk.vkCreateDescriptorSetLayout(ctx.device(), &li, nullptr, &material_layout_), "vkCreateDescriptorSetLayout");

  VkDescriptorSetLayout sets[2] = {frame_layout_, material_layout_};
  VkPushConstantRange pc{VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(DrawPush)};
  VkPipelineLayoutCreateInfo pli{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  pli.setLayoutCount = 2;
  pli.pSetLayouts = sets;
  pli.pushConstantRangeCount = 1;
  pli.pPushConstantRanges = &pc;
  vk_check(vk.vkCreatePipelineLayout(ctx.device(), &pli, nullptr, &layout_), "vkCreatePipelineLayout");

  VkSamplerCreateInfo si{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  si.magFilter = VK_FILTER_LINEAR;
  si.minFilter = VK_FILTER_LINEAR;
  si.mipmapMode = VK_SAMPLER_MIPMAP_MODE_LINEAR;
  si.addressModeU = si.addressModeV = si.addressModeW = VK_SAMPLER_ADDRESS_MODE_REPEAT;
  si.maxLod = VK_LOD_CLAMP_NONE;
  vk_check(vk.vkCreateSampler(ctx.device(), &si, nullptr, &sampler_), "vkCreateSampler");

  vert_ = make_module(ctx, mesh_vert_spv, sizeof(mesh_vert_spv));
  frag_ = make_module(ctx, pbr_frag_spv, sizeof(pbr_frag_spv));
}

RasterPass::~RasterPass() {
  const auto& vk = ctx_.vk();
  for (auto& [key, p] : pipelines_) vk.vkDestroyPipeline(ctx_.device(), p, nullptr);
  vk.vkDestroyShaderModule(ctx_.device(), vert_, nullptr);
  vk.vkDestroyShaderModule(ctx_.device(), frag_, nullptr);
  vk.vkDestroySampler(ctx_.device(), sampler_, nullptr);
  vk.vkDestroyPipelineLayout(ctx_.device(), layout_, nullptr);
  vk.vkDestroyDescriptorSetLayout(ctx_.device(), material_layout_, nullptr);
  vk.vkDestroyDescriptorSetLayout(ctx_.device(), frame_layout_, nullptr);
}

VkPipeline RasterPass::pipeline(VkFormat color, VkFormat depth, bool double_sided, bool blend, std::uint32_t textures) {
  auto key = std::make_tuple(color, depth, double_sided, blend, textures);
  if (auto it = pipelines_.find(key); it != pipelines_.end()) return it->second;
  const auto& vk = ctx_.vk();

  VkPipelineShaderStageCreateInfo stages[2] = {{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO},
                                               {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO}};
  stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
  stages[0].module = vert_;
  stages[0].pName = "main";
  stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
  stages[1].module = frag_;
  stages[1].pName = "main";
  VkSpecializationMapEntry entry{0, 0, sizeof(std::uint32_t)};
  VkSpecializationInfo spec{1, &entry, sizeof textures, &textures};
  stages[1].pSpecializationInfo = &spec;

  VkVertexInputBindingDescription bindings[2] = {{0, kOutputStride, VK_VERTEX_INPUT_RATE_VERTEX},
                                                 {1, 8, VK_VERTEX_INPUT_RATE_VERTEX}};
  VkVertexInputAttributeDescription attrs[3] = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0},
                                                {1, 0, VK_FORMAT_R32G32B32_SFLOAT, 12},
                                                {2, 1, VK_FORMAT_R32G32_SFLOAT, 0}};
  VkPipelineVertexInputStateCreateInfo vi{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  vi.vertexBindingDescriptionCount = 2;
  vi.pVertexBindingDescriptions = bindings;
  vi.vertexAttributeDescriptionCount = 3;
  vi.pVertexAttributeDescriptions = attrs;
  VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
  ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
  vp.viewportCount = 1;
  vp.scissorCount = 1;
  VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
  rs.polygonMode = VK_POLYGON_MODE_FILL;
  rs.cullMode = double_sided ? VK_CULL_MODE_NONE : VK_CULL_MODE_BACK_BIT;
  // glTF front faces wind counter-clockwise as seen by the viewer. The projection's y flip and
  // Vulkan's y-down framebuffer cancel, so Vulkan sees them counter-clockwise too.
  rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  rs.lineWidth = 1.0f;
  VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
  ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
  VkPipelineDepthStencilStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
  ds.depthTestEnable = VK_TRUE;
  ds.depthWriteEnable = blend ? VK_FALSE : VK_TRUE;
  ds.depthCompareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
  VkPipelineColorBlendAttachmentState cb{};
  cb.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
  if (blend) {
    cb.blendEnable = VK_TRUE;
    cb.srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
    cb.dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    cb.colorBlendOp = VK_BLEND_OP_ADD;
    cb.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
    cb.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    cb.alphaBlendOp = VK_BLEND_OP_ADD;
  }
  VkPipelineColorBlendStateCreateInfo cbs{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
  cbs.attachmentCount = 1;
  cbs.pAttachments = &cb;
  VkDynamicState dyn[2] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  VkPipelineDynamicStateCreateInfo dy{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
  dy.dynamicStateCount = 2;
  dy.pDynamicStates = dyn;
  VkPipelineRenderingCreateInfo ri{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
  ri.colorAttachmentCount = 1;
  ri.pColorAttachmentFormats = &color;
  ri.depthAttachmentFormat = depth;

  VkGraphicsPipelineCreateInfo gi{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
  gi.pNext = &ri;
  gi.stageCount = 2;
  gi.pStages = stages;
  gi.pVertexInputState = &vi;
  gi.pInputAssemblyState = &ia;
  gi.pViewportState = &vp;
  gi.pRasterizationState = &rs;
  gi.pMultisampleState = &ms;
  gi.pDepthStencilState = &ds;
  gi.pColorBlendState = &cbs;
  gi.pDynamicState = &dy;
  gi.layout = layout_;
  VkPipeline p = VK_NULL_HANDLE;
  vk_check(vk.vkCreateGraphicsPipelines(ctx_.device(), VK_NULL_HANDLE, 1, &gi, nullptr, &p), "vkCreateGraphicsPipelines");
  pipelines_[key] = p;
  return p;
}

void RasterPass::create_materials(const Context& ctx, Allocator& alloc, GpuAvatar& av) const {
  const AvatarAsset& asset = *av.asset;
  const auto& vk = ctx.vk();
  Uploader& up = *av.uploads;
  const std::vector<std::uint8_t> white = {255, 255, 255, 255}, flat = {128, 128, 255, 255};
  // Default textures live under negative image indices: -1 white (sRGB and linear), -2 flat normal.
  auto texture = [&](int image, bool srgb) -> const Image& {
    auto key = std::make_pair(image, srgb);
    if (auto it = av.textures.find(key); it != av.textures.end()) return it->second;
    const std::vector<std::uint8_t>* texels = image == -1 ? &white : image == -2 ? &flat : nullptr;
    ImageDesc d;
    d.width = d.height = 1;
    if (!texels) {
      const persona::Image& img = asset.images[static_cast<std::size_t>(image)];
      d.width = static_cast<std::uint32_t>(img.width);
      d.height = static_cast<std::uint32_t>(img.height);
      texels = &img.rgba8;
    }
    d.format = srgb ? VK_FORMAT_R8G8B8A8_SRGB : VK_FORMAT_R8G8B8A8_UNORM;
    VkFormatProperties fp{};
    vkGetPhysicalDeviceFormatProperties(ctx.physical_device(), d.format, &fp);
    const VkFormatFeatureFlags blit = VK_FORMAT_FEATURE_BLIT_SRC_BIT | VK_FORMAT_FEATURE_BLIT_DST_BIT |
                                      VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT;
    d.mip_levels = (fp.optimalTilingFeatures & blit) == blit ? mip_count(d.width, d.height) : 1;
    d.usage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    auto [it, inserted] = av.textures.emplace(key, Image(ctx, alloc, d));
    up.image(it->second, *texels);
    return it->second;
  };
  auto valid_image = [&](const TextureRef& t) {
    return t.image >= 0 && static_cast<std::size_t>(t.image) < asset.images.size() && t.texcoord == 0 &&
           !asset.images[static_cast<std::size_t>(t.image)].rgba8.empty();
  };

  std::vector<Material> materials = asset.materials;
  Material fallback;
  fallback.metallic = 0.0f;
  fallback.roughness = 0.6f;
  materials.push_back(fallback);
  for (const Material& m : materials) {
    GpuMaterial g;
    g.alpha_mode = m.alpha_mode;
    g.double_sided = m.double_sided;
    MaterialUbo u{};
    u.base_color = m.base_color;
    u.emissive_cutoff = glm::vec4(m.emissive, m.alpha_cutoff);
    const bool has_normal = valid_image(m.normal_texture);
    u.params = glm::vec4(m.metallic, m.roughness, has_normal ? m.normal_texture.scale : 1.0f,
                         static_cast<float>(static_cast<int>(m.alpha_mode)));
    u.flags = glm::uvec4(has_normal ? 1u : 0u, m.double_sided ? 1u : 0u, 0u, 0u);
    g.ubo = Buffer(ctx, alloc, sizeof u, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                   MemoryUsage::device_local);
    up.buffer(g.ubo, &u, sizeof u, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_UNIFORM_READ_BIT);
    g.textures = (valid_image(m.base_color_texture) ? 1u : 0u) | (valid_image(m.metallic_roughness_texture) ? 2u : 0u) |
                 (has_normal ? 4u : 0u) | (m.alpha_mode == AlphaMode::mask ? 8u : 0u);
    const Image& base = texture(valid_image(m.base_color_texture) ? m.base_color_texture.image : -1, true);
    const Image& mr = texture(valid_image(m.metallic_roughness_texture) ? m.metallic_roughness_texture.image : -1, false);
    const Image& nrm = texture(has_normal ? m.normal_texture.image : -2, false);

    VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    ai.descriptorPool = av.pool;
    ai.descriptorSetCount = 1;
    ai.pSetLayouts = &material_layout_;
    vk_check(vk.vkAllocateDescriptorSets(ctx.device(), &ai, &g.set), "vkAllocateDescriptorSets");
    VkDescriptorBufferInfo bi{g.ubo.get(), 0, VK_WHOLE_SIZE};
    VkDescriptorImageInfo ii[3] = {{sampler_, base.view(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
                                   {sampler_, mr.view(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
                                   {sampler_, nrm.view(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL}};
    std::array<VkWriteDescriptorSet, 4> w{};
    for (std::uint32_t i = 0; i < 4; ++i) {
      w[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
      w[i].dstSet = g.set;
      w[i].dstBinding = i;
      w[i].descriptorCount = 1;
      w[i].descriptorType = i == 0 ? VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER : VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
      if (i == 0)
        w[i].pBufferInfo = &bi;
      else
        w[i].pImageInfo = &ii[i - 1];
    }
    vk.vkUpdateDescriptorSets(ctx.device(), 4, w.data(), 0, nullptr);
    av.materials.push_back(std::move(g));
  }

  av.raster_frame = Buffer(ctx, alloc, sizeof(FrameUbo), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                           MemoryUsage::device_local);
  VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  ai.descriptorPool = av.pool;
  ai.descriptorSetCount = 1;
  ai.pSetLayouts = &frame_layout_;
  vk_check(vk.vkAllocateDescriptorSets(ctx.device(), &ai, &av.raster_set), "vkAllocateDescriptorSets");
  VkDescriptorBufferInfo bi{av.raster_frame.get(), 0, VK_WHOLE_SIZE};
  VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
  w.dstSet = av.raster_set;
  w.dstBinding = 0;
  w.descriptorCount = 1;
  w.descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
  w.pBufferInfo = &bi;
  vk.vkUpdateDescriptorSets(ctx.device(), 1, &w, 0, nullptr);
}

void RasterPass::record(VkCommandBuffer cmd, const GpuAvatar& av, const FrameInputs& in, const RecordTarget& target,
                        const Camera& camera) {
  const auto& vk = ctx_.vk();
  // Key light above, right of and in front of the camera, so every orbit view is lit.
  const glm::mat4 inv_view = glm::inverse(camera.view);
  const glm::vec3 right = glm::vec3(inv_view[0]), up = glm::vec3(inv_view[1]), back = glm::vec3(inv_view[2]);
  FrameUbo f{};
  f.view_proj = camera.projection * camera.view;
  f.camera_pos = glm::vec4(camera.position(), 1.0f);
  f.light_dir = glm::vec4(glm::normalize(0.45f * right + 0.7f * up + 0.55f * back), 0.0f);
  f.light_color = glm::vec4(2.6f, 2.5f, 2.4f, 0.0f);
  f.sky = glm::vec4(0.30f, 0.32f, 0.36f, 0.0f);
  f.ground = glm::vec4(0.10f, 0.09f, 0.08f, 0.0f);
  buffer_barrier(ctx_, cmd, av.raster_frame.get(), VK_PIPELINE_STAGE_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
                 0, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
  update_buffer(ctx_, cmd, av.raster_frame.get(), 0, &f, sizeof f);
  buffer_barrier(ctx_, cmd, av.raster_frame.get(), VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                 VK_PIPELINE_STAGE_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_UNIFORM_READ_BIT);

  VkRenderingAttachmentInfo color{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
  color.imageView = target.color_view;
  color.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  color.loadOp = target.clear ? VK_ATTACHMENT_LOAD_OP_CLEAR : VK_ATTACHMENT_LOAD_OP_LOAD;
  color.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  color.clearValue.color = {{target.clear_color.r, target.clear_color.g, target.clear_color.b, target.clear_color.a}};
  VkRenderingAttachmentInfo depth{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
  depth.imageView = target.depth_view;
  depth.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
  depth.loadOp = target.clear ? VK_ATTACHMENT_LOAD_OP_CLEAR : VK_ATTACHMENT_LOAD_OP_LOAD;
  depth.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  depth.clearValue.depthStencil = {1.0f, 0};
  VkRenderingInfo ri{VK_STRUCTURE_TYPE_RENDERING_INFO};
  ri.renderArea = {{0, 0}, {target.width, target.height}};
  ri.layerCount = 1;
  ri.colorAttachmentCount = 1;
  ri.pColorAttachments = &color;
  ri.pDepthAttachment = &depth;
  ctx_.begin_rendering(cmd, &ri);

  VkViewport viewport{0.0f, 0.0f, static_cast<float>(target.width), static_cast<float>(target.height), 0.0f, 1.0f};
  VkRect2D scissor{{0, 0}, {target.width, target.height}};
  vk.vkCmdSetViewport(cmd, 0, 1, &viewport);
  vk.vkCmdSetScissor(cmd, 0, 1, &scissor);
  vk.vkCmdBindIndexBuffer(cmd, av.indices.get(), 0, VK_INDEX_TYPE_UINT32);
  VkPipeline bound = VK_NULL_HANDLE;
  for (int blended = 0; blended < 2; ++blended) {
    for (const Segment& s : av.segments) {
      const GpuMaterial& m = av.material_of(s);
      if ((m.alpha_mode == AlphaMode::blend) != (blended == 1)) continue;
      const PrimitiveLayout& L = av.layouts[static_cast<std::size_t>(s.mesh)][static_cast<std::size_t>(s.primitive)];
      if (L.index_count == 0) continue;
      VkPipeline p = pipeline(target.color_format, target.depth_format, m.double_sided, blended == 1, m.textures);
      if (p != bound) {
        vk.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p);
        vk.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &av.raster_set, 0, nullptr);
        bound = p;
      }
      vk.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 1, 1, &m.set, 0, nullptr);
      DrawPush push;
      push.model = in.models[static_cast<std::size_t>(s.instance)];
      push.normal_matrix = glm::mat4(glm::inverseTranspose(glm::mat3(push.model)));
      vk.vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof push, &push);
      VkBuffer vbs[2] = {av.output.get(), av.uv.get()};
      VkDeviceSize offs[2] = {VkDeviceSize{s.out_first} * kOutputStride, VkDeviceSize{L.base_first} * 8};
      vk.vkCmdBindVertexBuffers(cmd, 0, 2, vbs, offs);
      vk.vkCmdDrawIndexed(cmd, L.index_count, 1, L.index_first, 0, 0);
    }
  }
  ctx_.end_rendering(cmd);
}

}  // namespace persona::gpu
