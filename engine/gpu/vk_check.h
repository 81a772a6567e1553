#pragma once
// Turning VkResult into persona errors. Internal code throws (persona::fail); the Engine's public
// functions convert to Result with persona::capture.
#include <string>

#include <volk.h>

#include "persona/core/error.h"

namespace persona::gpu {

const char* vk_result_name(VkResult r);

inline void vk_check(VkResult r, const char* what) {
  if (r != VK_SUCCESS) fail(ErrorCode::device, std::string(what) + " failed: " + vk_result_name(r));
}

}  // namespace persona::gpu
