#pragma once
// SlaveControl: the slave's 1 kHz control on a Plant (controller model C', thesis Fig. 3.1b), without DDS, a clock
// or files: the real-time half of the Slave (slave.hpp), whose I/O thread feeds and drains its SlaveChannels.
// Per tick(now_ns): every command handed in is offered to the CommandGate (owned, checked, ordered per writer,
// bounded, timed out → hold still); the impedance controller drives the tool toward the command (or holds it
// where the commands stopped), the plant is stepped, and every publish_every ticks a StateSample goes out.
// Hand-over: when command passes to another operator writer the gate has held the tool still for the command
// timeout; the reference is then capped at handover_speed_m_s until it caught up with the new owner's command.
// Estimation (on by default): per object a PushObserver learns friction and mass from the wrist sensor and the
// tool's kinematics while it pushes the object, gated by the tracker's "it moves" (observe_motion()); each sample
// goes out as an EstimationSample, and estimate() hands the latest to any thread.
// Threads: one thread (the control thread) calls tick(); reading(), observe_motion() and estimate() any thread;
// the counters after the control thread stopped. tick() never allocates, locks or waits: a full channel drops
// (counted in SlaveChannels).
#include <Eigen/Core>
#include <array>
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/histogram.hpp"
#include "common/lockfree.hpp"
#include "common/time.hpp"
#include "domains/controlled/estimation/push_observer.hpp"
#include "domains/controlled/slave/command_gate.hpp"
#include "domains/controlled/slave/impedance.hpp"
#include "domains/controlled/slave/plant.hpp"
#include "mmt_types.h"

namespace mmt::controlled {

struct SlaveConfig {
  ImpedanceConfig impedance;
  Workspace workspace;
  double command_timeout_s = 0.1;  //!< --slave-command-timeout: hold still after this long without a command
  double handover_speed_m_s = 0.1;  //!< --slave-handover-speed: the tool's top speed until it reached a new owner's command
  double rate_hz = 1000.0;         //!< control and world rate
  int rt_priority = 80;            //!< --slave-rt-priority: SCHED_FIFO of the control thread where permitted; 0 = off
  int publish_every = 2;           //!< mmt/slave every this many ticks (500 Hz)
  std::string log_dir;             //!< --log DIR: slave.csv, one row per published state; estimation.csv
  bool estimation = true;          //!< --no-estimation: learn nothing
  double confident_at = 0.3;       //!< an estimate is converged once both its confidences reach this (the node
                                   //!< sets the deadband's min_confidence, so "converged" means "may be sent")
  PushObserverConfig observer;
  //! Per object of the plant, in its order: the prior the estimator starts from (the object library's values).
  std::vector<FrictionMassConfig> priors;
};

//! One object's estimate as the control thread last published it.
struct SlaveEstimate {
  ParameterEstimate parameters;
  double sliding_s = 0.0;          //!< pushing time learned from, s
  double converged_after_s = -1.0; //!< run time when both confidences first reached the deadband's minimum, s (−1: not yet)
};

//! What the slave knows of its tool now: position, and the sensed contact force and object.
struct SlaveReading {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  //!< environment frame, m
  Eigen::Vector3d contact_force = Eigen::Vector3d::Zero();  //!< on the tool, N
  int contact_id = -1;
};

//! An operator command as it was taken from mmt/operator, with its writer (I/O → control).
struct CommandSample {
  mmt::msg::OperatorState state;
  WriterId writer{};
};

//! The slave's state every publish_every ticks (control → I/O: mmt/slave and slave.csv).
struct StateSample {
  Nanos stamp_ns = 0;
  std::uint64_t command_seq = 0;   //!< 0 while holding
  bool holding = true;
  std::array<double, 3> commanded{}, tool{}, contact_force{};
  std::int32_t contact_id = -1;
  WriterId following{};
  std::uint32_t handovers = 0;
};

//! One sample the estimator learned from (control → I/O: estimation.csv).
struct EstimationSample {
  Nanos stamp_ns = 0;
  std::uint32_t object_id = 0;
  double push_n = 0.0, accel_m_s2 = 0.0, reference_accel_m_s2 = 0.0, down_n = 0.0;
  ParameterEstimate parameters;
};

//! The lock-free hand-offs between the control thread and the I/O thread (one producer, one consumer each).
struct SlaveChannels {
  SpscRing<CommandSample, 256> commands;
  SpscRing<StateSample, 1024> states;
  SpscRing<EstimationSample, 1024> estimation;
  SeqLock<WriterId> owner;  //!< the writer the gate follows (or last followed), after each tick
  std::atomic<std::uint64_t> commands_dropped{0}, states_dropped{0}, estimation_dropped{0};
};

class SlaveControl {
 public:
  //! Throws ConfigError on an invalid config (or a plant of more than Plant::kMaxObjects objects). The plant
  //! and the channels must outlive the control; tick() is the plant's only user of step().
  SlaveControl(const SlaveConfig& config, Plant& plant, SlaveChannels& channels);

  //! One control period at `now_ns` (system clock: the gate's arrival times).
  void tick(Nanos now_ns);

  //! The tool as the latest tick left it (any thread).
  SlaveReading reading() const;
  //! The tracker saw object `index` moving in the frame captured at `stamp_ns` (system clock; any thread).
  void observe_motion(int index, Nanos stamp_ns);
  //! Object `index`'s latest estimate (any thread); nothing without estimation or before its first sample.
  std::optional<SlaveEstimate> estimate(int index) const;

  const SlaveConfig& config() const { return config_; }
  const CommandGate& gate() const { return gate_; }
  const ImpedanceController& controller() const { return controller_; }
  //! Counters for the summary (after the control thread stopped).
  struct Stats {
    std::uint64_t ticks = 0, hold_ticks = 0, holds = 0, saturated_ticks = 0;
    double max_actuation_n = 0.0;
    double max_handover_gap_s = 0.0, max_handover_jump_m = 0.0;  //!< hand-overs: longest hold, largest tool move
  };
  const Stats& stats() const { return stats_; }
  const Histogram& contact_force_mn() const { return contact_force_mn_; }
  const Histogram& tracking_error_um() const { return tracking_error_um_; }

 private:
  void take_commands(Nanos now_ns);
  void follow_handover();
  void track_handover(const Eigen::Vector3d& tool_position);
  void estimate_tick(Nanos now_ns, double dt);
  void publish(Nanos now_ns, const std::optional<Command>& cmd);

  SlaveConfig config_;
  Plant& plant_;
  SlaveChannels& channels_;
  CommandGate gate_;
  ImpedanceController controller_;
  bool holding_ = true;
  Eigen::Vector3d hold_at_;
  Stats stats_;
  // Hand-over: the tool's largest move over any kJumpWindow ticks from a hold's start through the catch-up.
  static constexpr int kJumpWindow = 10;
  std::array<Eigen::Vector3d, kJumpWindow> recent_tool_{};
  std::uint64_t seen_handovers_ = 0;
  bool catching_up_ = false;
  double window_jump_m_ = 0.0;
  Histogram contact_force_mn_, tracking_error_um_;
  struct PlainReading {
    std::array<double, 3> position{}, force{};
    int contact_id = -1;
  };
  SeqLock<PlainReading> tool_;
  // Estimation: one observer per plant object (built in the constructor; tick() never allocates).
  std::vector<PushObserver> observers_;
  std::array<std::atomic<Nanos>, Plant::kMaxObjects> moving_ns_{};
  std::array<SeqLock<SlaveEstimate>, Plant::kMaxObjects> estimates_;
  std::array<double, Plant::kMaxObjects> converged_s_{};
  Nanos start_ns_ = 0;
};

}  // namespace mmt::controlled
