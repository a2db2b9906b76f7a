// The controlled node's tracking step: the tool cut, each object's track step, contact fusion, the pose sample,
// the slave's motion cue and the evaluation against the truth.
#include "domains/controlled/node/tracking_step.hpp"

#include <cmath>

#include "domains/controlled/node/wire.hpp"

namespace mmt::controlled::node {

TrackResult TrackingStep::run(const Prepared& item, std::optional<double>& error_mm) {
  TrackResult first;
  const Cloud* all = item.object.get();
  if (item.tool) {  // the slave's tool is no object: its points go before any tracker sees them
    ToolRegion tool;
    const Pose env_in_sensor = st_.sensor_in_env.inverse();
    tool.centre = env_in_sensor * item.tool->position;
    tool.up = env_in_sensor.orientation * Eigen::Vector3d::UnitZ();
    tool.radius_m = tool_radius_m_;
    points_outside_tool(*item.object, tool, kToolMarginM, without_tool_);
    all = &without_tool_;
  }
  std::size_t sliding = 0, slides = 0;
  for (std::size_t k = 0; k < st_.tracks.size(); ++k) {
    const TrackResult tr = track_one(k, item, *all, k == 0 ? &error_mm : nullptr);
    if (k == 0) first = tr;
    if (st_.tracks[k].sliding) {
      sliding = k;
      ++slides;
    }
  }
  // The slave's estimator learns only while the tracker sees one object slide: one that pushes another shares
  // the tool's force with it, and would be learned as their sum.
  if (slave_ && slides == 1) slave_->observe_motion(static_cast<int>(sliding), item.capture_ns);
  if (window_) window_->update(*st_.set, in_, item.seq);  // where the next frames are preprocessed
  return first;
}

TrackResult TrackingStep::track_one(std::size_t k, const Prepared& item, const Cloud& all,
                                    std::optional<double>* error_mm) {
  const Track& t = st_.set->tracks()[k];
  NodeTrack& n = st_.tracks[k];
  const Nanos t0 = mono_now_ns();
  // Touched by the slave's tool (its own force sensor, the contact fusion's threshold): it may move any moment.
  const bool touched = item.tool && item.tool->contact_id == static_cast<int>(t.id) &&
                       n.contact.trusts(item.tool->contact_force);
  const TrackStep step = st_.set->step(k, all, item.frame.get(), in_, item.capture_ns, item.seq, touched);
  if (step.updated) n.track_ns.record(step.update_ns);
  const TrackResult& tr = step.result;
  Pose pose_env = st_.sensor_in_env * tr.pose_in_sensor;
  if (item.tool)
    pose_env.position += n.contact.update(item.tool->position, item.tool->contact_force, item.tool->contact_id,
                                          t.id, pose_env, t.box.size_m, tool_radius_m_, item.capture_ns, t.box.pose);
  // The tracker's own motion state, turned into the environment frame; none while lost.
  const bool lost = step.lost;
  const Eigen::Quaterniond& r = st_.sensor_in_env.orientation;
  const Eigen::Vector3d v = lost ? Eigen::Vector3d::Zero() : Eigen::Vector3d(r * tr.velocity);
  const Eigen::Vector3d w = lost ? Eigen::Vector3d::Zero() : Eigen::Vector3d(r * tr.spin);
  if (out_.poses->write(make_pose_sample(t.id, item.seq, item.capture_ns, pose_env, v, w, tr.quality)))
    ++n.published;
  if (log_.enabled())  // --log DIR: one row per object and frame (environment frame)
    log_.row("%llu,%lld,%u,%.6f,%.6f,%.6f,%.8f,%.8f,%.8f,%.8f,%.5f,%.5f,%.5f,%.4f,%d,%zu,%.3f,%d",
             static_cast<unsigned long long>(item.seq), static_cast<long long>(item.capture_ns), t.id,
             pose_env.position.x(), pose_env.position.y(), pose_env.position.z(), pose_env.orientation.w(),
             pose_env.orientation.x(), pose_env.orientation.y(), pose_env.orientation.z(), v.x(), v.y(), v.z(),
             tr.quality, tr.particles, step.points->size(), to_millis(mono_now_ns() - t0), lost ? 1 : 0);
  // Whether the tracker sees it slide (its horizontal speed over the last 0.2 s of tracked positions): the
  // slave's estimator learns from it (run()).
  n.sliding = !lost && horizontal_speed(n, pose_env.position, item.capture_ns) > kMovingSpeedMPerS;
  std::optional<Pose> truth = k == 0 ? item.truth_in_sensor : n.static_truth_in_sensor;
  if (k > 0 && k - 1 < item.more_truth_in_sensor.size()) truth = item.more_truth_in_sensor[k - 1];  // a live world
  if (truth) evaluate(t, n, item, pose_env, *truth, lost ? nullptr : error_mm, !lost);
  return tr;
}

void TrackingStep::evaluate(const Track& t, NodeTrack& n, const Prepared& item, const Pose& pose_env,
                            const Pose& truth_in_sensor, std::optional<double>* error_mm, bool record) {
  const Pose truth_env = st_.sensor_in_env * truth_in_sensor;
  n.truth_velocity.update(truth_env, item.capture_ns);
  out_.truth->write(make_pose_sample(t.id, item.seq, item.capture_ns, truth_env, n.truth_velocity.linear(),
                                     n.truth_velocity.angular(), 1.0));
  if (!record) return;
  // Of the estimate's equivalent closest to the truth: a mesh's half-turn about its own centre moves its origin.
  const Pose same = closest_symmetric(pose_env, truth_env, t.symmetry(), t.symmetry_frame());
  const double err_mm = translation_distance(same, truth_env) * 1e3;
  n.error_um.record(static_cast<std::int64_t>(err_mm * 1e3));
  const double err_deg = rotation_angle(same, truth_env) * 180.0 / M_PI;
  n.error_udeg.record(static_cast<std::int64_t>(err_deg * 1e6));
  if (error_mm) *error_mm = err_mm;
}

double TrackingStep::horizontal_speed(NodeTrack& t, const Eigen::Vector3d& p, Nanos stamp) {
  const std::size_t n = t.recent_m.size();
  const std::size_t slot = t.recent_count % n;
  const std::size_t oldest = t.recent_count >= n ? slot : 0;
  const Eigen::Vector3d from = t.recent_m[oldest];
  const Nanos from_ns = t.recent_ns[oldest];
  const bool full = t.recent_count >= n;
  t.recent_m[slot] = p;
  t.recent_ns[slot] = stamp;
  ++t.recent_count;
  if (!full || stamp <= from_ns) return 0.0;
  const Eigen::Vector3d d = p - from;
  return std::hypot(d.x(), d.y()) / to_seconds(stamp - from_ns);
}

}  // namespace mmt::controlled::node
