#pragma once
// The window-sized frame image and the render pass ImGui draws into: the views are copied into the
// image first, and the pass loads them, so the panel is drawn over them. Screenshots read it.
#include <vulkan/vulkan.h>

#include <memory>

#include "core/gpu/context.h"
#include "core/gpu/image.h"

namespace vklabel::gui {

struct FrameImage {
  const gpu::Context& ctx;
  std::unique_ptr<gpu::Image2D> image;  // RGBA8, rests in GENERAL
  VkRenderPass pass = VK_NULL_HANDLE;
  VkFramebuffer framebuffer = VK_NULL_HANDLE;

  void create(int width, int height);  // (re)creates the image and the framebuffer; the pass once
  void destroyFramebuffer();
  ~FrameImage();
};

}  // namespace vklabel::gui
