#pragma once
// Splits [0, n) into `threads` contiguous slices and runs fn(begin, end) on each, the first on
// the calling thread. An exception thrown in any slice is carried back and rethrown here once
// every thread has joined: an uncaught exception on a std::thread would call std::terminate and
// take the whole evaluation (and its unsaved episode) down with it.
#include <algorithm>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace qnav::sim {

template <class Fn>
void parallel_ranges(std::size_t n, int threads, Fn&& fn) {
  const std::size_t k = static_cast<std::size_t>(std::max(1, threads));
  if (k == 1 || n < 2) {
    fn(std::size_t{0}, n);
    return;
  }
  std::exception_ptr first;
  std::mutex m;
  auto guarded = [&](std::size_t a, std::size_t b) {
    try {
      fn(a, b);
    } catch (...) {
      std::lock_guard<std::mutex> lock(m);
      if (!first) first = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(k - 1);
  for (std::size_t i = 1; i < k; ++i) pool.emplace_back(guarded, n * i / k, n * (i + 1) / k);
  guarded(0, n / k);
  for (auto& t : pool) t.join();
  if (first) std::rethrow_exception(first);
}

}  // namespace qnav::sim
