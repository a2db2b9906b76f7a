#pragma once
// RemoteWorld: the real environment at the controlled side, simulated — the stand-in for the robot's workcell as
// the synthetic Kinect stands in for the camera: the slave's Plant (slave/plant.hpp) in simulation. A Bullet
// world (RAII facade; no Bullet type leaves this header): a static floor (top face z = 0), each object a dynamic
// rigid body — a box, a convex hull or a compound of convex parts (sensing/convex_parts.hpp, the decomposition
// the master models a mesh with) — with mass and inertia from its shape (uniform density, common/bullet/
// mass_properties.hpp) and the world's own physical parameters (its object–floor Coulomb coefficient and mass,
// which may differ from the master's model: the experiment's input); objects collide with one another. And the
// slave's tool, a sphere driven by a force (no gravity: the robot carries its own weight).
// The tool's contact is a compliant end effector's (Bullet's soft contact, RemoteWorldConfig), frictionless, and
// the floor's friction is Coulomb's cone for sliding contacts (bullet::ConeFrictionSolver, as in the master's
// model), so a push off the object's centre line turns it.
// Environment frame, SI units. Fixed step; step() never sleeps or reads a clock.
// Threads: one thread (the slave's) calls step() and tool(); snapshot() may be called from any thread (a SeqLock
// copy of the latest object and tool poses, which the synthetic Kinect renders).
#include "domains/controlled/sensing/library_box.hpp"
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "common/geometry.hpp"
#include "common/lockfree.hpp"
#include "domains/controlled/slave/plant.hpp"

namespace mmt::controlled {

struct RemoteWorldConfig {
  double step_s = 0.001;          //!< fixed step, s (> 0)
  double gravity = -9.81;         //!< along z, m/s²
  double tool_radius_m = 0.005;   //!< the tool's sphere (the master's proxy radius by default), m (> 0)
  double tool_mass_kg = 0.5;      //!< moving mass of the tool and the wrist, kg (> 0)
  Eigen::Vector3d tool_start_m{-0.2, 0.0, 0.12};  //!< where the tool is parked at start, m
  double margin_m = 0.0005;       //!< collision margin of every shape, m
  //! The tool's contact is compliant (a real end effector and its force sensor are): stiffness and damping of
  //! the contact (Bullet's soft contact, solved with the others), N/m and N·s/m. A penalty spring-damper applied
  //! explicitly yawed an off-centre push but chattered under stick-slip at μ 0.8 (1.6 N of force error after
  //! learning) and let a standing can roll away: not used.
  //! Rigid contact makes a 0.5 kg tool chatter (impulses of 1 to 5 N alternating each step under a steady
  //! 1.5 N push).
  double contact_stiffness_n_per_m = 20000.0;
  double contact_damping_n_s_per_m = 150.0;
  //! Bandwidth of the wrist force sensor (first-order low-pass of the measured contact force), Hz (> 0).
  double force_sensor_hz = 200.0;
};

//! One object of the world. Its pose is that of its own frame (a mesh's frame, a box's centre), as the tracker
//! tracks it; the body's centre of mass and principal axes are found from its shape.
struct RemoteObject {
  std::uint32_t id = 1;                               //!< object id (>= 1)
  Eigen::Vector3d size_m = library_box_size_m();           //!< a box's full edges (a mesh: its bounding box), m
  //! Convex parts (object frame, >= 4 points each, not flat): one is a hull, several a compound. Empty: the box.
  std::vector<std::vector<Eigen::Vector3d>> parts;
  double mass_kg = 0.3;                               //!< kg (> 0)
  double friction = 0.5;                              //!< object–floor Coulomb coefficient (>= 0)
  Pose pose;                                          //!< initial pose (resting on the floor), environment frame
};

//! Plain copy of the world's state for renderers (fixed size, trivially copyable).
struct WorldSnapshot {
  static constexpr int kMaxObjects = Plant::kMaxObjects;
  int objects = 0;
  std::array<std::array<double, 7>, kMaxObjects> object_pose{};  //!< x, y, z, qw, qx, qy, qz
  std::array<double, 3> tool{};
  double tool_radius_m = 0.0;
  Pose object(int i) const;
  Eigen::Vector3d tool_position() const { return {tool[0], tool[1], tool[2]}; }
};

//! The tool's ToolState::position is its sphere's centre.
class RemoteWorld final : public Plant {
 public:
  //! Throws ConfigError on an invalid config or object (at most WorldSnapshot::kMaxObjects objects).
  RemoteWorld(const RemoteWorldConfig& config, const std::vector<RemoteObject>& objects);
  ~RemoteWorld() override;

  //! One step with `actuation_n` (N, environment frame) on the tool; then the contact force is measured.
  void step(const Eigen::Vector3d& actuation_n) override;
  const ToolState& tool() const override { return tool_; }
  //! The plant's objects, in the constructor's order.
  int object_count() const override;
  std::uint32_t object_id(int i) const override;
  //! Object i's pose now (its own frame; the slave's thread).
  Pose object_pose(int i) const;
  //! The latest step's state (any thread).
  WorldSnapshot snapshot() const;
  std::uint64_t steps() const { return steps_; }
  const RemoteWorldConfig& config() const { return config_; }

 private:
  void tool_contacts();
  void measure_tool();
  void publish_snapshot();

  struct Impl;
  RemoteWorldConfig config_;
  std::unique_ptr<Impl> impl_;
  ToolState tool_;
  Eigen::Vector3d contact_force_ = Eigen::Vector3d::Zero();  // the contacts' force on the tool this step
  int contact_id_ = -1;                                       // what the strongest of them touched
  std::uint64_t steps_ = 0;
  SeqLock<WorldSnapshot> snapshot_;
};

}  // namespace mmt::controlled
