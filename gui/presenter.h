#pragma once
// How a window shows its composed frame (an RGBA8 image resting in GENERAL): through a Vulkan
// swapchain (SwapchainPresenter), or copied to the X server with XPutImage (X11CopyPresenter)
// where the GPU cannot present: Xvfb, a remote display. NVIDIA's driver crashes making a
// swapchain on Xvfb, so `auto` picks the copy there.
#include <vulkan/vulkan.h>

#include <map>
#include <string>

#include "core/gpu/image.h"

namespace vklabel::gui {

enum class PresentMode { automatic, swapchain, x11_copy };

// The names --present takes: auto, swapchain, copy; and its help.
const std::map<std::string, PresentMode>& presentModeNames();
inline constexpr const char* kPresentHelp =
    "How the window is shown: 'swapchain' (Vulkan), 'copy' (each frame copied to the X server with XPutImage), "
    "'auto' (copy when the X server has neither DRI3 nor NV-GLX, as Xvfb and remote displays)";
const char* presentModeName(PresentMode mode);

class Presenter {
 public:
  virtual ~Presenter() = default;
  // (Re)sizes for a framebuffer of width x height; returns the extent the frame image must have.
  virtual VkExtent2D resize(int width, int height) = 0;
  // Shows `frame` (its GPU work has completed). Returns once the display has it.
  virtual void present(const gpu::Image2D& frame) = 0;
};

}  // namespace vklabel::gui
