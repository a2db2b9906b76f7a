#pragma once
// StatusPublisher: the master's mmt/status, once a second from the telemetry thread and once more after a fault
// (so FAULT is seen): health (OK, DEGRADED while an object is stale, FAULT), the haptic loop's rate measured
// from its ticks' own stamps since the previous status (not the configured one), samples in/out/rejected, the
// pose stream's deadline misses, and a note naming what is wrong.
#include <cstdint>
#include <memory>
#include <string>
#include <utility>

#include "common/dds/participant.hpp"
#include "common/time.hpp"
#include "domains/master/node/network_input.hpp"
#include "mmt_types.h"

namespace mmt::master {

class StatusPublisher {
 public:
  explicit StatusPublisher(dds::Participant& participant);

  //! The newest haptic tick seen (its index and stamp), for the measured rate.
  void on_tick(std::uint64_t tick, Nanos stamp_ns) { newest_tick_ = {tick, stamp_ns}; }

  struct Figures {
    double uptime_s = 0.0;
    std::string fault;           //!< empty: no fault
    int stale_objects = 0;
    std::uint64_t samples_out = 0;  //!< operator commands published
  };
  void publish(const Figures& f, const NetworkCounters& counters, const dds::EndpointHealth& pose_health);

 private:
  double measured_rate_hz();

  std::unique_ptr<dds::Writer<mmt::msg::NodeStatus>> writer_;
  std::uint64_t seq_ = 0;
  std::pair<std::uint64_t, Nanos> newest_tick_{0, 0}, rate_from_{0, 0};  // (tick, stamp)
};

}  // namespace mmt::master
