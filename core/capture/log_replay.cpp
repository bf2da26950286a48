#include "core/capture/log_replay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/io/frame_prefetcher.h"
#include "core/types/error.h"

namespace vklabel::capture {

namespace {

// The depth in the log's stored units, as a sensor delivers it; the readers divided exactly
// these integers by depth_units_per_metre, so rounding gives them back.
ImageU16 rawDepth(const ImageF32& depth, double units_per_metre) {
  ImageU16 raw(depth.width, depth.height, 0);
  for (size_t i = 0; i < depth.pixels(); ++i) {
    const double v = std::round(double(depth.data[i]) * units_per_metre);
    raw.data[i] = uint16_t(std::clamp(v, 0.0, 65535.0));
  }
  return raw;
}

}  // namespace

LogReplay::LogReplay(std::unique_ptr<io::FrameSource> log, const LogReplayOptions& options)
    : log_(std::move(log)), options_([&] {
        LogReplayOptions o = options;
        o.end = std::min(o.end, log_->size());
        return o;
      }()) {
  VKL_CHECK(options_.first < options_.end)
      << log_->path() << ": no frames to replay (frames " << options_.first << ":" << options_.end << " of "
      << log_->size() << ")";
  VKL_CHECK(options_.rate_hz >= 0 && std::isfinite(options_.rate_hz))
      << "--rate " << options_.rate_hz << ": expected a positive number of frames per second";
}

LogReplay::~LogReplay() {
  stop();
  if (thread_.joinable()) thread_.join();
}

std::string LogReplay::describe() const {
  char pace[64];
  if (!options_.realtime)
    std::snprintf(pace, sizeof(pace), "every frame, as fast as fusion takes them");
  else if (options_.rate_hz > 0)
    std::snprintf(pace, sizeof(pace), "real time at %.4g Hz", options_.rate_hz);
  else
    std::snprintf(pace, sizeof(pace), "real time at the log's timestamps");
  return log_->path() + " (frames " + std::to_string(options_.first) + ":" + std::to_string(options_.end) +
         ", " + pace + ")";
}

std::optional<StreamFrame> LogReplay::next() {
  std::call_once(started_, [this] { thread_ = std::thread([this] { run(); }); });
  std::optional<StreamFrame> frame = mailbox_.take();
  if (frame) {
    std::lock_guard lock(mutex_);
    ++taken_;
  }
  changed_.notify_all();
  return frame;
}

void LogReplay::stop() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  mailbox_.close();
}

void LogReplay::run() {
  try {
    io::FramePrefetcher frames(*log_, options_.first, options_.end, std::max<size_t>(options_.decode_ahead, 1));
    const double units = log_->camera().depth_units_per_metre;
    const Clock::time_point start = Clock::now();
    const double t0 = log_->timestamp(options_.first);
    double last_offset_s = 0;
    for (size_t i = options_.first; i < options_.end; ++i) {
      StreamFrame f;
      f.frame = frames.next();
      f.raw_depth = rawDepth(f.frame.depth, units);
      std::unique_lock lock(mutex_);
      if (options_.realtime) {
        // Timestamps that go backwards (a broken log) are delivered at once, never earlier.
        const double offset_s = options_.rate_hz > 0 ? double(i - options_.first) / options_.rate_hz
                                                     : std::max(last_offset_s, log_->timestamp(i) - t0);
        last_offset_s = offset_s;
        const auto due = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(offset_s));
        changed_.wait_until(lock, due, [&] { return stop_; });
      } else {
        // One frame at a time: the next is posted once the consumer took the last, so none is skipped.
        const uint64_t posted = i - options_.first;
        changed_.wait(lock, [&] { return stop_ || taken_ >= posted; });
      }
      if (stop_) break;
      lock.unlock();
      f.arrival = Clock::now();
      mailbox_.post(std::move(f));
    }
    mailbox_.close();
  } catch (...) {
    mailbox_.close(std::current_exception());
  }
}

}  // namespace vklabel::capture
