#pragma once
// What `bench fuse` and `bench loop` share: one timed pass of the fusion engine over a sequence,
// and its loop-closure report.
#include <array>
#include <functional>
#include <memory>
#include <map>
#include <string>
#include <vector>

#include "core/fusion/fusion_engine.h"
#include "CLI/CLI.hpp"
#include "core/gpu/context.h"
#include "core/gpu/timing.h"
#include "core/io/frame_source.h"
#include "core/types/surfel_map.h"
#include "core/types/trajectory.h"

namespace vklabel::cli {

// The value at quantile q (0..1) of v, nearest rank; 0 for none.
double percentile(std::vector<double> v, double q);

// One benchmark pass of the engine over the chosen frames.
struct BenchRun {
  std::vector<double> frame_ms, gpu_ms, loop_check_ms, event_ms, deformed_ms;
  std::vector<double> input_ms;  // per frame, getting it: decoding it inline or waiting for a reader thread
  std::vector<double> submits, waits;  // per frame, queue submissions and CPU waits for the GPU
  // Per frame, the engine's CPU wall time per step (FrameResult::ms_*), by step name.
  std::map<std::string, std::vector<double>> step_ms;
  double total_s = 0;  // wall time of the whole pass, frames read included (end to end)
  size_t reader_threads = 0;  // runBenchOnLog's reader threads; 0: each frame decoded before its timers
  uint32_t max_surfels = 0;  // the largest map during the pass
  std::map<std::string, std::vector<double>> gpu_stage_ms;  // per GPU stage, per frame it ran in
  std::map<std::string, gpu::KernelTime> kernels;  // summed over all frames (kernel profiling)
  std::map<std::string, int> events;         // per kind of loop event
  fusion::LoopCost deformed_cost;            // summed over the events that deformed the map
  int lost = 0;
  std::array<double, 3> track_steps{};  // Gauss-Newton steps per pyramid level, summed over tracked frames
  int tracked = 0;
  uint32_t surfels = 0;
  Trajectory trajectory;  // as corrected by every loop closure
  std::vector<fusion::FrameResult> results;  // per frame, as the engine returned it (pose at that time)
  SurfelMap map;
};

// `frame(k)` gives the k-th of `frames` frames; it is read (decoded, rendered) before the frame's
// timing starts, and its time counted in input_ms and total_s.
BenchRun runBench(gpu::Context& ctx, gpu::Profiler& profiler, const Intrinsics& K, const fusion::FusionConfig& config, int frames,
                  const std::function<Frame(int)>& frame, bool quiet);

// Where a benchmark decodes a log's frames (--frame-reader, --reader-threads). inline: each frame
// before its timers start, as the Open3D peer does; the default on a CPU device, where decoder
// threads take cores from the fusion kernels. thread: on reader threads during fusion, as
// `vklabel fuse` does; the default on a GPU, which would otherwise idle between frames and clock
// down (docs/benchmarks.md, "The GPU's clock").
struct FrameReading {
  std::string reader = "auto";  // auto | thread | inline
  int threads = 0;              // reader threads (0: one per core)
};
void addFrameReadingOptions(CLI::App* sub, FrameReading& reading);

// runBench over frames [first, end) of `log`, downsampled by `downsample`, read as `reading`
// says; `open` opens another copy of the log for each reader thread past the first, and
// before(k), when given, runs before frame k is taken.
BenchRun runBenchOnLog(gpu::Context& ctx, gpu::Profiler& profiler, const Intrinsics& K,
                       const fusion::FusionConfig& config, io::FrameSource& log, size_t first, size_t end,
                       int downsample, const std::function<std::unique_ptr<io::FrameSource>()>& open,
                       const FrameReading& reading, bool quiet, const std::function<void(int)>& before = {});
// Where the run's frames were decoded, e.g. "on 16 reader threads during fusion (--frame-reader thread)".
std::string frameReadingLine(const BenchRun& run);

// Whether the device kept its speed over the run, from the stage whose work is the same every
// frame (preprocessing, per pixel): a line, and a warning when the last quarter's frames took
// more than 1.25x or less than 0.8x the first quarter's.
void printDeviceSpeed(const BenchRun& run);

// The run's loop events and their cost by step, its lost frames and Gauss-Newton steps.
void printLoopEvents(const BenchRun& run, const fusion::FusionConfig& config);

// Frame i of the log as fusion takes it (downsampled by `factor`), read on the calling thread.
Frame readDownsampled(io::FrameSource& log, size_t i, int factor);

}  // namespace vklabel::cli
