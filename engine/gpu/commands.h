#pragma once
// Own-device mode only: one command buffer and a fence for "record, submit, wait".
#include <functional>

#include <volk.h>

#include "context.h"

namespace persona::gpu {

class ImmediateCommands {
 public:
  explicit ImmediateCommands(const Context& ctx);
  ~ImmediateCommands();
  ImmediateCommands(const ImmediateCommands&) = delete;
  ImmediateCommands& operator=(const ImmediateCommands&) = delete;

  // Records with `fill`, submits to the context's queue and waits for completion.
  void run(const std::function<void(VkCommandBuffer)>& fill);

 private:
  const Context& ctx_;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
};

}  // namespace persona::gpu
