#include "core/io/frame_prefetcher.h"

#include <algorithm>

#include "core/types/error.h"

namespace vklabel::io {

FramePrefetcher::FramePrefetcher(FrameSource& log, size_t first, size_t end, PrefetchOptions options)
    : log_(log), first_(first), end_(end), options_(std::move(options)), stop_at_(end - first) {
  if (options_.threads == 0) options_.threads = std::max(1u, std::thread::hardware_concurrency());
  options_.threads = std::min(options_.threads, std::max<size_t>(end - first, 1));
  VKL_CHECK(options_.depth >= 1) << "frame prefetch depth must be at least 1";
  VKL_CHECK(first <= end && end <= log.size())
      << log.path() << ": frames " << first << ".." << end << " requested from a log of " << log.size();
  VKL_CHECK(options_.threads == 1 || options_.open)
      << "frame prefetch with " << options_.threads << " reader threads needs a way to open the log once per thread";
  options_.depth = std::max(options_.depth, options_.threads);
  slots_.resize(options_.depth);
  // Each extra thread opens its own copy of the log as it starts, so the copies open in parallel.
  for (size_t t = 0; t < options_.threads; ++t) readers_.emplace_back([this, t] { run(t == 0 ? &log_ : nullptr); });
}

FramePrefetcher::FramePrefetcher(FrameSource& log, size_t first, size_t end, size_t depth,
                                 std::function<Frame(Frame)> transform)
    : FramePrefetcher(log, first, end, PrefetchOptions{.depth = depth, .threads = 1, .transform = std::move(transform)}) {}

FramePrefetcher::~FramePrefetcher() {
  {
    std::lock_guard lock(mutex_);
    stop_at_ = 0;
  }
  space_.notify_all();
  for (std::thread& t : readers_) t.join();
}

void FramePrefetcher::run(FrameSource* log) {
  std::unique_ptr<FrameSource> own;  // this thread's copy of the log (threads past the first)
  std::exception_ptr open_error;     // opening it failed: the answer for the first frame it takes
  if (!log) {
    try {
      own = options_.open();
      VKL_CHECK(own && own->size() == log_.size())
          << log_.path() << ": a reader thread's copy of the log has " << (own ? own->size() : 0) << " frames instead of "
          << log_.size();
      log = own.get();
    } catch (...) {
      open_error = std::current_exception();
    }
  }
  for (;;) {
    size_t k = 0;  // the frame to read, relative to first_
    {
      std::unique_lock lock(mutex_);
      space_.wait(lock, [&] { return claimed_ >= stop_at_ || claimed_ < returned_ + options_.depth; });
      if (claimed_ >= stop_at_) break;
      k = claimed_++;
    }
    Slot slot;
    try {
      if (open_error) std::rethrow_exception(open_error);
      Frame f = log->read(first_ + k);
      if (options_.transform) f = options_.transform(std::move(f));
      slot.frame = std::move(f);
    } catch (...) {
      slot.error = std::current_exception();
    }
    {
      std::lock_guard lock(mutex_);
      if (slot.error) stop_at_ = std::min(stop_at_, k + 1);
      slots_[k % slots_.size()] = std::move(slot);
    }
    ready_.notify_all();
  }
  ready_.notify_all();
}

Frame FramePrefetcher::next() {
  std::unique_lock lock(mutex_);
  VKL_CHECK(first_ + returned_ < end_) << log_.path() << ": no frame after " << end_ - 1 << " to prefetch";
  Slot& slot = slots_[returned_ % slots_.size()];
  ready_.wait(lock, [&] { return slot.frame || slot.error; });
  if (slot.error) std::rethrow_exception(slot.error);  // again on every later call
  Frame f = std::move(*slot.frame);
  slot.frame.reset();
  ++returned_;
  lock.unlock();
  space_.notify_all();
  return f;
}

}  // namespace vklabel::io
