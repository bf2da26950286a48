#include "core/export/job_pool.h"

#include <algorithm>

namespace vklabel::exporters {

namespace {
thread_local const JobPool* current_pool = nullptr;  // the pool whose worker this thread is
}

JobPool::JobPool(unsigned threads, size_t max_queued) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  max_queued_ = max_queued ? max_queued : 4 * size_t(threads);
  for (unsigned i = 0; i < threads; ++i) workers_.emplace_back([this] { run(); });
}

JobPool::~JobPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    queue_.clear();
  }
  work_.notify_all();
  for (auto& t : workers_) t.join();
}

void JobPool::rethrowLocked(std::unique_lock<std::mutex>& lock) {
  if (!error_) return;
  std::exception_ptr e = error_;
  error_ = nullptr;  // reported once; the pool stays usable for clean-up
  lock.unlock();
  std::rethrow_exception(e);
}

void JobPool::submit(std::function<void()> job) {
  if (current_pool == this) {
    job();  // an exception fails the calling job
    return;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  space_.wait(lock, [&] { return queue_.size() < max_queued_ || error_; });
  rethrowLocked(lock);
  queue_.push_back(std::move(job));
  lock.unlock();
  work_.notify_one();
}

void JobPool::wait() {
  std::unique_lock<std::mutex> lock(mutex_);
  idle_.wait(lock, [&] { return (queue_.empty() && running_ == 0) || (error_ && running_ == 0); });
  rethrowLocked(lock);
}

void JobPool::run() {
  current_pool = this;
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    work_.wait(lock, [&] { return stop_ || !queue_.empty(); });
    if (stop_) return;
    std::function<void()> job = std::move(queue_.front());
    queue_.pop_front();
    ++running_;
    lock.unlock();
    space_.notify_one();
    std::exception_ptr failed;
    try {
      job();
    } catch (...) {
      failed = std::current_exception();
    }
    lock.lock();
    --running_;
    if (failed && !error_) {
      error_ = failed;
      queue_.clear();
      space_.notify_all();
    }
    if (queue_.empty() && running_ == 0) idle_.notify_all();
    if (error_ && running_ == 0) idle_.notify_all();
  }
}

}  // namespace vklabel::exporters
