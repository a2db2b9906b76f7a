#include "common/realtime_loop.hpp"

#include <sys/mman.h>

#include "common/summary.hpp"

namespace mmt {

void enter_realtime(int priority, RealtimeRun& run) {
  run.realtime_status = priority > 0 ? try_realtime_priority(priority) : "disabled by configuration";
  run.memory_locked = priority > 0 && mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
}

nlohmann::json realtime_json(const RealtimeRun& run) {
  return {{"rate_hz", run.loop.rate_hz()},
          {"period_error_us", stats_json(run.loop.wake_late_ns, 1e-3)},
          {"compute_us", stats_json(run.loop.compute_ns, 1e-3)},
          {"overruns", run.loop.overruns},
          {"skipped", run.loop.skipped},
          {"realtime", run.realtime_status.empty()},
          {"realtime_note", run.realtime_status.empty() ? "SCHED_FIFO" : run.realtime_status},
          {"memory_locked", run.memory_locked}};
}

}  // namespace mmt
