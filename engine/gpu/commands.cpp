#include "commands.h"

#include "vk_check.h"

namespace persona::gpu {

ImmediateCommands::ImmediateCommands(const Context& ctx) : ctx_(ctx) {
  const auto& vk = ctx.vk();
  VkCommandPoolCreateInfo pi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pi.queueFamilyIndex = ctx.queue_family();
  vk_check(vk.vkCreateCommandPool(ctx.device(), &pi, nullptr, &pool_), "vkCreateCommandPool");
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = pool_;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  vk_check(vk.vkAllocateCommandBuffers(ctx.device(), &ai, &cmd_), "vkAllocateCommandBuffers");
  VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  vk_check(vk.vkCreateFence(ctx.device(), &fi, nullptr, &fence_), "vkCreateFence");
}

ImmediateCommands::~ImmediateCommands() {
  const auto& vk = ctx_.vk();
  if (fence_) vk.vkDestroyFence(ctx_.device(), fence_, nullptr);
  if (pool_) vk.vkDestroyCommandPool(ctx_.device(), pool_, nullptr);
}

void ImmediateCommands::run(const std::function<void(VkCommandBuffer)>& fill) {
  const auto& vk = ctx_.vk();
  vk_check(vk.vkResetCommandBuffer(cmd_, 0), "vkResetCommandBuffer");
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  vk_check(vk.vkBeginCommandBuffer(cmd_, &bi), "vkBeginCommandBuffer");
  try {
    fill(cmd_);
  } catch (...) {
    vk.vkEndCommandBuffer(cmd_);
    throw;
  }
  vk_check(vk.vkEndCommandBuffer(cmd_), "vkEndCommandBuffer");
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd_;
  vk_check(vk.vkQueueSubmit(ctx_.queue(), 1, &si, fence_), "vkQueueSubmit");
  VkResult r = vk.vkWaitForFences(ctx_.device(), 1, &fence_, VK_TRUE, UINT64_MAX);
  vk.vkResetFences(ctx_.device(), 1, &fence_);
  vk_check(r, "vkWaitForFences");
}

}  // namespace persona::gpu
