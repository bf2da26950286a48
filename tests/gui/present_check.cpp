// The window's presenters, end to end: opens a WindowHost with --present MODE on $DISPLAY, shows
// a frame of known colours (every pixel different, red and blue apart) and reads the window back
// from the X server (XGetImage). Prints "present: MODE-IN-USE" and the pixels that differ; exits
// 0 when the window shows exactly the frame. Run by present_test.cpp under Xvfb.
#include <cstdio>
#include <string>
#include <vector>

#include "core/gpu/buffer.h"
#include "gui/window_host.h"
#include "tests/support/test_support.h"

// Last: Xlib defines macros (Success, None) that Eigen's headers above use as names.
#include <GLFW/glfw3.h>
#define GLFW_EXPOSE_NATIVE_X11
#include <GLFW/glfw3native.h>
#include <X11/Xlib.h>
#include <X11/Xutil.h>

using namespace vklabel;

namespace {
uint32_t expected(int x, int y) { return uint32_t((x * 7) & 255) << 16 | uint32_t((y * 5) & 255) << 8 | uint32_t((x + 3 * y) & 255); }
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2 || !gui::presentModeNames().count(argv[1])) {
    std::fprintf(stderr, "usage: %s auto|swapchain|copy\n", argv[0]);
    return 2;
  }
  try {
    const int W = 320, H = 240;
    gui::WindowHost host({.device = test::testDevice()}, gui::presentModeNames().at(argv[1]), "present check", W, H,
                         false);
    std::printf("present: %s\n", gui::presentModeName(host.presentMode()));
    VKL_CHECK(host.width() == W && host.height() == H) << "a " << host.width() << "x" << host.height() << " frame";
    std::vector<uint8_t> rgba(size_t(W) * H * 4);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const uint32_t p = expected(x, y);
        uint8_t* o = &rgba[(size_t(y) * W + x) * 4];
        o[0] = uint8_t(p >> 16), o[1] = uint8_t(p >> 8), o[2] = uint8_t(p), o[3] = 255;
      }
    gpu::RawBuffer pattern(host.ctx(), rgba.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
    pattern.uploadBytes(rgba.data(), rgba.size());
    for (int frame = 0; frame < 3; ++frame) {  // a swapchain may show a frame one present late
      bool resized = false;
      VKL_CHECK(host.beginFrame(&resized)) << "the window is minimised";
      host.newImGuiFrame();
      host.present([&](VkCommandBuffer cmd, const gpu::Image2D& image) {
        VkBufferImageCopy region{};
        region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.imageExtent = {image.width(), image.height(), 1};
        vkCmdCopyBufferToImage(cmd, pattern.handle(), image.handle(), VK_IMAGE_LAYOUT_GENERAL, 1, &region);
        VkMemoryBarrier b{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
        b.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        b.dstAccessMask = VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT;
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0, 1, &b, 0,
                             nullptr, 0, nullptr);
      });
    }
    Display* display = glfwGetX11Display();
    XSync(display, False);
    XImage* shown = XGetImage(display, glfwGetX11Window(host.window()), 0, 0, W, H, AllPlanes, ZPixmap);
    VKL_CHECK(shown) << "XGetImage failed";
    int bad = 0;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const uint32_t got = uint32_t(XGetPixel(shown, x, y)) & 0xffffff;
        if (got != expected(x, y) && ++bad <= 5)
          std::printf("pixel (%d, %d): 0x%06x on screen, 0x%06x in the frame\n", x, y, got, expected(x, y));
      }
    XDestroyImage(shown);
    std::printf("%d of %d pixels differ\n", bad, W * H);
    return bad == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "present_check: error: %s\n", e.what());
    return 1;
  }
}
