#include "core/capture/frame_mailbox.h"

#include <utility>

namespace vklabel::capture {

void FrameMailbox::attach(FrameSink* sink) {
  std::lock_guard lock(mutex_);
  sink_ = sink;
}

void FrameMailbox::post(StreamFrame frame, uint64_t lost) {
  {
    std::lock_guard lock(mutex_);
    if (closed_) return;
    ++stats_.received;
    stats_.lost += lost;
    // The sink sees the frame under the lock so that attach(nullptr) cannot race a push; push()
    // returns at once by contract.
    if (sink_) sink_->push(frame);
    if (slot_) ++stats_.skipped;
    slot_ = std::move(frame);
  }
  posted_.notify_one();
}

void FrameMailbox::close(std::exception_ptr error) {
  {
    std::lock_guard lock(mutex_);
    if (closed_) return;
    closed_ = true;
    error_ = std::move(error);
  }
  posted_.notify_all();
}

std::optional<StreamFrame> FrameMailbox::take() {
  std::unique_lock lock(mutex_);
  posted_.wait(lock, [&] { return slot_.has_value() || closed_; });
  if (slot_) {
    std::optional<StreamFrame> frame = std::move(slot_);
    slot_.reset();
    ++stats_.taken;
    return frame;
  }
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
  return std::nullopt;
}

StreamStats FrameMailbox::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

}  // namespace vklabel::capture
