#include "gui/window_host.h"

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_vulkan.h>

#include <cstdio>

#include "core/gpu/check.h"
#include "core/io/image_io.h"
#include "core/types/error.h"
#include "gui/frame_image.h"
#include "gui/swapchain.h"
#include "gui/x11_copy.h"

namespace vklabel::gui {

namespace {

void checkVk(VkResult r) {
  if (r != VK_SUCCESS) std::fprintf(stderr, "vklabel: ImGui Vulkan call failed: %s\n", gpu::resultName(r));
}

void writeScreenshot(const gpu::Image2D& frame, const std::string& path) {
  const std::vector<uint8_t> rgba = frame.download();
  ImageRgb8 img(int(frame.width()), int(frame.height()), 0);
  for (size_t i = 0; i < img.pixels(); ++i)
    for (int c = 0; c < 3; ++c) img.data[i * 3 + c] = rgba[i * 4 + c];
  io::writePngRgb8(path, img);
  std::fprintf(stderr, "vklabel: screenshot %s\n", path.c_str());
}

}  // namespace

struct WindowHost::Glfw {
  Glfw() { VKL_CHECK(glfwInit()) << "cannot open a window: no display (set DISPLAY, or run under xvfb-run)"; }
  ~Glfw() { glfwTerminate(); }
};

struct WindowHost::Impl {
  const gpu::Context& ctx;
  PresentMode mode;
  std::unique_ptr<Presenter> presenter;
  std::unique_ptr<FrameImage> frame;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  bool imgui = false;
};

WindowHost::WindowHost(gpu::ContextOptions options, PresentMode present, const char* title, int width, int height,
                       bool resizable, const std::function<void(GLFWwindow*)>& install_input)
    : glfw_(std::make_unique<Glfw>()) {
  try {
    open(options, present, title, width, height, resizable, install_input);
  } catch (...) {
    release();
    throw;
  }
}

void WindowHost::open(gpu::ContextOptions& options, PresentMode present, const char* title, int width, int height,
                      bool resizable, const std::function<void(GLFWwindow*)>& install_input) {
  const PresentMode mode = usesX11Copy(present) ? PresentMode::x11_copy : PresentMode::swapchain;
  if (present == PresentMode::automatic && mode == PresentMode::x11_copy)
    std::fprintf(stderr, "vklabel: the X server has no GPU presentation (no DRI3 or NV-GLX: Xvfb, a remote display): "
                         "frames are copied to it (--present copy)\n");
  if (mode == PresentMode::swapchain) {
    VKL_CHECK(glfwVulkanSupported()) << "GLFW finds no Vulkan loader/driver for windows";
    uint32_t count = 0;
    const char** extensions = glfwGetRequiredInstanceExtensions(&count);
    VKL_CHECK(extensions) << "GLFW reports no Vulkan surface extensions for this display (try --present copy)";
    options.instance_extensions.assign(extensions, extensions + count);
    options.device_extensions.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
  }
  ctx_ = std::make_unique<gpu::Context>(options);
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  glfwWindowHint(GLFW_RESIZABLE, resizable ? GLFW_TRUE : GLFW_FALSE);
  window_ = glfwCreateWindow(width, height, title, nullptr, nullptr);
  VKL_CHECK(window_) << "cannot create a " << width << "x" << height << " window";
  impl_.reset(new Impl{*ctx_, mode});
  Impl& m = *impl_;
  if (mode == PresentMode::swapchain)
    m.presenter = std::make_unique<SwapchainPresenter>(*ctx_, window_);
  else
    m.presenter = std::make_unique<X11CopyPresenter>(*ctx_, window_);
  int fb_w, fb_h;
  glfwGetFramebufferSize(window_, &fb_w, &fb_h);
  const VkExtent2D extent = m.presenter->resize(fb_w, fb_h);
  m.frame.reset(new FrameImage{*ctx_});
  m.frame->create(int(extent.width), int(extent.height));

  VkDescriptorPoolSize sizes{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 8};
  VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pi.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
  pi.maxSets = 8;
  pi.poolSizeCount = 1;
  pi.pPoolSizes = &sizes;
  VKL_VK(vkCreateDescriptorPool(ctx_->device(), &pi, nullptr, &m.pool));
  if (resizable && install_input) install_input(window_);
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  m.imgui = true;
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini: the layout is fixed
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForVulkan(window_, resizable);  // a fixed (replayed) window takes no real input
  ImGui_ImplVulkan_InitInfo ii{};
  ii.Instance = ctx_->instance();
  ii.PhysicalDevice = ctx_->physicalDevice();
  ii.Device = ctx_->device();
  ii.QueueFamily = ctx_->queueFamily();
  ii.Queue = ctx_->queue();
  ii.DescriptorPool = m.pool;
  ii.MinImageCount = 2;
  ii.ImageCount = 2;
  ii.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
  ii.CheckVkResultFn = checkVk;
  ImGui_ImplVulkan_Init(&ii, m.frame->pass);
  ctx_->submitAndWait([](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); });
  ImGui_ImplVulkan_DestroyFontUploadObjects();
}

WindowHost::~WindowHost() { release(); }

void WindowHost::release() {
  if (impl_) {
    Impl& m = *impl_;
    vkDeviceWaitIdle(ctx_->device());
    if (m.imgui) {
      ImGui_ImplVulkan_Shutdown();
      ImGui_ImplGlfw_Shutdown();
      ImGui::DestroyContext();
    }
    if (m.pool) vkDestroyDescriptorPool(ctx_->device(), m.pool, nullptr);
    m.frame.reset();
    m.presenter.reset();
  }
  impl_.reset();
  if (window_) glfwDestroyWindow(window_);
  window_ = nullptr;
  ctx_.reset();
}

int WindowHost::width() const { return int(impl_->frame->image->width()); }
int WindowHost::height() const { return int(impl_->frame->image->height()); }
bool WindowHost::shouldClose() const { return glfwWindowShouldClose(window_); }
PresentMode WindowHost::presentMode() const { return impl_->mode; }

bool WindowHost::beginFrame(bool* resized) {
  *resized = false;
  glfwPollEvents();
  int fb_w, fb_h;
  glfwGetFramebufferSize(window_, &fb_w, &fb_h);
  if (fb_w == 0 || fb_h == 0) {  // minimised
    glfwWaitEvents();
    return false;
  }
  Impl& m = *impl_;
  if (fb_w != width() || fb_h != height()) {
    vkDeviceWaitIdle(ctx_->device());
    const VkExtent2D extent = m.presenter->resize(fb_w, fb_h);
    m.frame->create(int(extent.width), int(extent.height));
    *resized = true;
  }
  return true;
}

void WindowHost::newImGuiFrame() {
  ImGui_ImplVulkan_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
}

void WindowHost::present(const std::function<void(VkCommandBuffer, const gpu::Image2D&)>& compose,
                         const std::string& screenshot) {
  Impl& m = *impl_;
  const gpu::Image2D& frame = *m.frame->image;
  ImGui::Render();
  ctx_->submitAndWait(
      [&](VkCommandBuffer cmd) {
        compose(cmd, frame);
        VkRenderPassBeginInfo bi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
        bi.renderPass = m.frame->pass;
        bi.framebuffer = m.frame->framebuffer;
        bi.renderArea = {{0, 0}, {frame.width(), frame.height()}};
        vkCmdBeginRenderPass(cmd, &bi, VK_SUBPASS_CONTENTS_INLINE);
        ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd);
        vkCmdEndRenderPass(cmd);
      },
      "frame");
  if (!screenshot.empty()) writeScreenshot(frame, screenshot);
  m.presenter->present(frame);
}

}  // namespace vklabel::gui
