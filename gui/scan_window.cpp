#include "gui/scan_window.h"

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <optional>
#include <thread>

#include "core/fusion/scan_stats.h"
#include "core/gpu/image.h"
#include "core/types/error.h"
#include "gui/orbit_camera.h"
#include "gui/view_renderer.h"
#include "gui/window_host.h"

namespace vklabel::gui {

namespace {

namespace fs = std::filesystem;
constexpr VkImageLayout kSrc = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, kDst = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
constexpr double kDepthRangeM = 4.0;  // depth shown white at 0, black from here on

std::vector<uint8_t> rgba(const ImageRgb8& rgb) {
  std::vector<uint8_t> out(rgb.pixels() * 4, 255);
  for (size_t i = 0; i < rgb.pixels(); ++i)
    for (int c = 0; c < 3; ++c) out[i * 4 + c] = rgb.data[i * 3 + c];
  return out;
}

// Near is bright, far dark, no depth blue: holes stand out from far surfaces.
std::vector<uint8_t> rgba(const ImageF32& depth) {
  std::vector<uint8_t> out(depth.pixels() * 4, 255);
  for (size_t i = 0; i < depth.pixels(); ++i) {
    const float d = depth.data[i];
    const auto v = uint8_t(255.0 * std::clamp(1.0 - d / kDepthRangeM, 0.0, 1.0));
    out[i * 4 + 0] = d > 0 ? v : 0, out[i * 4 + 1] = d > 0 ? v : 0, out[i * 4 + 2] = d > 0 ? v : 96;
  }
  return out;
}

// What the window observes of the job, filled on the job's thread.
class ScanMonitor final : public fusion::FuseObserver {
 public:
  explicit ScanMonitor(double map_refresh_s) : refresh_(map_refresh_s) {}

  void streamProgress(const fusion::StreamProgress& p) override {
    std::unique_lock lock(mutex_);
    stats_.add(p);
    pose_ = p.result.T_world_camera;
    color_ = p.frame.color, depth_ = p.frame.depth;
    images_new_ = true;
    const bool hold = hold_at_ >= 0 && p.result.index >= hold_at_;
    const auto now = std::chrono::steady_clock::now();
    if (hold || now - last_map_ >= std::chrono::duration<double>(refresh_)) {
      lock.unlock();  // the window keeps drawing while the map downloads
      // Only the copy here: the window's thread decodes it (read), off fusion's time.
      fusion::MapSnapshot snapshot = p.engine.snapshotMap();
      lock.lock();
      snapshot_ = std::move(snapshot);
      map_new_ = true;
      last_map_ = now;
    }
    if (hold) {
      held_index_ = p.result.index;
      changed_.notify_all();
      changed_.wait(lock, [&] { return stop_ || hold_at_ < 0 || p.result.index < hold_at_; });
    }
  }
  bool frameDone(const fusion::FrameResult&, int, int) override { return !stop_; }
  bool paused() override { return paused_; }
  bool takeReset() override {
    if (!reset_.exchange(false)) return false;
    std::lock_guard lock(mutex_);
    snapshot_ = {};
    map_new_ = true;
    return true;
  }
  bool takeSave() override { return save_.exchange(false); }

  // Window thread.
  void togglePause() { paused_ = !paused_; }
  void requestReset() { reset_ = true; }
  void requestSave() { save_ = true; }
  void stop() {
    std::lock_guard lock(mutex_);
    stop_ = true;
    changed_.notify_all();
  }
  void finished() {
    std::lock_guard lock(mutex_);
    finished_ = true;
    changed_.notify_all();
  }
  // Lets fusion run to log frame `index` and waits until it holds there (or the job ends).
  void runTo(int index) {
    std::unique_lock lock(mutex_);
    hold_at_ = index;
    changed_.notify_all();
    changed_.wait(lock, [&] { return finished_ || held_index_ >= index; });
  }
  bool isPaused() const { return paused_; }
  std::string json(double view_fps) {
    std::lock_guard lock(mutex_);
    return stats_.json(view_fps);
  }
  bool isFinished() {
    std::lock_guard lock(mutex_);
    return finished_;
  }
  // Copies what changed since the last call; returns the stats and pose under the same lock. A
  // new map is decoded here, on the window's thread, outside the lock fusion takes every frame.
  template <typename F>
  void read(F&& f) {
    std::optional<fusion::MapSnapshot> snapshot;
    {
      std::lock_guard lock(mutex_);
      if (map_new_) snapshot = std::move(snapshot_), snapshot_ = {};
      map_new_ = false;
    }
    if (snapshot) {
      const SurfelMap map = snapshot->decode();
      surfels_.clear();
      surfels_.reserve(map.surfels.size());
      for (const SurfelPoint& s : map.surfels)
        surfels_.push_back(makeSurfel(s.position, s.normal, s.color.cast<float>() / 255.0f, s.radius, s.confidence));
    }
    std::lock_guard lock(mutex_);
    f(stats_, pose_, snapshot ? &surfels_ : nullptr, images_new_ ? &color_ : nullptr, images_new_ ? &depth_ : nullptr);
    images_new_ = false;
  }

 private:
  const double refresh_;
  std::mutex mutex_;
  std::condition_variable changed_;
  fusion::ScanStats stats_;
  Eigen::Isometry3d pose_ = Eigen::Isometry3d::Identity();
  ImageRgb8 color_;
  ImageF32 depth_;
  fusion::MapSnapshot snapshot_;             // the newest map, not yet decoded
  std::vector<layout::ViewSurfel> surfels_;  // the window's thread's (read)
  bool map_new_ = false, images_new_ = false, finished_ = false;
  std::chrono::steady_clock::time_point last_map_{};
  int hold_at_ = -1, held_index_ = -1;
  std::atomic<bool> paused_{false}, reset_{false}, save_{false}, stop_{false};
};

// Mouse and keys of the window, through GLFW's user pointer.
struct Input {
  ScanMonitor* monitor = nullptr;
  OrbitCamera* orbit = nullptr;
  bool* follow = nullptr;
  bool* quit = nullptr;
  double last_x = 0, last_y = 0;
  bool dragging = false;

  void key(const std::string& name) {
    if (name == "Space" || name == "P") monitor->togglePause();
    else if (name == "R") monitor->requestReset();
    else if (name == "S") monitor->requestSave();
    else if (name == "F") *follow = !*follow;
    else if (name == "Escape") *quit = true;
  }
  void drag(double dx, double dy) {
    *follow = false;
    orbit->orbit(-dx * 0.01, -dy * 0.01);
  }
  void scroll(double steps) {
    *follow = false;
    orbit->zoom(std::pow(0.85, steps));
  }
};

void onKey(GLFWwindow* w, int key, int, int action, int) {
  if (action != GLFW_PRESS) return;
  auto* in = static_cast<Input*>(glfwGetWindowUserPointer(w));
  const char* name = key == GLFW_KEY_SPACE ? "Space" : key == GLFW_KEY_ESCAPE ? "Escape" : glfwGetKeyName(key, 0);
  if (name) {
    std::string n = name;
    if (n.size() == 1) n[0] = char(std::toupper((unsigned char)n[0]));
    in->key(n);
  }
}
void onMouseButton(GLFWwindow* w, int button, int action, int) {
  auto* in = static_cast<Input*>(glfwGetWindowUserPointer(w));
  if (button != GLFW_MOUSE_BUTTON_RIGHT) return;
  in->dragging = action == GLFW_PRESS;
  glfwGetCursorPos(w, &in->last_x, &in->last_y);
}
void onCursor(GLFWwindow* w, double x, double y) {
  auto* in = static_cast<Input*>(glfwGetWindowUserPointer(w));
  if (in->dragging) in->drag(x - in->last_x, y - in->last_y);
  in->last_x = x, in->last_y = y;
}
void onScroll(GLFWwindow* w, double, double dy) { static_cast<Input*>(glfwGetWindowUserPointer(w))->scroll(dy); }

// The view from behind and above the camera, looking at a point ahead of it: the map grows in
// front of the view, with the camera's surroundings in sight.
Eigen::Isometry3d followPose(const Eigen::Isometry3d& T_world_camera) {
  const Eigen::Vector3d eye = T_world_camera * Eigen::Vector3d(0.0, -0.3, -0.8);
  const Eigen::Vector3d at = T_world_camera * Eigen::Vector3d(0.0, 0.0, 1.5);
  return lookAt(eye, at, T_world_camera.linear().col(1));  // lookAt puts image y along its third argument
}

void blitInto(VkCommandBuffer cmd, const gpu::Image2D& src, const gpu::Image2D& frame, int x, int y, int w, int h) {
  const double s = std::min(double(w) / src.width(), double(h) / src.height());
  const int bw = int(src.width() * s), bh = int(src.height() * s);
  VkImageBlit b{};
  b.srcSubresource = b.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  b.srcOffsets[1] = {int(src.width()), int(src.height()), 1};
  b.dstOffsets[0] = {x + (w - bw) / 2, y + (h - bh) / 2, 0};
  b.dstOffsets[1] = {x + (w - bw) / 2 + bw, y + (h - bh) / 2 + bh, 1};
  gpu::recordLayoutTransition(cmd, src.handle(), VK_IMAGE_LAYOUT_GENERAL, kSrc);
  vkCmdBlitImage(cmd, src.handle(), kSrc, frame.handle(), kDst, 1, &b, VK_FILTER_LINEAR);
  gpu::recordLayoutTransition(cmd, src.handle(), kSrc, VK_IMAGE_LAYOUT_GENERAL);
}

void drawPanel(const fusion::ScanStats& st, bool replay, bool paused, bool follow, bool finished, double view_fps,
               int x, int y, int w, int h) {
  ImGui::SetNextWindowPos(ImVec2(float(x), float(y)));
  ImGui::SetNextWindowSize(ImVec2(float(w), float(h)));
  ImGui::Begin("scan", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove);
  ImGui::Text("%s  frame %d%s", fusion::statusName(st.status()), st.lastFrame(),
              finished ? "  (stream ended: scene saved)" : paused ? "  (paused)" : "");
  if (replay) {
    ImGui::Text("fusion -- fps   latency -- ms   view -- fps (replay)");
  } else {
    ImGui::Text("fusion %.1f fps   latency %.1f ms (p99 %.1f)", st.fps(), st.lastLatencyMs(), st.latencyPercentileMs(99));
    ImGui::Text("view %.0f fps", view_fps);
  }
  ImGui::Text("surfels %u", st.surfels());
  ImGui::Text("skipped %zu   dropped %llu   lost %d", st.skipped(), (unsigned long long)st.lost(), st.trackingLost());
  ImGui::Text("loops %d%s%s", st.loops(), st.lastLoop().empty() ? "" : ": ", st.lastLoop().c_str());
  ImGui::Separator();
  ImGui::Text("view: %s", follow ? "following the camera" : "orbit (right drag, wheel)");
  ImGui::TextWrapped("Space pause   R reset   S save   F follow/orbit   Esc stop and save");
  ImGui::End();
}

}  // namespace

ScanWindowResult runScanWindow(gpu::ContextOptions options, capture::FrameStream& stream,
                               const fusion::StreamJobOptions& job, capture::FrameSink* recorder,
                               const ScanWindowOptions& o) {
  const ReplayScript* replay = o.replay;
  if (replay) {
    for (const ReplayEvent& e : replay->events)
      VKL_CHECK(e.kind == "key" || e.kind == "wait" || e.kind == "frame" || e.kind == "drag" || e.kind == "scroll" ||
                e.kind == "screenshot" || e.kind == "quit")
          << "replay line " << e.line << ": '" << e.kind
          << "' is not a scan window event (key, wait, frame, drag, scroll, screenshot, quit)";
    const bool shots = std::any_of(replay->events.begin(), replay->events.end(),
                                   [](const ReplayEvent& e) { return e.kind == "screenshot"; });
    VKL_CHECK(!shots || !o.screenshot_dir.empty()) << "the replay takes screenshots: give --screenshot-dir";
  }
  if (!o.screenshot_dir.empty()) fs::create_directories(o.screenshot_dir);
  ScanMonitor monitor(o.map_refresh_s);
  OrbitCamera orbit;
  orbit.up = -Eigen::Vector3d::UnitY();  // world = the first camera, y down
  orbit.pivot_m = 1.0;
  bool follow = true, quit = false;
  Input input{&monitor, &orbit, &follow, &quit};
  WindowHost host(options, o.present, "vklabel scan", o.width, o.height, !replay, [](GLFWwindow* w) {
    glfwSetKeyCallback(w, onKey);
    glfwSetMouseButtonCallback(w, onMouseButton);
    glfwSetCursorPosCallback(w, onCursor);
    glfwSetScrollCallback(w, onScroll);
  });
  glfwSetWindowUserPointer(host.window(), &input);
  const gpu::Context& ctx = host.ctx();

  ScanWindowResult result;
  std::string job_error;
  // The job's own context: its submissions never wait on the window's, and the window's queue
  // (presenting, ImGui) is the window's alone.
  std::thread worker([&] {
    try {
      gpu::Context job_ctx(options);
      result.fused = fusion::fuseStream(job_ctx, stream, job, &monitor, recorder);
    } catch (const std::exception& e) {
      job_error = e.what();
    }
    monitor.finished();
  });

  int status = 0;
  double view_fps = 0;
  try {
    SceneGpu scene(ctx);
    bool map_shown = false;
    std::unique_ptr<ViewRenderer> view;
    std::unique_ptr<gpu::Image2D> color, depth;
    size_t next_event = 0;
    int wait_frames = 0;
    int frames = 0;
    const auto t0 = std::chrono::steady_clock::now();
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    while (!host.shouldClose() && !quit) {
      bool resized = false;
      if (!host.beginFrame(&resized)) continue;
      const int W = host.width(), H = host.height(), side = W / 3, map_w = W - side;
      const int image_h = std::min(side * 3 / 4, H * 3 / 10);  // colour, depth, then the panel
      if (!view || resized) view = std::make_unique<ViewRenderer>(ctx, uint32_t(map_w), uint32_t(H));
      std::string screenshot;
      if (replay) {
        if (wait_frames > 0) {
          --wait_frames;
        } else if (next_event < replay->events.size()) {
          const ReplayEvent& e = replay->events[next_event++];
          std::fprintf(stderr, "vklabel scan: replay line %d: %s\n", e.line, e.source.c_str());
          if (e.kind == "key") input.key(e.text);
          else if (e.kind == "wait") wait_frames = int(e.numbers[0]);
          else if (e.kind == "frame") monitor.runTo(int(e.numbers[0]));
          else if (e.kind == "drag") input.drag(e.numbers[2] - e.numbers[0], e.numbers[3] - e.numbers[1]);
          else if (e.kind == "scroll") input.scroll(e.numbers[2]);
          else if (e.kind == "screenshot") screenshot = (fs::path(o.screenshot_dir) / (e.text + ".png")).string();
          else quit = true;
        } else {
          quit = true;
        }
      }
      if (o.close_at_end && monitor.isFinished()) quit = true;
      fusion::ScanStats stats;
      monitor.read([&](const fusion::ScanStats& st, const Eigen::Isometry3d& T, const std::vector<layout::ViewSurfel>* s,
                       const ImageRgb8* c, const ImageF32* d) {
        stats = st;
        pose = T;
        if (s) {
          map_shown = !s->empty();
          if (map_shown) scene.setSurfels(*s);
        }
        if (c && !c->data.empty()) {
          if (!color || color->width() != uint32_t(c->width) || color->height() != uint32_t(c->height))
            color = std::make_unique<gpu::Image2D>(ctx, c->width, c->height, VK_FORMAT_R8G8B8A8_UNORM);
          const auto texels = rgba(*c);
          color->upload(texels.data(), texels.size());
        }
        if (d && !d->data.empty()) {
          if (!depth || depth->width() != uint32_t(d->width) || depth->height() != uint32_t(d->height))
            depth = std::make_unique<gpu::Image2D>(ctx, d->width, d->height, VK_FORMAT_R8G8B8A8_UNORM);
          const auto texels = rgba(*d);
          depth->upload(texels.data(), texels.size());
        }
      });
      if (follow) {
        orbit.T_world_camera = followPose(pose);
        orbit.pivot_m = 2.3;  // the point looked at: orbiting starts about it
      }
      ViewContent content;
      content.show_map = map_shown;
      content.stable_confidence = job.config.confidence_threshold;
      view->render(scene, {viewIntrinsics(map_w, H), orbit.T_world_camera}, content);
      ++frames;
      view_fps = frames / std::max(1e-3, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      host.newImGuiFrame();
      drawPanel(stats, replay != nullptr, monitor.isPaused(), follow, monitor.isFinished(), view_fps, map_w,
                2 * image_h, side, H - 2 * image_h);
      host.present(
          [&](VkCommandBuffer cmd, const gpu::Image2D& frame) {
            gpu::recordLayoutTransition(cmd, frame.handle(), VK_IMAGE_LAYOUT_GENERAL, kDst);
            VkClearColorValue bg{{0.08f, 0.08f, 0.09f, 1.0f}};
            VkImageSubresourceRange range{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
            vkCmdClearColorImage(cmd, frame.handle(), kDst, &bg, 1, &range);
            gpu::recordLayoutTransition(cmd, frame.handle(), kDst, kDst);
            blitInto(cmd, view->colorImage(), frame, 0, 0, map_w, H);
            if (color) blitInto(cmd, *color, frame, map_w, 0, side, image_h);
            if (depth) blitInto(cmd, *depth, frame, map_w, image_h, side, image_h);
            gpu::recordLayoutTransition(cmd, frame.handle(), kDst, VK_IMAGE_LAYOUT_GENERAL);
          },
          screenshot);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vklabel scan: error: %s\n", e.what());
    status = 1;
  }
  monitor.stop();  // before the stream: the job sees the stop at its next frame and writes the scene
  stream.stop();
  worker.join();
  result.stats_json = monitor.json(view_fps);
  if (!job_error.empty()) {
    std::fprintf(stderr, "vklabel scan: error: %s\n", job_error.c_str());
    status = 1;
  }
  vkDeviceWaitIdle(ctx.device());
  for (const std::string& m : ctx.validationMessages()) {
    std::fprintf(stderr, "vklabel scan: Vulkan validation: %s\n", m.c_str());
    status = status ? status : 2;
  }
  result.status = status;
  return result;
}

}  // namespace vklabel::gui
