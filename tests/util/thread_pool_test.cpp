#include "core/util/thread_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

#include "core/types/error.h"

namespace vklabel {
namespace {

// Jobs that submit jobs (a frame's job running the exporters) finish even with a queue of one
// that the outer jobs keep full; an inner job's exception fails its outer job and reaches wait().
TEST(ThreadPool, JobsSubmittedFromJobsRunOnTheirThread) {
  util::ThreadPool jobs(2, 1);
  std::atomic<int> inner{0};
  for (int i = 0; i < 20; ++i)
    jobs.submit([&] {
      for (int k = 0; k < 3; ++k) jobs.submit([&] { ++inner; });
    });
  jobs.wait();
  EXPECT_EQ(inner, 60);
  jobs.submit([&] { jobs.submit([] { throw Error("inner job failed"); }); });
  EXPECT_THROW(jobs.wait(), Error);
}

// Every index of [0, n) is visited once, by contiguous chunks numbered 0..workers-1; an
// exception of any chunk reaches the caller once all chunks have stopped.
TEST(ParallelChunks, CoversTheRangeOnceAndRethrows) {
  std::vector<int> seen(1000, 0), chunk_of(1000, -1);
  util::parallelChunks(seen.size(), 4, [&](size_t b, size_t e, int w) {
    for (size_t i = b; i < e; ++i) ++seen[i], chunk_of[i] = w;
  });
  for (size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], 1) << i;
  EXPECT_EQ(chunk_of.front(), 0);
  EXPECT_EQ(chunk_of.back(), 3);
  EXPECT_THROW(util::parallelChunks(100, 3, [](size_t, size_t, int w) { if (w == 2) throw std::runtime_error("chunk"); }),
               std::runtime_error);
  EXPECT_EQ(util::workerCount(8, 100, 30), 3);
  EXPECT_EQ(util::workerCount(2, 1000, 1), 2);
}

}  // namespace
}  // namespace vklabel
