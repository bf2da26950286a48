#include "core/util/thread_pool.h"

#include <algorithm>

namespace vklabel::util {

namespace {
thread_local const ThreadPool* current_pool = nullptr;  // the pool whose worker this thread is
}

ThreadPool::ThreadPool(unsigned threads, size_t max_queued) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  max_queued_ = max_queued ? max_queued : 4 * size_t(threads);
  for (unsigned i = 0; i < threads; ++i) workers_.emplace_back([this] { run(); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    queue_.clear();
  }
  work_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::rethrowLocked(std::unique_lock<std::mutex>& lock) {
  if (!error_) return;
  std::exception_ptr e = error_;
  error_ = nullptr;  // reported once; the pool stays usable for clean-up
  lock.unlock();
  std::rethrow_exception(e);
}

void ThreadPool::submit(std::function<void()> job) {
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

void ThreadPool::wait() {
  std::unique_lock<std::mutex> lock(mutex_);
  idle_.wait(lock, [&] { return (queue_.empty() && running_ == 0) || (error_ && running_ == 0); });
  rethrowLocked(lock);
}

void ThreadPool::run() {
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

int workerCount(int threads, size_t items, size_t min_per_worker) {
  const int hw = std::max(1, int(std::thread::hardware_concurrency()));
  const int want = threads > 0 ? threads : hw;
  const size_t by_size = std::max<size_t>(1, items / std::max<size_t>(1, min_per_worker));
  return int(std::min<size_t>(size_t(want), by_size));
}

void parallelChunks(size_t n, int workers, const std::function<void(size_t, size_t, int)>& fn) {
  if (workers <= 1 || n < 2) {
    fn(size_t(0), n, 0);
    return;
  }
  ThreadPool pool(unsigned(workers - 1), size_t(workers));
  const size_t chunk = (n + size_t(workers) - 1) / size_t(workers);
  for (int w = 1; w < workers; ++w) {
    const size_t b = std::min(n, size_t(w) * chunk), e = std::min(n, b + chunk);
    pool.submit([&fn, b, e, w] { fn(b, e, w); });
  }
  std::exception_ptr failed;
  try {
    fn(size_t(0), std::min(n, chunk), 0);
  } catch (...) {
    failed = std::current_exception();
  }
  pool.wait();  // the other chunks use fn's captures: they end before an exception leaves
  if (failed) std::rethrow_exception(failed);
}

}  // namespace vklabel::util
