#pragma once
// Small builders shared by the master unit tests: poses by position, boxes added to a PhysicsWorld.
#include <cstdint>
#include <vector>

#include "common/geometry.hpp"
#include "domains/master/model/physics_world.hpp"

namespace mmt::master::fixtures {

inline Pose at(double x, double y, double z) {
  Pose p;
  p.position = Eigen::Vector3d(x, y, z);
  return p;
}

//! A 0.5 kg box with friction 0.5 and no restitution.
inline int add_box(PhysicsWorld& w, std::uint32_t id, const Eigen::Vector3d& size, const Pose& pose) {
  return w.add(PhysicsWorld::prepare_box(id, size, 0.5, 0.5, 0.0, pose));
}

//! A box of the given mass and friction, no restitution.
inline int add_box(PhysicsWorld& w, std::uint32_t id, const Eigen::Vector3d& size, const Pose& pose, double mass_kg,
                   double friction) {
  return w.add(PhysicsWorld::prepare_box(id, size, mass_kg, friction, 0.0, pose));
}

//! The eight corners of the axis-aligned box [lo, hi]: a convex part.
inline std::vector<Eigen::Vector3d> box_corners(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < 8; ++i) out.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
  return out;
}

//! The shared L bracket as its two arms (as convex_parts splits it): 140 x 35 mm along x, 35 x 90 mm along y,
//! 50 mm tall, in its bounding box's frame. Its inner corner is at (-0.035, -0.010); the notch beyond it (x >
//! -0.035, y > -0.010) is outside the bracket and inside its hull.
inline std::vector<std::vector<Eigen::Vector3d>> bracket_parts() {
  return {box_corners({-0.070, -0.045, -0.025}, {0.070, -0.010, 0.025}),
          box_corners({-0.070, -0.045, -0.025}, {-0.035, 0.045, 0.025})};
}

}  // namespace mmt::master::fixtures
