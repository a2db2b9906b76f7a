#include "common/lockfree.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "tests/support/alloc_counter.hpp"

namespace mmt {
namespace {

struct Triple {
  std::uint64_t a, b, c;  // always written as (n, 2n, 3n)
};

TEST(SeqLock, EmptyUntilFirstStore) {
  SeqLock<Triple> s;
  EXPECT_FALSE(s.load().has_value());
  s.store({1, 2, 3});
  ASSERT_TRUE(s.load().has_value());
  EXPECT_EQ(s.load()->c, 3u);
  EXPECT_EQ(s.version(), 1u);
}

TEST(SeqLock, ReaderNeverSeesATornValue) {
  SeqLock<Triple> s;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::uint64_t n = 1; !done; ++n) {
      s.store({n, 2 * n, 3 * n});
      if (n % 16 == 0) std::this_thread::yield();
    }
  });
  std::uint64_t torn = 0, distinct = 0, last = 0;
  // Read until many different values were seen, so the reads really overlapped the writes. Both threads yield
  // now and then: on a loaded host that leaves them one core between them, they still interleave thousands of
  // times (without, a busy 2-core CI host gave 783 distinct values in 4.5 s).
  for (std::uint64_t reads = 0; distinct < 10000 && reads < 2'000'000'000; ++reads) {
    if (reads % 256 == 0) std::this_thread::yield();
    if (auto v = s.load()) {
      torn += (v->b != 2 * v->a || v->c != 3 * v->a);
      distinct += v->a != last;
      last = v->a;
    }
  }
  done = true;
  writer.join();
  EXPECT_GE(distinct, 10000u);
  EXPECT_EQ(torn, 0u);
}

TEST(SeqLock, BoundedReadSaysEmptyThenValue) {
  SeqLock<Triple> s;
  Triple out{7, 7, 7};
  EXPECT_EQ(s.try_load(out, 1), SeqLock<Triple>::Read::kEmpty);
  EXPECT_EQ(out.a, 7u);  // untouched
  s.store({1, 2, 3});
  EXPECT_EQ(s.try_load(out, 1), SeqLock<Triple>::Read::kValue);
  EXPECT_EQ(out.c, 3u);
}

// A real-time reader with one attempt per call against a writer that never pauses: every call returns (it can
// not spin), a value it reports is never torn, and a busy read leaves the caller's last value as it was.
TEST(SeqLock, BoundedReadNeverSpinsAndNeverTears) {
  SeqLock<Triple> s;
  s.store({1, 2, 3});
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::uint64_t n = 2; !done; ++n) s.store({n, 2 * n, 3 * n});
  });
  std::uint64_t torn = 0, values = 0, busy = 0;
  Triple out{1, 2, 3};
  for (int reads = 0; reads < 2'000'000; ++reads) {
    const Triple before = out;
    const auto r = s.try_load(out, 1);
    if (r == SeqLock<Triple>::Read::kValue) ++values;
    if (r == SeqLock<Triple>::Read::kBusy) {
      ++busy;
      torn += out.a != before.a;  // busy must not write
    }
    torn += (out.b != 2 * out.a || out.c != 3 * out.a);
  }
  done = true;
  writer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_GT(values, 0u);
  EXPECT_EQ(values + busy, 2'000'000u);
}

TEST(SpscRing, FifoOrderAndFullRefusal) {
  SpscRing<int, 4> r;
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(r.push(i));
  EXPECT_FALSE(r.push(99));  // full: the producer is told, never blocked
  for (int i = 0; i < 4; ++i) EXPECT_EQ(r.pop(), i);
  EXPECT_FALSE(r.pop().has_value());
}

TEST(SpscRing, TransfersEverythingAcrossThreadsInOrder) {
  auto r = std::make_unique<SpscRing<std::uint64_t, 1024>>();
  constexpr std::uint64_t kN = 200000;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kN;)
      if (r->push(i)) ++i;
  });
  std::uint64_t expected = 0;
  bool in_order = true;
  while (expected < kN)
    if (auto v = r->pop()) in_order &= (*v == expected++);
  producer.join();
  EXPECT_TRUE(in_order);
}

TEST(SpscRing, PushAndPopDoNotAllocate) {
  auto r = std::make_unique<SpscRing<Triple, 64>>();
  test::AllocationCounter allocations;
  for (std::uint64_t i = 0; i < 1000; ++i) {
    r->push({i, i, i});
    r->pop();
  }
  EXPECT_EQ(allocations.count(), 0u);
}

}  // namespace
}  // namespace mmt
