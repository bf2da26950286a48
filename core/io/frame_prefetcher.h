#pragma once
// Reads a span of a log's frames on a background thread, a few frames ahead of the consumer, so
// decoding (PNG depth, JPEG colour) overlaps the consumer's work
// instead of leaving the GPU idle between frames. Frames come back in order. An error while
// reading a frame is rethrown by the next() call that would have returned it, after the frames
// before it; the reader then stops.
// Its own thread rather than util::ThreadPool: it is one long-lived producer that reads the log
// in order (a FrameSource is read by one thread), held back by the consumer, not a set of
// independent jobs.
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

#include "core/io/frame_source.h"

namespace vklabel::io {

class FramePrefetcher {
 public:
  // Frames [first, end) of `log`, each passed through `transform` (e.g. downsampling) on the
  // reader thread; at most `depth` (>= 1) frames wait. `log` must outlive the prefetcher and is
  // read only by its thread meanwhile.
  FramePrefetcher(FrameSource& log, size_t first, size_t end, size_t depth = 4,
                  std::function<Frame(Frame)> transform = {});
  ~FramePrefetcher();  // stops the reader (finishing a read in progress) and joins it
  FramePrefetcher(const FramePrefetcher&) = delete;
  FramePrefetcher& operator=(const FramePrefetcher&) = delete;

  // The next frame in order; throws the reader's error, or vklabel::Error past the end.
  Frame next();

 private:
  void run();

  FrameSource& log_;
  const size_t first_, end_, depth_;
  const std::function<Frame(Frame)> transform_;
  std::mutex mutex_;
  std::condition_variable ready_, space_;
  std::deque<Frame> queue_;
  size_t returned_ = 0;
  bool stop_ = false, finished_ = false;
  std::exception_ptr error_;
  std::thread reader_;  // last: starts once the members above exist
};

}  // namespace vklabel::io
