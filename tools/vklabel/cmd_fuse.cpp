// vklabel fuse LOG -o SCENE: dense surfel fusion of an RGB-D log into a scene folder
// (trajectory.txt, map.ply, fusion_log.csv, scene.yaml), and `vklabel bench fuse LOG`.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "core/eval/trajectory_metrics.h"
#include "core/fusion/fusion_engine.h"
#include "core/io/frame_ops.h"
#include "core/io/frame_source.h"
#include "core/io/image_io.h"
#include "core/io/trajectory_io.h"
#include "core/scene/scene.h"
#include "core/types/error.h"
#include "tools/vklabel/commands.h"
#include "tools/vklabel/gpu_options.h"
#include "tools/vklabel/log_options.h"

namespace vklabel::cli {

namespace fs = std::filesystem;

namespace {

std::atomic<bool> g_interrupted{false};
void onSigint(int) { g_interrupted = true; }

struct FuseOptions {
  std::string log, scene;
  io::LogOptions log_options;
  int start = 0, frames = -1;
  uint32_t capacity = 4000000;
  float depth_cutoff = 3.0f;
  float confidence = 10.0f;
  float rgb_weight = fusion::FusionConfig{}.rgb_weight;
  uint32_t active_window = fusion::FusionConfig{}.active_window;
  bool quiet = false;
  int downsample = 1;
  bool no_loop_closure = false, no_relocalisation = false;
};

void addFusionOptions(CLI::App* sub, FuseOptions& o) {
  sub->add_option("--start", o.start, "First frame")->check(CLI::NonNegativeNumber);
  sub->add_option("--frames", o.frames, "Number of frames (default: all)");
  sub->add_option("--capacity", o.capacity,
                  "Map capacity in surfels (32 bytes each); when full, no surfels are added (warning)")
      ->check(CLI::Range(1u, fusion::FusionConfig::kMaxCapacity));
  sub->add_option("--depth-cutoff", o.depth_cutoff, "Ignore depth beyond this many metres (ElasticFusion: 3)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--confidence", o.confidence, "Confidence of stable surfels (ElasticFusion: 10)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--rgb-weight", o.rgb_weight,
                  "Weight of the photometric tracking term relative to ICP in the normal equations; 0 = ICP only "
                  "(ElasticFusion: ICP weight 10, i.e. 0.01)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--active-window", o.active_window,
                  "Surfels updated within this many frames are active: predicted for tracking and fused "
                  "(ElasticFusion: 200)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--downsample", o.downsample, "Fuse at 1/N resolution (2: 640x480 -> 320x240)")
      ->check(CLI::Range(1, 8));
  sub->add_flag("--no-loop-closure", o.no_loop_closure,
                "No local/global loop closure (the map is never deformed; ElasticFusion's -nc)");
  sub->add_flag("--no-relocalisation", o.no_relocalisation,
                "Lost frames do not try to relocalise against the fern keyframes");
  addLogOptions(*sub, o.log_options);
}

Intrinsics fusedIntrinsics(const io::FrameSource& log, int factor) {
  Frame probe;
  probe.intrinsics = log.camera().intrinsics;
  probe.depth = ImageF32(probe.intrinsics.width, probe.intrinsics.height);
  return io::downsampleFrame(probe, factor).intrinsics;
}

fusion::FusionConfig configFor(const FuseOptions& o) {
  fusion::FusionConfig c;
  c.capacity = o.capacity;
  c.depth_cutoff_m = o.depth_cutoff;
  c.confidence_threshold = o.confidence;
  c.rgb_weight = o.rgb_weight;
  c.active_window = o.active_window;
  c.unstable_window = std::min(c.unstable_window, o.active_window);
  c.loop_closure = !o.no_loop_closure;
  c.relocalisation = !o.no_relocalisation;
  return c;
}

// Runs the engine over the chosen frames; `each` sees every result. Stops early on Ctrl-C.
template <typename Each>
void runFusion(fusion::FusionEngine& engine, io::FrameSource& log, const FuseOptions& o, Each each) {
  const int total = int(log.size());
  VKL_CHECK(o.start < total) << log.path() << ": --start " << o.start << " but the log has " << total << " frames";
  const int end = o.frames < 0 ? total : std::min(total, o.start + o.frames);
  for (int i = o.start; i < end && !g_interrupted; ++i) {
    const Frame f = io::downsampleFrame(log.read(size_t(i)), o.downsample);
    each(engine.processFrame(f), i - o.start + 1, end - o.start);
  }
}

void fuse(const GlobalOptions& global, const FuseOptions& o) {
  auto log = io::openLog(o.log, o.log_options);
  gpu::Context ctx(contextOptions(global));
  const Intrinsics K = fusedIntrinsics(*log, o.downsample);
  fusion::FusionEngine engine(ctx, K, configFor(o));
  fs::create_directories(o.scene);
  std::fprintf(stderr, "vklabel fuse: %s (%zu frames, %dx%d) on %s\n", o.log.c_str(), log->size(), K.width, K.height,
               ctx.info().name.c_str());
  std::signal(SIGINT, onSigint);
  Trajectory traj;
  std::ostringstream csv, tum_comments;
  csv << "frame,timestamp,status,icp_rmse_m,inlier_fraction,inliers,condition,surfels,added,removed,map_full,"
         "ms_preprocess,ms_track,ms_fuse,ms_predict,ms_loop,loop,loop_deformed,loop_correction_mm,loop_correction_deg,"
         "loop_constraints,loop_ms,keyframe,lost_reason,loop_note\n";
  int lost = 0, loops = 0;
  std::vector<double> timestamps;
  bool warned_full = false;
  const auto t0 = std::chrono::steady_clock::now();
  runFusion(engine, *log, o, [&](const fusion::FrameResult& r, int done, int total) {
    timestamps.push_back(r.timestamp);
    lost += r.status == fusion::TrackingStatus::Lost;
    const bool loop = r.loop.kind != fusion::LoopKind::None;
    loops += loop;
    char line[768];
    std::snprintf(line, sizeof(line),
                  "%d,%.6f,%s,%.6f,%.4f,%llu,%.3g,%u,%u,%u,%d,%.2f,%.2f,%.2f,%.2f,%.2f,%s,%d,%.2f,%.3f,%u,%.2f,%d,%s,%s\n",
                  r.index, r.timestamp, fusion::statusName(r.status), r.icp_rmse_m, r.inlier_fraction,
                  (unsigned long long)r.inliers, r.condition, r.surfels, r.added, r.removed, r.map_full ? 1 : 0,
                  r.ms_preprocess, r.ms_track, r.ms_fuse, r.ms_predict, r.ms_loop, fusion::loopKindName(r.loop.kind),
                  r.loop.deformed ? 1 : 0, 1e3 * r.loop.correction_m, r.loop.correction_deg, r.loop.constraints,
                  r.loop.ms, r.keyframe ? 1 : 0, r.lost_reason.c_str(), r.loop.rejected.c_str());
    csv << line;
    if (loop)
      std::fprintf(stderr, "\nvklabel fuse: frame %d: %s loop closure (%s, correction %.1f mm / %.2f deg, %.0f ms)\n",
                   r.index, fusion::loopKindName(r.loop.kind), r.loop.deformed ? "map deformed" : "models agreed",
                   1e3 * r.loop.correction_m, r.loop.correction_deg, r.loop.ms);
    if (r.map_full && !warned_full) {
      std::fprintf(stderr, "\nvklabel fuse: warning: map full at frame %d (%u surfels): no new surfels are added; "
                           "raise --capacity\n", r.index, r.surfels);
      warned_full = true;
    }
    if (r.status == fusion::TrackingStatus::Lost)
      std::fprintf(stderr, "\nvklabel fuse: frame %d lost (%s): not fused\n", r.index, r.lost_reason.c_str());
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (done % 10 == 0 || done == total)
      std::fprintf(stderr, "\r  frame %d/%d  %.1f fps  %u surfels  %d lost  %d loops", done, total, done / s,
                   r.surfels, lost, loops);
  });
  // The trajectory as corrected by every loop closure (not the poses as first tracked).
  const auto& corrected = engine.trajectory();
  for (size_t i = 0; i < timestamps.size(); ++i) traj.poses.push_back({timestamps[i], corrected[i]});
  std::fprintf(stderr, "\n");
  if (g_interrupted) std::fprintf(stderr, "vklabel fuse: interrupted: saving the %zu frames fused so far\n", traj.size());
  VKL_CHECK(!traj.empty()) << "vklabel fuse: no frame was processed";
  const fs::path dir(o.scene);
  io::writeTumTrajectory((dir / "trajectory.txt").string(), traj);
  const std::string csv_text = csv.str();
  io::writeFileAtomic((dir / "fusion_log.csv").string(), csv_text.data(), csv_text.size());
  const SurfelMap map = engine.downloadMap();
  fusion::writeSurfelPly((dir / "map.ply").string(), map);
  scene::Scene s;
  if (fs::exists(dir / "scene.yaml")) s = scene::loadScene(o.scene);
  s.folder = fs::absolute(dir).lexically_normal().string();
  s.files.log = fs::absolute(o.log).lexically_normal().string();
  s.files.trajectory = "trajectory.txt";
  scene::saveScene(s);
  std::printf("fused %zu frames (%d lost, %d loop closures) into %s: trajectory.txt, map.ply (%zu surfels), "
              "fusion_log.csv\n", traj.size(), lost, loops, o.scene.c_str(), map.surfels.size());
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5))];
}

// One benchmark pass of the engine over the chosen frames.
struct BenchRun {
  std::vector<double> frame_ms, gpu_ms, loop_check_ms, event_ms, deformed_ms;
  std::map<std::string, double> gpu_totals;  // per GPU stage, summed over frames
  std::map<std::string, int> events;         // per kind of loop event
  fusion::LoopCost deformed_cost;            // summed over the events that deformed the map
  int lost = 0;
  uint32_t surfels = 0;
  Trajectory trajectory;  // as corrected by every loop closure
  SurfelMap map;
};

BenchRun runBench(gpu::Context& ctx, io::FrameSource& log, const Intrinsics& K, const FuseOptions& o) {
  fusion::FusionEngine engine(ctx, K, configFor(o));
  BenchRun run;
  std::vector<double> timestamps;
  const int total = int(log.size());
  const int end = o.frames < 0 ? total : std::min(total, o.start + o.frames);
  for (int i = o.start; i < end && !g_interrupted; ++i) {
    // Frames are decoded before timing each so file I/O is not counted.
    const Frame f = io::downsampleFrame(log.read(size_t(i)), o.downsample);
    ctx.resetProfile();
    const auto t0 = std::chrono::steady_clock::now();
    const fusion::FrameResult r = engine.processFrame(f);
    run.frame_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    double g = 0;
    for (const auto& [k, v] : ctx.profile()) run.gpu_totals[k] += v, g += v;
    run.gpu_ms.push_back(g);
    run.surfels = r.surfels;
    timestamps.push_back(r.timestamp);
    run.lost += r.status == fusion::TrackingStatus::Lost;
    run.loop_check_ms.push_back(r.ms_loop);
    if (r.loop.kind != fusion::LoopKind::None) {
      ++run.events[std::string(fusion::loopKindName(r.loop.kind)) + (r.loop.deformed ? " (deformed)" : " (agreed)")];
      run.event_ms.push_back(r.loop.ms);
      if (r.loop.deformed) run.deformed_ms.push_back(r.loop.ms), run.deformed_cost += r.loop.cost;
      if (!o.quiet)
        std::fprintf(stderr, "\n  frame %d: %s loop (%s, correction %.1f mm / %.2f deg, %.0f ms)", r.index,
                     fusion::loopKindName(r.loop.kind), r.loop.deformed ? "map deformed" : "models agreed",
                     1e3 * r.loop.correction_m, r.loop.correction_deg, r.loop.ms);
    }
    if (!o.quiet && (i - o.start + 1) % 25 == 0) std::fprintf(stderr, "\r  frame %d/%d", i - o.start + 1, end - o.start);
  }
  std::fprintf(stderr, "\n");
  VKL_CHECK(!run.frame_ms.empty()) << "bench: no frames";
  const auto& corrected = engine.trajectory();
  for (size_t i = 0; i < timestamps.size(); ++i) run.trajectory.poses.push_back({timestamps[i], corrected[i]});
  run.map = engine.downloadMap();
  return run;
}

void printLoopEvents(const BenchRun& run, const FuseOptions& o) {
  std::printf("loop closure %s, relocalisation %s: %zu events", o.no_loop_closure ? "off" : "on",
              o.no_relocalisation ? "off" : "on", run.event_ms.size());
  for (const auto& [k, v] : run.events) std::printf(", %d %s", v, k.c_str());
  std::printf("\n");
  if (!run.event_ms.empty()) {
    double sum = 0;
    for (double v : run.event_ms) sum += v;
    std::printf("loop-closure cost per event (wall, all events): mean %.1f ms, median %.1f ms, max %.1f ms\n",
                sum / double(run.event_ms.size()), percentile(run.event_ms, 0.5), percentile(run.event_ms, 1.0));
  }
  if (!run.deformed_ms.empty()) {
    const double k = 1.0 / double(run.deformed_ms.size());
    const fusion::LoopCost& c = run.deformed_cost;
    std::printf("per deforming event (%zu; wall, mean ms by step; median total %.1f ms):\n", run.deformed_ms.size(),
                percentile(run.deformed_ms, 0.5));
    const std::pair<const char*, double> steps[] = {
        {"inactive prediction + readback", c.inactive}, {"registration (model-to-model ICP)", c.registration},
        {"map download", c.map_download},               {"graph nodes + constraints", c.graph},
        {"Ceres solve", c.solve},                       {"GPU node weights + deformation", c.deform},
        {"trajectory + keyframe poses", c.poses},       {"reactivation", c.reactivate}};
    for (const auto& [name, ms] : steps) std::printf("  %-36s %9.1f ms\n", name, k * ms);
  }
  std::printf("loop checks per frame (wall, included above): median %.2f ms, p99 %.2f ms; %d lost frames\n",
              percentile(run.loop_check_ms, 0.5), percentile(run.loop_check_ms, 0.99), run.lost);
}

void benchFuse(const GlobalOptions& global, const FuseOptions& o) {
  auto log = io::openLog(o.log, o.log_options);
  gpu::Context ctx(contextOptions(global));
  const Intrinsics K = fusedIntrinsics(*log, o.downsample);
  ctx.setProfiling(true);
  const BenchRun run = runBench(ctx, *log, K, o);
  const size_t n = run.frame_ms.size();
  std::printf("device: %s (%s)\n", ctx.info().name.c_str(), ctx.info().driver.c_str());
  std::printf("log: %s, %zu frames at %dx%d\n", o.log.c_str(), n, K.width, K.height);
  std::printf("wall time per frame (upload, GPU work, CPU solves, readbacks): median %.2f ms, p99 %.2f ms\n",
              percentile(run.frame_ms, 0.5), percentile(run.frame_ms, 0.99));
  std::printf("GPU time per frame (timestamps): median %.2f ms, p99 %.2f ms\n", percentile(run.gpu_ms, 0.5),
              percentile(run.gpu_ms, 0.99));
  std::printf("GPU time per stage, mean per frame:\n");
  for (const auto& [k, v] : run.gpu_totals) std::printf("  %-12s %8.3f ms\n", k.c_str(), v / double(n));
  printLoopEvents(run, o);
  if (const auto gt = log->groundTruth(); gt && gt->size() >= 3) {
    const auto ate = eval::computeAte(*gt, run.trajectory);
    std::printf("ATE (corrected trajectory vs ground truth, %zu poses): RMSE %.1f mm, mean %.1f mm, max %.1f mm\n",
                ate.translation.count, 1e3 * ate.translation.rmse, 1e3 * ate.translation.mean,
                1e3 * ate.translation.max);
  }
  std::printf("surfels: %u, %zu bytes per surfel, map %.1f MiB (capacity %u surfels = %.1f MiB, x2 buffers)\n",
              run.surfels, fusion::FusionEngine::kBytesPerSurfel,
              double(run.surfels) * fusion::FusionEngine::kBytesPerSurfel / (1 << 20), o.capacity,
              double(o.capacity) * fusion::FusionEngine::kBytesPerSurfel / (1 << 20));
}

}  // namespace

void registerFuse(CLI::App& app, const GlobalOptions& global) {
  static FuseOptions o;
  CLI::App* sub = app.add_subcommand(
      "fuse",
      "Dense surfel fusion (ElasticFusion-style, Vulkan compute) of an RGB-D log into a scene folder: "
      "trajectory.txt (TUM, T_world_camera per frame, world = first camera; lost frames keep the last pose and "
      "are marked lost in fusion_log.csv), map.ply (surfels: position, normal, colour, radius, confidence), "
      "fusion_log.csv (per-frame residual, inliers, surfels, status, loop-closure events). Loop closure deforms "
      "the map and the trajectory; trajectory.txt is the corrected one. Ctrl-C saves what exists.");
  sub->add_option("log", o.log, "RGB-D log (any format `vklabel info` reads)")->required();
  sub->add_option("-o,--out", o.scene, "Scene folder to write")->required();
  addFusionOptions(sub, o);
  sub->callback([&global] { fuse(global, o); });
}

void registerBenchFuse(CLI::App& bench, const GlobalOptions& global) {
  static FuseOptions o;
  CLI::App* sub = bench.add_subcommand(
      "fuse", "Fusion speed on a log: wall and GPU ms/frame (median, p99), GPU time per stage, loop-closure events "
              "and cost per event, ATE when the log has ground truth, surfels, memory");
  sub->add_option("log", o.log, "RGB-D log")->required();
  addFusionOptions(sub, o);
  sub->callback([&global] { benchFuse(global, o); });
}

}  // namespace vklabel::cli
