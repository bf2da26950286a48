#pragma once
// A desktop window for a gui: GLFW, its own gpu::Context, Dear ImGui and a Presenter (a Vulkan
// swapchain, or a copy through the X server where the GPU cannot present). Each frame the caller
// composes its views into the window-sized frame image, ImGui draws over it, and the presenter
// shows it; screenshots read the same frame image. vklabel-annotate and the scan window run on it.
#include <vulkan/vulkan.h>

#include <functional>
#include <memory>
#include <string>

#include "core/gpu/context.h"
#include "core/gpu/image.h"
#include "gui/presenter.h"

struct GLFWwindow;

namespace vklabel::gui {

class WindowHost {
 public:
  // Throws vklabel::Error when there is no display or the device cannot present to it. A
  // resizable window takes real input: `install_input` sets the caller's GLFW callbacks before
  // ImGui's, which chain to them.
  WindowHost(gpu::ContextOptions options, PresentMode present, const char* title, int width, int height,
             bool resizable, const std::function<void(GLFWwindow*)>& install_input = {});
  ~WindowHost();
  WindowHost(const WindowHost&) = delete;
  WindowHost& operator=(const WindowHost&) = delete;

  const gpu::Context& ctx() const { return *ctx_; }
  GLFWwindow* window() const { return window_; }
  int width() const;  // of the frame image (the framebuffer)
  int height() const;
  bool shouldClose() const;
  PresentMode presentMode() const;  // the one in use: never automatic

  // Polls input; after a resize resizes the presenter and the frame image and sets *resized.
  // False while minimised: skip this frame.
  bool beginFrame(bool* resized);
  // Starts ImGui's frame: draw the panel between this and present().
  void newImGuiFrame();
  // Records `compose` (which fills the frame image; it rests in GENERAL), draws ImGui over it,
  // writes the frame to `screenshot` (a PNG path) when given, and presents.
  void present(const std::function<void(VkCommandBuffer, const gpu::Image2D& frame)>& compose,
               const std::string& screenshot = "");

 private:
  void open(gpu::ContextOptions& options, PresentMode present, const char* title, int width, int height, bool resizable,
            const std::function<void(GLFWwindow*)>& install_input);
  void release();  // also after a failed construction
  struct Glfw;
  struct Impl;
  std::unique_ptr<Glfw> glfw_;  // first in, last out: the context asks GLFW for its extensions
  std::unique_ptr<gpu::Context> ctx_;
  GLFWwindow* window_ = nullptr;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vklabel::gui
