#include "domains/master/node/master_summary.hpp"

#include <algorithm>
#include <vector>

#include "common/netem/netem_transport.hpp"
#include "common/summary.hpp"

namespace mmt::master {
namespace {

// Evaluation only: the local model against the truth once the remote box rested (`model_objects`, in object id
// order — the controlled side's --object order —, and the worst), with the force error while touching each.
void add_final_model_error(nlohmann::json& j, const ModelMailbox& mailbox, const ModelErrorMeter& m,
                           const TransparencyMeter& transparency) {
  nlohmann::json per = nlohmann::json::array();
  double worst_mm = -1.0, worst_deg = -1.0;
  std::vector<int> slots(static_cast<std::size_t>(mailbox.object_count()));
  for (std::size_t k = 0; k < slots.size(); ++k) slots[k] = static_cast<int>(k);
  std::sort(slots.begin(), slots.end(), [&](int a, int b) { return mailbox.object_id(a) < mailbox.object_id(b); });
  for (const int slot : slots) {
    const ModelErrorMeter::FinalError& f = m.final_error(slot);
    const std::uint32_t id = mailbox.object_id(slot);
    nlohmann::json o = {{"id", id}, {"model_displacement_m", m.model_displacement_m(slot)}};
    if (transparency.object_pairs(id) > 0) {
      o["force_error_rms_n"] = transparency.object_rms_n(id);
      o["force_pairs"] = transparency.object_pairs(id);
    }
    if (f.valid) {
      o["model_error_final_mm"] = f.mm;
      o["model_error_final_deg"] = f.deg;
    }
    per.push_back(o);
    if (!f.valid) continue;
    worst_mm = std::max(worst_mm, f.mm);
    worst_deg = std::max(worst_deg, f.deg);
  }
  j["model_objects"] = per;
  if (worst_mm >= 0.0) {
    j["model_error_final_mm"] = worst_mm;
    j["model_error_final_deg"] = worst_deg;
  }
}

// Evaluation only: the model's error over the run, in contact, and the tracked pose's age.
void add_model_error(nlohmann::json& j, const ModelErrorMeter& m) {
  if (m.error_um().count() > 0) j["model_error_mm"] = stats_json(m.error_um(), 1e-3);
  if (m.contact_error_mdeg().count() > 0) j["model_error_in_contact_deg"] = stats_json(m.contact_error_mdeg(), 1e-3);
  j["model_error_skipped_stale_truth"] = m.stale();
  if (m.pose_age_us().count() > 0) j["pose_age_ms"] = stats_json(m.pose_age_us(), 1e-3);
}

// The haptic loop's figures (summary `haptic`).
nlohmann::json haptic_json(const MasterConfig& c, const HapticLoop& loop, const PhysicsWorld& world) {
  const HapticStats& hs = loop.stats();
  nlohmann::json j = realtime_json(loop.realtime_run());
  j.update(nlohmann::json{{"ticks", hs.ticks},
                 {"target_rate_hz", c.rate_hz},
                 {"period_us", stats_json(hs.period_ns, 1e-3)},
                 {"gaps_over_ms",  // ticks that came this long after the previous one (loop stalls)
                  {{"2", hs.period_ns.count_above(2'000'000)},
                   {"5", hs.period_ns.count_above(5'000'000)},
                   {"20", hs.period_ns.count_above(20'000'000)}}},
                 {"dropped_substeps", world.dropped_substeps()},
                 {"device_faults", hs.device_faults},
                 {"bodies_refused", hs.bodies_refused},
                 {"seqlock_gave_up", hs.seqlock_gave_up},
                 {"telemetry_dropped", hs.telemetry_dropped}});
  return j;
}

}  // namespace

nlohmann::json summary_json(const MasterConfig& c, const HapticLoop& loop, const PhysicsWorld& world,
                            const ModelMailbox& mailbox, const NetworkCounters& counters,
                            const NetworkThread& network, const Telemetry& tel, const dds::Participant& participant,
                            double duration_s) {
  const HapticStats& hs = loop.stats();
  nlohmann::json j;
  j["node"] = "master";
  j["device"] = c.device;
  j["duration_s"] = duration_s;
  j["scene_received"] = counters.scene_received.load();
  j["scenes_rejected"] = counters.scenes_rejected.load();
  j["objects"] = mailbox.object_count();
  j["objects_received"] = counters.objects_received.load();
  j["objects_rejected"] = counters.objects_rejected.load();
  j["init"] = counters.truth_start && counters.detected_start ? "mixed"
              : counters.truth_start                          ? "truth"
              : counters.detected_start                       ? "detection"
                                                              : "none";
  j["poses_received"] = counters.poses_received.load();
  j["poses_rejected"] = counters.poses_rejected.load();
  j["poses_unknown_object"] = counters.poses_unknown_object.load();
  j["poses_duplicate"] = counters.poses_duplicate.load();
  j["poses_out_of_order"] = counters.poses_out_of_order.load();
  j["poses_bad_stamp"] = counters.poses_bad_stamp.load();
  j["poses_lost"] = counters.poses_lost.load();
  j["pose_stream_restarts"] = counters.pose_stream_restarts.load();
  j["evaluate"] = c.evaluate;
  j["ground_truth_received"] = counters.truth_received.load();
  j["ground_truth_rejected"] = counters.truth_rejected.load();
  j["corrections_applied"] = hs.corrections_applied;
  j["corrections_refused"] = hs.corrections_refused;
  j["low_quality_held"] = hs.low_quality_held;
  j["model_updates_received"] = counters.model_updates_received.load();
  j["model_updates_rejected"] = counters.model_updates_rejected.load();
  j["model_updates_applied"] = hs.model_updates_applied;
  j["faces_applied"] = hs.faces_applied;
  j["haptic"] = haptic_json(c, loop, world);
  if (const ModelErrorMeter* m = tel.model_error()) add_model_error(j, *m);
  j["max_force_n"] = hs.max_force_n;
  j["max_force_step_n"] = hs.max_force_step_n;
  j["contact_ticks"] = hs.contact_ticks;
  j["slip_ticks"] = hs.slip_ticks;
  nlohmann::json stale_ids = nlohmann::json::array();
  for (int slot = 0; slot < mailbox.object_count(); ++slot) {
    if (loop.slot_stale(slot)) stale_ids.push_back(mailbox.object_id(slot));
  }
  j["stale"] = !stale_ids.empty();
  j["stale_objects"] = stale_ids;
  j["stale_events"] = hs.stale_events;
  j["correction"] = {{"time_constant_s", c.physics.correction_time_constant_s},
                     {"contact_force_rate_n_per_s", c.correction_force_rate_n_per_s},
                     {"max_extrapolation_s", c.physics.max_extrapolation_s},
                     {"stale_after_s", c.physics.stale_after_s},
                     {"pushable", loop.pushable()}};
  j["operator_published"] = tel.commands().published();
  j["observe"] = c.observe;
  j["operator_writer"] = dds::to_string(tel.commands().writer_id());
  j["operator_strength"] = c.observe ? nlohmann::json() : nlohmann::json(c.operator_strength);
  j["in_command_at_end"] = tel.commands().in_command();
  j["command_changes"] = tel.commands().command_changes();
  j["commanded_slave_s"] = tel.commands().commanded_s();
  j["command_delay_s"] = tel.commands().command_delay_s();
  j["slave_received"] = counters.slave_received.load();
  j["slave_rejected"] = counters.slave_rejected.load();
  if (counters.slave_received > 0) {
    nlohmann::json t = tel.transparency().summary();
    t["force_step_max_n"] = hs.max_force_step_n;
    t["correction_step_max_n"] = hs.max_correction_step_n;
    t["correction_energy_j"] = world.correction_energy_j();  // what corrections did on the operator (passive: ~0)
    j["transparency"] = t;
    j["pushes"] = tel.pushes_json();
  }
  if (const ModelErrorMeter* m = tel.model_error()) add_final_model_error(j, mailbox, *m, tel.transparency());
  const dds::EndpointHealth ph = network.pose_health();
  j["poses_deadline_missed"] = ph.deadline_missed;
  j["poses_liveliness_lost"] = ph.liveliness_lost;
  if (c.common.netem) j["netem"] = netem::netem_json(*c.common.netem, *participant.netem_stats());
  j["dds"] = {{"domain", participant.domain_id()},
              {"qos_file", participant.qos_file()},
              {"reannouncements", participant.reannouncements()}};
  return j;
}


}  // namespace mmt::master
