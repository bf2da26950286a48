// CPU reference vs GPU parity for the reductions, on random inputs: the normal equations to
// 1e-5 relative to the largest entry (float partial sums vs a double reference); compaction and
// key counts exactly (integers).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "core/kernels/layout.h"
#include "core/kernels/reduction.h"
#include "core/kernels/reference/reduction_reference.h"
#include "tests/support/gpu_fixture.h"

namespace vklabel {
namespace {

using Kernels = test::GpuTest;

std::vector<kernels::NormalEquationRow> randomRows(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uni(-1.0f, 1.0f);
  std::vector<kernels::NormalEquationRow> rows(n);
  for (auto& r : rows) {
    for (float& j : r.J) j = uni(rng);
    r.residual = uni(rng) * 0.05f;
    r.weight = uni(rng) > -0.5f ? 0.5f + 0.5f * uni(rng) : 0.0f;  // ~25 % without data
  }
  return rows;
}

TEST_F(Kernels, NormalEquationReductionMatchesReference) {
  kernels::NormalEquationReducer reducer(ctx());
  for (size_t n : {size_t(0), size_t(1), size_t(1000), size_t(76801)}) {
    const auto rows = randomRows(n, uint32_t(n + 1));
    gpu::Buffer<kernels::NormalEquationRow> rb(ctx(), n);
    rb.upload(rows);
    gpu::Buffer<float> out(ctx(), VKL_REDUCE_STRIDE);
    ctx().submitAndWait([&](VkCommandBuffer cmd) { reducer.record(cmd, rb, uint32_t(n), out); });
    const auto gpu_ne = kernels::NormalEquationReducer::unpack(out.download());
    const auto ref = kernels::normalEquationsReference(rows);
    EXPECT_EQ(gpu_ne.count, ref.count) << n << " rows";
    const double scale = std::max(1.0, ref.JtJ.cwiseAbs().maxCoeff());
    EXPECT_LE((gpu_ne.JtJ - ref.JtJ).cwiseAbs().maxCoeff(), 1e-5 * scale) << n << " rows";
    EXPECT_LE((gpu_ne.Jtr - ref.Jtr).cwiseAbs().maxCoeff(), 1e-5 * std::max(1.0, ref.Jtr.cwiseAbs().maxCoeff()));
    EXPECT_NEAR(gpu_ne.weighted_residual_sq, ref.weighted_residual_sq,
                1e-5 * std::max(1.0, ref.weighted_residual_sq));
  }
}

TEST_F(Kernels, StreamCompactionIsStableAndExact) {
  kernels::StreamCompaction compaction(ctx());
  std::mt19937 rng(11);
  // Block edges of a GPU (1024 elements a block) and of a CPU device (32768).
  for (size_t n : {0, 1, 1023, 1024, 1025, 32767, 32768, 32769, 300001}) {
    for (double density : {0.0, 0.3, 1.0}) {
      std::bernoulli_distribution keep(density);
      std::vector<uint32_t> flags(n);
      for (auto& f : flags) f = keep(rng) ? 1u + (rng() % 7u) : 0u;  // any non-zero value keeps
      EXPECT_EQ(compaction.run(flags), kernels::streamCompactionReference(flags))
          << n << " elements, density " << density;
    }
  }
}

TEST_F(Kernels, KeyCounterMatchesReference) {
  kernels::KeyCounter counter(ctx());
  std::mt19937 rng(5);
  for (size_t n : {size_t(1), size_t(255), size_t(256), size_t(257), size_t(76800)}) {
    for (double density : {0.0, 0.4, 1.0}) {
      std::bernoulli_distribution has_key(density);
      std::vector<uint32_t> a(n), b(n);
      for (auto& k : a) k = has_key(rng) ? uint32_t(rng() % 1000u) : VKL_EMPTY_KEY;
      for (auto& k : b) k = has_key(rng) ? uint32_t(rng() % 1000u) : VKL_EMPTY_KEY;
      gpu::Buffer<uint32_t> ga(ctx(), n), gb(ctx(), n);
      ga.upload(a);
      gb.upload(b);
      EXPECT_EQ(counter.run(ga, gb, uint32_t(n)), kernels::countKeysReference(a, b)) << n << " entries, density " << density;
    }
  }
}

}  // namespace
}  // namespace vklabel
