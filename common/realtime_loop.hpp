#pragma once
// One real-time thread's discipline, the same for the master's haptic loop and the slave's control loop:
// SCHED_FIFO where the host permits it (else the reason, and normal scheduling), the process memory locked
// resident (a first touch of a page would fault and wait on another thread's mapping), absolute deadlines with
// overruns counted (RateLoop), and the first exception captured rather than escaping the thread. `tick()` runs once
// per period and returns false to stop the loop; the loop owns all timing, the tick reads no clock of its own
// beyond the stamp it is given.
#include <atomic>
#include <exception>
#include <nlohmann/json.hpp>
#include <string>

#include "common/rate_loop.hpp"
#include "common/thread.hpp"

namespace mmt {

struct RealtimeRun {
  std::string realtime_status;  //!< empty when SCHED_FIFO was granted, else why not ("disabled by configuration")
  bool memory_locked = false;   //!< mlockall(MCL_CURRENT | MCL_FUTURE) succeeded
  RateLoopStats loop;           //!< period error, compute time, overruns, skipped deadlines, rate
  std::string fault;            //!< the exception that stopped the loop, in words; empty when none
  bool stopped_by_tick = false; //!< tick() returned false
};

//! A report for a loop that has not run yet (its scheduling says so).
inline RealtimeRun not_started() {
  RealtimeRun r;
  r.realtime_status = "not started";
  return r;
}

//! The summary's fragment of a real-time loop, the same keys for both sides: {rate_hz, period_error_us,
//! compute_us, overruns, skipped, realtime, realtime_note, memory_locked}.
nlohmann::json realtime_json(const RealtimeRun& run);

//! Asks for SCHED_FIFO at `priority` (0 = off) and locks memory; fills the two fields of `run`.
void enter_realtime(int priority, RealtimeRun& run);

//! Runs `tick(stamp_ns)` every 1/rate_hz s on `clock`'s absolute deadlines until `stop` or tick() returns false;
//! the stamp is clock time + `stamp_offset_ns` (the system clock for a monotonic clock, see wall_now_ns()).
template <typename Tick>
RealtimeRun run_realtime(const char* thread_name, Clock& clock, Nanos stamp_offset_ns, double rate_hz,
                         int rt_priority, const std::atomic<bool>& stop, Tick&& tick) {
  RealtimeRun run;
  set_thread_name(thread_name);
  enter_realtime(rt_priority, run);
  RateLoop loop(clock, from_seconds(1.0 / rate_hz));
  loop.start();
  try {
    while (!stop.load(std::memory_order_relaxed)) {
      if (!tick(clock.now_ns() + stamp_offset_ns)) {
        run.stopped_by_tick = true;
        break;
      }
      loop.wait();
    }
  } catch (const std::exception& e) {
    run.fault = e.what();
  } catch (...) {
    run.fault = "unknown exception";
  }
  run.loop = loop.stats();
  return run;
}

}  // namespace mmt
