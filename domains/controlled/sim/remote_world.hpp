#pragma once
// RemoteWorld: the real environment at the controlled side, simulated — the stand-in for the robot's workcell as
// the synthetic Kinect stands in for the camera: the slave's Plant (slave/plant.hpp) in simulation. A Bullet
// world (RAII facade; no Bullet type leaves this header): a static floor (top face z = 0), each box a dynamic
// rigid body with the world's own physical parameters (its box–floor Coulomb coefficient and mass, which may
// differ from the master's model: the experiment's input), and the slave's tool, a sphere driven by a force (no
// gravity: the robot carries its own weight).
// Environment frame, SI units. Fixed step; step() never sleeps or reads a clock.
// Threads: one thread (the slave's) calls step() and tool(); snapshot() may be called from any thread (a SeqLock
// copy of the latest box and tool poses, which the synthetic Kinect renders).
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
  //! the contact, N/m and N·s/m. Rigid contact makes a 0.5 kg tool chatter (impulses of 1 to 5 N alternating
  //! each step under a steady 1.5 N push).
  double contact_stiffness_n_per_m = 20000.0;
  double contact_damping_n_s_per_m = 150.0;
  //! Bandwidth of the wrist force sensor (first-order low-pass of the measured contact force), Hz (> 0).
  double force_sensor_hz = 200.0;
};

struct RemoteBox {
  std::uint32_t id = 1;                               //!< object id (>= 1)
  Eigen::Vector3d size_m{0.21, 0.09, 0.06};           //!< full edges, m
  double mass_kg = 0.3;                               //!< kg (> 0)
  double friction = 0.5;                              //!< box–floor Coulomb coefficient (>= 0)
  Pose pose;                                          //!< initial pose (resting on the floor), environment frame
};

//! Plain copy of the world's state for renderers (fixed size, trivially copyable).
struct WorldSnapshot {
  static constexpr int kMaxBoxes = Plant::kMaxObjects;
  int boxes = 0;
  std::array<std::array<double, 7>, kMaxBoxes> box_pose{};  //!< x, y, z, qw, qx, qy, qz
  std::array<std::array<double, 3>, kMaxBoxes> box_size{};
  std::array<double, 3> tool{};
  double tool_radius_m = 0.0;
  Pose box(int i) const;
  Eigen::Vector3d tool_position() const { return {tool[0], tool[1], tool[2]}; }
};

//! The tool's ToolState::position is its sphere's centre.
class RemoteWorld final : public Plant {
 public:
  //! Throws ConfigError on an invalid config or box (at most WorldSnapshot::kMaxBoxes boxes).
  RemoteWorld(const RemoteWorldConfig& config, const std::vector<RemoteBox>& boxes);
  ~RemoteWorld() override;

  //! One step with `actuation_n` (N, environment frame) on the tool; then the contact force is measured.
  void step(const Eigen::Vector3d& actuation_n) override;
  const ToolState& tool() const override { return tool_; }
  //! The plant's objects are the boxes, in order.
  int object_count() const override { return box_count(); }
  std::uint32_t object_id(int i) const override { return box_id(i); }
  //! Box i's pose now (the slave's thread).
  Pose box_pose(int i) const;
  int box_count() const;
  //! Box i's object id.
  std::uint32_t box_id(int i) const;
  //! The latest step's state (any thread).
  WorldSnapshot snapshot() const;
  std::uint64_t steps() const { return steps_; }
  const RemoteWorldConfig& config() const { return config_; }

 private:
  void measure_contacts();
  void publish_snapshot();

  struct Impl;
  RemoteWorldConfig config_;
  std::unique_ptr<Impl> impl_;
  ToolState tool_;
  std::uint64_t steps_ = 0;
  SeqLock<WorldSnapshot> snapshot_;
};

}  // namespace mmt::controlled
