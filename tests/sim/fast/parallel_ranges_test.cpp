// The simulator's worker threads (renderer rows, true-map clearance) carry a slice's exception
// back to the caller instead of calling std::terminate, and the pool they run on serves
// repeated, nested and concurrent calls.
#include <gtest/gtest.h>

#include <atomic>
#include <functional>
#include <stdexcept>
#include <thread>
#include <vector>

#include "qnav/sim/parallel_ranges.hpp"

namespace qnav::sim {
namespace {

TEST(ParallelRanges, CoversEveryIndexOnce) {
  for (int threads : {1, 2, 3, 7}) {
    std::vector<std::atomic<int>> seen(101);
    parallel_ranges(seen.size(), threads, [&](size_t a, size_t b) {
      for (size_t i = a; i < b; ++i) ++seen[i];
    });
    for (size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i].load(), 1) << threads << " threads, index " << i;
  }
}

TEST(ParallelRanges, CarriesAWorkerExceptionBackToTheCaller) {
  // The last slice runs on a worker thread, never on the caller.
  std::atomic<int> finished{0};
  EXPECT_THROW(parallel_ranges(100, 4,
                               [&](size_t a, size_t b) {
                                 if (b == 100) throw std::runtime_error("slice " + std::to_string(a));
                                 ++finished;
                               }),
               std::runtime_error);
  EXPECT_EQ(finished.load(), 3);  // the other slices ran to the end before the rethrow
  // An exception on the calling thread's own slice still joins the workers first.
  EXPECT_THROW(parallel_ranges(100, 2, [&](size_t a, size_t) {
                 if (a == 0) throw std::logic_error("first slice");
               }),
               std::logic_error);
}

// Slices run on a pool of threads kept between calls: many calls in a row, calls from inside
// a slice and calls from two threads at once each cover their range exactly once.
TEST(ParallelRanges, ManyNestedAndConcurrentCallsEachCoverTheirRange) {
  for (int call = 0; call < 500; ++call) {
    const int threads = 1 + call % 4;
    std::vector<std::atomic<int>> seen(37 + call % 5);
    parallel_ranges(seen.size(), threads, [&](size_t a, size_t b) {
      for (size_t i = a; i < b; ++i) ++seen[i];
    });
    for (size_t i = 0; i < seen.size(); ++i) ASSERT_EQ(seen[i].load(), 1) << "call " << call << ", index " << i;
  }
  std::vector<std::atomic<int>> nested(64 * 16);
  parallel_ranges(64, 2, [&](size_t a, size_t b) {
    for (size_t i = a; i < b; ++i)
      parallel_ranges(16, 2, [&](size_t c, size_t d) {
        for (size_t j = c; j < d; ++j) ++nested[i * 16 + j];
      });
  });
  for (size_t i = 0; i < nested.size(); ++i) ASSERT_EQ(nested[i].load(), 1) << "nested index " << i;
  std::vector<std::atomic<int>> left(5000), right(5000);
  auto hammer = [](std::vector<std::atomic<int>>& v) {
    for (int round = 0; round < 200; ++round)
      parallel_ranges(v.size(), 2, [&](size_t a, size_t b) {
        for (size_t i = a; i < b; ++i) ++v[i];
      });
  };
  std::thread other(hammer, std::ref(left));
  hammer(right);
  other.join();
  for (size_t i = 0; i < left.size(); ++i) {
    ASSERT_EQ(left[i].load(), 200) << "index " << i;
    ASSERT_EQ(right[i].load(), 200) << "index " << i;
  }
}

}  // namespace
}  // namespace qnav::sim
