#include "domains/master/node/status_publisher.hpp"

#include "common/dds/names.hpp"

namespace mmt::master {

StatusPublisher::StatusPublisher(dds::Participant& participant)
    : writer_(participant.make_writer<mmt::msg::NodeStatus>(dds::topic::kStatus, dds::profile::kStatusWriter)) {}

// The haptic loop's rate since the previous status, from the ticks' own stamps (0 before two samples).
double StatusPublisher::measured_rate_hz() {
  const auto [tick, ns] = newest_tick_;
  const auto [tick0, ns0] = rate_from_;
  rate_from_ = newest_tick_;
  return ns0 > 0 && ns > ns0 ? static_cast<double>(tick - tick0) / to_seconds(ns - ns0) : 0.0;
}

void StatusPublisher::publish(const Figures& f, const NetworkCounters& counters,
                              const dds::EndpointHealth& pose_health) {
  mmt::msg::NodeStatus s;
  s.node("master");
  s.seq(seq_++);
  s.stamp_ns(wall_now_ns());
  s.uptime_s(f.uptime_s);
  s.health(!f.fault.empty()       ? mmt::msg::HEALTH_FAULT
           : f.stale_objects > 0 ? mmt::msg::HEALTH_DEGRADED
                                 : mmt::msg::HEALTH_OK);
  s.loop_rate_hz(measured_rate_hz());
  s.samples_in(counters.poses_received.load());
  s.samples_out(f.samples_out);
  s.samples_rejected(counters.poses_rejected.load() + counters.poses_duplicate.load() +
                     counters.poses_out_of_order.load() + counters.poses_bad_stamp.load() +
                     counters.objects_rejected.load());
  s.deadline_misses(pose_health.deadline_missed);
  std::string note = f.fault;
  const auto add = [&note](const std::string& part) { note += (note.empty() ? "" : "; ") + part; };
  if (pose_health.liveliness_lost > 0)
    add("pose stream lost liveliness " + std::to_string(pose_health.liveliness_lost) + " times");
  if (f.stale_objects > 0) add(std::to_string(f.stale_objects) + " objects stale or lost");
  if (counters.objects_rejected > 0) add(std::to_string(counters.objects_rejected.load()) + " objects_rejected");
  if (counters.poses_rejected > 0) add(std::to_string(counters.poses_rejected.load()) + " poses_rejected");
  if (!note.empty()) s.message(note.substr(0, 127));
  writer_->write(s);
}

}  // namespace mmt::master
