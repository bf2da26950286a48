// The background frame reader: order, transform, errors in place, early stop.
#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <vector>
#include <string>

#include "core/io/frame_prefetcher.h"
#include "core/types/error.h"

namespace vklabel::test {
namespace {

// A log of `n` 4x4 frames whose depth is the frame index; reading frame `bad` throws.
class CountingLog : public io::FrameSource {
 public:
  CountingLog(size_t n, size_t bad) : n_(n), bad_(bad) {}
  io::LogFormat format() const override { return io::LogFormat::Folder; }
  const std::string& path() const override { return path_; }
  size_t size() const override { return n_; }
  Frame read(size_t index) override {
    ++reads;
    VKL_CHECK(index != bad_) << path_ << ": frame " << index << ": corrupt depth";
    Frame f;
    f.index = int(index);
    f.depth = ImageF32(4, 4);
    for (float& d : f.depth.data) d = float(index);
    return f;
  }
  double timestamp(size_t index) const override { return double(index); }
  const CameraModel& camera() const override { return camera_; }
  std::optional<Trajectory> groundTruth() const override { return std::nullopt; }
  std::string cameraOrigin() const override { return "test"; }
  std::atomic<size_t> reads{0};

 private:
  size_t n_, bad_;
  std::string path_ = "counting-log";
  CameraModel camera_;
};

TEST(FramePrefetcher, ReturnsTheSpanInOrderThroughTheTransform) {
  CountingLog log(20, size_t(-1));
  io::FramePrefetcher frames(log, 3, 15, 2, [](Frame f) {
    f.timestamp = 100.0 + f.index;
    return f;
  });
  for (int i = 3; i < 15; ++i) {
    const Frame f = frames.next();
    EXPECT_EQ(f.index, i);
    EXPECT_EQ(f.depth.data[5], float(i));
    EXPECT_EQ(f.timestamp, 100.0 + i);
  }
  EXPECT_THROW(frames.next(), Error) << "past the end";
  EXPECT_EQ(log.reads.load(), 12u);
}

TEST(FramePrefetcher, AReadErrorComesAfterTheFramesBeforeIt) {
  CountingLog log(10, 6);
  io::FramePrefetcher frames(log, 2, 10);
  for (int i = 2; i < 6; ++i) EXPECT_EQ(frames.next().index, i);
  try {
    frames.next();
    FAIL() << "frame 6 cannot be read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("counting-log: frame 6: corrupt depth"), std::string::npos) << e.what();
  }
  EXPECT_EQ(log.reads.load(), 5u) << "the reader stops at the error";
}

TEST(FramePrefetcher, ReadsAtMostItsDepthAheadAndStopsEarly) {
  CountingLog log(1000, size_t(-1));
  {
    io::FramePrefetcher frames(log, 0, 1000, 3);
    EXPECT_EQ(frames.next().index, 0);
    // The reader fills the queue (3 frames) plus the frame it waits to push at most.
    for (int spin = 0; spin < 200 && log.reads.load() < 4; ++spin) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    EXPECT_LE(log.reads.load(), 5u);
  }  // destroyed long before the end: must not hang or read on
  EXPECT_LE(log.reads.load(), 5u);
  EXPECT_THROW(io::FramePrefetcher(log, 5, 2000), Error) << "a span past the log's end";
}

// Several reader threads, each on its own copy of the log: the frames still come in order, an
// error still comes in its place after the frames before it, and no thread reads past it.
TEST(FramePrefetcher, ReaderThreadsOnTheirOwnCopiesKeepTheOrderAndTheErrorsPlace) {
  CountingLog log(60, 45);
  std::atomic<size_t> opened{0};
  io::PrefetchOptions o{.depth = 8, .threads = 4, .transform = {}, .open = [&]() -> std::unique_ptr<io::FrameSource> {
    return std::make_unique<CountingLog>(60, 45);
  }};
  o.open = [&, make = o.open]() {
    ++opened;
    return make();
  };
  {
    io::FramePrefetcher frames(log, 5, 60, o);
    EXPECT_EQ(frames.threads(), 4u);
    for (int i = 5; i < 45; ++i) EXPECT_EQ(frames.next().index, i);
    EXPECT_THROW(frames.next(), Error) << "frame 45 cannot be read";
    EXPECT_THROW(frames.next(), Error) << "and stays the answer";
  }
  EXPECT_EQ(opened.load(), 3u) << "the first thread reads the caller's log";
  o.open = {};
  EXPECT_THROW(io::FramePrefetcher(log, 0, 10, o), Error) << "extra threads need their own copies";
}

}  // namespace
}  // namespace vklabel::test
