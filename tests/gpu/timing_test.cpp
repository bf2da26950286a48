// GPU timing: timestamps a caller writes (GpuTimer) and the profiler attached to a context, which
// times labelled submissions and, on request, each dispatch inside them.
#include <gtest/gtest.h>

#include <vector>

#include "core/gpu/buffer.h"
#include "core/gpu/timing.h"
#include "core/kernels/reduction.h"
#include "core/kernels/reference/reduction_reference.h"
#include "core/types/error.h"
#include "tests/support/gpu_fixture.h"

namespace vklabel {
namespace {

using Timing = test::GpuTest;

TEST_F(Timing, TimestampsAreMonotonic) {
  if (!ctx().info().timestamps) GTEST_SKIP() << "device has no timestamp queries";
  gpu::GpuTimer timer(ctx(), 2);
  gpu::Buffer<uint32_t> b(ctx(), 1 << 16);
  ctx().submitAndWait([&](VkCommandBuffer cmd) {
    timer.reset(cmd);
    timer.mark(cmd, 0);
    b.recordFill(cmd, 1);
    timer.mark(cmd, 1);
  });
  const auto ticks = timer.read(2);
  EXPECT_GE(timer.elapsedMs(ticks, 0, 1), 0.0);
}

// bench kernels / bench fuse: each labelled submission's GPU time summed by label; unlabelled
// submissions and in-flight command buffers untimed; nothing timed once the profiler is gone.
TEST_F(Timing, ProfilerSumsLabelledSubmissionsByLabel) {
  if (!ctx().info().timestamps) GTEST_SKIP() << "device has no timestamp queries";
  gpu::Buffer<uint32_t> b(ctx(), 1 << 16);
  auto fill = [&](VkCommandBuffer cmd) { b.recordFill(cmd, 1); };
  {
    gpu::Profiler profiler(ctx());
    EXPECT_EQ(ctx().profiler(), &profiler);
    EXPECT_THROW(gpu::Profiler second(ctx()), Error) << "one profiler per context";
    ctx().submitAndWait(fill);
    gpu::InFlightCommands commands(ctx());
    commands.submit(fill);
    commands.wait();
    EXPECT_TRUE(profiler.submissionMs().empty());
    ctx().submitAndWait(fill, "a");
    const double once = profiler.submissionMs()["a"];
    EXPECT_GE(once, 0.0);
    ctx().submitAndWait(fill, "a");
    ctx().submitAndWait(fill, "b");
    const auto ms = profiler.submissionMs();
    ASSERT_EQ(ms.size(), 2u);
    EXPECT_GE(ms.at("a"), once);
    EXPECT_GE(ms.at("b"), 0.0);
    EXPECT_THROW(ctx().submitAndWait([](VkCommandBuffer) { throw Error("recording failed"); }, "failed"), Error);
    ctx().submitAndWait(fill, "a");
    EXPECT_EQ(profiler.submissionMs().count("failed"), 0u);
    profiler.resetSubmissions();
    EXPECT_TRUE(profiler.submissionMs().empty());
    EXPECT_TRUE(profiler.kernelTimes().empty()) << "kernel timing is off by default";
  }
  EXPECT_EQ(ctx().profiler(), nullptr);
  ctx().submitAndWait(fill, "a");  // detached: records no timestamps
  gpu::Profiler again(ctx());
  EXPECT_TRUE(again.submissionMs().empty());
}

// bench fuse --kernels: each dispatch of a labelled, profiled submission timed on its own, by
// shader and variant; nothing else timed, and the work itself unchanged.
TEST_F(Timing, KernelProfilingTimesEachDispatchOfALabelledSubmission) {
  if (!ctx().info().timestamps) GTEST_SKIP() << "device has no timestamp queries";
  kernels::StreamCompaction compaction(ctx());
  std::vector<uint32_t> flags(100000);
  for (size_t i = 0; i < flags.size(); ++i) flags[i] = i % 3 == 0;
  const uint32_t n = uint32_t(flags.size());
  gpu::Buffer<uint32_t> f(ctx(), n), sums(ctx(), compaction.blocks(n) + 1), idx(ctx(), n);
  f.upload(flags);
  auto compact = [&](VkCommandBuffer cmd) { compaction.record(cmd, f, n, sums, idx); };
  gpu::Context& c = ctx();
  gpu::Profiler profiler(c);
  profiler.setKernelTiming(true);
  c.submitAndWait(compact);  // unlabelled: not timed
  EXPECT_TRUE(profiler.kernelTimes().empty());
  c.submitAndWait(compact, "twice");
  c.submitAndWait(compact, "twice");
  const auto kernels = profiler.kernelTimes();
  double sum = 0;
  for (const char* k : {"compact.comp [0]", "compact.comp [1]", "compact.comp [2]"}) {
    ASSERT_TRUE(kernels.count(k)) << k;
    EXPECT_EQ(kernels.at(k).dispatches, 2u) << k;
    EXPECT_GT(kernels.at(k).ms, 0.0) << k;
    sum += kernels.at(k).ms;
  }
  EXPECT_EQ(kernels.size(), 3u);
  EXPECT_LE(sum, profiler.submissionMs()["twice"] * 1.01 + 1e-3) << "the dispatches lie within their submissions";
  const uint32_t kept = sums.download(1, compaction.blocks(n))[0];
  EXPECT_EQ(idx.download(kept), kernels::streamCompactionReference(flags));
  // More dispatches than the timestamp pool holds: the first 2048 are timed, the rest not.
  profiler.resetKernelTimes();
  c.submitAndWait([&](VkCommandBuffer cmd) {
    for (int k = 0; k < 700; ++k) {
      compaction.record(cmd, f, 1000, sums, idx);
      gpu::computeBarrier(cmd);
    }
  }, "many");
  uint64_t timed = 0;
  double many_ms = 0;
  for (const auto& [k, t] : profiler.kernelTimes()) {
    timed += t.dispatches;
    many_ms += t.ms;
    EXPECT_GE(t.ms, 0.0) << k;
  }
  EXPECT_EQ(timed, 2048u);
  EXPECT_LE(many_ms, profiler.submissionMs()["many"] * 1.01 + 1e-3);
  profiler.setKernelTiming(false);
  profiler.resetKernelTimes();
  c.submitAndWait(compact, "off");
  EXPECT_TRUE(profiler.kernelTimes().empty());
}

// One submission holding several stages (fusion's frame): markStage splits its GPU time by
// label; a mark outside a profiled submission changes nothing.
TEST_F(Timing, MarkStageSplitsASubmissionByLabel) {
  if (!ctx().info().timestamps) GTEST_SKIP() << "device has no timestamp queries";
  gpu::Buffer<uint32_t> b(ctx(), 1 << 16);
  gpu::Profiler profiler(ctx());
  ctx().submitAndWait([&](VkCommandBuffer cmd) {
    b.recordFill(cmd, 1);
    gpu::computeBarrier(cmd);
    ctx().markStage(cmd, "second");
    b.recordFill(cmd, 2);
    gpu::computeBarrier(cmd);
    ctx().markStage(cmd, "third");
    b.recordFill(cmd, 3);
  }, "first");
  const auto ms = profiler.submissionMs();
  ASSERT_EQ(ms.size(), 3u);
  for (const char* label : {"first", "second", "third"}) EXPECT_GE(ms.at(label), 0.0) << label;
  ctx().submitAndWait([&](VkCommandBuffer cmd) { ctx().markStage(cmd, "unprofiled"); });
  EXPECT_EQ(profiler.submissionMs().count("unprofiled"), 0u);
  EXPECT_EQ(b.download(1)[0], 3u);
}

// bench fuse counts the round trips per frame: every queue submission and every wait for the
// GPU, whichever path made it; one reused command buffer serves many submissions.
TEST_F(Timing, ContextCountsSubmissionsAndWaits) {
  gpu::Buffer<uint32_t> b(ctx(), 256);
  const gpu::Context::SubmitCounts before = ctx().submitCounts();
  for (uint32_t k = 0; k < 50; ++k) ctx().submitAndWait([&](VkCommandBuffer cmd) { b.recordFill(cmd, k); });
  gpu::InFlightCommands commands(ctx());
  commands.submit([&](VkCommandBuffer cmd) { b.recordFill(cmd, 99); });
  commands.wait();
  const gpu::Context::SubmitCounts after = ctx().submitCounts();
  EXPECT_EQ(after.submits - before.submits, 51u);
  EXPECT_EQ(after.waits - before.waits, 51u);
  EXPECT_EQ(b.download(1)[0], 99u);
}

}  // namespace
}  // namespace vklabel
