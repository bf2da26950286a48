#pragma once
// A recorded log as a sensor (`vklabel scan LOG`): a FrameStream that decodes the log ahead on
// its own thread and hands each frame over through a FrameMailbox. With `realtime` a frame is
// delivered at its timestamp (or at `rate_hz`) whether or not the consumer is ready, so a slow
// consumer gets the newest frame and the others are skipped and counted, exactly as with a
// sensor; without it every frame is delivered, one at a time, as fast as the consumer takes them.
// The replay starts with the first next() call: its clock is the consumer's, set-up time (opening
// the GPU, building pipelines) skips no frames.
#include <condition_variable>
#include <cstddef>
#include <limits>
#include <memory>
#include <mutex>
#include <thread>

#include "core/capture/frame_mailbox.h"
#include "core/io/frame_source.h"

namespace vklabel::capture {

struct LogReplayOptions {
  size_t first = 0;                                  // frames [first, end) of the log
  size_t end = std::numeric_limits<size_t>::max();   // clamped to the log's size
  bool realtime = false;
  double rate_hz = 0;  // realtime only: > 0 delivers at this rate instead of the timestamps
  size_t decode_ahead = 4;
};

class LogReplay final : public FrameStream {
 public:
  // Throws vklabel::Error naming the log when the range is empty or the rate is not positive.
  LogReplay(std::unique_ptr<io::FrameSource> log, const LogReplayOptions& options);
  ~LogReplay() override;  // stops and joins the replay thread
  LogReplay(const LogReplay&) = delete;
  LogReplay& operator=(const LogReplay&) = delete;

  std::string describe() const override;
  const CameraModel& camera() const override { return log_->camera(); }
  void attach(FrameSink* sink) override { mailbox_.attach(sink); }
  // StreamFrame::frame.index is the frame's index in the log (the log's own sequence).
  std::optional<StreamFrame> next() override;
  void stop() override;
  StreamStats stats() const override { return mailbox_.stats(); }

 private:
  void run();

  std::unique_ptr<io::FrameSource> log_;
  const LogReplayOptions options_;
  FrameMailbox mailbox_;
  std::mutex mutex_;
  std::condition_variable changed_;
  uint64_t taken_ = 0;  // frames next() returned (the replay thread waits on it when not realtime)
  bool stop_ = false;
  std::once_flag started_;
  std::thread thread_;  // started by the first next()
};

}  // namespace vklabel::capture
