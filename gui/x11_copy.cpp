#include "gui/x11_copy.h"

#include <GLFW/glfw3.h>
#define GLFW_EXPOSE_NATIVE_X11
#include <GLFW/glfw3native.h>
#include <X11/Xlib.h>
#include <X11/Xutil.h>

#include <bit>
#include <cstring>

#include "core/types/error.h"

namespace vklabel::gui {

namespace {

bool hasExtension(Display* display, const char* name) {
  int opcode = 0, event = 0, error = 0;
  return XQueryExtension(display, name, &opcode, &event, &error);
}

}  // namespace

bool usesX11Copy(PresentMode mode) {
  if (mode != PresentMode::automatic) return mode == PresentMode::x11_copy;
  Display* display = glfwGetX11Display();
  return display && !hasExtension(display, "DRI3") && !hasExtension(display, "NV-GLX");
}

struct X11CopyPresenter::X {
  Display* display = nullptr;  // GLFW's connection; used on GLFW's (the main) thread only
  Window window = 0;
  Visual* visual = nullptr;
  int depth = 0;
  GC gc = nullptr;
  XImage* image = nullptr;  // wraps pixels_, made per size

  void dropImage() {
    if (!image) return;
    image->data = nullptr;  // pixels_ is ours: XDestroyImage would free it
    XDestroyImage(image);
    image = nullptr;
  }
};

X11CopyPresenter::X11CopyPresenter(const gpu::Context& ctx, GLFWwindow* window) : ctx_(ctx), x_(new X) {
  x_->display = glfwGetX11Display();
  x_->window = glfwGetX11Window(window);
  VKL_CHECK(x_->display && x_->window) << "--present copy needs an X11 display (DISPLAY); this window is not on X";
  XWindowAttributes a{};
  VKL_CHECK(XGetWindowAttributes(x_->display, x_->window, &a)) << "cannot read the X window's attributes";
  // The frame is packed as 0x00RRGGBB words: the layout of 24-bit TrueColor visuals.
  VKL_CHECK(a.visual->c_class == TrueColor && (a.depth == 24 || a.depth == 32) && a.visual->red_mask == 0xff0000 &&
            a.visual->green_mask == 0xff00 && a.visual->blue_mask == 0xff)
      << "--present copy needs a 24-bit TrueColor X display; this one has depth " << a.depth
      << " (for Xvfb: -screen 0 1280x800x24)";
  x_->visual = a.visual;
  x_->depth = a.depth;
  x_->gc = XCreateGC(x_->display, x_->window, 0, nullptr);
}

X11CopyPresenter::~X11CopyPresenter() {
  x_->dropImage();
  if (x_->gc) XFreeGC(x_->display, x_->gc);
}

VkExtent2D X11CopyPresenter::resize(int width, int height) {
  extent_ = {uint32_t(width), uint32_t(height)};
  readback_ = std::make_unique<gpu::RawBuffer>(ctx_, VkDeviceSize(width) * height * 4, 0, true);
  pixels_.assign(size_t(width) * height, 0);
  x_->dropImage();
  x_->image = XCreateImage(x_->display, x_->visual, unsigned(x_->depth), ZPixmap, 0,
                           reinterpret_cast<char*>(pixels_.data()), extent_.width, extent_.height, 32,
                           int(extent_.width * 4));
  VKL_CHECK(x_->image) << "XCreateImage failed for a " << width << "x" << height << " frame";
  // The words are in host byte order; Xlib swaps them if the server wants the other.
  x_->image->byte_order = std::endian::native == std::endian::little ? LSBFirst : MSBFirst;
  XInitImage(x_->image);
  return extent_;
}

void X11CopyPresenter::present(const gpu::Image2D& frame) {
  VKL_CHECK(frame.width() == extent_.width && frame.height() == extent_.height && frame.texelBytes() == 4)
      << "X11CopyPresenter: a " << frame.width() << "x" << frame.height() << " frame for a " << extent_.width << "x"
      << extent_.height << " window";
  ctx_.submitAndWait([&](VkCommandBuffer cmd) { frame.recordCopyTo(cmd, readback_->handle(), 0); });
  const auto* rgba = static_cast<const uint8_t*>(readback_->hostData());
  for (size_t i = 0; i < pixels_.size(); ++i)
    pixels_[i] = uint32_t(rgba[i * 4]) << 16 | uint32_t(rgba[i * 4 + 1]) << 8 | rgba[i * 4 + 2];
  XPutImage(x_->display, x_->window, x_->gc, x_->image, 0, 0, 0, 0, extent_.width, extent_.height);
  XSync(x_->display, False);  // one frame in flight, as with a FIFO swapchain
}

}  // namespace vklabel::gui
