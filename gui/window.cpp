#include "gui/window.h"

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "core/gpu/check.h"
#include "core/gpu/image.h"
#include "core/types/error.h"
#include "gui/annotator.h"
#include "gui/panel.h"
#include "gui/window_host.h"

namespace vklabel::gui {

namespace {

namespace fs = std::filesystem;

constexpr VkImageLayout kSrc = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, kDst = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;

// Mouse state for turning GLFW events into left-button presses, camera drags and wheel steps on
// the Annotator.
struct Input {
  Annotator* annotator = nullptr;
  double last_x = 0, last_y = 0;
  int dragging = 0;  // 1 = orbit (right button), 2 = pan (middle button)
  bool left_down = false;  // pressed outside the panel
  // The views are re-rendered only after input: this frame, and the next one, whose panel
  // (drawn after the views) may have acted on it.
  int redraw_frames = 2;
};

std::string keyName(int key, int mods) {
  if (key >= GLFW_KEY_A && key <= GLFW_KEY_Z) {
    const std::string k(1, char('A' + key - GLFW_KEY_A));
    return (mods & GLFW_MOD_CONTROL) ? "Ctrl+" + k : k;
  }
  if (key >= GLFW_KEY_0 && key <= GLFW_KEY_9) return std::string(1, char('0' + key - GLFW_KEY_0));
  switch (key) {
    case GLFW_KEY_ENTER:
    case GLFW_KEY_KP_ENTER: return "Enter";
    case GLFW_KEY_BACKSPACE: return "R";
    case GLFW_KEY_ESCAPE: return "Escape";
    case GLFW_KEY_DELETE: return "Delete";
    case GLFW_KEY_LEFT: return "Left";
    case GLFW_KEY_RIGHT: return "Right";
    case GLFW_KEY_UP: return "Up";
    case GLFW_KEY_DOWN: return "Down";
    case GLFW_KEY_PAGE_UP: return "PageUp";
    case GLFW_KEY_PAGE_DOWN: return "PageDown";
    case GLFW_KEY_F1: return "F1";
    case GLFW_KEY_LEFT_BRACKET: return "[";
    case GLFW_KEY_RIGHT_BRACKET: return "]";
    default: return "";
  }
}

void onKey(GLFWwindow* w, int key, int, int action, int mods) {
  auto* in = static_cast<Input*>(glfwGetWindowUserPointer(w));
  in->redraw_frames = 2;
  if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
  if (ImGui::GetIO().WantCaptureKeyboard) return;  // typing in the library search box
  const std::string name = keyName(key, mods);
  if (!name.empty()) in->annotator->key(name);
}

void onMouseButton(GLFWwindow* w, int button, int action, int) {
  auto* in = static_cast<Input*>(glfwGetWindowUserPointer(w));
  in->redraw_frames = 2;
  double x, y;
  glfwGetCursorPos(w, &x, &y);
  if (action == GLFW_PRESS && ImGui::GetIO().WantCaptureMouse) return;
  if (button == GLFW_MOUSE_BUTTON_LEFT) {
    if (action == GLFW_PRESS) in->left_down = true, in->annotator->mouseDown(x, y);
    if (action == GLFW_RELEASE && in->left_down) in->left_down = false, in->annotator->mouseUp(x, y);
  } else {
    const int kind = button == GLFW_MOUSE_BUTTON_RIGHT ? 1 : button == GLFW_MOUSE_BUTTON_MIDDLE ? 2 : 0;
    in->dragging = action == GLFW_PRESS ? kind : 0;
    in->last_x = x, in->last_y = y;
  }
}

void onCursor(GLFWwindow* w, double x, double y) {
  auto* in = static_cast<Input*>(glfwGetWindowUserPointer(w));
  if (in->left_down) in->redraw_frames = 2, in->annotator->mouseMove(x, y);
  if (in->dragging) in->redraw_frames = 2, in->annotator->drag(x - in->last_x, y - in->last_y, in->dragging, in->last_x, in->last_y);
  in->last_x = x, in->last_y = y;
}

void onScroll(GLFWwindow* w, double, double dy) {
  static_cast<Input*>(glfwGetWindowUserPointer(w))->redraw_frames = 2;
  if (ImGui::GetIO().WantCaptureMouse) return;
  double x, y;
  glfwGetCursorPos(w, &x, &y);
  static_cast<Input*>(glfwGetWindowUserPointer(w))->annotator->scroll(x, y, dy);
}

// Copies the views (or the scaled review image) into the frame image.
void composeViews(VkCommandBuffer cmd, const Views& views, const gpu::Image2D& frame) {
  // Images rest in GENERAL (gpu::Image2D); copies use the transfer layouts and go back.
  gpu::recordLayoutTransition(cmd, frame.handle(), VK_IMAGE_LAYOUT_GENERAL, kDst);
  VkClearColorValue bg{{0.08f, 0.08f, 0.09f, 1.0f}};
  VkImageSubresourceRange range{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdClearColorImage(cmd, frame.handle(), kDst, &bg, 1, &range);
  gpu::recordLayoutTransition(cmd, frame.handle(), kDst, kDst);
  const auto copy = [&](const ViewRenderer* v, const Rect& r) {
    if (!v) return;
    VkImageCopy c{};
    c.srcSubresource = c.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    c.dstOffset = {r.x, r.y, 0};
    c.extent = {v->width(), v->height(), 1};
    gpu::recordLayoutTransition(cmd, v->colorImage().handle(), VK_IMAGE_LAYOUT_GENERAL, kSrc);
    vkCmdCopyImage(cmd, v->colorImage().handle(), kSrc, frame.handle(), kDst, 1, &c);
    gpu::recordLayoutTransition(cmd, v->colorImage().handle(), kSrc, VK_IMAGE_LAYOUT_GENERAL);
  };
  if (const gpu::Image2D* review = views.reviewImage()) {
    const Rect& r = views.layout().review;
    const double s = std::min(double(r.width) / review->width(), double(r.height) / review->height());
    const int w = int(review->width() * s), h = int(review->height() * s);
    const int x0 = r.x + (r.width - w) / 2, y0 = r.y + (r.height - h) / 2;
    VkImageBlit b{};
    b.srcSubresource = b.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    b.srcOffsets[1] = {int(review->width()), int(review->height()), 1};
    b.dstOffsets[0] = {x0, y0, 0};
    b.dstOffsets[1] = {x0 + w, y0 + h, 1};
    gpu::recordLayoutTransition(cmd, review->handle(), VK_IMAGE_LAYOUT_GENERAL, kSrc);
    vkCmdBlitImage(cmd, review->handle(), kSrc, frame.handle(), kDst, 1, &b, VK_FILTER_LINEAR);
    gpu::recordLayoutTransition(cmd, review->handle(), kSrc, VK_IMAGE_LAYOUT_GENERAL);
  } else {
    copy(views.mapView(), views.layout().map);
    copy(views.meshView(), views.layout().mesh);
  }
  gpu::recordLayoutTransition(cmd, frame.handle(), kDst, VK_IMAGE_LAYOUT_GENERAL);
}

}  // namespace

int runWindow(gpu::ContextOptions options, const std::string& scene_folder, const AnnotatorOptions& annotator_options,
              int width, int height, PresentMode present, const ReplayScript* replay,
              const std::string& screenshot_dir) {
  if (replay) {
    const bool shots = std::any_of(replay->events.begin(), replay->events.end(),
                                   [](const ReplayEvent& e) { return e.kind == "screenshot"; });
    VKL_CHECK(!shots || !screenshot_dir.empty()) << "the replay takes screenshots: give --screenshot-dir";
  }
  if (!screenshot_dir.empty()) fs::create_directories(screenshot_dir);
  // A replay's layout is fixed: not resizable, and it ignores the real mouse and keyboard.
  WindowHost host(std::move(options), present, "vklabel-annotate", width, height, !replay, [](GLFWwindow* window) {
    glfwSetKeyCallback(window, onKey);
    glfwSetMouseButtonCallback(window, onMouseButton);
    glfwSetCursorPosCallback(window, onCursor);
    glfwSetScrollCallback(window, onScroll);
  });
  const gpu::Context& ctx = host.ctx();
  int status = 0;
  {
    Annotator annotator(ctx, scene_folder, annotator_options);
    annotator.resize(host.width(), host.height());
    Input input{&annotator};
    glfwSetWindowUserPointer(host.window(), &input);  // before the first poll, which calls the callbacks
    char filter[64] = "";
    size_t next_event = 0;
    int wait_frames = 0;
    try {
      while (!host.shouldClose()) {
        bool resized = false;
        if (!host.beginFrame(&resized)) continue;
        std::string screenshot;
        if (replay) {
          if (wait_frames > 0) {
            --wait_frames;
          } else if (next_event < replay->events.size()) {
            const ReplayEvent& e = replay->events[next_event++];
            input.redraw_frames = 2;
            std::fprintf(stderr, "vklabel-annotate: replay line %d: %s\n", e.line, e.source.c_str());
            if (!applyReplayEvent(annotator, e, &wait_frames, &screenshot)) break;
          } else {
            break;
          }
        }
        if (resized) {
          annotator.resize(host.width(), host.height());
          input.redraw_frames = 2;
        }
        if (input.redraw_frames > 0) {
          annotator.renderViews();
          --input.redraw_frames;
        }
        host.newImGuiFrame();
        drawPanel(annotator, filter, sizeof(filter));
        host.present([&](VkCommandBuffer cmd, const gpu::Image2D& frame) { composeViews(cmd, annotator.views(), frame); },
                     screenshot.empty() ? "" : (fs::path(screenshot_dir) / (screenshot + ".png")).string());
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "vklabel-annotate: error: %s\n", e.what());
      status = 1;
    }
    vkDeviceWaitIdle(ctx.device());
  }
  for (const std::string& m : ctx.validationMessages()) {
    std::fprintf(stderr, "vklabel-annotate: Vulkan validation: %s\n", m.c_str());
    status = status ? status : 2;
  }
  return status;
}

}  // namespace vklabel::gui
