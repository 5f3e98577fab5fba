// The simulator's worker threads (renderer rows, true-map clearance) carry a slice's exception
// back to the caller instead of calling std::terminate.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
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

}  // namespace
}  // namespace qnav::sim
