// The controlled node's report: the node's health and rates on mmt/status, and the summary JSON (timings, every
// object's poses, losses and errors, the floor, DDS, and in teleop what the slave learned and how far boxes moved).
#include "domains/controlled/node/report.hpp"

#include <algorithm>
#include <cmath>

#include "common/summary.hpp"

namespace mmt::controlled::node {

std::uint64_t poses_published(const TrackedScene& st) {
  std::uint64_t n = 0;
  for (const NodeTrack& t : st.tracks) n += t.published;
  return n;
}

void publish_status(Writers& out, std::uint64_t seq, Nanos start, std::uint64_t tracked, const Histogram& track_ns,
                    const Acquisition& acq, const TrackedScene& st, double quality, const std::string& fault) {
  mmt::msg::NodeStatus s;
  s.node("controlled");
  s.seq(seq);
  s.stamp_ns(wall_now_ns());
  s.uptime_s(to_seconds(mono_now_ns() - start));
  std::string lost;
  for (const Track& t : st.set->tracks())
    if (t.loss.lost()) lost += (lost.empty() ? "lost (re-detecting): object " : ", ") + std::to_string(t.id);
  s.health(!fault.empty()                   ? mmt::msg::HEALTH_FAULT
           : quality > 0.3 && lost.empty() ? mmt::msg::HEALTH_OK
                                           : mmt::msg::HEALTH_DEGRADED);
  s.loop_rate_hz(static_cast<double>(tracked) / std::max(1e-9, to_seconds(mono_now_ns() - start)));
  s.processing_ms_mean(track_ns.mean() * 1e-6);
  s.processing_ms_p99(static_cast<double>(track_ns.quantile(0.99)) * 1e-6);
  s.samples_in(acq.acquired.load());
  s.samples_out(poses_published(st));
  s.samples_rejected(acq.dropped.load());
  s.deadline_misses(out.poses->health().deadline_missed);
  const std::string message = !fault.empty() ? fault : lost;
  if (!message.empty()) s.message(message.substr(0, 127));
  out.status->write(s);
}

nlohmann::json summary_json(const ControlledConfig& c, const FrameSource& source, const Preprocessor& pre,
                            const TrackedScene& st, const Acquisition& acq, const Histogram& track_ns,
                            const Histogram& particles, std::uint64_t tracked, double elapsed, const Writers& out,
                            const dds::Participant& participant, const Recorder* recorder) {
  nlohmann::json j;
  j["node"] = "controlled";
  j["source"] = source.description();
  j["scenario"] = scenario_name(c.synthetic.scenario);
  j["object"] = c.object_entry.name;
  j["tracker"] = st.set->tracks().front().tracker->name();
  j["duration_s"] = elapsed;
  j["frames"] = acq.acquired.load();
  j["frames_tracked"] = tracked;
  j["frames_dropped"] = acq.dropped.load();
  nlohmann::json objects = nlohmann::json::array();
  bool any_truth = false, any_detection = false;
  for (std::size_t k = 0; k < st.tracks.size(); ++k) {
    const Track& t = st.set->tracks()[k];
    const NodeTrack& n = st.tracks[k];
    nlohmann::json o = {{"id", t.id}, {"name", t.entry.name}, {"poses_published", n.published}, {"init", t.init}};
    nlohmann::json windows = nlohmann::json::array();
    for (const auto& w : t.loss.windows()) windows.push_back({{"lost_at_frame", w.from_frame}, {"found_at_frame", w.to_frame}});
    o["lost"] = {{"events", t.loss.windows().size()}, {"frames", t.loss.lost_frames()}, {"windows", windows}};
    if (c.slave)
      o["contact_fusion"] = {{"frames", n.contact.contact_frames()},
                             {"offset_mm", {n.contact.offset().x() * 1e3, n.contact.offset().y() * 1e3,
                                            n.contact.offset().z() * 1e3}}};
    (std::string(t.init) == "truth" ? any_truth : any_detection) = true;
    if (n.track_ns.count() > 0) o["tracking_ms"] = stats_json(n.track_ns, 1e-6);
    if (n.error_um.count() > 0) {
      o["error_mm"] = stats_json(n.error_um, 1e-3);
      o["error_deg"] = stats_json(n.error_udeg, 1e-6);  // what the object's symmetry hides left out
    }
    objects.push_back(o);
  }
  j["init"] = any_truth && any_detection ? "mixed" : any_truth ? "truth" : "detection";
  j["poses_published"] = poses_published(st);  // of every tracked object
  j["objects"] = objects;
  j["tracking_rate_hz"] = static_cast<double>(tracked) / std::max(elapsed, 1e-9);
  j["tracking_ms"] = stats_json(track_ns, 1e-6);
  j["preprocess_ms"] = stats_json(acq.preprocess_ns, 1e-6);
  j["preprocess_stages_ms"] = {{"roi", stats_json(acq.roi_ns, 1e-6)},
                               {"floor", stats_json(acq.floor_ns, 1e-6)},
                               {"voxel", stats_json(acq.voxel_ns, 1e-6)}};
  // How many frames were preprocessed in the tracked objects' window, and its share of the image (‰).
  j["preprocess_window"] = {{"margin_mm", c.window_margin_m * 1e3},
                            {"frames", acq.window_permille.count()},
                            {"image_permille", stats_json(acq.window_permille, 1.0)}};
  if (!st.detection.is_null()) j["detection"] = st.detection;
  if (recorder) j["recorded"] = {{"dir", c.record_dir}, {"frames", recorder->frames_written()}};
  j["particles"] = stats_json(particles, 1.0);
  if (st.tracks.front().error_um.count() > 0) {  // the first object's, as in every scenario
    j["error_mm"] = objects.front()["error_mm"];
    j["error_deg"] = objects.front()["error_deg"];
  }
  j["leaf_mm"] = c.tracker.leaf_m * 1e3;
  const FloorRemoval& floor = pre.floor();
  j["floor"] = {{"normal_in_sensor", {floor.floor().normal.x(), floor.floor().normal.y(), floor.floor().normal.z()}},
                {"cut_height_mm", floor.cut_height_m() * 1e3}};
  j["dds"] = {{"domain", participant.domain_id()}, {"qos_file", participant.qos_file()},
              {"reannouncements", participant.reannouncements()},
              {"pose_subscribers", out.poses->matched()}};
  j["poses_deadline_missed"] = out.poses->health().deadline_missed;
  if (c.common.netem) j["netem"] = netem::netem_json(*c.common.netem, *participant.netem_stats());
  return j;
}

nlohmann::json estimation_json(const TrackedScene& st, const Slave& slave) {
  nlohmann::json list = nlohmann::json::array();
  for (std::size_t k = 0; k < st.tracks.size(); ++k) {
    const Track& t = st.set->tracks()[k];
    const NodeTrack& n = st.tracks[k];
    if (!n.deadband) continue;
    const SlaveEstimate e = slave.estimate(static_cast<int>(k)).value_or(SlaveEstimate{});
    const bool any = e.parameters.samples > 0;
    list.push_back({{"id", t.id},
                    {"friction", any ? e.parameters.friction : t.entry.friction},
                    {"mass_kg", any ? e.parameters.mass_kg : t.entry.mass_kg},
                    {"friction_confidence", e.parameters.friction_confidence},
                    {"mass_confidence", e.parameters.mass_confidence},
                    {"friction_sigma", e.parameters.friction_sigma},
                    {"mass_sigma_kg", e.parameters.mass_sigma_kg},
                    {"prior_friction", t.entry.friction},
                    {"prior_mass_kg", t.entry.mass_kg},
                    {"samples", e.parameters.samples},
                    {"sliding_s", e.sliding_s},
                    {"updates_sent", n.deadband->sent()},
                    {"updates_suppressed", n.deadband->suppressed()},
                    {"model_revision", n.model_revision},
                    {"split_revision", n.split_revision},
                    {"converged_after_s", e.converged_after_s >= 0.0 ? nlohmann::json(e.converged_after_s)
                                                                      : nlohmann::json(nullptr)}});
  }
  return list;
}

nlohmann::json world_json(const RemoteWorld& world, const std::vector<Pose>& start) {
  nlohmann::json objects = nlohmann::json::array();
  for (int i = 0; i < world.object_count(); ++i) {
    const Pose end = world.object_pose(i);
    const Pose& s0 = start[static_cast<std::size_t>(i)];
    objects.push_back({{"id", world.object_id(i)},
                       {"displacement_m", (end.position - s0.position).norm()},
                       {"displacement_x_m", end.position.x() - s0.position.x()},
                       {"rotation_deg", Eigen::AngleAxisd(end.orientation * s0.orientation.conjugate()).angle() * 180.0 / M_PI},
                       {"yaw_deg", so3_log(end.orientation * s0.orientation.conjugate()).z() * 180.0 / M_PI}});
  }
  return {{"objects", objects}};
}

}  // namespace mmt::controlled::node
