#pragma once
// Reads a span of a log's frames on background threads, a few frames ahead of the consumer, so
// decoding (PNG depth, JPEG colour) overlaps the consumer's work instead of leaving the GPU idle
// between frames. Frames come back in order. An error while reading a frame is rethrown by the
// next() call that would have returned it, after the frames before it; the readers then stop.
// Its own threads rather than util::ThreadPool: long-lived producers that read the log in order,
// held back by the consumer, not a set of independent jobs. A FrameSource is read by one thread,
// so each extra reader thread reads its own copy of the log (PrefetchOptions::open).
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "core/io/frame_source.h"

namespace vklabel::io {

struct PrefetchOptions {
  size_t depth = 4;    // frames decoded ahead of the consumer at most (>= threads)
  size_t threads = 1;  // reader threads; 0: one per core (std::thread::hardware_concurrency)
  // Frames pass through it on the reader threads (e.g. downsampling); empty: as read.
  std::function<Frame(Frame)> transform;
  // Opens another copy of the log for each reader thread past the first; required for threads > 1.
  std::function<std::unique_ptr<FrameSource>()> open;
};

class FramePrefetcher {
 public:
  // Frames [first, end) of `log`; `log` must outlive the prefetcher and is read only by its
  // first thread meanwhile.
  FramePrefetcher(FrameSource& log, size_t first, size_t end, PrefetchOptions options);
  // One reader thread, at most `depth` (>= 1) frames waiting.
  FramePrefetcher(FrameSource& log, size_t first, size_t end, size_t depth = 4,
                  std::function<Frame(Frame)> transform = {});
  ~FramePrefetcher();  // stops the readers (finishing reads in progress) and joins them
  FramePrefetcher(const FramePrefetcher&) = delete;
  FramePrefetcher& operator=(const FramePrefetcher&) = delete;

  // The next frame in order; throws the reader's error, or vklabel::Error past the end.
  Frame next();
  size_t threads() const { return readers_.size(); }

 private:
  struct Slot {
    std::optional<Frame> frame;
    std::exception_ptr error;
  };
  void run(FrameSource* log);  // one reader thread; null: it opens its own copy of the log

  FrameSource& log_;
  const size_t first_, end_;
  PrefetchOptions options_;
  std::mutex mutex_;
  std::condition_variable ready_, space_;
  std::vector<Slot> slots_;  // frame i in slots_[(i - first_) % depth]
  size_t returned_ = 0;      // frames handed out by next()
  size_t claimed_ = 0;       // frames taken by a reader so far
  size_t stop_at_;           // no frame at or past it is read (an error, or the destructor)
  std::vector<std::thread> readers_;  // last: start once the members above exist
};

}  // namespace vklabel::io
