// Worker-thread helpers of the map builder: contiguous ranges over independent items, and a parallel sort.
#pragma once

#include <algorithm>
#include <cstddef>
#include <thread>
#include <vector>

namespace thermomap::mapping_detail {

// Worker threads for `requested` (0 = one per hardware thread), at most one per work item.
inline int workerCount(int requested, std::size_t items) {
  int n = requested > 0 ? requested : int(std::thread::hardware_concurrency());
  n = std::clamp(n, 1, 16);
  return int(std::min<std::size_t>(std::size_t(n), std::max<std::size_t>(1, items)));
}

// fn(begin, end) over [0, n) split into one contiguous range per worker (independent items only).
template <typename Fn>
void parallelRanges(std::size_t n, int requested, Fn&& fn, std::size_t min_items = 20000) {
  const int workers = n < min_items ? 1 : workerCount(requested, n);
  if (workers <= 1) {
    fn(std::size_t(0), n);
    return;
  }
  const std::size_t chunk = (n + std::size_t(workers) - 1) / std::size_t(workers);
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) {
    const std::size_t b = std::min(n, std::size_t(w) * chunk), e = std::min(n, b + chunk);
    if (b < e) pool.emplace_back([&fn, b, e] { fn(b, e); });
  }
  fn(std::size_t(0), std::min(n, chunk));
  for (auto& t : pool) t.join();
}

// std::sort of v, its ranges sorted by the workers and merged. Same result as one std::sort when no two
// elements compare equal (the keys carry a unique point index).
template <typename T>
void parallelSort(std::vector<T>& v, int requested) {
  const int workers = v.size() < 100000 ? 1 : workerCount(requested, v.size());
  std::vector<std::size_t> bounds;
  for (int w = 0; w <= workers; ++w) bounds.push_back(v.size() * std::size_t(w) / std::size_t(workers));
  parallelRanges(std::size_t(workers), workers, [&](std::size_t b, std::size_t e) {
    for (std::size_t w = b; w < e; ++w) std::sort(v.begin() + bounds[w], v.begin() + bounds[w + 1]);
  }, 2);
  for (int w = 1; w < workers; ++w)
    std::inplace_merge(v.begin(), v.begin() + bounds[w], v.begin() + bounds[w + 1]);
}

}  // namespace thermomap::mapping_detail
