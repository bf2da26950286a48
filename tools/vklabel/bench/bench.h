#pragma once
// The benchmarks behind `vklabel bench ...` (docs/benchmarks.md), each added to the `bench`
// subcommand by registerBench (tools/vklabel/cmd_bench.cpp).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <vector>

#include "core/types/intrinsics.h"
#include "tools/vklabel/commands.h"

namespace vklabel::cli {

// The benchmarks' camera: a Kinect's focal length (525 px at 640 wide) scaled to `width`, the
// principal point at the image centre.
inline Intrinsics benchIntrinsics(int width, int height) {
  return {width, height, 525.0 * width / 640.0, 525.0 * width / 640.0, (width - 1) / 2.0, (height - 1) / 2.0};
}

// The middle of repeated timings (the upper one of an even count); 0 for none.
inline double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// The median time of the same work over the first and the last quarter of a run's repetitions
// (zeros for fewer than 8). Timestamps measure the device at whatever speed it runs, and that
// speed changes: an NVIDIA driver lowers the clock of a GPU kept mostly idle for a few seconds
// (docs/benchmarks.md, "The GPU's clock"), a CPU device shares its cores.
struct QuarterMedians {
  double first_ms = 0, last_ms = 0;
};
inline QuarterMedians quarterMedians(const std::vector<double>& same_work_ms) {
  if (same_work_ms.size() < 8) return {};
  const auto& v = same_work_ms;
  const auto q = long(v.size() / 4);
  return {median({v.begin(), v.begin() + q}), median({v.end() - q, v.end()})};
}

void registerBenchKernels(CLI::App& bench, const GlobalOptions& global);
void registerBenchFuse(CLI::App& bench, const GlobalOptions& global);
void registerBenchLoop(CLI::App& bench, const GlobalOptions& global);
void registerBenchRender(CLI::App& bench, const GlobalOptions& global);
void registerBenchIcp(CLI::App& bench, const GlobalOptions& global);
void registerBenchMesh(CLI::App& bench, const GlobalOptions& global);
void registerBenchGraph(CLI::App& bench, const GlobalOptions& global);

}  // namespace vklabel::cli
