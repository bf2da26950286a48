#pragma once
// Live RGB-D input: a sensor (OpenNI2) or a log replayed at its timestamps (`vklabel scan`,
// `vklabel record`). Unlike io::FrameSource, which reads a recorded log at any index, a stream
// only moves forward on its own clock: a consumer that is slower than the sensor gets the newest
// frame and the older ones are dropped and counted, while a recorder attached as a FrameSink
// still receives every frame the sensor delivered (docs/capture.md).
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "core/types/frame.h"
#include "core/types/image.h"
#include "core/types/intrinsics.h"

namespace vklabel::capture {

using Clock = std::chrono::steady_clock;

struct StreamFrame {
  // Metric depth and RGB as every stage takes them; frame.index is the frame's sequence number
  // since the stream started (dropped frames keep their numbers, so gaps show) and
  // frame.timestamp the device's clock in seconds.
  Frame frame;
  // The depth exactly as delivered, in camera().depth_units_per_metre units: what a lossless
  // recorder writes (metric depth would round-trip through float).
  ImageU16 raw_depth;
  Clock::time_point arrival;  // when vklabel received it: latency is measured from here
};

struct StreamStats {
  uint64_t received = 0;  // frames the sensor delivered
  uint64_t taken = 0;     // returned by FrameStream::next()
  uint64_t skipped = 0;   // replaced by a newer frame before the consumer took them
  uint64_t lost = 0;      // gaps in the sensor's own sequence (late or dropped on the device side)
};

// Receives every frame on the capture thread. push() must return at once (a recorder queues the
// frame and writes on its own threads; when the queue is full it drops and counts, it never blocks
// capture).
class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual void push(const StreamFrame& frame) = 0;
};

class FrameStream {
 public:
  virtual ~FrameStream() = default;
  // For status lines and logs: the device and mode, or the log and replay rate.
  virtual std::string describe() const = 0;
  virtual const CameraModel& camera() const = 0;
  // Every frame delivered from now on is pushed to sink (null detaches) before next() sees it.
  virtual void attach(FrameSink* sink) = 0;
  // Blocks until a frame newer than the last one taken arrives and returns the newest; nullopt
  // when the stream has ended (end of a log, stop()). Throws vklabel::Error when the device fails
  // (a disconnect, a timeout), naming the device.
  virtual std::optional<StreamFrame> next() = 0;
  // From any thread: ends the stream; a blocked next() returns nullopt.
  virtual void stop() = 0;
  virtual StreamStats stats() const = 0;
};

}  // namespace vklabel::capture
