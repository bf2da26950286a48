#pragma once
// Private helpers of the alignment library. A minimal parallel-for over index ranges with
// std::thread: the alignment loops are short (a few ms) and few, so threads are spawned per call;
// no pool, no new dependency.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <numeric>
#include <random>
#include <thread>
#include <vector>

namespace vklabel::align::detail {

// Worker count for `threads` (0 = all hardware threads), never more than one per `min_per_thread`
// items.
inline int workerCount(int threads, size_t items, size_t min_per_thread) {
  const int hw = std::max(1, int(std::thread::hardware_concurrency()));
  const int want = threads > 0 ? threads : hw;
  const size_t by_size = std::max<size_t>(1, items / std::max<size_t>(1, min_per_thread));
  return int(std::min<size_t>(size_t(want), by_size));
}

// Calls fn(begin, end, worker) on `workers` contiguous chunks of [0, n); worker 0 runs on the
// calling thread.
template <typename Fn>
void parallelChunks(size_t n, int workers, Fn&& fn) {
  if (workers <= 1 || n < 2) {
    fn(size_t(0), n, 0);
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(size_t(workers - 1));
  const size_t chunk = (n + size_t(workers) - 1) / size_t(workers);
  for (int w = 1; w < workers; ++w) {
    const size_t b = std::min(n, size_t(w) * chunk), e = std::min(n, b + chunk);
    pool.emplace_back([&fn, b, e, w] { fn(b, e, w); });
  }
  fn(size_t(0), std::min(n, chunk), 0);
  for (auto& t : pool) t.join();
}

// Indices of up to `count` of n items, uniformly at random without replacement (partial
// Fisher-Yates with a fixed engine: the same subset on every run); all of them when count is 0 or
// at least n.
inline std::vector<uint32_t> randomSubset(size_t n, size_t count, uint32_t seed) {
  std::vector<uint32_t> idx(n);
  std::iota(idx.begin(), idx.end(), 0u);
  if (count == 0 || count >= n) return idx;
  std::mt19937 rng(seed);
  for (size_t i = 0; i < count; ++i) {
    const size_t j = i + size_t(rng() % uint32_t(n - i));
    std::swap(idx[i], idx[j]);
  }
  idx.resize(count);
  return idx;
}

}  // namespace vklabel::align::detail
