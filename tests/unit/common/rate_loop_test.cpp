#include "common/rate_loop.hpp"

#include <gtest/gtest.h>

#include "common/error.hpp"

namespace mmt {
namespace {

// Deterministic clock: sleeping jumps time to the deadline (plus a configurable wake-up latency); work advances
// time explicitly.
class FakeClock final : public Clock {
 public:
  Nanos now_ns() override { return now; }
  void sleep_until_ns(Nanos deadline) override {
    ++sleeps;
    if (deadline > now) now = deadline + wake_latency;
  }
  Nanos now = 1'000'000'000;
  Nanos wake_latency = 0;
  int sleeps = 0;
};

TEST(RateLoop, DeadlinesAreAbsoluteSoWorkDoesNotCauseDrift) {
  FakeClock clock;
  RateLoop loop(clock, 1'000'000);
  loop.start();
  const Nanos t0 = clock.now;
  for (int i = 0; i < 1000; ++i) {
    clock.now += 300'000;  // 0.3 ms of work each cycle
    loop.wait();
  }
  // After 1000 cycles we are exactly 1000 periods after the start, whatever the work took.
  EXPECT_EQ(clock.now - t0, 1000 * 1'000'000);
  EXPECT_EQ(loop.stats().overruns, 0u);
  EXPECT_DOUBLE_EQ(loop.stats().rate_hz(), 1000.0);
  EXPECT_NEAR(static_cast<double>(loop.stats().compute_ns.quantile(0.5)), 300e3, 0.01 * 300e3);
}

TEST(RateLoop, LateCycleCountsAnOverrunAndCatchesUp) {
  FakeClock clock;
  RateLoop loop(clock, 1'000'000);
  loop.start();
  const Nanos t0 = clock.now;
  clock.now += 2'500'000;  // one long cycle: 2.5 periods of work
  loop.wait();             // deadline 1 ms already passed: no sleep
  EXPECT_EQ(loop.stats().overruns, 1u);
  for (int i = 0; i < 10; ++i) loop.wait();  // zero work: catches up to the schedule
  EXPECT_EQ(clock.now - t0, 11 * 1'000'000);
  EXPECT_EQ(loop.stats().skipped, 0u);
}

TEST(RateLoop, LongStallReanchorsAndCountsSkippedCycles) {
  FakeClock clock;
  RateLoop loop(clock, 1'000'000, 10);
  loop.start();
  const Nanos t0 = clock.now;
  clock.now += 100'000'000;  // a 100 ms stall
  loop.wait();
  EXPECT_EQ(loop.stats().skipped, 99u);
  loop.wait();
  // Re-anchored: the next deadline is on the period grid just after the stall, not 99 catch-up cycles.
  EXPECT_EQ(clock.now - t0, 101'000'000);
}

TEST(RateLoop, WakeLatencyIsRecordedAsPeriodError) {
  FakeClock clock;
  clock.wake_latency = 20'000;
  RateLoop loop(clock, 1'000'000);
  loop.start();
  for (int i = 0; i < 100; ++i) loop.wait();
  EXPECT_NEAR(static_cast<double>(loop.stats().wake_late_ns.quantile(0.5)), 20'000, 200);
}

TEST(RateLoop, RejectsNonPositivePeriod) {
  FakeClock clock;
  EXPECT_THROW(RateLoop(clock, 0), ConfigError);
}

}  // namespace
}  // namespace mmt
