#pragma once
// The one thread pool of vklabel: a fixed set of workers behind a bounded queue. submit() blocks
// while the queue is full, so a fast producer (the label renderer) cannot pile up work in memory;
// the first job that throws is remembered and rethrown by the next submit() or wait(), after which
// the remaining queued jobs are dropped (a failed export must stop, not write on). A job may submit
// jobs itself (a frame's job calling the exporters): those run at once on its thread, since a
// worker waiting for queue space that only workers make could wait forever.
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace vklabel::util {

class ThreadPool {
 public:
  // threads = 0: one per hardware thread. max_queued = 0: 4 per thread.
  explicit ThreadPool(unsigned threads = 0, size_t max_queued = 0);
  ~ThreadPool();  // waits for running jobs, drops queued ones when unwinding after an error
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  void submit(std::function<void()> job);  // from a worker of this pool: runs job at once
  // Returns when every submitted job has finished; rethrows the first job's exception.
  void wait();
  unsigned threads() const { return unsigned(workers_.size()); }

 private:
  void run();
  void rethrowLocked(std::unique_lock<std::mutex>& lock);

  std::mutex mutex_;
  std::condition_variable work_, space_, idle_;
  std::deque<std::function<void()>> queue_;
  size_t max_queued_ = 0;
  size_t running_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
  std::vector<std::thread> workers_;
};

// Worker count for `threads` (0 = all hardware threads), never more than one per `min_per_worker`
// items.
int workerCount(int threads, size_t items, size_t min_per_worker);

// Calls fn(begin, end, chunk) on `workers` contiguous chunks of [0, n) and returns when all are
// done; chunk 0 runs on the calling thread, the others on a pool of workers - 1 threads made for
// the call (short loops, few calls: no pool to keep). The first exception is rethrown.
void parallelChunks(size_t n, int workers, const std::function<void(size_t, size_t, int)>& fn);

}  // namespace vklabel::util
