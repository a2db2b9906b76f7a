#pragma once
// The slave (controller model C', thesis Fig. 3.1b): executes the operator's commands from mmt/operator on the
// remote world at 1 kHz and reports what the tool meets on mmt/slave. Its own thread (run()): takes every new
// command (CommandGate: owned, checked, ordered per writer, bounded, timed out → hold still), drives the tool with the impedance
// controller, steps the remote world, and publishes a SlaveState every publish_every ticks (500 Hz by default).
// The tool's position is what a robot knows of its own end effector (forward kinematics), so the tracker may
// use it to ignore the tool's points; nothing here reads the boxes' truth.
// Hand-over: when command passes to another operator writer (the owner stopped, or a stronger one joined), the
// slave has held still for the command timeout, then follows the new owner with its reference capped at
// handover_speed_m_s until it caught up (no jolt however far the new station's hand is); mmt/slave says whom it
// follows, so a station starts its work only once it commands. Fast DDS 2.9 passes exclusive ownership on when the
// owner's writer is unmatched (deleted, or its participant's lease expired: 3 s), not when its liveliness lapses;
// so when the followed writer's 0.3 s liveliness lapses the slave re-creates its mmt/operator reader, whose
// ownership then starts afresh with the live writers (a one-off allocation on the slave thread, while it holds).
// Estimation (on by default): per box a PushObserver learns friction and mass from the wrist sensor and the
// tool's kinematics while it pushes the box, gated by the tracker's "it moves" (observe_motion()); estimate()
// hands the latest to any thread.
#include <array>
#include <atomic>
#include <optional>
#include <vector>
#include <memory>
#include <nlohmann/json.hpp>

#include "common/dds/participant.hpp"
#include "common/csv_log.hpp"
#include "common/histogram.hpp"
#include "common/lockfree.hpp"
#include "domains/controlled/estimation/push_observer.hpp"
#include "domains/controlled/sim/remote_world.hpp"
#include "domains/controlled/slave/command_gate.hpp"
#include "domains/controlled/slave/impedance.hpp"

namespace mmt::controlled {

struct SlaveConfig {
  ImpedanceConfig impedance;
  Workspace workspace;
  double command_timeout_s = 0.1;  //!< --slave-command-timeout: hold still after this long without a command
  double handover_speed_m_s = 0.1;  //!< --slave-handover-speed: the tool's top speed until it reached a new owner's command
  double rate_hz = 1000.0;         //!< control and world rate
  int publish_every = 2;           //!< mmt/slave every this many ticks (500 Hz)
  std::string log_dir;             //!< --log DIR: slave.csv, one row per published state; estimation.csv
  bool estimation = true;          //!< --no-estimation: learn nothing
  PushObserverConfig observer;
  //! Per box of the world, in its order: the prior the estimator starts from (the object library's values).
  std::vector<FrictionMassConfig> priors;
};

//! One box's estimate as the slave thread last published it.
struct SlaveEstimate {
  ParameterEstimate parameters;
  double sliding_s = 0.0;          //!< pushing time learned from, s
  double converged_after_s = -1.0; //!< run time when both confidences first reached the deadband's minimum, s (−1: not yet)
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
  //! The tracker saw world box `index` moving in the frame captured at `stamp_ns` (system clock; any thread).
  void observe_motion(int index, Nanos stamp_ns);
  //! Box `index`'s latest estimate (any thread); nothing without estimation or before its first sample.
  std::optional<SlaveEstimate> estimate(int index) const;
  //! After run(): why it stopped on an error (empty when it did not).
  const std::string& error() const { return error_; }
  //! The summary's `slave` object (after run()).
  nlohmann::json summary() const;

 private:
  void tick(Nanos now_ns);
  void publish(Nanos now_ns, const std::optional<Command>& cmd);
  void estimate_tick(Nanos now_ns, double dt);
  void track_handover(const Eigen::Vector3d& tool_position);
  void take_commands(Nanos now_ns);

  SlaveConfig config_;
  RemoteWorld& world_;
  dds::Participant& participant_;
  CommandGate gate_;
  ImpedanceController controller_;
  std::unique_ptr<dds::Reader<mmt::msg::OperatorState>> commands_;
  std::unique_ptr<dds::Writer<mmt::msg::SlaveState>> states_;
  bool holding_ = true;
  Eigen::Vector3d hold_at_;
  std::uint64_t ticks_ = 0, hold_ticks_ = 0, holds_ = 0, published_ = 0, saturated_ticks_ = 0;
  double max_actuation_n_ = 0.0;
  // Hand-over: the tool's largest move over any kJumpWindow ticks from a hold's start through the catch-up.
  static constexpr int kJumpWindow = 10;
  std::array<Eigen::Vector3d, kJumpWindow> recent_tool_{};
  std::uint64_t seen_handovers_ = 0, seen_liveliness_losses_ = 0, reader_restarts_ = 0;
  bool catching_up_ = false;
  double window_jump_m_ = 0.0, max_handover_gap_s_ = 0.0, max_handover_jump_m_ = 0.0;
  Histogram contact_force_mn_, tracking_error_um_;
  struct PlainReading {
    std::array<double, 3> position{}, force{};
    int contact_id = -1;
  };
  SeqLock<PlainReading> tool_;
  CsvLog log_;
  std::string error_;
  // Estimation: one observer per world box (built in the constructor; the loop never allocates).
  std::vector<PushObserver> observers_;
  std::array<std::atomic<Nanos>, WorldSnapshot::kMaxBoxes> moving_ns_{};
  std::array<SeqLock<SlaveEstimate>, WorldSnapshot::kMaxBoxes> estimates_;
  std::array<double, WorldSnapshot::kMaxBoxes> converged_s_{};
  Nanos start_ns_ = 0;
  CsvLog estimation_log_;
};

}  // namespace mmt::controlled
