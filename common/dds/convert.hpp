#pragma once
// Conversions between our geometry vocabulary (Eigen) and the IDL wire types: vectors, poses, planes, an object's
// symmetry and the convex parts of its model (both ways; the controlled node writes them, the master reads them).
#include <vector>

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

//! A descriptor's symmetry frame; an all-zero quaternion (a writer that leaves it unset) is the identity.
inline Pose symmetry_frame_from_wire(const mmt::msg::Transform& t) {
  const auto& q = t.orientation();
  if (q.w() == 0 && q.x() == 0 && q.y() == 0 && q.z() == 0) return Pose{};
  return from_wire(t);
}

inline mmt::msg::Plane to_wire(const Plane& p) {
  mmt::msg::Plane w;
  w.normal(to_wire(p.normal));
  w.d(p.d);
  return w;
}

//! The three symmetries map one to one.
inline mmt::msg::ObjectSymmetry to_wire(Symmetry s) {
  return s == Symmetry::None    ? mmt::msg::SYMMETRY_NONE
         : s == Symmetry::Axial ? mmt::msg::SYMMETRY_AXIAL
                                : mmt::msg::SYMMETRY_BOX;
}

inline Symmetry from_wire(mmt::msg::ObjectSymmetry s) {
  return s == mmt::msg::SYMMETRY_NONE    ? Symmetry::None
         : s == mmt::msg::SYMMETRY_AXIAL ? Symmetry::Axial
                                         : Symmetry::Box;
}

//! A model's convex parts (hull vertices, object frame) into `d`: none is SHAPE_BOX, one a SHAPE_CONVEX_HULL, more
//! a SHAPE_COMPOUND whose part_sizes split hull_points. The caller keeps within the IDL's bounds (1024, 16).
inline void set_parts(mmt::msg::ObjectDescriptor& d, const std::vector<std::vector<Eigen::Vector3d>>& parts) {
  d.shape(parts.empty()       ? mmt::msg::SHAPE_BOX
          : parts.size() == 1 ? mmt::msg::SHAPE_CONVEX_HULL
                              : mmt::msg::SHAPE_COMPOUND);
  for (const auto& part : parts) {
    for (const auto& p : part) d.hull_points().push_back(to_wire(p));
    if (parts.size() > 1) d.part_sizes().push_back(static_cast<std::uint16_t>(part.size()));
  }
}

//! The inverse, for a descriptor check() accepted: a hull is one part of all the points, a compound's sizes split
//! them, a box has none.
inline std::vector<std::vector<Eigen::Vector3d>> parts_from_wire(const mmt::msg::ObjectDescriptor& d) {
  std::vector<std::vector<Eigen::Vector3d>> parts;
  if (d.shape() != mmt::msg::SHAPE_CONVEX_HULL && d.shape() != mmt::msg::SHAPE_COMPOUND) return parts;
  std::size_t next = 0;
  for (std::size_t n : d.shape() == mmt::msg::SHAPE_COMPOUND
                           ? std::vector<std::size_t>(d.part_sizes().begin(), d.part_sizes().end())
                           : std::vector<std::size_t>{d.hull_points().size()}) {
    auto& part = parts.emplace_back();
    for (std::size_t k = 0; k < n; ++k) part.push_back(from_wire(d.hull_points()[next++]));
  }
  return parts;
}

}  // namespace mmt::dds
