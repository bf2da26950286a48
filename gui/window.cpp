#include "gui/window.h"

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_vulkan.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "core/gpu/check.h"
#include "core/gpu/image.h"
#include "core/io/image_io.h"
#include "core/types/error.h"
#include "gui/annotator.h"
#include "gui/frame_image.h"
#include "gui/panel.h"
#include "gui/swapchain.h"

namespace vklabel::gui {

namespace {

namespace fs = std::filesystem;

constexpr VkImageLayout kSrc = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, kDst = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;

void checkVk(VkResult r) {
  if (r != VK_SUCCESS) std::fprintf(stderr, "vklabel-annotate: ImGui Vulkan call failed: %s\n", gpu::resultName(r));
}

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

void writeScreenshot(const gpu::Image2D& frame, const fs::path& path) {
  const std::vector<uint8_t> rgba = frame.download();
  ImageRgb8 img(int(frame.width()), int(frame.height()), 0);
  for (size_t i = 0; i < img.pixels(); ++i)
    for (int c = 0; c < 3; ++c) img.data[i * 3 + c] = rgba[i * 4 + c];
  io::writePngRgb8(path.string(), img);
  std::fprintf(stderr, "vklabel-annotate: screenshot %s\n", path.c_str());
}

}  // namespace

int runWindow(gpu::ContextOptions options, const std::string& scene_folder, const AnnotatorOptions& annotator_options,
              int width, int height, const ReplayScript* replay, const std::string& screenshot_dir) {
  VKL_CHECK(glfwInit()) << "cannot open a window: no display (set DISPLAY, or run under xvfb-run)";
  struct GlfwGuard {
    ~GlfwGuard() { glfwTerminate(); }
  } glfw_guard;
  VKL_CHECK(glfwVulkanSupported()) << "GLFW finds no Vulkan loader/driver for windows";
  uint32_t count = 0;
  const char** extensions = glfwGetRequiredInstanceExtensions(&count);
  VKL_CHECK(extensions) << "GLFW reports no Vulkan surface extensions for this display";
  options.instance_extensions.assign(extensions, extensions + count);
  options.device_extensions.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
  if (replay) {
    const bool shots = std::any_of(replay->events.begin(), replay->events.end(),
                                   [](const ReplayEvent& e) { return e.kind == "screenshot"; });
    VKL_CHECK(!shots || !screenshot_dir.empty()) << "the replay takes screenshots: give --screenshot-dir";
  }
  if (!screenshot_dir.empty()) fs::create_directories(screenshot_dir);

  gpu::Context ctx(options);
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  glfwWindowHint(GLFW_RESIZABLE, replay ? GLFW_FALSE : GLFW_TRUE);  // a replay's layout is fixed
  GLFWwindow* window = glfwCreateWindow(width, height, "vklabel-annotate", nullptr, nullptr);
  VKL_CHECK(window) << "cannot create a " << width << "x" << height << " window";
  VkSurfaceKHR surface = VK_NULL_HANDLE;
  // Destroyed before the context, also when loading the scene throws.
  struct WindowGuard {
    const gpu::Context& ctx;
    GLFWwindow* window;
    VkSurfaceKHR& surface;
    ~WindowGuard() {
      if (surface) vkDestroySurfaceKHR(ctx.instance(), surface, nullptr);
      glfwDestroyWindow(window);
    }
  } window_guard{ctx, window, surface};
  VKL_VK(glfwCreateWindowSurface(ctx.instance(), window, nullptr, &surface));
  VkBool32 present = VK_FALSE;
  VKL_VK(vkGetPhysicalDeviceSurfaceSupportKHR(ctx.physicalDevice(), ctx.queueFamily(), surface, &present));
  VKL_CHECK(present) << "'" << ctx.info().name << "' cannot present to this window from its compute/graphics queue";

  int status = 0;
  {
    int fb_w, fb_h;
    glfwGetFramebufferSize(window, &fb_w, &fb_h);
    Swapchain swapchain{ctx, surface};
    swapchain.create(fb_w, fb_h);
    FrameImage frame{ctx};
    frame.create(int(swapchain.extent.width), int(swapchain.extent.height));
    Annotator annotator(ctx, scene_folder, annotator_options);
    annotator.resize(int(swapchain.extent.width), int(swapchain.extent.height));

    Input input{&annotator};
    glfwSetWindowUserPointer(window, &input);
    if (!replay) {  // a replay ignores the real mouse and keyboard
      glfwSetKeyCallback(window, onKey);
      glfwSetMouseButtonCallback(window, onMouseButton);
      glfwSetCursorPosCallback(window, onCursor);
      glfwSetScrollCallback(window, onScroll);
    }

    VkDescriptorPool pool = VK_NULL_HANDLE;
    VkDescriptorPoolSize sizes{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 8};
    VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pi.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
    pi.maxSets = 8;
    pi.poolSizeCount = 1;
    pi.pPoolSizes = &sizes;
    VKL_VK(vkCreateDescriptorPool(ctx.device(), &pi, nullptr, &pool));
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini: the layout is fixed
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForVulkan(window, !replay);
    ImGui_ImplVulkan_InitInfo ii{};
    ii.Instance = ctx.instance();
    ii.PhysicalDevice = ctx.physicalDevice();
    ii.Device = ctx.device();
    ii.QueueFamily = ctx.queueFamily();
    ii.Queue = ctx.queue();
    ii.DescriptorPool = pool;
    ii.MinImageCount = 2;
    ii.ImageCount = 2;
    ii.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
    ii.CheckVkResultFn = checkVk;
    ImGui_ImplVulkan_Init(&ii, frame.pass);
    ctx.submitAndWait([](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); });
    ImGui_ImplVulkan_DestroyFontUploadObjects();

    VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    VkFence acquired = VK_NULL_HANDLE;
    VKL_VK(vkCreateFence(ctx.device(), &fi, nullptr, &acquired));
    char filter[64] = "";
    size_t next_event = 0;
    int wait_frames = 0;
    try {
      while (!glfwWindowShouldClose(window)) {
        glfwPollEvents();
        std::string screenshot;
        if (replay) {
          if (wait_frames > 0) {
            --wait_frames;
          } else if (next_event < replay->events.size()) {
            const ReplayEvent& e = replay->events[next_event++];
            input.redraw_frames = 2;
            std::fprintf(stderr, "vklabel-annotate: replay line %d: %s %s\n", e.line, e.kind.c_str(), e.text.c_str());
            if (!applyReplayEvent(annotator, e, &wait_frames, &screenshot)) break;
          } else {
            break;
          }
        }
        glfwGetFramebufferSize(window, &fb_w, &fb_h);
        if (fb_w == 0 || fb_h == 0) {  // minimised
          glfwWaitEvents();
          continue;
        }
        if (uint32_t(fb_w) != frame.image->width() || uint32_t(fb_h) != frame.image->height()) {
          vkDeviceWaitIdle(ctx.device());
          swapchain.create(fb_w, fb_h);
          frame.create(int(swapchain.extent.width), int(swapchain.extent.height));
          annotator.resize(int(swapchain.extent.width), int(swapchain.extent.height));
          input.redraw_frames = 2;
        }
        if (input.redraw_frames > 0) {
          annotator.renderViews();
          --input.redraw_frames;
        }
        ImGui_ImplVulkan_NewFrame();
        ImGui_ImplGlfw_NewFrame();
        ImGui::NewFrame();
        drawPanel(annotator, filter, sizeof(filter));
        ImGui::Render();
        ctx.submitAndWait(
            [&](VkCommandBuffer cmd) {
              composeViews(cmd, annotator.views(), *frame.image);
              VkRenderPassBeginInfo bi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
              bi.renderPass = frame.pass;
              bi.framebuffer = frame.framebuffer;
              bi.renderArea = {{0, 0}, {frame.image->width(), frame.image->height()}};
              vkCmdBeginRenderPass(cmd, &bi, VK_SUBPASS_CONTENTS_INLINE);
              ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd);
              vkCmdEndRenderPass(cmd);
            },
            "frame");
        if (!screenshot.empty()) writeScreenshot(*frame.image, fs::path(screenshot_dir) / (screenshot + ".png"));

        uint32_t index = 0;
        VkResult r = vkAcquireNextImageKHR(ctx.device(), swapchain.handle, UINT64_MAX, VK_NULL_HANDLE, acquired, &index);
        if (r == VK_ERROR_OUT_OF_DATE_KHR) continue;  // resized: recreated next frame
        VKL_CHECK(r == VK_SUCCESS || r == VK_SUBOPTIMAL_KHR) << "vkAcquireNextImageKHR: " << gpu::resultName(r);
        VKL_VK(vkWaitForFences(ctx.device(), 1, &acquired, VK_TRUE, UINT64_MAX));
        VKL_VK(vkResetFences(ctx.device(), 1, &acquired));
        const VkImage target = swapchain.images[index], source = frame.image->handle();
        ctx.submitAndWait([&](VkCommandBuffer cmd) {
          gpu::recordLayoutTransition(cmd, target, VK_IMAGE_LAYOUT_UNDEFINED, kDst);
          VkImageBlit b{};
          b.srcSubresource = b.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
          b.srcOffsets[1] = {int(frame.image->width()), int(frame.image->height()), 1};
          b.dstOffsets[1] = {int(swapchain.extent.width), int(swapchain.extent.height), 1};
          gpu::recordLayoutTransition(cmd, source, VK_IMAGE_LAYOUT_GENERAL, kSrc);
          vkCmdBlitImage(cmd, source, kSrc, target, kDst, 1, &b, VK_FILTER_NEAREST);
          gpu::recordLayoutTransition(cmd, source, kSrc, VK_IMAGE_LAYOUT_GENERAL);
          gpu::recordLayoutTransition(cmd, target, kDst, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR);
        });
        // The blit has completed (submitAndWait), so presenting needs no semaphore.
        VkPresentInfoKHR present_info{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
        present_info.swapchainCount = 1;
        present_info.pSwapchains = &swapchain.handle;
        present_info.pImageIndices = &index;
        r = vkQueuePresentKHR(ctx.queue(), &present_info);
        VKL_CHECK(r == VK_SUCCESS || r == VK_SUBOPTIMAL_KHR || r == VK_ERROR_OUT_OF_DATE_KHR)
            << "vkQueuePresentKHR: " << gpu::resultName(r);
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "vklabel-annotate: error: %s\n", e.what());
      status = 1;
    }
    vkDeviceWaitIdle(ctx.device());
    vkDestroyFence(ctx.device(), acquired, nullptr);
    ImGui_ImplVulkan_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    vkDestroyDescriptorPool(ctx.device(), pool, nullptr);
    swapchain.destroy();
  }
  for (const std::string& m : ctx.validationMessages()) {
    std::fprintf(stderr, "vklabel-annotate: Vulkan validation: %s\n", m.c_str());
    status = status ? status : 2;
  }
  return status;
}

}  // namespace vklabel::gui
