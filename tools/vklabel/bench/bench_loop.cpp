// vklabel bench loop [SCENE]: loop closure measured on a loop with ground truth, fused with and
// without it: the synthetic LoopRoom (issue #7's acceptance), a `vklabel synth` scene, or a real
// log played as a loop (--sequence, issue #25's acceptance).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>

#include "core/eval/map_metrics.h"
#include "core/eval/trajectory_metrics.h"
#include "core/fusion/fuse_job.h"
#include "core/io/frame_ops.h"
#include "core/io/image_io.h"
#include "core/io/sequence_view.h"
#include "core/synth/synth.h"
#include "core/types/error.h"
#include "tools/vklabel/bench/bench_fuse.h"
#include "tools/vklabel/bench/bench.h"
#include "tools/vklabel/bench/loop_sequences.h"
#include "tools/vklabel/fuse_options.h"
#include "tools/vklabel/gpu_options.h"

namespace vklabel::cli {

namespace fs = std::filesystem;

namespace {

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
  std::string sequence;  // a real log in fuse.log played in this order (loopSequenceFrames)
  int stride = 1;        // every stride-th frame of the sequence
  FrameReading reading;  // --sequence: where its frames are decoded
};

// Issue #25's acceptance on a real log played as a loop: loops fired, ATE with and without loop
// closure, one surface at the revisit, every accepted event against the truth, recovery after
// jumps.
void benchRealLoop(gpu::Context& ctx, const BenchLoopOptions& o) {
  const FuseOptions& f = o.fuse;
  std::vector<size_t> order = loopSequenceFrames(o.sequence);
  if (o.stride > 1) {
    std::vector<size_t> thinned;
    for (size_t k = 0; k < order.size(); k += size_t(o.stride)) thinned.push_back(order[k]);
    order = std::move(thinned);
  }
  auto open = [&] {
    auto base = io::openLog(f.log, f.log_options);
    const double fps = base->camera().fps > 0 ? base->camera().fps : 30.0;
    return io::sequenceView(std::move(base), order, fps);
  };
  auto log = open();
  const auto truth = log->groundTruth();
  VKL_CHECK(truth && truth->size() == order.size())
      << f.log << ": --sequence needs a ground-truth pose for every frame it plays (" << (truth ? truth->size() : 0)
      << " of " << order.size() << ")";
  const Intrinsics K = fusion::fusedIntrinsics(*log, f.downsample);
  fusion::FusionConfig config = configFor(f);
  config.loop_closure = true;
  fusion::FusionConfig off_config = config;
  off_config.loop_closure = false;
  const int n = int(order.size());
  std::fprintf(stderr, "vklabel bench loop: %s as '%s' (%d frames, stride %d) at %dx%d on %s, loop closure on, then "
               "off\n", f.log.c_str(), o.sequence.c_str(), n, o.stride, K.width, K.height, ctx.info().name.c_str());
  gpu::Profiler profiler(ctx);
  const BenchRun with =
      runBenchOnLog(ctx, profiler, K, config, *log, 0, size_t(n), f.downsample, open, o.reading, f.quiet);
  const BenchRun without =
      runBenchOnLog(ctx, profiler, K, off_config, *log, 0, size_t(n), f.downsample, open, o.reading, f.quiet);
  const uint32_t way_out = uint32_t(wayOutLength(order, size_t(o.stride)));

  std::printf("device: %s (%s)\n", ctx.info().name.c_str(), ctx.info().driver.c_str());
  std::printf("sequence: %s as '%s', %d frames (stride %d; the way out: the first %u) at %dx%d; frames decoded %s\n",
              f.log.c_str(), o.sequence.c_str(), n, o.stride, way_out, K.width, K.height, frameReadingLine(with).c_str());
  printLoopEvents(with, config);
  // Why the checks that reached a registration were refused (the coverage test ends most others).
  std::map<std::string, std::vector<std::string>> refused;  // reason -> the attempts' full notes
  for (const fusion::FrameResult& r : with.results) {
    // The local check's note, then the global one's (FusionEngine joins them with " | ").
    for (size_t begin = 0; begin < r.loop.rejected.size();) {
      const size_t end = std::min(r.loop.rejected.find(" | ", begin), r.loop.rejected.size());
      const std::string note = r.loop.rejected.substr(begin, end - begin);
      begin = end + 3;
      if (note.find("too little of the inactive") == std::string::npos)
        refused[note.substr(0, note.find(" ("))].push_back("frame " + std::to_string(r.index) + ": " + note);
    }
  }
  for (const auto& [why, notes] : refused) {
    std::printf("  refused %zu times: %s; e.g. %s\n", notes.size(), why.c_str(), notes[notes.size() / 2].c_str());
    if (!f.quiet)
      for (const std::string& n : notes) std::fprintf(stderr, "    %s\n", n.c_str());
  }
  const std::vector<EventCheck> checks = checkLoopEvents(with, order, *truth, size_t(o.stride));
  int wrong = 0, wrong_deformed = 0;
  for (const EventCheck& c : checks) {
    wrong += c.wrong, wrong_deformed += c.wrong && c.deformed;
    if (c.wrong || !f.quiet)
      std::printf("  event at frame %d (log frame %zu): %s%s, pose error %.1f mm / %.2f deg (reference %.1f mm / "
                  "%.2f deg)%s\n", c.frame, order[size_t(c.frame)], c.kind.c_str(), c.deformed ? ", deformed" : "",
                  1e3 * c.after.m, c.after.deg, 1e3 * c.reference.m, c.reference.deg, c.wrong ? ": WRONG" : "");
  }
  std::printf("wrong events (pose moved away from the truth by > 30 mm or 3 deg): %d, of them deforming: %d\n", wrong,
              wrong_deformed);
  const std::vector<JumpRecovery> jumps = jumpRecoveries(with, order, *truth, size_t(o.stride));
  for (const JumpRecovery& j : jumps)
    std::printf("jump at frame %d (log frame %zu -> %zu): %s after %d frames; %d frames fused > 10 cm from the "
                "truth before\n", j.at, order[size_t(j.at) - 1], order[size_t(j.at)],
                j.frames < 0 ? "never recovered" : "recovered", j.frames, j.fused_wrong);
  const double ate_on = eval::computeAte(*truth, with.trajectory).translation.rmse;
  const double ate_off = eval::computeAte(*truth, without.trajectory).translation.rmse;
  const TrajectorySplit split_on = splitTrajectoryError(with, order, *truth, way_out, size_t(o.stride));
  const TrajectorySplit split_off = splitTrajectoryError(without, order, *truth, way_out, size_t(o.stride));
  const std::vector<double> d_on = revisitSurfaceDistances(with.map, way_out);
  const std::vector<double> d_off = revisitSurfaceDistances(without.map, way_out);
  auto q = [](const std::vector<double>& v, double p) { return v.empty() ? 0.0 : 1e3 * eval::sortedQuantile(v, p); };
  std::printf("%-62s %14s %14s\n", "", "loop closure", "without");
  std::printf("%-62s %14u %14u\n", "surfels at the end", with.surfels, without.surfels);
  std::printf("%-62s %14.2f %14.2f\n", "ATE RMSE (corrected trajectory), mm", 1e3 * ate_on, 1e3 * ate_off);
  std::printf("%-62s %6.1f / %5.1f %6.1f / %5.1f\n", "  of it the way out / the way back (one alignment), mm",
              1e3 * split_on.way_out_m, 1e3 * split_on.way_back_m, 1e3 * split_off.way_out_m,
              1e3 * split_off.way_back_m);
  if (split_on.revisits == 0)
    std::printf("%-62s %29s\n", "way back against the first visit of each frame, RMSE mm", "n/a (no frame revisited)");
  else
    std::printf("%-62s %14.2f %14.2f\n", "way back against the first visit of each frame, RMSE mm",
                1e3 * split_on.revisit_m, 1e3 * split_off.revisit_m);
  std::printf("%-62s %14zu %14zu\n", "surfels of the way back beside a way-out surfel (sampled)", d_on.size(),
              d_off.size());
  std::printf("%-62s %6.1f / %5.1f %6.1f / %5.1f\n", "  distance to the way-out surface, median / 90 %, mm",
              q(d_on, 0.5), q(d_on, 0.9), q(d_off, 0.5), q(d_off, 0.9));
  std::printf("wall time per frame with / without loop closure: median %.2f / %.2f ms, p99 %.2f / %.2f ms\n",
              percentile(with.frame_ms, 0.5), percentile(without.frame_ms, 0.5), percentile(with.frame_ms, 0.99),
              percentile(without.frame_ms, 0.99));
  std::printf("end to end (frames read and decoded included) with / without loop closure: %.1f / %.1f frames/s\n",
              double(n) / with.total_s, double(n) / without.total_s);
  std::printf("GPU time per frame with loop closure: median %.2f ms, p99 %.2f ms\n", percentile(with.gpu_ms, 0.5),
              percentile(with.gpu_ms, 0.99));
  printDeviceSpeed(with);
  // Which frames make the p99: those with an event, those whose check reached a registration
  // and was refused, and the rest (a coverage test at most).
  std::map<std::string, std::vector<double>> gpu_by_check;
  for (size_t k = 0; k < with.results.size() && k < with.gpu_ms.size(); ++k) {
    const fusion::LoopEvent& e = with.results[k].loop;
    gpu_by_check[e.kind != fusion::LoopKind::None ? "an event"
                 : e.cost.registration > 0    ? "a registration, refused"
                                              : "no registration"].push_back(with.gpu_ms[k]);
  }
  for (const auto& [what, ms] : gpu_by_check)
    std::printf("  frames with %s: %zu, GPU median %.2f ms, p99 %.2f ms, max %.2f ms\n", what.c_str(), ms.size(),
                percentile(ms, 0.5), percentile(ms, 0.99), *std::max_element(ms.begin(), ms.end()));
  int closed = 0;
  for (const auto& [kind, count] : with.events) closed += kind.starts_with("relocalised") ? 0 : count;
  for (const JumpRecovery& j : jumps)
    std::printf("acceptance (issue #25), jump at frame %d: relocalised within 10 frames: %s; fused nowhere wrong "
                "(no second map): %s\n", j.at, j.frames >= 0 && j.frames <= 10 ? "yes" : "no",
                j.fused_wrong == 0 ? "yes" : "no");
  std::printf("acceptance (issue #25): loops closed %d (>= 1: %s); ATE with / without %.0f %% (<= 70 %%: %s); "
              "one surface at the revisit (median <= 5 mm): %s; no wrong event: %s\n", closed,
              closed >= 1 ? "yes" : "no", 100.0 * ate_on / ate_off, ate_on <= 0.7 * ate_off ? "yes" : "no",
              !d_on.empty() && eval::sortedQuantile(d_on, 0.5) <= 0.005 ? "yes" : "no", wrong == 0 ? "yes" : "no");
}

// The LoopRoom sequence (synth.h) fused as tests/fusion/loop/loop_closure_test.cpp does, or the log of
// a `vklabel synth` scene folder with its fusion options.
void benchLoop(const GlobalOptions& global, const BenchLoopOptions& o) {
  gpu::Context ctx(contextOptions(global));
  if (!o.sequence.empty()) {
    VKL_CHECK(!o.fuse.log.empty()) << "bench loop --sequence " << o.sequence
                                   << ": give the log to play (e.g. ../shared/data/7scenes-redkitchen-seq01)";
    return benchRealLoop(ctx, o);
  }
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
    seq.K = fusion::fusedIntrinsics(*log, f.downsample);
    seq.config = configFor(f);
    seq.frames = (f.frames < 0 ? int(log->size()) : std::min(int(log->size()), f.start + f.frames)) - f.start;
    seq.truth = *gt;
    seq.frame = [&log, f](int k) { return readDownsampled(*log, size_t(f.start + k), f.downsample); };
  }
  seq.config.loop_closure = true;
  benchLoop(ctx, std::move(seq), o.fuse.quiet);
}

}  // namespace

void registerBenchLoop(CLI::App& bench, const GlobalOptions& global) {
  auto o = std::make_shared<BenchLoopOptions>();
  CLI::App* sub = bench.add_subcommand(
      "loop", "Loop closure on a loop with ground truth, fused with and without loop closure: ATE, pose error over "
              "the loop, the map against the exact depth of the first frame (all stable surfels and those fused on "
              "the return), loop events and their cost by step. Without SCENE: the LoopRoom sequence (a full turn "
              "on the spot in a room with objects, Kinect-like noise) as the loop-closure test fuses it; with "
              "SCENE: the log of a `vklabel synth` scene folder (e.g. --orbit-degrees 360)");
  sub->add_option("scene", o->fuse.log,
                  "Scene folder written by vklabel synth (log/, gt/); with --sequence a log with ground truth; empty: "
                  "LoopRoom");
  sub->add_option("--sequence", o->sequence,
                  std::string("Play the log SCENE as a loop: a preset, ") + loopSequencePresets() +
                      ", or a frame list such as 0-300,120-0; fused with and without loop closure and judged "
                      "against the log's ground truth (issue #25)");
  sub->add_option("--stride", o->stride, "--sequence: every N-th frame of it (a quicker, coarser loop)")
      ->check(CLI::Range(1, 10))
      ->capture_default_str();
  sub->add_option("--room-frames", o->frames, "LoopRoom: frames per turn")->check(CLI::Range(8, 100000));
  sub->add_option("--room-width", o->width, "LoopRoom: image width")->check(CLI::Range(32, 4096));
  sub->add_option("--room-height", o->height, "LoopRoom: image height")->check(CLI::Range(32, 4096));
  sub->add_option("--noise-seed", o->noise_seed,
                  "LoopRoom: another draw of the depth noise (0: the one the test judges issue #7's ATE bar on)");
  addFusionOptions(sub, o->fuse);
  addFrameReadingOptions(sub, o->reading);
  sub->callback([&global, o] { benchLoop(global, *o); });
}

}  // namespace vklabel::cli
