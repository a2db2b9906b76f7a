#include "common/histogram.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>

#include "tests/support/alloc_counter.hpp"

namespace mmt {
namespace {

TEST(Histogram, EmptyReportsZeros) {
  Histogram h;
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.quantile(0.5), 0);
  EXPECT_EQ(h.max(), 0);
  EXPECT_DOUBLE_EQ(h.mean(), 0.0);
}

TEST(Histogram, SmallValuesAreExact) {
  Histogram h;
  for (int v = 0; v < 100; ++v) h.record(v);
  EXPECT_EQ(h.quantile(0.5), 49);
  EXPECT_EQ(h.quantile(1.0), 99);
  EXPECT_EQ(h.min(), 0);
  EXPECT_DOUBLE_EQ(h.mean(), 49.5);
}

TEST(Histogram, QuantilesOfLargeValuesWithinOnePercent) {
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<std::int64_t> u(1'000, 50'000'000);
  std::vector<std::int64_t> values(20000);
  Histogram h;
  for (auto& v : values) {
    v = u(rng);
    h.record(v);
  }
  std::sort(values.begin(), values.end());
  for (double q : {0.1, 0.5, 0.9, 0.99}) {
    const auto exact = static_cast<double>(values[static_cast<std::size_t>(std::ceil(q * 20000)) - 1]);
    EXPECT_NEAR(static_cast<double>(h.quantile(q)), exact, 0.01 * exact) << "q=" << q;
  }
  EXPECT_EQ(h.max(), values.back());
}

TEST(Histogram, MergeEqualsRecordingEverything) {
  Histogram a, b, all;
  for (int i = 0; i < 1000; ++i) {
    (i % 2 ? a : b).record(i * 1000);
    all.record(i * 1000);
  }
  a.merge(b);
  EXPECT_EQ(a.count(), all.count());
  EXPECT_EQ(a.quantile(0.9), all.quantile(0.9));
  EXPECT_EQ(a.max(), all.max());
  EXPECT_DOUBLE_EQ(a.mean(), all.mean());
}

TEST(Histogram, CountAboveCountsTheSamplesBeyondAThreshold) {
  Histogram h;
  for (int i = 0; i < 1000; ++i) h.record(1'000'000);  // 1 ms ticks
  for (int i = 0; i < 7; ++i) h.record(6'000'000);
  h.record(30'000'000);
  EXPECT_EQ(h.count_above(2'000'000), 8u);
  EXPECT_EQ(h.count_above(5'000'000), 8u);
  EXPECT_EQ(h.count_above(20'000'000), 1u);
  EXPECT_EQ(h.count_above(40'000'000), 0u);
  EXPECT_EQ(h.count_above(0), 1008u);
}

TEST(Histogram, RecordDoesNotAllocate) {
  auto h = std::make_unique<Histogram>();
  test::AllocationCounter allocations;
  for (std::int64_t i = 0; i < 100000; ++i) h->record(i * 977);
  EXPECT_EQ(allocations.count(), 0u);
}

}  // namespace
}  // namespace mmt
