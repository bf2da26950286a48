#pragma once
// Private helpers of the alignment library.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <numeric>
#include <random>
#include <vector>

#include "core/util/thread_pool.h"

namespace vklabel::align::detail {

// The parallel loops of the alignment library (short, few): util's chunked loop.
using util::parallelChunks;
using util::workerCount;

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
