// A log as a sensor: without --realtime every frame reaches the consumer however slow it is; in
// real time frames come at their pace, a slow consumer gets the newest and the rest are skipped
// and counted, while the sink sees every frame; stop() ends a blocked next(); raw depth is the
// log's stored integers.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>
#include <vector>

#include "core/capture/log_replay.h"
#include "core/types/error.h"
#include "tests/support/test_support.h"

namespace vklabel::capture {
namespace {

namespace fs = std::filesystem;

struct IndexSink final : FrameSink {
  std::vector<int> indices;  // pushed on the replay thread, read after it ended
  void push(const StreamFrame& frame) override { indices.push_back(frame.frame.index); }
};

std::unique_ptr<io::FrameSource> kitchen() {
  const fs::path log = test::dataPath("7scenes-redkitchen-seq01");
  return log.empty() ? nullptr : io::openLog(log.string());
}

std::vector<int> range(int first, int end) {
  std::vector<int> v;
  for (int i = first; i < end; ++i) v.push_back(i);
  return v;
}

TEST(LogReplay, WithoutRealtimeASlowConsumerGetsEveryFrame) {
  auto log = kitchen();
  if (!log) GTEST_SKIP() << test::missingDataReason("7scenes-redkitchen-seq01");
  const double units = log->camera().depth_units_per_metre;
  LogReplay replay(std::move(log), {.first = 5, .end = 13});
  IndexSink sink;
  replay.attach(&sink);
  std::vector<int> taken;
  while (auto f = replay.next()) {
    taken.push_back(f->frame.index);
    ASSERT_EQ(f->raw_depth.width, f->frame.depth.width);
    for (size_t i = 0; i < f->raw_depth.pixels(); i += 97)
      ASSERT_EQ(f->raw_depth.data[i], uint16_t(std::lround(f->frame.depth.data[i] * units))) << "pixel " << i;
    std::this_thread::sleep_for(std::chrono::milliseconds(30));  // slower than the log's 30 Hz
  }
  EXPECT_EQ(taken, range(5, 13));
  EXPECT_EQ(sink.indices, range(5, 13));
  const StreamStats s = replay.stats();
  EXPECT_EQ(s.received, 8u);
  EXPECT_EQ(s.taken, 8u);
  EXPECT_EQ(s.skipped, 0u);
}

TEST(LogReplay, RealtimeSkipsWhatASlowConsumerMissesAndTheSinkSeesAll) {
  auto log = kitchen();
  if (!log) GTEST_SKIP() << test::missingDataReason("7scenes-redkitchen-seq01");
  LogReplay replay(std::move(log), {.first = 0, .end = 20, .realtime = true, .rate_hz = 50});
  IndexSink sink;
  replay.attach(&sink);
  std::vector<int> taken;
  const auto t0 = std::chrono::steady_clock::now();
  while (auto f = replay.next()) {
    if (!taken.empty()) {
      EXPECT_GT(f->frame.index, taken.back());
    }
    taken.push_back(f->frame.index);
    std::this_thread::sleep_for(std::chrono::milliseconds(60));  // 3 frame periods
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(s, 19 / 50.0);  // paced: the last frame is due 0.38 s after the first
  EXPECT_EQ(taken.back(), 19);  // the newest frame is never lost at the end
  EXPECT_EQ(sink.indices, range(0, 20));
  const StreamStats st = replay.stats();
  EXPECT_EQ(st.received, 20u);
  EXPECT_EQ(st.taken, taken.size());
  EXPECT_EQ(st.taken + st.skipped, st.received);
  // 3x slower than the stream: about 2 of 3 frames skipped (fewer if decoding on a busy machine
  // delays frames).
  EXPECT_GE(st.skipped, 5u);
}

TEST(LogReplay, StopEndsABlockedNext) {
  auto log = kitchen();
  if (!log) GTEST_SKIP() << test::missingDataReason("7scenes-redkitchen-seq01");
  LogReplay replay(std::move(log), {.first = 0, .end = 100, .realtime = true, .rate_hz = 0.5});
  ASSERT_TRUE(replay.next());  // frame 0 comes at once, frame 1 only after 2 s
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    replay.stop();
  });
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(replay.next());
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.5);
  stopper.join();
}

TEST(LogReplay, AnEmptyRangeIsRefusedNamingTheLog) {
  auto log = kitchen();
  if (!log) GTEST_SKIP() << test::missingDataReason("7scenes-redkitchen-seq01");
  const size_t n = log->size();
  try {
    LogReplay replay(std::move(log), {.first = n, .end = n + 5});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("7scenes-redkitchen-seq01"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no frames to replay"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vklabel::capture
