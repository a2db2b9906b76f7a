#pragma once
// Fixed-rate loop pacing on absolute deadlines: deadline_k = start + k·period, so there is no drift from
// relative sleeps. A late cycle runs at once (catch-up) and is counted as an overrun; when the loop falls more
// than max_lag periods behind it re-anchors on now and counts the skipped cycles. wait() records how late each
// wake-up was (period error) and how long the work since the previous wake took (compute time).
// Never allocates or locks after construction, so it is safe on the haptic thread.
#include <cstdint>

#include "common/histogram.hpp"
#include "common/time.hpp"

namespace mmt {

struct RateLoopStats {
  std::uint64_t cycles = 0;      //!< completed wait() calls
  std::uint64_t overruns = 0;    //!< cycles whose work ran past the next deadline
  std::uint64_t skipped = 0;     //!< deadlines dropped when re-anchoring after a long stall
  Histogram wake_late_ns;        //!< wake-up time minus deadline, ns (>= 0)
  Histogram compute_ns;          //!< time from one wake-up to the next wait() call, ns
  Nanos started_ns = 0;          //!< clock time of start()
  Nanos last_wake_ns = 0;        //!< clock time of the latest wake-up
  //! Mean achieved rate over the run: cycles / elapsed time, Hz.
  double rate_hz() const;
};

class RateLoop {
 public:
  //! period_ns > 0; max_lag_periods >= 1 bounds how far catch-up may run before re-anchoring.
  RateLoop(Clock& clock, Nanos period_ns, int max_lag_periods = 50);

  //! Anchors the schedule on the clock's current time; the first deadline is one period later.
  void start();
  //! Marks the end of this cycle's work and sleeps to the next deadline.
  void wait();

  Nanos period_ns() const { return period_; }
  //! The deadline the latest wait() slept to (clock time).
  Nanos current_deadline_ns() const { return deadline_; }
  const RateLoopStats& stats() const { return stats_; }

 private:
  Clock& clock_;
  Nanos period_;
  int max_lag_;
  Nanos deadline_ = 0;
  RateLoopStats stats_;
};

}  // namespace mmt
