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
#include "core/io/image_io.h"
#include "core/types/error.h"
#include "gui/annotator.h"

namespace vklabel::gui {

namespace {

namespace fs = std::filesystem;

void checkVk(VkResult r) {
  if (r != VK_SUCCESS) std::fprintf(stderr, "vklabel-annotate: ImGui Vulkan call failed: %s\n", gpu::resultName(r));
}

// The swapchain: a blit destination only (the frame is composed offscreen).
struct Swapchain {
  const gpu::Context& ctx;
  VkSurfaceKHR surface;
  VkSwapchainKHR handle = VK_NULL_HANDLE;
  VkFormat format = VK_FORMAT_UNDEFINED;
  VkExtent2D extent{};
  std::vector<VkImage> images;

  void create(int width, int height) {
    VkSurfaceCapabilitiesKHR caps;
    VKL_VK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(ctx.physicalDevice(), surface, &caps));
    VKL_CHECK(caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_DST_BIT)
        << "the window's swapchain images cannot be blitted to on '" << ctx.info().name << "'";
    uint32_t n = 0;
    VKL_VK(vkGetPhysicalDeviceSurfaceFormatsKHR(ctx.physicalDevice(), surface, &n, nullptr));
    std::vector<VkSurfaceFormatKHR> formats(n);
    VKL_VK(vkGetPhysicalDeviceSurfaceFormatsKHR(ctx.physicalDevice(), surface, &n, formats.data()));
    VKL_CHECK(!formats.empty()) << "the window surface offers no formats";
    // UNORM: the views are already display colours; an sRGB swapchain would brighten them.
    VkSurfaceFormatKHR chosen = formats.front();
    for (const auto& f : formats)
      if (f.format == VK_FORMAT_B8G8R8A8_UNORM || f.format == VK_FORMAT_R8G8B8A8_UNORM) chosen = f;
    format = chosen.format;
    extent = caps.currentExtent.width != UINT32_MAX ? caps.currentExtent : VkExtent2D{uint32_t(width), uint32_t(height)};
    VkSwapchainCreateInfoKHR ci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
    ci.surface = surface;
    ci.minImageCount = caps.maxImageCount ? std::min(caps.minImageCount + 1, caps.maxImageCount) : caps.minImageCount + 1;
    ci.imageFormat = chosen.format;
    ci.imageColorSpace = chosen.colorSpace;
    ci.imageExtent = extent;
    ci.imageArrayLayers = 1;
    ci.imageUsage = VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    ci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    ci.preTransform = caps.currentTransform;
    ci.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
    ci.presentMode = VK_PRESENT_MODE_FIFO_KHR;  // always available
    ci.clipped = VK_TRUE;
    ci.oldSwapchain = handle;
    VkSwapchainKHR created = VK_NULL_HANDLE;
    VKL_VK(vkCreateSwapchainKHR(ctx.device(), &ci, nullptr, &created));
    destroy();
    handle = created;
    VKL_VK(vkGetSwapchainImagesKHR(ctx.device(), handle, &n, nullptr));
    images.resize(n);
    VKL_VK(vkGetSwapchainImagesKHR(ctx.device(), handle, &n, images.data()));
  }
  void destroy() {
    if (handle) vkDestroySwapchainKHR(ctx.device(), handle, nullptr);
    handle = VK_NULL_HANDLE;
  }
  ~Swapchain() { destroy(); }
};

void imageBarrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to) {
  VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  b.srcAccessMask = VK_ACCESS_MEMORY_WRITE_BIT;
  b.dstAccessMask = VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT;
  b.oldLayout = from;
  b.newLayout = to;
  b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0, 0, nullptr, 0,
                       nullptr, 1, &b);
}

// The window-sized frame image and the render pass ImGui draws into (keeping the views).
struct Frame {
  const gpu::Context& ctx;
  std::unique_ptr<gpu::Image2D> image;
  VkRenderPass pass = VK_NULL_HANDLE;
  VkFramebuffer framebuffer = VK_NULL_HANDLE;

  void create(int width, int height) {
    destroyFramebuffer();
    image = std::make_unique<gpu::Image2D>(ctx, uint32_t(width), uint32_t(height), VK_FORMAT_R8G8B8A8_UNORM,
                                           VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT);
    if (!pass) {
      VkAttachmentDescription a{};
      a.format = VK_FORMAT_R8G8B8A8_UNORM;
      a.samples = VK_SAMPLE_COUNT_1_BIT;
      a.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
      a.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
      a.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
      a.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
      a.initialLayout = VK_IMAGE_LAYOUT_GENERAL;
      a.finalLayout = VK_IMAGE_LAYOUT_GENERAL;
      VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
      VkSubpassDescription sub{};
      sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
      sub.colorAttachmentCount = 1;
      sub.pColorAttachments = &ref;
      VkSubpassDependency deps[2]{};
      deps[0] = {VK_SUBPASS_EXTERNAL, 0, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_PIPELINE_STAGE_ALL_GRAPHICS_BIT,
                 VK_ACCESS_MEMORY_WRITE_BIT, VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT, 0};
      deps[1] = {0, VK_SUBPASS_EXTERNAL, VK_PIPELINE_STAGE_ALL_GRAPHICS_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT,
                 VK_ACCESS_MEMORY_WRITE_BIT, VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT, 0};
      VkRenderPassCreateInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
      rp.attachmentCount = 1;
      rp.pAttachments = &a;
      rp.subpassCount = 1;
      rp.pSubpasses = &sub;
      rp.dependencyCount = 2;
      rp.pDependencies = deps;
      VKL_VK(vkCreateRenderPass(ctx.device(), &rp, nullptr, &pass));
    }
    const VkImageView view = image->view();
    VkFramebufferCreateInfo fb{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
    fb.renderPass = pass;
    fb.attachmentCount = 1;
    fb.pAttachments = &view;
    fb.width = uint32_t(width);
    fb.height = uint32_t(height);
    fb.layers = 1;
    VKL_VK(vkCreateFramebuffer(ctx.device(), &fb, nullptr, &framebuffer));
  }
  void destroyFramebuffer() {
    if (framebuffer) vkDestroyFramebuffer(ctx.device(), framebuffer, nullptr);
    framebuffer = VK_NULL_HANDLE;
  }
  ~Frame() {
    destroyFramebuffer();
    if (pass) vkDestroyRenderPass(ctx.device(), pass, nullptr);
  }
};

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

const char* kHelp[][2] = {
    {"T", "table: click a table point"},
    {"3", "3 clicks: 3 object points in the map, 3 on the mesh"},
    {"1", "1 click: one object point in the map"},
    {"Enter", "accept the proposal (saved at once)"},
    {"R / Backspace", "retry: clear clicks and proposal"},
    {"U / Ctrl+Z", "undo (clicks, proposal, saved changes)"},
    {"gizmo (left drag)", "on the proposal or the selected object: arrows move along the axis, rings turn about it"},
    {"Arrows, PgUp/PgDn", "nudge the proposal or the selected object 5 mm (table frame)"},
    {"Q / E", "turn it 5 degrees about the table normal"},
    {"I", "re-run ICP from the moved pose"},
    {"Delete", "delete the selected object"},
    {"N", "rename: selected object becomes the chosen mesh"},
    {"S", "save the objects file again"},
    {"V", "label review on/off;  [ ] previous/next frame"},
    {"M", "map colours: RGB / normals / confidence (blue: unstable, yellow to red: stable)"},
    {"Escape", "leave the current tool"},
    {"H / F1", "this help"},
    {"mouse", "left: click/pick, right drag: orbit, middle drag: pan, wheel: zoom"},
};

// The confidence ramp (gui::confidenceColor) as a bar, the stable threshold C marked.
void drawConfidenceLegend(float stable) {
  const ImVec2 p = ImGui::GetCursorScreenPos();
  const float w = ImGui::GetContentRegionAvail().x, h = 14.0f, at_c = w / VKL_CONF_TOP;
  const auto color = [&](float c) {
    const Eigen::Vector3f rgb = confidenceColor(c, stable);
    return ImU32(ImColor(rgb.x(), rgb.y(), rgb.z()));
  };
  ImDrawList* d = ImGui::GetWindowDrawList();
  // Both ramps are linear, so two gradients draw them exactly.
  d->AddRectFilledMultiColor(p, ImVec2(p.x + at_c, p.y + h), color(0), color(0.999f * stable), color(0.999f * stable),
                             color(0));
  d->AddRectFilledMultiColor(ImVec2(p.x + at_c, p.y), ImVec2(p.x + w, p.y + h), color(stable),
                             color(VKL_CONF_TOP * stable), color(VKL_CONF_TOP * stable), color(stable));
  d->AddLine(ImVec2(p.x + at_c, p.y - 2), ImVec2(p.x + at_c, p.y + h + 2), IM_COL32(255, 255, 255, 255), 2.0f);
  ImGui::Dummy(ImVec2(w, h));
  ImGui::Text("0          stable from %g          %g and more", stable, VKL_CONF_TOP * stable);
}

void drawPanel(Annotator& a, char* filter, size_t filter_size) {
  const Layout& l = a.layout();
  ImGui::SetNextWindowPos(ImVec2(float(l.panel.x), 0));
  ImGui::SetNextWindowSize(ImVec2(float(l.panel.width), float(l.panel.height)));
  ImGui::Begin("vklabel-annotate", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  ImGui::TextWrapped("%s", a.status().c_str());
  ImGui::Separator();
  if (ImGui::Button("Table (T)")) a.setTool(Tool::Table);
  ImGui::SameLine();
  if (ImGui::Button("3 clicks (3)")) a.setTool(Tool::ThreeClick);
  ImGui::SameLine();
  if (ImGui::Button("1 click (1)")) a.setTool(Tool::OneClick);
  ImGui::SameLine();
  if (ImGui::Button(a.review() ? "Map (V)" : "Review (V)")) a.setReview(!a.review());
  if (a.review() && a.frameCount() > 0) {
    int frame = a.reviewFrame();
    if (ImGui::SliderInt("frame", &frame, 0, a.frameCount() - 1)) a.setReviewFrame(frame);
  }
  if (const auto& p = a.proposal()) {
    ImGui::Separator();
    ImGui::Text("%s of %s", p->method.c_str(), a.chosenObject().c_str());
    ImGui::Text("RMSE %.2f mm  inliers %.1f %%  overlap %.1f %%  %s", p->fit.quality.rmse_m * 1000,
                100 * p->fit.quality.inlier_fraction, 100 * p->fit.quality.overlap,
                p->fit.quality.passed ? "pass" : "FAIL");
    if (!p->note.empty()) ImGui::TextWrapped("%s", p->note.c_str());
    if (ImGui::Button("Accept (Enter)")) a.accept();
    ImGui::SameLine();
    if (ImGui::Button("Retry (R)")) a.retry();
    ImGui::SameLine();
    if (ImGui::Button("ICP (I)")) a.rerunIcp();
  }
  ImGui::Separator();
  ImGui::Text("Library (%zu meshes)", a.library().size());
  ImGui::InputText("search", filter, filter_size);
  if (ImGui::BeginListBox("##library", ImVec2(-1, 150))) {
    for (const ObjectClass& o : a.library().objects()) {
      if (filter[0] && o.name.find(filter) == std::string::npos) continue;
      if (ImGui::Selectable(o.name.c_str(), o.name == a.chosenObject())) a.chooseObject(o.name);
    }
    ImGui::EndListBox();
  }
  ImGui::Separator();
  ImGui::Text("Objects (%zu)", a.objects().size());
  if (ImGui::BeginTable("objects", 4, ImGuiTableFlags_Borders | ImGuiTableFlags_ScrollY, ImVec2(-1, 180))) {
    for (const char* h : {"inst", "object", "class", "fit"}) ImGui::TableSetupColumn(h);
    ImGui::TableHeadersRow();
    for (const auto& o : a.objects()) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      const std::string id = std::to_string(o.instance_id);
      if (ImGui::Selectable(id.c_str(), o.instance_id == a.selected(), ImGuiSelectableFlags_SpanAllColumns))
        a.selectInstance(o.instance_id);
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(o.object.c_str());
      ImGui::TableNextColumn();
      ImGui::Text("%d", o.class_id);
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(o.fit ? (o.fit->passed ? o.fit->method.c_str() : "FAIL") : "-");
    }
    ImGui::EndTable();
  }
  if (ImGui::Button("Delete (Del)")) a.deleteSelected();
  ImGui::SameLine();
  if (ImGui::Button("Rename (N)")) a.renameSelected();
  ImGui::SameLine();
  if (ImGui::Button("Undo (U)")) a.undo();
  ImGui::Separator();
  ImGui::TextUnformatted("Map colours (M):");
  for (ColorMode m : {ColorMode::Color, ColorMode::Normals, ColorMode::Confidence}) {
    ImGui::SameLine();
    ImGui::BeginDisabled(m == ColorMode::Confidence && !a.hasConfidence());
    if (ImGui::RadioButton(colorModeName(m), a.colorMode() == m)) a.setColorMode(m);
    ImGui::EndDisabled();
  }
  if (a.colorMode() == ColorMode::Confidence) drawConfidenceLegend(a.options().stable_confidence);
  ImGui::TextUnformatted("Help: H");
  ImGui::End();
  if (a.showHelp()) {
    // Over the map view, so the whole table fits at 1280x800.
    ImGui::SetNextWindowPos(ImVec2(20, 20));
    ImGui::SetNextWindowSize(ImVec2(std::min(600.0f, float(l.map.width + l.mesh.width) - 40), 0));
    ImGui::SetNextWindowBgAlpha(0.9f);
    ImGui::Begin("Shortcuts (H closes)", nullptr,
                 ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
    if (ImGui::BeginTable("help", 2, ImGuiTableFlags_SizingStretchProp)) {
      ImGui::TableSetupColumn("key", ImGuiTableColumnFlags_WidthFixed, 150.0f);
      ImGui::TableSetupColumn("action", ImGuiTableColumnFlags_WidthStretch);
      for (const auto& h : kHelp) {
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(h[0]);
        ImGui::TableNextColumn();
        ImGui::TextWrapped("%s", h[1]);
      }
      ImGui::EndTable();
    }
    ImGui::End();
  }
}

// Copies the views (or the scaled review image) into the frame image.
void composeViews(VkCommandBuffer cmd, const Annotator& a, const gpu::Image2D& frame) {
  // Images rest in GENERAL (gpu::Image2D); copies use the transfer layouts and go back.
  constexpr VkImageLayout kSrc = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, kDst = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
  imageBarrier(cmd, frame.handle(), VK_IMAGE_LAYOUT_GENERAL, kDst);
  VkClearColorValue bg{{0.08f, 0.08f, 0.09f, 1.0f}};
  VkImageSubresourceRange range{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdClearColorImage(cmd, frame.handle(), kDst, &bg, 1, &range);
  imageBarrier(cmd, frame.handle(), kDst, kDst);
  const auto copy = [&](const ViewRenderer* v, const Rect& r) {
    if (!v) return;
    VkImageCopy c{};
    c.srcSubresource = c.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    c.dstOffset = {r.x, r.y, 0};
    c.extent = {v->width(), v->height(), 1};
    imageBarrier(cmd, v->colorImage().handle(), VK_IMAGE_LAYOUT_GENERAL, kSrc);
    vkCmdCopyImage(cmd, v->colorImage().handle(), kSrc, frame.handle(), kDst, 1, &c);
    imageBarrier(cmd, v->colorImage().handle(), kSrc, VK_IMAGE_LAYOUT_GENERAL);
  };
  if (const gpu::Image2D* review = a.reviewImage()) {
    const Rect& r = a.layout().review;
    const double s = std::min(double(r.width) / review->width(), double(r.height) / review->height());
    const int w = int(review->width() * s), h = int(review->height() * s);
    const int x0 = r.x + (r.width - w) / 2, y0 = r.y + (r.height - h) / 2;
    VkImageBlit b{};
    b.srcSubresource = b.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    b.srcOffsets[1] = {int(review->width()), int(review->height()), 1};
    b.dstOffsets[0] = {x0, y0, 0};
    b.dstOffsets[1] = {x0 + w, y0 + h, 1};
    imageBarrier(cmd, review->handle(), VK_IMAGE_LAYOUT_GENERAL, kSrc);
    vkCmdBlitImage(cmd, review->handle(), kSrc, frame.handle(), kDst, 1, &b, VK_FILTER_LINEAR);
    imageBarrier(cmd, review->handle(), kSrc, VK_IMAGE_LAYOUT_GENERAL);
  } else {
    copy(a.mapView(), a.layout().map);
    copy(a.meshView(), a.layout().mesh);
  }
  imageBarrier(cmd, frame.handle(), kDst, VK_IMAGE_LAYOUT_GENERAL);
}

void writeScreenshot(const gpu::Image2D& frame, const fs::path& path) {
  const std::vector<uint8_t> rgba = frame.download();
  ImageRgb8 img(int(frame.width()), int(frame.height()), 0);
  for (size_t i = 0; i < img.pixels(); ++i)
    for (int c = 0; c < 3; ++c) img.data[i * 3 + c] = rgba[i * 4 + c];
  io::writePngRgb8(path.string(), img);
  std::fprintf(stderr, "vklabel-annotate: screenshot %s\n", path.c_str());
}

// Applies one replay event; returns false for `quit`.
bool applyEvent(Annotator& a, const ReplayEvent& e, int* wait_frames, std::string* screenshot) {
  const auto& n = e.numbers;
  if (e.kind == "click") a.click(n[0], n[1]);
  else if (e.kind == "press") a.mouseDown(n[0], n[1]);
  else if (e.kind == "move") a.mouseMove(n[0], n[1]);
  else if (e.kind == "release") a.mouseUp(n[0], n[1]);
  else if (e.kind == "drag") {
    const int steps = 10;
    for (int i = 0; i < steps; ++i)
      a.drag((n[2] - n[0]) / steps, (n[3] - n[1]) / steps, e.text == "middle" ? 2 : 1,
             n[0] + (n[2] - n[0]) * i / steps, n[1] + (n[3] - n[1]) * i / steps);
  } else if (e.kind == "scroll") a.scroll(n[0], n[1], n[2]);
  else if (e.kind == "key") a.key(e.text);
  else if (e.kind == "colors") a.setColorMode(*colorModeByName(e.text));  // checked by readReplay
  else if (e.kind == "object") a.chooseObject(e.text);
  else if (e.kind == "select") a.selectInstance(int(n[0]));
  else if (e.kind == "frame") a.setReviewFrame(int(n[0]));
  else if (e.kind == "camera") a.setMapCameraToFrame(int(n[0]));
  else if (e.kind == "wait") *wait_frames = int(n[0]);
  else if (e.kind == "screenshot") *screenshot = e.text;
  else if (e.kind == "quit") return false;
  return true;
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
    Frame frame{ctx};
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
            if (!applyEvent(annotator, e, &wait_frames, &screenshot)) break;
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
              composeViews(cmd, annotator, *frame.image);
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
        const VkImage target = swapchain.images[index];
        ctx.submitAndWait([&](VkCommandBuffer cmd) {
          imageBarrier(cmd, target, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
          VkImageBlit b{};
          b.srcSubresource = b.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
          b.srcOffsets[1] = {int(frame.image->width()), int(frame.image->height()), 1};
          b.dstOffsets[1] = {int(swapchain.extent.width), int(swapchain.extent.height), 1};
          imageBarrier(cmd, frame.image->handle(), VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
          vkCmdBlitImage(cmd, frame.image->handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target,
                         VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &b, VK_FILTER_NEAREST);
          imageBarrier(cmd, frame.image->handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_GENERAL);
          imageBarrier(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR);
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
