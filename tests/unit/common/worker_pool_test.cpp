#include "common/worker_pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <vector>

#include "tests/support/alloc_counter.hpp"

namespace mmt {
namespace {

TEST(WorkerPool, CoversTheRangeExactlyOnceInParallelChunks) {
  for (int threads : {1, 2, 3, 8}) {
    WorkerPool pool(threads);
    for (int n : {0, 1, 2, 7, 1000}) {
      std::vector<std::atomic<int>> hits(static_cast<std::size_t>(n));
      pool.run(n, [&](int b, int e) {
        for (int i = b; i < e; ++i) hits[static_cast<std::size_t>(i)].fetch_add(1);
      });
      for (int i = 0; i < n; ++i) ASSERT_EQ(hits[static_cast<std::size_t>(i)].load(), 1) << threads << " " << n;
    }
  }
}

TEST(WorkerPool, RunDoesNotAllocateAfterConstruction) {
  WorkerPool pool(4);
  std::vector<double> out(4096);
  auto job = [&](int b, int e) {
    for (int i = b; i < e; ++i) out[static_cast<std::size_t>(i)] = i * 0.5;
  };
  pool.run(4096, job);
  test::AllocationCounter allocations;
  for (int k = 0; k < 200; ++k) pool.run(4096, job);
  EXPECT_EQ(allocations.count(), 0u);
  EXPECT_EQ(out[4095], 4095 * 0.5);
}

}  // namespace
}  // namespace mmt
