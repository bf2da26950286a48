#pragma once
// Presenting by copy: the composed frame is read back into host memory and put into the window
// with XPutImage. For X servers the GPU cannot present to (Xvfb, a remote display); it needs no
// surface or swapchain extension. Also how `auto` tells the two apart (usesX11Copy).
#include <vulkan/vulkan.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "core/gpu/buffer.h"
#include "core/gpu/context.h"
#include "gui/presenter.h"

struct GLFWwindow;

namespace vklabel::gui {

// After glfwInit: true when `mode` is x11_copy, or automatic and the X server offers neither
// DRI3 (Mesa's drivers) nor NV-GLX (NVIDIA's), so no GPU driver presents to it directly.
bool usesX11Copy(PresentMode mode);

class X11CopyPresenter final : public Presenter {
 public:
  // Throws vklabel::Error when the window is not on X or its visual is not 24-bit TrueColor.
  X11CopyPresenter(const gpu::Context& ctx, GLFWwindow* window);
  ~X11CopyPresenter() override;
  X11CopyPresenter(const X11CopyPresenter&) = delete;
  X11CopyPresenter& operator=(const X11CopyPresenter&) = delete;

  VkExtent2D resize(int width, int height) override;
  void present(const gpu::Image2D& frame) override;

 private:
  struct X;
  const gpu::Context& ctx_;
  std::unique_ptr<X> x_;
  std::unique_ptr<gpu::RawBuffer> readback_;
  std::vector<uint32_t> pixels_;  // the frame in the window's pixel format
  VkExtent2D extent_{};
};

}  // namespace vklabel::gui
