#pragma once
// Small builders shared by the master unit tests: poses by position, boxes added to a PhysicsWorld.
#include <cstdint>

#include "common/geometry.hpp"
#include "domains/master/physics_world.hpp"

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

}  // namespace mmt::master::fixtures
