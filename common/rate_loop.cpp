#include "common/rate_loop.hpp"

#include "common/error.hpp"

namespace mmt {

double RateLoopStats::rate_hz() const {
  const Nanos elapsed = last_wake_ns - started_ns;
  return elapsed > 0 ? static_cast<double>(cycles) / to_seconds(elapsed) : 0.0;
}

RateLoop::RateLoop(Clock& clock, Nanos period_ns, int max_lag_periods)
    : clock_(clock), period_(period_ns), max_lag_(max_lag_periods) {
  MMT_THROW_UNLESS(period_ns > 0, "RateLoop: the period must be positive");
  MMT_THROW_UNLESS(max_lag_periods >= 1, "RateLoop: max_lag_periods must be at least 1");
}

void RateLoop::start() {
  stats_ = RateLoopStats{};
  stats_.started_ns = stats_.last_wake_ns = clock_.now_ns();
  deadline_ = stats_.started_ns;
}

void RateLoop::wait() {
  const Nanos work_end = clock_.now_ns();
  stats_.compute_ns.record(work_end - stats_.last_wake_ns);
  deadline_ += period_;
  if (work_end > deadline_) {
    ++stats_.overruns;
    const Nanos behind = (work_end - deadline_) / period_;
    if (behind >= max_lag_) {
      stats_.skipped += static_cast<std::uint64_t>(behind);
      deadline_ += behind * period_;
    }
  }
  clock_.sleep_until_ns(deadline_);
  const Nanos woke = clock_.now_ns();
  stats_.wake_late_ns.record(woke > deadline_ ? woke - deadline_ : 0);
  stats_.last_wake_ns = woke;
  ++stats_.cycles;
}

}  // namespace mmt
