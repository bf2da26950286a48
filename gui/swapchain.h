#pragma once
// The window's swapchain: a blit destination only (the frame is composed offscreen, FrameImage).
#include <vulkan/vulkan.h>

#include <vector>

#include "core/gpu/context.h"

namespace vklabel::gui {

struct Swapchain {
  const gpu::Context& ctx;
  VkSurfaceKHR surface;
  VkSwapchainKHR handle = VK_NULL_HANDLE;
  VkFormat format = VK_FORMAT_UNDEFINED;
  VkExtent2D extent{};
  std::vector<VkImage> images;

  void create(int width, int height);  // (re)creates it for a framebuffer of that size
  void destroy();
  ~Swapchain() { destroy(); }
};

}  // namespace vklabel::gui
