#pragma once
// A small fixed thread pool for the exporters' PNG encodes and file writes. submit() blocks
// while the queue is full, so a fast renderer cannot pile up frames in memory; the first job
// that throws is remembered and rethrown by the next submit() or wait(), after which the
// remaining queued jobs are dropped (a failed export must stop, not write on). A job may submit
// jobs itself (a frame's job calling the exporters): those run at once on its thread, since a
// worker waiting for queue space that only workers make could wait forever.
#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace vklabel::exporters {

class JobPool {
 public:
  // threads = 0: one per hardware thread. max_queued = 0: 4 per thread.
  explicit JobPool(unsigned threads = 0, size_t max_queued = 0);
  ~JobPool();  // waits for running jobs, drops queued ones when unwinding after an error
  JobPool(const JobPool&) = delete;
  JobPool& operator=(const JobPool&) = delete;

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

}  // namespace vklabel::exporters
