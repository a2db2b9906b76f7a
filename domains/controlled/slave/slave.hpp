#pragma once
// The slave (controller model C', thesis Fig. 3.1b): executes the operator's commands from mmt/operator on the
// remote world at 1 kHz and reports what the tool meets on mmt/slave. Its own thread (run()): takes every new
// command (CommandGate: checked, ordered, bounded, timed out → hold still), drives the tool with the impedance
// controller, steps the remote world, and publishes a SlaveState every publish_every ticks (500 Hz by default).
// The tool's position is what a robot knows of its own end effector (forward kinematics), so the tracker may
// use it to ignore the tool's points; nothing here reads the boxes' truth.
#include <atomic>
#include <memory>
#include <nlohmann/json.hpp>

#include "common/dds/participant.hpp"
#include "common/csv_log.hpp"
#include "common/histogram.hpp"
#include "common/lockfree.hpp"
#include "domains/controlled/sim/remote_world.hpp"
#include "domains/controlled/slave/command_gate.hpp"
#include "domains/controlled/slave/impedance.hpp"

namespace mmt::controlled {

struct SlaveConfig {
  ImpedanceConfig impedance;
  Workspace workspace;
  double command_timeout_s = 0.1;  //!< --slave-command-timeout: hold still after this long without a command
  double rate_hz = 1000.0;         //!< control and world rate
  int publish_every = 2;           //!< mmt/slave every this many ticks (500 Hz)
  std::string log_dir;             //!< --log DIR: slave.csv, one row per published state
};

class Slave {
 public:
  //! The world must outlive the slave; run() is its only user of step().
  Slave(const SlaveConfig& config, RemoteWorld& world, dds::Participant& participant);

  //! Runs until `stop`; never throws (an exception ends the loop and is kept for error()).
  void run(const std::atomic<bool>& stop);
  //! What the slave knows of its tool now (any thread): position, and the sensed contact force and object.
  struct Reading {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();  //!< environment frame, m
    Eigen::Vector3d contact_force = Eigen::Vector3d::Zero();  //!< on the tool, N
    int contact_id = -1;
  };
  Reading reading() const;
  Eigen::Vector3d tool_position() const { return reading().position; }
  //! After run(): why it stopped on an error (empty when it did not).
  const std::string& error() const { return error_; }
  //! The summary's `slave` object (after run()).
  nlohmann::json summary() const;

 private:
  void tick(Nanos now_ns);
  void publish(Nanos now_ns, const std::optional<Command>& cmd);

  SlaveConfig config_;
  RemoteWorld& world_;
  CommandGate gate_;
  ImpedanceController controller_;
  std::unique_ptr<dds::Reader<mmt::msg::OperatorState>> commands_;
  std::unique_ptr<dds::Writer<mmt::msg::SlaveState>> states_;
  bool holding_ = true;
  Eigen::Vector3d hold_at_;
  std::uint64_t ticks_ = 0, hold_ticks_ = 0, holds_ = 0, published_ = 0, saturated_ticks_ = 0;
  double max_actuation_n_ = 0.0;
  Histogram contact_force_mn_, tracking_error_um_;
  struct PlainReading {
    std::array<double, 3> position{}, force{};
    int contact_id = -1;
  };
  SeqLock<PlainReading> tool_;
  CsvLog log_;
  std::string error_;
};

}  // namespace mmt::controlled
