#include "core/io/frame_prefetcher.h"

#include "core/types/error.h"

namespace vklabel::io {

FramePrefetcher::FramePrefetcher(FrameSource& log, size_t first, size_t end, size_t depth,
                                 std::function<Frame(Frame)> transform)
    : log_(log), first_(first), end_(end), depth_(depth), transform_(std::move(transform)) {
  VKL_CHECK(depth >= 1) << "frame prefetch depth must be at least 1";
  VKL_CHECK(first <= end && end <= log.size())
      << log.path() << ": frames " << first << ".." << end << " requested from a log of " << log.size();
  reader_ = std::thread([this] { run(); });
}

FramePrefetcher::~FramePrefetcher() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  space_.notify_all();
  reader_.join();
}

void FramePrefetcher::run() {
  for (size_t i = first_; i < end_; ++i) {
    {
      std::unique_lock lock(mutex_);
      space_.wait(lock, [&] { return stop_ || queue_.size() < depth_; });
      if (stop_) break;
    }
    try {
      Frame f = log_.read(i);
      if (transform_) f = transform_(std::move(f));
      std::lock_guard lock(mutex_);
      queue_.push_back(std::move(f));
    } catch (...) {
      std::lock_guard lock(mutex_);
      error_ = std::current_exception();
      break;
    }
    ready_.notify_one();
  }
  {
    std::lock_guard lock(mutex_);
    finished_ = true;
  }
  ready_.notify_one();
}

Frame FramePrefetcher::next() {
  std::unique_lock lock(mutex_);
  VKL_CHECK(first_ + returned_ < end_) << log_.path() << ": no frame after " << end_ - 1 << " to prefetch";
  ready_.wait(lock, [&] { return !queue_.empty() || finished_; });
  if (queue_.empty()) {
    VKL_CHECK(error_) << log_.path() << ": the frame reader stopped before frame " << first_ + returned_;
    std::rethrow_exception(error_);
  }
  Frame f = std::move(queue_.front());
  queue_.pop_front();
  ++returned_;
  lock.unlock();
  space_.notify_one();
  return f;
}

}  // namespace vklabel::io
