// vklabel bench fuse LOG: fusion speed on a log (wall and GPU time per frame, per stage and per
// kernel, loop-closure cost, ATE), optionally against Open3D's dense SLAM taking turns with it.
#include "tools/vklabel/bench/bench_fuse.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <unistd.h>

#include "core/eval/trajectory_metrics.h"
#include "core/fusion/fuse_job.h"
#include "core/io/folder_writer.h"
#include "core/io/frame_ops.h"
#include "core/io/frame_prefetcher.h"
#include "core/io/trajectory_io.h"
#include "core/types/error.h"
#include "tools/vklabel/bench/bench.h"
#include "tools/vklabel/fuse_options.h"
#include "tools/vklabel/gpu_options.h"
#include "tools/vklabel/bench/peer.h"

namespace vklabel::cli {

namespace fs = std::filesystem;

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5))];
}

Frame readDownsampled(io::FrameSource& log, size_t i, int factor) { return io::downsampleFrame(log.read(i), factor); }

BenchRun runBench(gpu::Context& ctx, gpu::Profiler& profiler, const Intrinsics& K, const fusion::FusionConfig& config, int frames,
                  const std::function<Frame(int)>& frame, bool quiet) {
  fusion::FusionEngine engine(ctx, K, config);
  BenchRun run;
  profiler.resetKernelTimes();
  std::vector<double> timestamps;
  using clock = std::chrono::steady_clock;
  auto since = [](clock::time_point t) { return std::chrono::duration<double, std::milli>(clock::now() - t).count(); };
  const auto start = clock::now();
  for (int k = 0; k < frames; ++k) {
    const auto ti = clock::now();
    const Frame f = frame(k);
    run.input_ms.push_back(since(ti));
    profiler.resetSubmissions();
    const gpu::Context::SubmitCounts before = ctx.submitCounts();
    const auto t0 = clock::now();
    const fusion::FrameResult r = engine.processFrame(f);
    run.frame_ms.push_back(since(t0));
    const gpu::Context::SubmitCounts after = ctx.submitCounts();
    run.submits.push_back(double(after.submits - before.submits));
    run.waits.push_back(double(after.waits - before.waits));
    const std::pair<const char*, double> steps[] = {{"1 preprocess + track submission", r.ms_preprocess},
                                                    {"2 tracking result, relocalisation", r.ms_track},
                                                    {"3 fuse, cleanup, prediction", r.ms_fuse},
                                                    {"4 second splat (reuse off)", r.ms_predict},
                                                    {"5 loop checks, keyframes", r.ms_loop}};
    for (const auto& [name, ms] : steps) run.step_ms[name].push_back(ms);
    run.max_surfels = std::max(run.max_surfels, r.surfels);
    double g = 0;
    for (const auto& [k, v] : profiler.submissionMs()) run.gpu_stage_ms[k].push_back(v), g += v;
    run.gpu_ms.push_back(g);
    run.surfels = r.surfels;
    timestamps.push_back(r.timestamp);
    run.lost += r.status == fusion::TrackingStatus::Lost;
    if (r.status == fusion::TrackingStatus::Tracked) {
      ++run.tracked;
      for (size_t l = 0; l < r.track_steps.size(); ++l) run.track_steps[l] += r.track_steps[l];
    }
    run.loop_check_ms.push_back(r.ms_loop);
    run.results.push_back(r);
    if (r.loop.kind != fusion::LoopKind::None) {
      ++run.events[std::string(fusion::loopKindName(r.loop.kind)) + (r.loop.deformed ? " (deformed)" : " (agreed)")];
      run.event_ms.push_back(r.loop.ms);
      if (r.loop.deformed) run.deformed_ms.push_back(r.loop.ms), run.deformed_cost += r.loop.cost;
      if (!quiet)
        std::fprintf(stderr,
                     "\n  frame %d: %s loop (%s, correction %.1f mm / %.2f deg; inactive view %.2f, inliers %.2f, "
                     "rmse %.1f mm, covariance %.3g; %.0f ms)",
                     r.index, fusion::loopKindName(r.loop.kind), r.loop.deformed ? "map deformed" : "models agreed",
                     1e3 * r.loop.correction_m, r.loop.correction_deg, r.loop.inactive_fraction,
                     r.loop.inlier_fraction, 1e3 * r.loop.rmse_m, r.loop.covariance, r.loop.ms);
    }
    if (!quiet && (k + 1) % 25 == 0) std::fprintf(stderr, "\r  frame %d/%d", k + 1, frames);
  }
  run.total_s = since(start) * 1e-3;
  std::fprintf(stderr, "\n");
  VKL_CHECK(!run.frame_ms.empty()) << "bench: no frames";
  const auto& corrected = engine.trajectory();
  for (size_t i = 0; i < timestamps.size(); ++i) run.trajectory.poses.push_back({timestamps[i], corrected[i]});
  run.map = engine.downloadMap();
  run.kernels = profiler.kernelTimes();
  return run;
}

void addFrameReadingOptions(CLI::App* sub, FrameReading& reading) {
  sub->add_option("--frame-reader", reading.reader,
                  "Where frames are decoded: 'thread' (reader threads during fusion, as `vklabel fuse` does), "
                  "'inline' (each frame before its timers start, as the Open3D peer does) or 'auto' (inline on a "
                  "CPU device, whose cores the fusion kernels use; thread on a GPU, which would clock down between "
                  "frames otherwise)")
      ->check(CLI::IsMember({"auto", "thread", "inline"}))
      ->capture_default_str();
  sub->add_option("--reader-threads", reading.threads,
                  "With reader threads: how many decode frames ahead in parallel, each on its own copy of the log "
                  "(0: one per core)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
}

BenchRun runBenchOnLog(gpu::Context& ctx, gpu::Profiler& profiler, const Intrinsics& K,
                       const fusion::FusionConfig& config, io::FrameSource& log, size_t first, size_t end,
                       int downsample, const std::function<std::unique_ptr<io::FrameSource>()>& open,
                       const FrameReading& reading, bool quiet, const std::function<void(int)>& before) {
  const int frames = int(end - first);
  const bool inline_reader = reading.reader == "inline" ||
                             (reading.reader == "auto" && ctx.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU);
  if (inline_reader)
    return runBench(ctx, profiler, K, config, frames, [&](int k) {
      if (before) before(k);
      return readDownsampled(log, first + size_t(k), downsample);
    }, quiet);
  const size_t cores = std::max(1u, std::thread::hardware_concurrency());
  io::FramePrefetcher prefetched(log, first, end,
                                 {.depth = 2 * cores,
                                  .threads = size_t(reading.threads),
                                  .transform = fusion::downsampler(downsample),
                                  .open = open});
  BenchRun run = runBench(ctx, profiler, K, config, frames, [&](int k) {
    if (before) before(k);
    return prefetched.next();
  }, quiet);
  run.reader_threads = prefetched.threads();
  return run;
}

std::string frameReadingLine(const BenchRun& run) {
  if (run.reader_threads == 0) return "before each frame's timers (--frame-reader inline)";
  return "on " + std::to_string(run.reader_threads) + (run.reader_threads == 1 ? " reader thread" : " reader threads") +
         " during fusion (--frame-reader thread)";
}

void printDeviceSpeed(const BenchRun& run) {
  const auto stage = run.gpu_stage_ms.find("preprocess");
  if (stage == run.gpu_stage_ms.end()) return;
  const QuarterMedians q = quarterMedians(stage->second);
  if (!(q.first_ms > 0)) return;
  const double ratio = q.last_ms / q.first_ms;
  std::printf("device speed over the run: preprocessing (the same work every frame) took %.3f ms a frame over the "
              "first quarter of the frames, %.3f ms over the last (%.2fx)\n", q.first_ms, q.last_ms, ratio);
  if (ratio > 1.25 || ratio < 0.8)
    std::printf("warning: the device ran at another speed by the end, so this run's GPU times mix speeds (an NVIDIA "
                "driver lowers the clock of a GPU that is mostly idle for a few seconds; a CPU device shares its "
                "cores); compare runs at the same speed (docs/benchmarks.md, \"The GPU's clock\")\n");
}

void printLoopEvents(const BenchRun& run, const fusion::FusionConfig& config) {
  std::printf("loop closure %s, relocalisation %s: %zu events", config.loop_closure ? "on" : "off",
              config.relocalisation ? "on" : "off", run.event_ms.size());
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
    for (const auto& [name, ms] : c.steps()) std::printf("  %-40s %9.1f ms\n", name, k * ms);
  }
  std::printf("loop checks per frame (wall, included above): median %.2f ms, p99 %.2f ms; %d lost frames\n",
              percentile(run.loop_check_ms, 0.5), percentile(run.loop_check_ms, 0.99), run.lost);
  if (run.tracked) {
    const double k = 1.0 / run.tracked;
    std::printf("Gauss-Newton steps per tracked frame, mean, levels 0 / 1 / 2 (at most %d / %d / %d): %.2f / %.2f / "
                "%.2f\n", config.icp_iterations[0], config.icp_iterations[1], config.icp_iterations[2],
                k * run.track_steps[0], k * run.track_steps[1], k * run.track_steps[2]);
  }
}

namespace {

// bench fuse --open3d: Open3D's tensor dense SLAM (tools/bench_open3d.py) as the peer.
struct Open3dPeerOptions {
  std::string python;  // empty: no peer
  std::string script = "tools/bench_open3d.py";
  double voxel_m = 0.01;
  int interleave = 25;  // frames per turn; 0: the peer runs after vklabel
};

void printAte(const char* what, const Trajectory& gt, const Trajectory& est) {
  const auto ate = eval::computeAte(gt, est);
  std::printf("ATE (%s vs ground truth, %zu poses): RMSE %.1f mm, mean %.1f mm, max %.1f mm\n", what,
              ate.translation.count, 1e3 * ate.translation.rmse, 1e3 * ate.translation.mean, 1e3 * ate.translation.max);
}

// The peer's frames as fused (after --downsample), in a plain folder because the peer reads
// image files; removed with this.
struct PeerFolder {
  fs::path dir = fs::temp_directory_path() / ("vklabel-bench-open3d-" + std::to_string(::getpid()));
  PeerFolder(io::FrameSource& log, const Intrinsics& K, int begin, int end, int downsample) {
    std::error_code ec;
    fs::remove_all(dir, ec);
    std::fprintf(stderr, "open3d peer: writing frames %d-%d to %s\n", begin, end - 1, dir.c_str());
    CameraModel camera = log.camera();
    camera.intrinsics = K;
    io::FolderWriter writer(dir.string(), camera);
    if (const auto gt = log.groundTruth()) writer.setGroundTruth(*gt);
    for (int i = begin; i < end; ++i) writer.write(readDownsampled(log, size_t(i), downsample));
    writer.close();
  }
  ~PeerFolder() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  PeerFolder(const PeerFolder&) = delete;
  PeerFolder& operator=(const PeerFolder&) = delete;
  fs::path trajectory() const { return dir / "open3d-trajectory.txt"; }
};

constexpr const char* kOpen3dResult = "open3d slam.Model per frame: median %lf ms";

std::string open3dCommand(const Open3dPeerOptions& peer, const PeerFolder& folder) {
  char voxel[32];
  std::snprintf(voxel, sizeof voxel, "%g", peer.voxel_m);
  auto quoted = [](const std::string& s) {  // for the shell: '...' with each ' as '\''
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  };
  std::string cmd = peer.python + " " + quoted(peer.script) + " " + quoted(folder.dir.string()) + " --voxel " + voxel +
                    " --trajectory " + quoted(folder.trajectory().string());
  if (peer.interleave > 0) cmd += " --step " + std::to_string(peer.interleave);
  return cmd;
}

// The peer taking turns with vklabel (--interleave): it waits before its first frame and after
// every `interleave` frames for vklabel's run of the same frames, so that both meet the same
// machine whatever its speed does meanwhile.
class InterleavedPeer {
 public:
  InterleavedPeer(const Open3dPeerOptions& peer, const PeerFolder& folder)
      : interleave_(peer.interleave), process_("open3d", open3dCommand(peer, folder), kOpen3dResult) {
    VKL_CHECK(process_.readUntil("step: waiting")) << "the open3d peer ended before its first frame";
  }
  // Before vklabel's frame k: at the end of a turn, the peer fuses the frames vklabel just did.
  void beforeFrame(int k) {
    if (k == 0 || k % interleave_ != 0) return;
    process_.send("go");
    VKL_CHECK(process_.readUntil("step: waiting")) << "the open3d peer ended before frame " << k;
  }
  // The peer's last turn and its result (median ms per frame).
  double finish() {
    process_.send("go");
    return process_.finish();
  }
  struct Turn {
    int begin = 0, end = 0;  // frames [begin, end)
    double peer_ms = 0;      // the peer's median over them
  };
  std::vector<Turn> turns() const {
    std::vector<Turn> t;
    for (const std::string& line : process_.lines()) {
      Turn turn;
      int last = 0;
      if (std::sscanf(line.c_str(), "step: frames %d-%d: median %lf ms", &turn.begin, &last, &turn.peer_ms) == 3)
        turn.end = last + 1, t.push_back(turn);
    }
    return t;
  }

 private:
  int interleave_;
  PeerProcess process_;
};

// Per turn, vklabel's median over the same frames against the peer's: the median, least and
// greatest ratio.
void printTurnRatios(const std::vector<InterleavedPeer::Turn>& turns, const BenchRun& run) {
  std::vector<double> gpu, wall;
  std::printf("turns (median ms per frame): frames, vklabel GPU time, vklabel wall time, open3d\n");
  for (const auto& t : turns) {
    if (t.begin < 0 || t.end > int(run.gpu_ms.size()) || t.begin >= t.end || !(t.peer_ms > 0)) continue;
    auto median = [&](const std::vector<double>& v) {
      return percentile(std::vector<double>(v.begin() + t.begin, v.begin() + t.end), 0.5);
    };
    const double g = median(run.gpu_ms), w = median(run.frame_ms);
    std::printf("  %4d-%-4d %9.2f %9.2f %9.2f\n", t.begin, t.end - 1, g, w, t.peer_ms);
    gpu.push_back(g / t.peer_ms);
    wall.push_back(w / t.peer_ms);
  }
  VKL_CHECK(!gpu.empty()) << "the open3d peer reported no turns";
  std::printf("vklabel / open3d per turn (each side's median ms over the same frames), %zu turns: GPU time median "
              "%.2fx (%.2f-%.2fx), wall time median %.2fx (%.2f-%.2fx)\n",
              gpu.size(), percentile(gpu, 0.5), percentile(gpu, 0.0), percentile(gpu, 1.0), percentile(wall, 0.5),
              percentile(wall, 0.0), percentile(wall, 1.0));
}

// --refine-poses: the refinement pass over the run's fused frames (fuse_job.h's final pass), its
// cost per frame and the refined trajectory's ATE.
void benchRefine(gpu::Context& ctx, const FuseOptions& o, io::FrameSource& log, const Intrinsics& K,
                 const BenchRun& run) {
  const fusion::PoseRefiner refiner(ctx, configFor(o), K, run.map, refineOptionsFor(o));
  Trajectory refined = run.trajectory;
  std::vector<double> ms;
  size_t kept = 0;
  for (size_t k = 0; k < run.results.size(); ++k) {
    if (run.results[k].status == fusion::TrackingStatus::Lost) continue;
    const Frame f = readDownsampled(log, size_t(o.start) + k, o.downsample);
    const auto t0 = std::chrono::steady_clock::now();
    const fusion::PoseRefinement r = refiner.run(f, run.trajectory.poses[k].T_world_camera);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    kept += !r.refined;
    refined.poses[k].T_world_camera = r.T_world_camera;
  }
  std::printf("pose refinement against the final map (--refine-poses, %d iterations at the finest level): %zu frames, "
              "%zu kept their fused pose; wall time per frame (frame decoded before) median %.2f ms, p99 %.2f ms\n",
              o.refine_iterations, ms.size(), kept, percentile(ms, 0.5), percentile(ms, 0.99));
  if (const auto gt = log.groundTruth(); gt && gt->size() >= 3) printAte("refined trajectory", *gt, refined);
}

struct BenchFuseOptions {
  bool kernels = false;  // time every dispatch too
  FrameReading reading;
  Open3dPeerOptions open3d;
};

void benchFuse(const GlobalOptions& global, const FuseOptions& o, const BenchFuseOptions& bo) {
  const Open3dPeerOptions& peer = bo.open3d;
  auto log = io::openLog(o.log, o.log_options);
  gpu::Context ctx(contextOptions(global));
  const Intrinsics K = fusion::fusedIntrinsics(*log, o.downsample);
  gpu::Profiler profiler(ctx);
  profiler.setKernelTiming(bo.kernels);
  const int end = o.frames < 0 ? int(log->size()) : std::min(int(log->size()), o.start + o.frames);
  std::optional<PeerFolder> peer_folder;
  std::optional<InterleavedPeer> interleaved;
  if (!peer.python.empty()) {
    peer_folder.emplace(*log, K, o.start, end, o.downsample);
    if (peer.interleave > 0) interleaved.emplace(peer, *peer_folder);
  }
  auto beforeFrame = [&](int k) {
    if (interleaved) interleaved->beforeFrame(k);
  };
  // An interleaved peer's turn lines show the progress; vklabel's own counter would run into them.
  const bool quiet = o.quiet || interleaved.has_value();
  // The reader threads are joined (runBenchOnLog returns) before the peer reads the log again.
  const BenchRun run = runBenchOnLog(ctx, profiler, K, configFor(o), *log, size_t(o.start), size_t(end), o.downsample,
                                     [&] { return io::openLog(o.log, o.log_options); }, bo.reading, quiet,
                                     beforeFrame);
  const size_t n = run.frame_ms.size();
  std::printf("device: %s (%s)\n", ctx.info().name.c_str(), ctx.info().driver.c_str());
  std::printf("log: %s, %zu frames at %dx%d; frames decoded %s\n", o.log.c_str(), n, K.width, K.height,
              frameReadingLine(run).c_str());
  std::printf("end to end (frames read and decoded included): %zu frames in %.2f s = %.1f frames/s, %.2f ms/frame\n",
              n, run.total_s, double(n) / run.total_s, 1e3 * run.total_s / double(n));
  std::printf("getting each frame (%s): median %.2f ms, p99 %.2f ms\n",
              run.reader_threads == 0 ? "decoding it" : "waiting for the reader threads", percentile(run.input_ms, 0.5),
              percentile(run.input_ms, 0.99));
  std::printf("wall time per frame (the engine: uploads, GPU work, CPU decisions, readbacks): median %.2f ms, p99 "
              "%.2f ms\n", percentile(run.frame_ms, 0.5), percentile(run.frame_ms, 0.99));
  std::printf("GPU time per frame (timestamps): median %.2f ms, p99 %.2f ms\n", percentile(run.gpu_ms, 0.5),
              percentile(run.gpu_ms, 0.99));
  printDeviceSpeed(run);
  std::printf("round trips per frame: queue submissions median %.0f (max %.0f), CPU waits for the GPU median %.0f "
              "(max %.0f)\n", percentile(run.submits, 0.5), percentile(run.submits, 1.0), percentile(run.waits, 0.5),
              percentile(run.waits, 1.0));
  std::printf("engine wall time per step, median / p99 / mean:\n");
  for (const auto& [k, v] : run.step_ms) {
    double sum = 0;
    for (double x : v) sum += x;
    std::printf("  %-36s %8.3f / %8.3f / %8.3f ms\n", k.c_str() + 2, percentile(v, 0.5), percentile(v, 0.99),
                sum / double(v.size()));
  }
  std::printf("GPU time per stage: mean over all frames; median, p99 over the frames it ran in:\n");
  for (const auto& [k, v] : run.gpu_stage_ms) {
    double sum = 0;
    for (double x : v) sum += x;
    std::printf("  %-12s mean %8.3f ms, median %8.3f ms, p99 %8.3f ms (%zu frames)\n", k.c_str(), sum / double(n),
                percentile(v, 0.5), percentile(v, 0.99), v.size());
  }
  if (bo.kernels) {
    // Sorted by time; each dispatch is timed alone, so the sum falls short of the stages' total by
    // the gaps between dispatches (barriers, copies, fills).
    std::vector<std::pair<std::string, gpu::KernelTime>> kernels(run.kernels.begin(), run.kernels.end());
    std::sort(kernels.begin(), kernels.end(), [](const auto& a, const auto& b) { return a.second.ms > b.second.ms; });
    double sum = 0;
    for (const auto& [k, t] : kernels) sum += t.ms;
    std::printf("GPU time per kernel (each dispatch timed alone), mean per frame over all frames: %.2f ms in all\n",
                sum / double(n));
    for (const auto& [k, t] : kernels)
      std::printf("  %-34s %8.3f ms %5.1f %%  %6.1f dispatches\n", k.c_str(), t.ms / double(n), 100.0 * t.ms / sum,
                  double(t.dispatches) / double(n));
  }
  printLoopEvents(run, configFor(o));
  if (const auto gt = log->groundTruth(); gt && gt->size() >= 3) printAte("corrected trajectory", *gt, run.trajectory);
  if (o.refine_poses) benchRefine(ctx, o, *log, K, run);
  std::printf("surfels: %u at the end, %u at most, %zu bytes per surfel, map %.1f MiB (capacity %u surfels = %.1f MiB, "
              "x2 buffers)\n",
              run.surfels, run.max_surfels, fusion::FusionEngine::kBytesPerSurfel,
              double(run.surfels) * fusion::FusionEngine::kBytesPerSurfel / (1 << 20), o.capacity,
              double(o.capacity) * fusion::FusionEngine::kBytesPerSurfel / (1 << 20));
  if (peer_folder) {
    std::printf("load average before the peer's %s: %s\n", interleaved ? "last turn" : "run", loadAverage().c_str());
    const double peer_ms =
        interleaved ? interleaved->finish() : runPeer("open3d", open3dCommand(peer, *peer_folder), kOpen3dResult);
    std::printf("load average after the peer: %s\n", loadAverage().c_str());
    if (const auto gt = log->groundTruth(); gt && gt->size() >= 3)
      printAte("open3d slam.Model", *gt, io::readTumTrajectory(peer_folder->trajectory().string()));
    std::printf("vklabel / open3d, median ms per frame: GPU time %.2fx, wall time %.2fx (below 1: vklabel is faster)\n",
                percentile(run.gpu_ms, 0.5) / peer_ms, percentile(run.frame_ms, 0.5) / peer_ms);
    if (interleaved) printTurnRatios(interleaved->turns(), run);
  }
}

}  // namespace

void registerBenchFuse(CLI::App& bench, const GlobalOptions& global) {
  auto o = std::make_shared<FuseOptions>();
  auto bo = std::make_shared<BenchFuseOptions>();
  CLI::App* sub = bench.add_subcommand(
      "fuse", "Fusion speed on a log: wall and GPU ms/frame (median, p99), GPU time per stage, loop-closure events "
              "and cost per event, ATE when the log has ground truth, surfels, memory; with --open3d, Open3D's "
              "dense SLAM on the same frames in the same run");
  sub->add_option("log", o->log, "RGB-D log")->required();
  addFusionOptions(sub, *o);
  addRefineOptions(sub, *o);
  sub->add_flag("--kernels", bo->kernels,
               "Also time every compute dispatch on its own and print GPU time per kernel (adds a little time)");
  addFrameReadingOptions(sub, bo->reading);
  sub->add_option("--open3d", bo->open3d.python,
                  "Python with open3d (pip install open3d): runs tools/bench_open3d.py, Open3D's tensor slam.Model, "
                  "on the same frames (the peer), taking turns with vklabel (--interleave), and prints its ms/frame, "
                  "ATE and the ratios");
  sub->add_option("--open3d-script", bo->open3d.script, "Path of bench_open3d.py");
  sub->add_option("--open3d-voxel", bo->open3d.voxel_m, "The peer's TSDF voxel size in metres")
      ->check(CLI::PositiveNumber);
  sub->add_option("--interleave", bo->open3d.interleave,
                  "With --open3d: vklabel and the peer take turns of this many frames each, so that both see the "
                  "machine at the same speed (a shared machine's drifts by tens of percent within minutes); also "
                  "prints the ratio per turn. 0: the peer runs after vklabel")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->callback([&global, o, bo] { benchFuse(global, *o, *bo); });
}

}  // namespace vklabel::cli
