#pragma once
// Plant: what the slave needs of the robot it drives, and nothing more. The slave's control thread steps it once
// per control period with an actuation force on the tool, then reads the tool's state: where it is and how fast
// it moves (the robot's forward kinematics), what force the environment exerts on it and on what (the wrist force
// sensor and the contact's object id), and which objects it may touch (the boxes the slave learns friction and
// mass of). The simulated remote world (sim/remote_world.hpp) is one implementation; a robot driver would be
// another. The slave never reads an object's pose: that is the tracker's job.
// Threads: one thread (the slave's control thread) calls step() and tool(); object_count() and object_id() are
// fixed at construction. step() and tool() are on the real-time path: an implementation must not block, sleep,
// read a clock or allocate there (a driver hands its I/O to a thread of its own, as the slave does).
// Environment frame, SI units.
#include <Eigen/Core>
#include <cstdint>

namespace mmt::controlled {

//! What the tool meets: the environment's force on it (a wrist force sensor), and on what.
struct ToolState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();        //!< tool centre, m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();        //!< m/s
  Eigen::Vector3d contact_force = Eigen::Vector3d::Zero();   //!< N, on the tool, from the last step
  int contact_id = -1;                                       //!< -1 none, 0 floor, else the object id
};

class Plant {
 public:
  //! The most objects a plant offers (the slave's per-object state is sized for it).
  static constexpr int kMaxObjects = 8;

  virtual ~Plant() = default;
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  //! One control period with `actuation_n` (N, environment frame) on the tool; then the tool's state is measured.
  virtual void step(const Eigen::Vector3d& actuation_n) = 0;
  //! The tool's state after the latest step() (before the first: where it starts).
  virtual const ToolState& tool() const = 0;
  //! The objects the tool may touch, at most kMaxObjects; object i's id (>= 1) as ToolState::contact_id says it.
  virtual int object_count() const = 0;
  virtual std::uint32_t object_id(int i) const = 0;

 protected:
  Plant() = default;
};

}  // namespace mmt::controlled
