#pragma once
// Vulkan result checks, always compiled in; the message names the failed call.
#include <vulkan/vulkan.h>

#include "core/types/error.h"

namespace vklabel::gpu {
const char* resultName(VkResult r);
}

#define VKL_VK(call)                                                                    \
  do {                                                                                  \
    VkResult vkl_result_ = (call);                                                      \
    VKL_CHECK(vkl_result_ == VK_SUCCESS)                                                \
        << "Vulkan call " #call " failed: " << ::vklabel::gpu::resultName(vkl_result_); \
  } while (0)
