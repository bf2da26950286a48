// The capture hand-over: the consumer always gets the newest frame, skipped frames are counted,
// the sink sees every frame, and an error reaches the consumer after the last good frame.
#include <gtest/gtest.h>

#include <stdexcept>
#include <thread>
#include <vector>

#include "core/capture/frame_mailbox.h"

namespace vklabel::capture {
namespace {

StreamFrame frameNumbered(int index) {
  StreamFrame f;
  f.frame.index = index;
  f.arrival = Clock::now();
  return f;
}

struct RecordingSink : FrameSink {
  std::vector<int> indices;
  void push(const StreamFrame& frame) override { indices.push_back(frame.frame.index); }
};

TEST(FrameMailbox, SlowConsumerGetsTheNewestAndSkipsAreCounted) {
  FrameMailbox box;
  RecordingSink sink;
  box.attach(&sink);
  box.post(frameNumbered(0));
  box.post(frameNumbered(1));
  box.post(frameNumbered(2), /*lost=*/3);
  auto taken = box.take();
  ASSERT_TRUE(taken);
  EXPECT_EQ(taken->frame.index, 2);
  EXPECT_EQ(sink.indices, (std::vector<int>{0, 1, 2}));  // the recorder sees every frame
  StreamStats s = box.stats();
  EXPECT_EQ(s.received, 3u);
  EXPECT_EQ(s.taken, 1u);
  EXPECT_EQ(s.skipped, 2u);
  EXPECT_EQ(s.lost, 3u);
}

TEST(FrameMailbox, CloseDeliversTheLastFrameThenTheError) {
  FrameMailbox box;
  box.post(frameNumbered(7));
  box.close(std::make_exception_ptr(std::runtime_error("device gone")));
  auto taken = box.take();
  ASSERT_TRUE(taken);
  EXPECT_EQ(taken->frame.index, 7);
  EXPECT_THROW(box.take(), std::runtime_error);
  EXPECT_FALSE(box.take());  // the error is reported once; then the stream is just over
  box.post(frameNumbered(8));  // posts after close are ignored
  EXPECT_EQ(box.stats().received, 1u);
}

TEST(FrameMailbox, BlockedConsumerWakesForAFrameAndForClose) {
  FrameMailbox box;
  std::thread producer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    box.post(frameNumbered(1));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    box.close();
  });
  auto first = box.take();
  ASSERT_TRUE(first);
  EXPECT_EQ(first->frame.index, 1);
  EXPECT_FALSE(box.take());
  producer.join();
}

}  // namespace
}  // namespace vklabel::capture
