#pragma once
// Splits [0, n) into `threads` contiguous slices and runs fn(begin, end) on each, the first on
// the calling thread. An exception thrown in any slice is carried back and rethrown here once
// every slice has finished: an uncaught exception on a std::thread would call std::terminate
// and take the whole evaluation (and its unsaved episode) down with it.
//
// The other slices run on a process-wide pool of threads started on first use and kept: the
// renderer calls this once per frame (about a thousand times per episode), and starting and
// joining threads for each call cost more than the slices of a small image. A call made while
// the pool is busy (from another thread, or from inside a slice) starts threads of its own, so
// nesting and concurrent callers never wait on each other. The slices and the order of work
// inside each are the same either way, so results do not depend on which threads run them.
#include <algorithm>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace qnav::sim {

namespace detail {
// Runs job(1) ... job(k - 1) on pool threads and job(0) on the caller, and returns once all
// have finished; false (nothing run) when the pool is serving another call. `job` must not
// throw (parallel_ranges wraps it).
bool run_on_pool(std::size_t k, const std::function<void(std::size_t)>& job);
}  // namespace detail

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
  const std::function<void(std::size_t)> slice = [&](std::size_t i) { guarded(n * i / k, n * (i + 1) / k); };
  if (!detail::run_on_pool(k, slice)) {
    std::vector<std::thread> own;
    own.reserve(k - 1);
    for (std::size_t i = 1; i < k; ++i) own.emplace_back(slice, i);
    slice(0);
    for (auto& t : own) t.join();
  }
  if (first) std::rethrow_exception(first);
}

}  // namespace qnav::sim
