#pragma once
// What a live scan reports (`vklabel scan`'s status lines, its window and --stats-json): the
// fusion rate, the latency from a frame's arrival to its pose, the tracking state, loop events,
// and the frames skipped (fusion fell behind) or lost (the sensor dropped them).
#include <chrono>
#include <cstddef>
#include <string>
#include <vector>

#include "core/fusion/fuse_job.h"

namespace vklabel::fusion {

class ScanStats {
 public:
  // From FuseObserver::streamProgress, for each fused frame.
  void add(const StreamProgress& progress);

  size_t fused() const { return latencies_ms_.size(); }
  // Fused frames per second over the last second (all frames while fewer have passed).
  double fps() const;
  double lastLatencyMs() const { return latencies_ms_.empty() ? 0.0 : latencies_ms_.back(); }
  // Latency percentile over all fused frames (p in [0, 100]); 0 before the first frame.
  double latencyPercentileMs(double p) const;
  TrackingStatus status() const { return status_; }
  int lastFrame() const { return last_frame_; }
  uint32_t surfels() const { return surfels_; }
  size_t skipped() const { return skipped_; }
  uint64_t lost() const { return stream_.lost; }
  uint64_t received() const { return stream_.received; }
  int trackingLost() const { return lost_frames_; }
  int loops() const { return loops_; }
  // The last loop event ("local loop at frame 120: 12.3 mm / 0.50 deg"), empty before one.
  const std::string& lastLoop() const { return last_loop_; }
  double wallSeconds() const;

  // One status line, key=value for robots: frame fps latency_ms state surfels skipped dropped loops lost.
  std::string statusLine() const;
  // The run's summary as JSON (docs/capture-scan.md lists the keys); `view_fps` < 0 leaves it out.
  std::string json(double view_fps = -1) const;

 private:
  using Clock = std::chrono::steady_clock;
  std::vector<double> latencies_ms_;
  std::vector<Clock::time_point> done_;  // when each fused frame got its pose
  Clock::time_point start_ = Clock::now();
  TrackingStatus status_ = TrackingStatus::First;
  int last_frame_ = -1, lost_frames_ = 0, loops_ = 0;
  uint32_t surfels_ = 0;
  size_t skipped_ = 0;
  capture::StreamStats stream_;
  std::string last_loop_;
};

}  // namespace vklabel::fusion
