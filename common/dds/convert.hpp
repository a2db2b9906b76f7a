#pragma once
// Conversions between our geometry vocabulary (Eigen) and the IDL wire types.
#include "common/geometry.hpp"
#include "mmt_types.h"

namespace mmt::dds {

inline mmt::msg::Vec3 to_wire(const Eigen::Vector3d& v) {
  mmt::msg::Vec3 w;
  w.x(v.x());
  w.y(v.y());
  w.z(v.z());
  return w;
}

inline Eigen::Vector3d from_wire(const mmt::msg::Vec3& w) { return {w.x(), w.y(), w.z()}; }

inline mmt::msg::Transform to_wire(const Pose& p) {
  mmt::msg::Transform t;
  t.position(to_wire(p.position));
  mmt::msg::Quat q;
  q.w(p.orientation.w());
  q.x(p.orientation.x());
  q.y(p.orientation.y());
  q.z(p.orientation.z());
  t.orientation(q);
  return t;
}

//! The wire pose; the quaternion is normalised (callers validate it first when it comes from the network).
inline Pose from_wire(const mmt::msg::Transform& t) {
  Pose p;
  p.position = from_wire(t.position());
  p.orientation = Eigen::Quaterniond(t.orientation().w(), t.orientation().x(), t.orientation().y(),
                                     t.orientation().z());
  p.orientation.normalize();
  return p;
}

inline mmt::msg::Plane to_wire(const Plane& p) {
  mmt::msg::Plane w;
  w.normal(to_wire(p.normal));
  w.d(p.d);
  return w;
}

}  // namespace mmt::dds
