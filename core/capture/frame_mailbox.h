#pragma once
// The hand-over between a capture thread and a slower consumer, shared by every FrameStream: the
// capture thread posts each frame (sink first, then the one slot, replacing a frame not yet taken),
// the consumer takes the newest. One slot is what bounds latency and memory when fusion falls
// behind: never a queue that grows.
#include <condition_variable>
#include <exception>
#include <mutex>
#include <optional>

#include "core/capture/frame_stream.h"

namespace vklabel::capture {

class FrameMailbox {
 public:
  void attach(FrameSink* sink);
  // Capture thread. `lost` counts frames the sensor's sequence skipped before this one.
  void post(StreamFrame frame, uint64_t lost = 0);
  // Capture thread, at the end of the stream; with an error, take() rethrows it once the slot is
  // empty, so that the consumer still gets the last good frame first.
  void close(std::exception_ptr error = nullptr);
  // Consumer: blocks for the next frame; nullopt once closed and empty.
  std::optional<StreamFrame> take();
  StreamStats stats() const;

 private:
  mutable std::mutex mutex_;
  std::condition_variable posted_;
  FrameSink* sink_ = nullptr;
  std::optional<StreamFrame> slot_;
  bool closed_ = false;
  std::exception_ptr error_;
  StreamStats stats_;
};

}  // namespace vklabel::capture
