// vklabel-annotate SCENE: the annotation window (GLFW + Vulkan swapchain + Dear ImGui) over the
// headless Annotator; --replay drives it from an event file, --bench times the map view.
// docs/gui.md documents the shortcuts and the replay format.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>

#include "core/gpu/timing.h"
#include "core/types/error.h"
#include "gui/annotator_options.h"
#include "gui/orbit_camera.h"
#include "gui/replay.h"
#include "gui/view_renderer.h"
#include "gui/window.h"

namespace {

using namespace vklabel;

// Median frame time of the map view over a synthetic map of `surfels` splats (a textured
// floor and a sphere), offscreen at width x height.
int bench(const gpu::ContextOptions& copt, size_t surfels, int width, int height, int frames) {
  gpu::Context ctx(copt);
  gpu::Profiler profiler(ctx);
  gui::SceneGpu scene(ctx);
  std::vector<gui::layout::ViewSurfel> s(surfels);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (size_t i = 0; i < surfels; ++i) {
    Eigen::Vector3f p, n;
    if (i % 3) {
      p = {u(rng) * 1.5f, u(rng) * 1.5f, 0.0f}, n = Eigen::Vector3f::UnitZ();
    } else {
      n = Eigen::Vector3f(u(rng), u(rng), u(rng)).normalized();
      p = Eigen::Vector3f(0, 0, 0.3f) + 0.3f * n;
    }
    s[i] = gui::makeSurfel(p, n, 0.5f * (n + Eigen::Vector3f::Ones()), 0.004f);
  }
  scene.setSurfels(s);
  gui::ViewRenderer view(ctx, uint32_t(width), uint32_t(height));
  gui::OrbitCamera cam;
  cam.pivot_m = 2.5;
  cam.T_world_camera.linear() << 1, 0, 0, 0, -0.6, -0.8, 0, 0.8, -0.6;
  cam.T_world_camera.translation() = Eigen::Vector3d(0, 0, 0.3) - cam.T_world_camera.linear().col(2) * 2.5;
  std::vector<double> ms, gpu_ms, splat_ms, resolve_ms;
  for (int f = 0; f < frames + 2; ++f) {
    cam.orbit(0.02, 0.0);  // a new camera every frame, as while orbiting
    const double gpu0 = profiler.submissionMs()["view"];
    const auto t0 = std::chrono::steady_clock::now();
    view.render(scene, {gui::viewIntrinsics(width, height), cam.T_world_camera}, {});
    const double dt = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (f < 2) continue;  // warm-up
    ms.push_back(dt);
    gpu_ms.push_back(profiler.submissionMs()["view"] - gpu0);
    splat_ms.push_back(view.stageTimes().splat_ms);
    resolve_ms.push_back(view.stageTimes().resolve_ms);
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  const double wall = median(ms);
  std::printf("bench gui: %zu surfels, %dx%d on %s: median %.2f ms per frame wall (%.1f fps; min %.2f, max %.2f), "
              "GPU %.2f ms (splat %.2f, resolve %.2f), %d frames\n",
              surfels, width, height, ctx.info().name.c_str(), wall, 1000.0 / wall,
              *std::min_element(ms.begin(), ms.end()), *std::max_element(ms.begin(), ms.end()), median(gpu_ms),
              median(splat_ms), median(resolve_ms), frames);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"vklabel-annotate: align object meshes in a scene by clicking, and review the labels (docs/gui.md)"};
  std::string scene, replay, shots, device, present = "auto";
  bool validation = false, run_bench = false;
  size_t bench_surfels = 1000000;
  int bench_frames = 30, width = 1280, height = 800;
  app.add_option("scene", scene, "Scene folder (scene.yaml)");
  app.add_option("--replay", replay, "Replay input events from this file, then exit (docs/gui.md)");
  app.add_option("--screenshot-dir", shots, "Folder for the replay's screenshots");
  app.add_option("--device", device, "Vulkan device (index or name substring)");
  app.add_flag("--validation", validation, "Vulkan validation layer; messages are printed and fail the run");
  app.add_option("--present", present, gui::kPresentHelp)
      ->check(CLI::IsMember(gui::presentModeNames()))
      ->capture_default_str();
  gui::AnnotatorOptions annotator;
  app.add_option("--stable-confidence", annotator.stable_confidence,
                 "map.ply confidence of stable surfels, marked by the confidence view (vklabel fuse --confidence)")
      ->check(CLI::PositiveNumber);
  app.add_option("--width", width, "Window width")->check(CLI::Range(640, 8192));
  app.add_option("--height", height, "Window height")->check(CLI::Range(480, 8192));
  app.add_flag("--bench", run_bench, "Time the map view offscreen (no window, no scene) and exit");
  app.add_option("--bench-surfels", bench_surfels, "Splats in the benchmark map")->check(CLI::Range(1, 100000000));
  app.add_option("--bench-frames", bench_frames, "Frames timed")->check(CLI::Range(3, 100000));
  CLI11_PARSE(app, argc, argv);
  try {
    gpu::ContextOptions copt{.device = device, .validation = validation};
    if (run_bench) return bench(copt, bench_surfels, width, height, bench_frames);
    VKL_CHECK(!scene.empty()) << "give a scene folder (or --bench)";
    gui::ReplayScript script;
    if (!replay.empty()) {
      script = gui::readReplay(replay);
      width = script.width, height = script.height;
    }
    return gui::runWindow(copt, scene, annotator, width, height, gui::presentModeNames().at(present),
                          replay.empty() ? nullptr : &script, shots);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vklabel-annotate: error: %s\n", e.what());
    return 1;
  }
}
