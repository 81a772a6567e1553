#include "deform_pass.h"

#include <algorithm>
#include <array>

#include <persona_shaders/morph_skin_comp.spv.h>

#include "vk_check.h"

namespace persona::gpu {
namespace {

constexpr std::uint32_t kBindings = 6;  // base, deltas, skin, statics, frame (texel buffers), out

struct Push {
  std::uint32_t groups_first;
  std::uint32_t joints_first;
};

}  // namespace

void update_buffer(const Context& ctx, VkCommandBuffer cmd, VkBuffer buffer, VkDeviceSize offset, const void* data,
                   VkDeviceSize bytes) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  while (bytes > 0) {
    const VkDeviceSize n = std::min<VkDeviceSize>(bytes, 65536);
    ctx.vk().vkCmdUpdateBuffer(cmd, buffer, offset, n, p);
    offset += n;
    p += n;
    bytes -= n;
  }
}

DeformPass::DeformPass(const Context& ctx) : ctx_(ctx) {
  const auto& vk = ctx.vk();
  std::array<VkDescriptorSetLayoutBinding, kBindings> b{};
  for (std::uint32_t i = 0; i < kBindings; ++i)
    b[i] = {i, i + 1 < kBindings ? VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1,
            VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
  VkDescriptorSetLayoutCreateInfo li{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  li.bindingCount = kBindings;
  li.pBindings = b.data();
  vk_check(vk.vkCreateDescriptorSetLayout(ctx.device(), &li, nullptr, &set_layout_), "vkCreateDescriptorSetLayout");

  VkPushConstantRange pc{VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(Push)};
  VkPipelineLayoutCreateInfo pli{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  pli.setLayoutCount = 1;
  pli.pSetLayouts = &set_layout_;
  pli.pushConstantRangeCount = 1;
  pli.pPushConstantRanges = &pc;
  vk_check(vk.vkCreatePipelineLayout(ctx.device(), &pli, nullptr, &layout_), "vkCreatePipelineLayout");

  VkShaderModuleCreateInfo mi{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  mi.codeSize = sizeof(morph_skin_comp_spv);
  mi.pCode = morph_skin_comp_spv;
  VkShaderModule module = VK_NULL_HANDLE;
  vk_check(vk.vkCreateShaderModule(ctx.device(), &mi, nullptr, &module), "vkCreateShaderModule");
  VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  ci.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  ci.stage.module = module;
  ci.stage.pName = "main";
  ci.layout = layout_;
  VkResult r = vk.vkCreateComputePipelines(ctx.device(), VK_NULL_HANDLE, 1, &ci, nullptr, &pipeline_);
  vk.vkDestroyShaderModule(ctx.device(), module, nullptr);
  vk_check(r, "vkCreateComputePipelines");
}

DeformPass::~DeformPass() {
  const auto& vk = ctx_.vk();
  if (pipeline_) vk.vkDestroyPipeline(ctx_.device(), pipeline_, nullptr);
  if (layout_) vk.vkDestroyPipelineLayout(ctx_.device(), layout_, nullptr);
  if (set_layout_) vk.vkDestroyDescriptorSetLayout(ctx_.device(), set_layout_, nullptr);
}

void DeformPass::write_set(const GpuAvatar& av) const {
  const VkBufferView views[kBindings - 1] = {av.base_view, av.deltas_view, av.skin_view, av.statics_view, av.frame_view};
  VkDescriptorBufferInfo out{av.output.get(), 0, VK_WHOLE_SIZE};
  std::array<VkWriteDescriptorSet, kBindings> writes{};
  for (std::uint32_t i = 0; i < kBindings; ++i) {
    writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    writes[i].dstSet = av.deform_set;
    writes[i].dstBinding = i;
    writes[i].descriptorCount = 1;
    if (i + 1 < kBindings) {
      writes[i].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
      writes[i].pTexelBufferView = &views[i];
    } else {
      writes[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      writes[i].pBufferInfo = &out;
    }
  }
  ctx_.vk().vkUpdateDescriptorSets(ctx_.device(), kBindings, writes.data(), 0, nullptr);
}

void DeformPass::upload(VkCommandBuffer cmd, const GpuAvatar& av, const FrameInputs& in) const {
  // Earlier frames: the dispatch read the frame buffer, the draws read the output.
  buffer_barrier(ctx_, cmd, av.frame.get(), VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, VK_PIPELINE_STAGE_TRANSFER_BIT,
                 VK_ACCESS_TRANSFER_WRITE_BIT);
  const VkDeviceSize head = (av.active_first + in.active_total) * sizeof(glm::uvec4);
  update_buffer(ctx_, cmd, av.frame.get(), 0, in.frame.data(), head);
  if (av.joint_total > 0)
    update_buffer(ctx_, cmd, av.frame.get(), av.joints_first * sizeof(glm::uvec4), &in.frame[av.joints_first],
                  (av.frame_capacity - av.joints_first) * sizeof(glm::uvec4));
  buffer_barrier(ctx_, cmd, av.frame.get(), VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                 VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
  buffer_barrier(ctx_, cmd, av.output.get(), VK_PIPELINE_STAGE_VERTEX_INPUT_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT, 0,
                 VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT);
}

void DeformPass::dispatch(VkCommandBuffer cmd, const GpuAvatar& av) const {
  const auto& vk = ctx_.vk();

  vk.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_);
  vk.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout_, 0, 1, &av.deform_set, 0, nullptr);
  Push push{av.groups_first, av.joints_first};
  vk.vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof push, &push);
  vk.vkCmdDispatch(cmd, av.group_count, 1, 1);
}

}  // namespace persona::gpu
