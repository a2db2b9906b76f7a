// The controlled node's IDL mapping: pose samples, object descriptors and the scene announcement.
#include "domains/controlled/node/wire.hpp"

#include <string>

#include "common/dds/convert.hpp"

namespace mmt::controlled::node {

mmt::msg::ObjectPose make_pose_sample(std::uint32_t object_id, std::uint64_t seq, Nanos capture_ns, const Pose& pose,
                                      const Eigen::Vector3d& v, const Eigen::Vector3d& w, double quality) {
  mmt::msg::ObjectPose s;
  s.object_id(object_id);
  s.frame_seq(seq);
  s.capture_stamp_ns(capture_ns);
  s.pose(dds::to_wire(pose));
  s.linear_velocity(dds::to_wire(v));
  s.angular_velocity(dds::to_wire(w));
  s.quality(static_cast<float>(quality));
  s.publish_stamp_ns(wall_now_ns());
  return s;
}

mmt::msg::ObjectDescriptor descriptor(const Track& t, const NodeTrack& n, const Pose& sensor_in_env) {
  mmt::msg::ObjectDescriptor d;
  d.object_id(t.id);
  d.name(t.entry.name);
  dds::set_parts(d, n.model.parts);
  d.box_size(dds::to_wire(t.entry.dimensions_m));
  d.mass(n.deadband ? n.deadband->sent_mass_kg() : t.entry.mass_kg);
  d.friction(n.deadband ? n.deadband->sent_friction() : t.entry.friction);
  d.restitution(t.entry.restitution);
  d.initial_pose(dds::to_wire(sensor_in_env * t.start_in_sensor));
  d.stamp_ns(wall_now_ns());
  d.initial_pose_source(t.init);
  d.model_revision(n.model_revision);
  d.symmetry(dds::to_wire(t.symmetry()));
  d.symmetry_frame(dds::to_wire(t.symmetry_frame()));
  return d;
}

mmt::msg::SceneInfo scene_info(const FrameSource& source, const Plane& floor_in_sensor, const Pose& sensor_in_env) {
  const Intrinsics& in = source.intrinsics();
  mmt::msg::SceneInfo info;
  info.run_id(std::to_string(wall_now_ns()));
  info.source(source.description());
  info.stamp_ns(wall_now_ns());
  info.floor_in_sensor(dds::to_wire(floor_in_sensor));
  info.sensor_in_environment(dds::to_wire(sensor_in_env));
  mmt::msg::CameraIntrinsics ci;
  ci.width(static_cast<std::uint32_t>(in.width));
  ci.height(static_cast<std::uint32_t>(in.height));
  ci.fx(in.fx);
  ci.fy(in.fy);
  ci.cx(in.cx);
  ci.cy(in.cy);
  ci.fps(in.fps);
  info.intrinsics(ci);
  info.pose_rate_hz(in.fps);
  return info;
}

}  // namespace mmt::controlled::node
