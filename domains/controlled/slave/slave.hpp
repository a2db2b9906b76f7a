#pragma once
// The slave (controller model C', thesis Fig. 3.1b): executes the operator's commands from mmt/operator on a Plant
// at 1 kHz and reports what the tool meets on mmt/slave. Two threads, as the master's: run() is the control thread
// (SlaveControl: the command gate, the impedance controller, the plant's step, the estimation; no DDS, no files)
// and starts the I/O thread, which takes the commands from mmt/operator into the control's hand-off, writes
// each state it hands out on mmt/slave (500 Hz by default) and the CSV rows (--log: slave.csv, estimation.csv).
// The I/O thread wakes on a command, or every kIoPeriodS for the states.
// The tool's position is what a robot knows of its own end effector (forward kinematics), so the tracker may
// use it to ignore the tool's points; nothing here reads the boxes' truth.
// Hand-over: when command passes to another operator writer (the owner stopped, or a stronger one joined), the
// slave has held still for the command timeout, then follows the new owner with its reference capped at
// handover_speed_m_s until it caught up (no jolt however far the new station's hand is); mmt/slave says whom it
// follows, so a station starts its work only once it commands. Fast DDS 2.9 passes exclusive ownership on when the
// owner's writer is unmatched (deleted, or its participant's lease expired: 3 s), not when its liveliness lapses;
// so when the followed writer's 0.3 s liveliness lapses the I/O thread re-creates its mmt/operator reader, whose
// ownership then starts afresh with the live writers (the control holds meanwhile: the gate timed out).
// Estimation (on by default): see SlaveControl; estimate() hands the latest to any thread.
#include <atomic>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "common/csv_log.hpp"
#include "common/dds/participant.hpp"
#include "common/realtime_loop.hpp"
#include "domains/controlled/slave/plant.hpp"
#include "domains/controlled/slave/slave_control.hpp"

namespace mmt::controlled {

class Slave {
 public:
  using Reading = SlaveReading;
  //! The I/O thread's longest wait for a command before it looks for states to write, s.
  static constexpr double kIoPeriodS = 0.0005;

  //! The plant must outlive the slave; run() is its only user of step(). Throws ConfigError on an invalid config.
  Slave(const SlaveConfig& config, Plant& plant, dds::Participant& participant);
  ~Slave();
  Slave(const Slave&) = delete;
  Slave& operator=(const Slave&) = delete;

  //! Runs the control here and the I/O on a thread of its own until `stop`; never throws (an exception in
  //! either ends both and is kept for error()).
  void run(const std::atomic<bool>& stop);
  //! What the slave knows of its tool now (any thread): position, and the sensed contact force and object.
  Reading reading() const { return control_.reading(); }
  Eigen::Vector3d tool_position() const { return reading().position; }
  //! The tracker saw plant object `index` moving in the frame captured at `stamp_ns` (system clock; any thread).
  void observe_motion(int index, Nanos stamp_ns) { control_.observe_motion(index, stamp_ns); }
  //! Object `index`'s latest estimate (any thread); nothing without estimation or before its first sample.
  std::optional<SlaveEstimate> estimate(int index) const { return control_.estimate(index); }
  //! After run(): why it stopped on an error (empty when it did not).
  const std::string& error() const { return error_; }
  //! The summary's `slave` object (after run()).
  nlohmann::json summary() const;

 private:
  void run_io(const std::atomic<bool>& stop);
  void restart_reader_if_owner_lapsed();
  void take_commands();
  void drain_outputs();

  dds::Participant& participant_;
  SlaveChannels channels_;
  SlaveControl control_;
  // The I/O thread's: mmt/operator (re-created when the owner's liveliness lapses), mmt/slave, the CSV streams.
  std::unique_ptr<dds::Reader<mmt::msg::OperatorState>> commands_;
  std::unique_ptr<dds::ReadySet> ready_;
  std::unique_ptr<dds::Writer<mmt::msg::SlaveState>> states_;
  CsvLog log_;
  CsvLog estimation_log_;
  std::uint64_t seen_liveliness_losses_ = 0, reader_restarts_ = 0, published_ = 0;
  int state_readers_ = 0;  // the most mmt/slave readers matched at once: masters, observers included (I/O thread)
  std::atomic<bool> control_done_{false};  // the control thread stopped: the I/O thread drains and ends
  std::atomic<bool> io_failed_{false};
  std::string io_error_;  // written before io_failed_ (release)
  std::string error_;
  RealtimeRun realtime_ = not_started();  // the control thread's, after run()
};

}  // namespace mmt::controlled
