#pragma once
// Reductions and compaction: the data-parallel primitives the tracker and the surfel map need.
// Their CPU references are in core/kernels/reference (linked by tests only).
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "core/gpu/buffer.h"
#include "core/gpu/context.h"
#include "core/gpu/pipeline.h"
#include "core/kernels/layout.h"

namespace vklabel::kernels {

// One Gauss-Newton row per pixel: Jacobian (6), residual, weight (w <= 0: pixel has no term).
struct NormalEquationRow {
  float J[6];
  float residual;
  float weight;
};
static_assert(sizeof(NormalEquationRow) == 8 * sizeof(float));

// The 6x6 system sum w J J^T x = -sum w J r, accumulated in double on the CPU side.
struct NormalEquations {
  Eigen::Matrix<double, 6, 6> JtJ = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> Jtr = Eigen::Matrix<double, 6, 1>::Zero();
  double weighted_residual_sq = 0.0;
  uint64_t count = 0;  // rows with w > 0
  // A second kind of term summed into the same system (the tracker's photometric rows).
  double secondary_residual_sq = 0.0;
  uint64_t secondary_count = 0;
};

// Workgroups of a reduction's first pass on this device: fixed per device, so the summation
// order, and the result, is the same run to run. A GPU gets enough to fill it; a CPU device
// (lavapipe) a few, because it runs each workgroup on one thread and pays for every workgroup
// that waits at a barrier, even with nothing to sum (docs/benchmarks.md, "Fusion").
uint32_t reduceGroups(const gpu::Context& ctx);

class NormalEquationReducer {
 public:
  NormalEquationReducer(const gpu::Context& ctx);
  // Records both passes; the result lands in `out` (VKL_REDUCE_STRIDE floats).
  void record(VkCommandBuffer cmd, const gpu::Buffer<NormalEquationRow>& rows, uint32_t count,
              gpu::Buffer<float>& out) const;
  // Unpacks a reduced system (VKL_REDUCE_VALUES floats, layout in core/kernels/layout.h).
  static NormalEquations unpack(const std::vector<float>& values);
  gpu::Buffer<float>& partials() const { return partials_; }

 private:
  const gpu::Context& ctx_;
  uint32_t groups_;
  gpu::ComputePipeline rows_pass_, final_pass_;
  mutable gpu::Buffer<float> partials_;
};

// Stable stream compaction: indices i with flags[i] != 0, ascending, and their count.
class StreamCompaction {
 public:
  // Elements per thread: few on a GPU (many small blocks); many on a CPU device, where every
  // workgroup that meets a barrier costs lavapipe a fixed price, but not so many that too few
  // blocks are left for its threads (docs/benchmarks.md, "GPU building blocks").
  explicit StreamCompaction(const gpu::Context& ctx);
  uint32_t blocks(uint32_t count) const;
  // block_sums needs blocks(count) + 1 entries; the count lands in block_sums[blocks(count)].
  void record(VkCommandBuffer cmd, const gpu::Buffer<uint32_t>& flags, uint32_t count,
              gpu::Buffer<uint32_t>& block_sums, gpu::Buffer<uint32_t>& indices) const;
  // Convenience: uploads, runs, reads back.
  std::vector<uint32_t> run(const std::vector<uint32_t>& flags) const;

 private:
  const gpu::Context& ctx_;
  uint32_t per_thread_;
  gpu::ComputePipeline count_, scan_, scatter_;
};

// How many entries of two key maps hold a key (!= VKL_EMPTY_KEY), counted on the GPU so that a
// caller needing only the coverage of an index map reads back 8 bytes instead of the map.
class KeyCounter {
 public:
  explicit KeyCounter(const gpu::Context& ctx);
  // counts (2 uints) receives {keys in a, keys in b} over the first `count` entries of each.
  void record(VkCommandBuffer cmd, const gpu::Buffer<uint32_t>& a, const gpu::Buffer<uint32_t>& b, uint32_t count,
              gpu::Buffer<uint32_t>& counts) const;
  // Convenience: runs on device buffers and reads the two counts back.
  std::array<uint32_t, 2> run(const gpu::Buffer<uint32_t>& a, const gpu::Buffer<uint32_t>& b, uint32_t count) const;

 private:
  const gpu::Context& ctx_;
  gpu::ComputePipeline pipeline_;
  mutable gpu::Buffer<uint32_t> counts_;  // run()'s result, host-visible
};

}  // namespace vklabel::kernels
