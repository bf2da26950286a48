// vklabel fuse LOG -o SCENE: dense surfel fusion of an RGB-D log into a scene folder
// (trajectory.txt, map.ply, fusion_log.csv, scene.yaml), and `vklabel bench fuse LOG`.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <sstream>

#include "core/eval/map_metrics.h"
#include "core/eval/trajectory_metrics.h"
#include "core/fusion/fusion_engine.h"
#include "core/gpu/timing.h"
#include "core/io/frame_ops.h"
#include "core/io/frame_prefetcher.h"
#include "core/io/folder_writer.h"
#include "core/io/frame_source.h"
#include "core/io/image_io.h"
#include "core/io/trajectory_io.h"
#include "core/scene/scene.h"
#include "core/synth/synth.h"
#include "core/types/error.h"
#include "tools/vklabel/commands.h"
#include "tools/vklabel/gpu_options.h"
#include "tools/vklabel/log_options.h"
#include "tools/vklabel/bench/peer.h"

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
  std::vector<std::string> set;  // NAME=VALUE, applied last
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
  sub->add_flag("--quiet", o.quiet, "No progress line on the terminal (warnings and lost frames still print)");
  std::string names;
  for (const auto& n : fusion::parameterNames())
    names += (names.empty() ? "" : ", ") + n + " (" + fusion::parameterValue(fusion::FusionConfig{}, n) + ")";
  sub->add_option("--set", o.set,
                  "Set any fusion parameter, NAME=VALUE (repeatable; applied after the flags above). Each is "
                  "documented with ElasticFusion's default in core/fusion/fusion_config.h. Names (defaults): " +
                      names)
      ->allow_extra_args(false);
  addLogOptions(*sub, o.log_options);
}

// What the frame reader applies to each frame: the --downsample factor.
std::function<Frame(Frame)> downsampler(int factor) {
  if (factor == 1) return {};
  return [factor](Frame f) { return io::downsampleFrame(std::move(f), factor); };
}

// Frame i of the log as fusion takes it (downsampled by `factor`), read on the calling thread.
Frame readDownsampled(io::FrameSource& log, size_t i, int factor) { return io::downsampleFrame(log.read(i), factor); }

Intrinsics fusedIntrinsics(const io::FrameSource& log, int factor) {
  Frame probe;
  probe.intrinsics = log.camera().intrinsics;
  probe.depth = ImageF32(probe.intrinsics.width, probe.intrinsics.height);
  return io::downsampleFrame(probe, factor).intrinsics;
}

// The flags, then `scenario` (a sequence's own settings), then --set, which wins over both.
fusion::FusionConfig configFor(const FuseOptions& o, void (*scenario)(fusion::FusionConfig&) = nullptr) {
  fusion::FusionConfig c;
  c.capacity = o.capacity;
  c.depth_cutoff_m = o.depth_cutoff;
  c.confidence_threshold = o.confidence;
  c.rgb_weight = o.rgb_weight;
  c.active_window = o.active_window;
  c.unstable_window = std::min(c.unstable_window, o.active_window);
  c.loop_closure = !o.no_loop_closure;
  c.relocalisation = !o.no_relocalisation;
  if (scenario) scenario(c);
  for (const auto& a : o.set) fusion::setParameter(c, a);
  return c;
}

// Runs the engine over the chosen frames; `each` sees every result. Stops early on Ctrl-C.
template <typename Each>
void runFusion(fusion::FusionEngine& engine, io::FrameSource& log, const FuseOptions& o, Each each) {
  const int total = int(log.size());
  VKL_CHECK(o.start < total) << log.path() << ": --start " << o.start << " but the log has " << total << " frames";
  const int end = o.frames < 0 ? total : std::min(total, o.start + o.frames);
  io::FramePrefetcher frames(log, size_t(o.start), size_t(end), 4, downsampler(o.downsample));
  for (int i = o.start; i < end && !g_interrupted; ++i)
    each(engine.processFrame(frames.next()), i - o.start + 1, end - o.start);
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
    if (!o.quiet && (done % 10 == 0 || done == total))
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
  std::map<std::string, std::vector<double>> gpu_stage_ms;  // per GPU stage, per frame it ran in
  std::map<std::string, gpu::KernelTime> kernels;  // summed over all frames (kernel profiling)
  std::map<std::string, int> events;         // per kind of loop event
  fusion::LoopCost deformed_cost;            // summed over the events that deformed the map
  int lost = 0;
  std::array<double, 3> track_steps{};  // Gauss-Newton steps per pyramid level, summed over tracked frames
  int tracked = 0;
  uint32_t surfels = 0;
  Trajectory trajectory;  // as corrected by every loop closure
  SurfelMap map;
};

// `frame(k)` gives the k-th of `frames` frames; it is read (decoded, rendered) before the frame's
// timing starts.
BenchRun runBench(gpu::Context& ctx, gpu::Profiler& profiler, const Intrinsics& K, const fusion::FusionConfig& config, int frames,
                  const std::function<Frame(int)>& frame, bool quiet) {
  fusion::FusionEngine engine(ctx, K, config);
  BenchRun run;
  profiler.resetKernelTimes();
  std::vector<double> timestamps;
  for (int k = 0; k < frames && !g_interrupted; ++k) {
    const Frame f = frame(k);
    profiler.resetSubmissions();
    const auto t0 = std::chrono::steady_clock::now();
    const fusion::FrameResult r = engine.processFrame(f);
    run.frame_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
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
    if (r.loop.kind != fusion::LoopKind::None) {
      ++run.events[std::string(fusion::loopKindName(r.loop.kind)) + (r.loop.deformed ? " (deformed)" : " (agreed)")];
      run.event_ms.push_back(r.loop.ms);
      if (r.loop.deformed) run.deformed_ms.push_back(r.loop.ms), run.deformed_cost += r.loop.cost;
      if (!quiet)
        std::fprintf(stderr, "\n  frame %d: %s loop (%s, correction %.1f mm / %.2f deg, %.0f ms)", r.index,
                     fusion::loopKindName(r.loop.kind), r.loop.deformed ? "map deformed" : "models agreed",
                     1e3 * r.loop.correction_m, r.loop.correction_deg, r.loop.ms);
    }
    if (!quiet && (k + 1) % 25 == 0) std::fprintf(stderr, "\r  frame %d/%d", k + 1, frames);
  }
  std::fprintf(stderr, "\n");
  VKL_CHECK(!run.frame_ms.empty()) << "bench: no frames";
  const auto& corrected = engine.trajectory();
  for (size_t i = 0; i < timestamps.size(); ++i) run.trajectory.poses.push_back({timestamps[i], corrected[i]});
  run.map = engine.downloadMap();
  run.kernels = profiler.kernelTimes();
  return run;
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
    const std::pair<const char*, double> steps[] = {
        {"inactive prediction + readback", c.inactive}, {"registration (model-to-model ICP)", c.registration},
        {"map download", c.map_download},               {"graph nodes + constraints", c.graph},
        {"Ceres solve", c.solve},                       {"GPU node weights + deformation", c.deform},
        {"trajectory + keyframe poses", c.poses},       {"reactivation", c.reactivate}};
    for (const auto& [name, ms] : steps) std::printf("  %-36s %9.1f ms\n", name, k * ms);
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
    for (int i = begin; i < end && !g_interrupted; ++i) writer.write(readDownsampled(log, size_t(i), downsample));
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

struct BenchFuseOptions {
  bool kernels = false;  // time every dispatch too
  std::string reader = "auto";  // auto | thread | inline: where frames are decoded
  Open3dPeerOptions open3d;
};

void benchFuse(const GlobalOptions& global, const FuseOptions& o, const BenchFuseOptions& bo) {
  const Open3dPeerOptions& peer = bo.open3d;
  auto log = io::openLog(o.log, o.log_options);
  gpu::Context ctx(contextOptions(global));
  const Intrinsics K = fusedIntrinsics(*log, o.downsample);
  gpu::Profiler profiler(ctx);
  profiler.setKernelTiming(bo.kernels);
  const int end = o.frames < 0 ? int(log->size()) : std::min(int(log->size()), o.start + o.frames);
  std::optional<PeerFolder> peer_folder;
  std::optional<InterleavedPeer> interleaved;
  if (!peer.python.empty()) {
    peer_folder.emplace(*log, K, o.start, end, o.downsample);
    if (peer.interleave > 0 && !g_interrupted) interleaved.emplace(peer, *peer_folder);
  }
  auto beforeFrame = [&](int k) {
    if (interleaved) interleaved->beforeFrame(k);
  };
  // An interleaved peer's turn lines show the progress; vklabel's own counter would run into them.
  const bool quiet = o.quiet || interleaved.has_value();
  // inline: each frame is decoded before its timers start and not during fusion, as the Open3D
  // peer does; the default on a CPU device, where a decoder thread takes cores from the fusion
  // kernels. thread: on a reader thread during fusion, as `fuse` does; the default on a GPU,
  // which would otherwise idle between frames and clock down (docs/benchmarks.md).
  const bool inline_reader =
      bo.reader == "inline" || (bo.reader == "auto" && ctx.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU);
  const BenchRun run = [&] {  // the reader thread is joined before the peer reads the log again
    if (inline_reader)
      return runBench(ctx, profiler, K, configFor(o), end - o.start,
                      [&](int k) {
                        beforeFrame(k);
                        return readDownsampled(*log, size_t(o.start + k), o.downsample);
                      },
                      quiet);
    io::FramePrefetcher frames(*log, size_t(o.start), size_t(end), 4, downsampler(o.downsample));
    return runBench(ctx, profiler, K, configFor(o), end - o.start,
                    [&](int k) {
                      beforeFrame(k);
                      return frames.next();
                    },
                    quiet);
  }();
  const size_t n = run.frame_ms.size();
  std::printf("device: %s (%s)\n", ctx.info().name.c_str(), ctx.info().driver.c_str());
  std::printf("log: %s, %zu frames at %dx%d; frames decoded %s\n", o.log.c_str(), n, K.width, K.height,
              inline_reader ? "before each frame's timers (--frame-reader inline)"
                            : "on a reader thread during fusion (--frame-reader thread)");
  std::printf("wall time per frame (upload, GPU work, CPU solves, readbacks): median %.2f ms, p99 %.2f ms\n",
              percentile(run.frame_ms, 0.5), percentile(run.frame_ms, 0.99));
  std::printf("GPU time per frame (timestamps): median %.2f ms, p99 %.2f ms\n", percentile(run.gpu_ms, 0.5),
              percentile(run.gpu_ms, 0.99));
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
  std::printf("surfels: %u, %zu bytes per surfel, map %.1f MiB (capacity %u surfels = %.1f MiB, x2 buffers)\n",
              run.surfels, fusion::FusionEngine::kBytesPerSurfel,
              double(run.surfels) * fusion::FusionEngine::kBytesPerSurfel / (1 << 20), o.capacity,
              double(o.capacity) * fusion::FusionEngine::kBytesPerSurfel / (1 << 20));
  if (peer_folder && !g_interrupted) {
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

// What bench loop fuses twice (loop closure on, then off), with its truth.
struct LoopSequence {
  std::string name;
  Intrinsics K;
  fusion::FusionConfig config;
  int frames = 0;
  std::function<Frame(int)> frame;
  Trajectory truth;
  ImageF32 first_depth;  // exact depth of the first frame (the fusion world is that camera)
};

// Issue #7's acceptance: ATE with and without loop closure, the pose error over the loop, and
// the map against the exact depth of the first frame: all stable surfels in its view, and
// those created in the last quarter of the frames, on the way back (without loop closure a
// second copy of the start, offset by the drift).
void benchLoop(gpu::Context& ctx, LoopSequence seq, bool quiet) {
  gpu::Profiler profiler(ctx);
  fusion::FusionConfig off_config = seq.config;
  off_config.loop_closure = false;
  std::fprintf(stderr, "vklabel bench loop: %s, %d frames at %dx%d on %s, loop closure on, then off\n",
               seq.name.c_str(), seq.frames, seq.K.width, seq.K.height, ctx.info().name.c_str());
  const BenchRun with = runBench(ctx, profiler, seq.K, seq.config, seq.frames, seq.frame, quiet);
  const BenchRun without = runBench(ctx, profiler, seq.K, off_config, seq.frames, seq.frame, quiet);
  const uint32_t return_from = uint32_t(3 * with.frame_ms.size() / 4);
  struct Measure {
    double ate = 0, loop_error = 0;
    std::vector<double> stable, back;
  };
  auto measure = [&](const BenchRun& run) {
    Measure m;
    const auto ate = eval::computeAte(seq.truth, run.trajectory);
    m.ate = ate.translation.rmse;
    // The pose error over the loop: the last pose relative to the first, against the truth's.
    const auto &first = ate.pairs.front(), &last = ate.pairs.back();
    const Eigen::Isometry3d G =
        seq.truth.poses[first.gt].T_world_camera.inverse() * seq.truth.poses[last.gt].T_world_camera;
    const Eigen::Isometry3d P =
        run.trajectory.poses[first.est].T_world_camera.inverse() * run.trajectory.poses[last.est].T_world_camera;
    m.loop_error = (G.inverse() * P).translation().norm();
    // The world is the first camera as tracked (the truth's frame), whatever the loop closure
    // did to that pose afterwards.
    const Eigen::Isometry3d world = Eigen::Isometry3d::Identity();
    m.stable = eval::surfelToDepthDistances(run.map, seq.first_depth, seq.K, world,
                                            {.min_confidence = seq.config.confidence_threshold});
    m.back = eval::surfelToDepthDistances(
        run.map, seq.first_depth, seq.K, world,
        {.min_confidence = seq.config.prediction_min_confidence, .min_init_time = return_from});
    return m;
  };
  const Measure a = measure(with), b = measure(without);
  std::printf("device: %s (%s)\n", ctx.info().name.c_str(), ctx.info().driver.c_str());
  std::printf("sequence: %s, %zu frames at %dx%d\n", seq.name.c_str(), with.frame_ms.size(), seq.K.width, seq.K.height);
  printLoopEvents(with, seq.config);
  std::printf("wall time per frame with / without loop closure: median %.2f / %.2f ms, p99 %.2f / %.2f ms\n",
              percentile(with.frame_ms, 0.5), percentile(without.frame_ms, 0.5), percentile(with.frame_ms, 0.99),
              percentile(without.frame_ms, 0.99));
  auto q = [](const std::vector<double>& v, double p) { return 1e3 * eval::sortedQuantile(v, p); };
  char back_label[96];
  std::snprintf(back_label, sizeof(back_label), "surfels in the first view created from frame %u (the return)",
                return_from);
  std::printf("%-60s %14s %14s\n", "", "loop closure", "without");
  std::printf("%-60s %14u %14u\n", "surfels at the end", with.surfels, without.surfels);
  std::printf("%-60s %14.2f %14.2f\n", "ATE RMSE (corrected trajectory), mm", 1e3 * a.ate, 1e3 * b.ate);
  std::printf("%-60s %14.2f %14.2f\n", "pose error over the loop (last vs first frame), mm", 1e3 * a.loop_error,
              1e3 * b.loop_error);
  std::printf("%-60s %14zu %14zu\n", "stable surfels in the first view", a.stable.size(), b.stable.size());
  std::printf("%-60s %6.1f / %5.1f %6.1f / %5.1f\n", "  to the true surface, median / 90 %, mm", q(a.stable, 0.5),
              q(a.stable, 0.9), q(b.stable, 0.5), q(b.stable, 0.9));
  std::printf("%-60s %14zu %14zu\n", back_label, a.back.size(), b.back.size());
  std::printf("%-60s %6.1f / %5.1f %6.1f / %5.1f\n", "  to the true surface, median / 90 %, mm", q(a.back, 0.5),
              q(a.back, 0.9), q(b.back, 0.5), q(b.back, 0.9));
  // Issue #7: the ATE at least halved; the map at the loop within 5 mm of the truth (with
  // fewer than 100 surfels created on the return there, no second surface to measure).
  const double reduction = 1.0 - a.ate / b.ate;
  const bool map_ok = eval::sortedQuantile(a.stable, 0.5) <= 0.005 &&
                      (a.back.size() < 100 || eval::sortedQuantile(a.back, 0.5) <= 0.005);
  std::printf("acceptance (issue #7): ATE reduced by %.0f %% (>= 50 %%: %s); surfel-to-truth at the loop "
              "<= 5 mm: %s\n", 100.0 * reduction, reduction >= 0.5 ? "yes" : "no", map_ok ? "yes" : "no");
}

struct BenchLoopOptions {
  FuseOptions fuse;  // a synth scene folder in fuse.log, or empty: the LoopRoom sequence
  int frames = 90, width = 160, height = 120;
  uint32_t noise_seed = 0;
};

// The LoopRoom sequence (synth.h) fused as tests/fusion/loop_closure_test.cpp does, or the log of
// a `vklabel synth` scene folder with its fusion options.
void benchLoop(const GlobalOptions& global, const BenchLoopOptions& o) {
  gpu::Context ctx(contextOptions(global));
  LoopSequence seq;
  std::unique_ptr<synth::LoopRoom> room;
  std::unique_ptr<io::FrameSource> log;
  if (o.fuse.log.empty()) {
    // 0.75 x the width as focal length: a 67-degree field of view, as the test's 160x120 camera.
    seq.K = Intrinsics{o.width, o.height, 0.75 * o.width, 0.75 * o.width, 0.5 * (o.width - 1), 0.5 * (o.height - 1)};
    room = std::make_unique<synth::LoopRoom>(ctx, seq.K, o.noise_seed);
    const std::vector<Eigen::Isometry3d> path = synth::LoopRoom::path(o.frames);
    seq.name = "LoopRoom (a full turn on the spot)";
    seq.frames = int(path.size());
    for (size_t i = 0; i < path.size(); ++i) seq.truth.poses.push_back({double(i) / 30.0, path[i]});
    seq.frame = [&room, path](int k) { return room->frame(path[size_t(k)], k); };
    seq.first_depth = room->frame(path.front(), 0, false).depth;
    seq.config = configFor(o.fuse, fusion::useLoopRoomSettings);
  } else {
    const FuseOptions& f = o.fuse;
    const fs::path scene(f.log);
    log = io::openLog((scene / "log").string(), f.log_options);
    const auto gt = log->groundTruth();
    VKL_CHECK(gt && gt->size() >= 3) << f.log << "/log: no ground-truth trajectory (groundtruth.txt)";
    char name[32];
    std::snprintf(name, sizeof(name), "%06d-depth.png", f.start);
    const fs::path truth_path = scene / "gt" / name;
    VKL_CHECK(fs::exists(truth_path)) << truth_path.string() << ": missing (vklabel synth writes it)";
    Frame first;
    first.intrinsics = log->camera().intrinsics;
    const ImageU16 exact = io::readPngU16(truth_path.string());
    first.depth = ImageF32(exact.width, exact.height);
    for (size_t i = 0; i < exact.data.size(); ++i)
      first.depth.data[i] = float(exact.data[i] / log->camera().depth_units_per_metre);
    seq.first_depth = io::downsampleFrame(first, f.downsample).depth;
    seq.name = f.log;
    seq.K = fusedIntrinsics(*log, f.downsample);
    seq.config = configFor(f);
    seq.frames = (f.frames < 0 ? int(log->size()) : std::min(int(log->size()), f.start + f.frames)) - f.start;
    seq.truth = *gt;
    seq.frame = [&log, f](int k) { return readDownsampled(*log, size_t(f.start + k), f.downsample); };
  }
  seq.config.loop_closure = true;
  benchLoop(ctx, std::move(seq), o.fuse.quiet);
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

void registerBenchLoop(CLI::App& bench, const GlobalOptions& global) {
  static BenchLoopOptions o;
  CLI::App* sub = bench.add_subcommand(
      "loop", "Loop closure on a loop with ground truth, fused with and without loop closure: ATE, pose error over "
              "the loop, the map against the exact depth of the first frame (all stable surfels and those fused on "
              "the return), loop events and their cost by step. Without SCENE: the LoopRoom sequence (a full turn "
              "on the spot in a room with objects, Kinect-like noise) as the loop-closure test fuses it; with "
              "SCENE: the log of a `vklabel synth` scene folder (e.g. --orbit-degrees 360)");
  sub->add_option("scene", o.fuse.log, "Scene folder written by vklabel synth (log/, gt/); empty: LoopRoom");
  sub->add_option("--room-frames", o.frames, "LoopRoom: frames per turn")->check(CLI::Range(8, 100000));
  sub->add_option("--room-width", o.width, "LoopRoom: image width")->check(CLI::Range(32, 4096));
  sub->add_option("--room-height", o.height, "LoopRoom: image height")->check(CLI::Range(32, 4096));
  sub->add_option("--noise-seed", o.noise_seed,
                  "LoopRoom: another draw of the depth noise (0: the one the test judges issue #7's ATE bar on)");
  addFusionOptions(sub, o.fuse);
  sub->callback([&global] { benchLoop(global, o); });
}

void registerBenchFuse(CLI::App& bench, const GlobalOptions& global) {
  static FuseOptions o;
  static BenchFuseOptions bo;
  CLI::App* sub = bench.add_subcommand(
      "fuse", "Fusion speed on a log: wall and GPU ms/frame (median, p99), GPU time per stage, loop-closure events "
              "and cost per event, ATE when the log has ground truth, surfels, memory; with --open3d, Open3D's "
              "dense SLAM on the same frames in the same run");
  sub->add_option("log", o.log, "RGB-D log")->required();
  addFusionOptions(sub, o);
  sub->add_flag("--kernels", bo.kernels,
               "Also time every compute dispatch on its own and print GPU time per kernel (adds a little time)");
  sub->add_option("--frame-reader", bo.reader,
                  "Where frames are decoded: 'thread' (a reader thread during fusion, as `vklabel fuse` does), "
                  "'inline' (each frame before its timers start, as the Open3D peer does) or 'auto' (inline on a "
                  "CPU device, whose cores the fusion kernels use; thread on a GPU, which would clock down between "
                  "frames otherwise)")
      ->check(CLI::IsMember({"auto", "thread", "inline"}))
      ->capture_default_str();
  sub->add_option("--open3d", bo.open3d.python,
                  "Python with open3d (pip install open3d): runs tools/bench_open3d.py, Open3D's tensor slam.Model, "
                  "on the same frames (the peer), taking turns with vklabel (--interleave), and prints its ms/frame, "
                  "ATE and the ratios");
  sub->add_option("--open3d-script", bo.open3d.script, "Path of bench_open3d.py");
  sub->add_option("--open3d-voxel", bo.open3d.voxel_m, "The peer's TSDF voxel size in metres")
      ->check(CLI::PositiveNumber);
  sub->add_option("--interleave", bo.open3d.interleave,
                  "With --open3d: vklabel and the peer take turns of this many frames each, so that both see the "
                  "machine at the same speed (a shared machine's drifts by tens of percent within minutes); also "
                  "prints the ratio per turn. 0: the peer runs after vklabel")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->callback([&global] { benchFuse(global, o, bo); });
}

}  // namespace vklabel::cli
