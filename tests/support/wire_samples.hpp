#pragma once
// Valid wire samples for tests that break one field at a time (validation, the master's input, hostile peers).
#include <cstdint>

#include "mmt_types.h"

namespace mmt::test {

inline mmt::msg::Vec3 vec(double x, double y, double z) {
  mmt::msg::Vec3 v;
  v.x(x);
  v.y(y);
  v.z(z);
  return v;
}

inline mmt::msg::Transform pose_at(double x, double y, double z) {
  mmt::msg::Transform t;
  t.position(vec(x, y, z));
  mmt::msg::Quat q;
  q.w(1.0);
  t.orientation(q);
  return t;
}

//! The default box of the synthetic scene, as mmt-controlled announces it.
inline mmt::msg::ObjectDescriptor valid_box(std::uint32_t id = 1) {
  mmt::msg::ObjectDescriptor d;
  d.object_id(id);
  d.name("box:0.21x0.09x0.06");
  d.shape(mmt::msg::SHAPE_BOX);
  d.box_size(vec(0.21, 0.09, 0.06));
  d.mass(0.3);
  d.friction(0.5);
  d.restitution(0.1);
  d.initial_pose(pose_at(-0.125, 0.0, 0.03));
  d.stamp_ns(1);
  d.initial_pose_source("detection");
  return d;
}

//! The L bracket as mmt-controlled announces it: SHAPE_COMPOUND of its two arms (8 corners each), resting at x 0.2.
inline mmt::msg::ObjectDescriptor valid_compound(std::uint32_t id = 1) {
  mmt::msg::ObjectDescriptor d = valid_box(id);
  d.name("l_bracket");
  d.shape(mmt::msg::SHAPE_COMPOUND);
  d.box_size(vec(0.14, 0.09, 0.05));
  d.initial_pose(pose_at(0.2, 0.0, 0.025));
  d.symmetry(mmt::msg::SYMMETRY_NONE);
  const double arms[2][6] = {{-0.07, -0.045, -0.025, 0.07, -0.01, 0.025},
                             {-0.07, -0.045, -0.025, -0.035, 0.045, 0.025}};
  for (const auto& a : arms)
    for (int i = 0; i < 8; ++i) d.hull_points().push_back(vec(i & 1 ? a[3] : a[0], i & 2 ? a[4] : a[1], i & 4 ? a[5] : a[2]));
  d.part_sizes({8, 8});
  return d;
}

inline mmt::msg::ObjectPose valid_pose(std::uint32_t id, std::uint64_t seq, std::int64_t capture_ns) {
  mmt::msg::ObjectPose p;
  p.object_id(id);
  p.frame_seq(seq);
  p.capture_stamp_ns(capture_ns);
  p.publish_stamp_ns(capture_ns);
  p.pose(pose_at(-0.125, 0.0, 0.03));
  p.quality(0.9f);
  return p;
}

inline mmt::msg::OperatorState valid_operator(std::uint64_t seq, std::int64_t stamp_ns) {
  mmt::msg::OperatorState o;
  o.seq(seq);
  o.stamp_ns(stamp_ns);
  o.device_position(vec(-0.25, 0.0, 0.03));
  o.proxy_position(vec(-0.25, 0.0, 0.03));
  o.contact_object_id(-1);
  return o;
}

}  // namespace mmt::test
