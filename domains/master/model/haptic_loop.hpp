#pragma once
// The master's 1 kHz haptic loop (thesis §3.2). One tick: take newly discovered bodies and pose corrections from
// the mailbox → read the device → map its position into the environment frame → god-object proxy against the
// local model → F = k·(x_proxy − x_device), saturated → write the force to the device (mapped back) and the
// reaction to the body → step Bullet by one period → publish the model poses and a telemetry sample.
// Pose corrections carry their capture stamp: tick() hands PhysicsWorld the age (now − capture, system clock)
// so the model extrapolates the delayed pose to the present, and counts bodies whose poses stopped (stale). Of an
// axial body (a can, the mailbox's symmetry) only the axis and the position are corrected: its spin about the axis
// is unobservable to the tracker, so the target keeps the model's (a can rolling on its side rolls on its own
// contacts, not on the tracker's guess).
// The force the hand gets is shaped last, so that nothing upstream can jolt it: it changes by at most
// kMaxForceStepN per tick (500 N/s at 1 kHz: a contact at any speed a hand moves renders unchanged, a step — a
// proxy popping free, a body that vanished, a saturated push let go — becomes a ramp), and when pushing in the
// model turns off while the operator touches a body (the slave or the remote side left mid-push) the force ramps
// out over kReleaseTicks and stays out until the operator leaves that contact: the proxy lets go rather than
// press the hand against a model no robot follows any more. Pushing back on mid-contact ramps it in again.
// tick() never allocates, locks, sleeps or touches DDS (a unit test counts allocations); run() owns the timing
// (absolute deadlines, SCHED_FIFO when permitted). Telemetry leaves through a lock-free ring.
#include <atomic>
#include <cstdint>
#include <string>

#include "common/histogram.hpp"
#include "common/lockfree.hpp"
#include "common/rate_loop.hpp"
#include "common/realtime_loop.hpp"
#include "domains/master/devices/haptic_device.hpp"
#include "domains/master/model/haptic_proxy.hpp"
#include "domains/master/model/model_mailbox.hpp"
#include "domains/master/model/physics_world.hpp"

namespace mmt::master {

//! Device frame → environment frame: x_env = offset + scale · R · x_device. Forces map back with Rᵀ only, so the
//! stiffness the hand feels is k·scale (checked against the device's maximum stiffness).
struct WorkspaceMapping {
  double scale = 3.0;                                            //!< environment metres per device metre
  Eigen::Vector3d offset_m{0.0, 0.0, 0.075};                     //!< environment position of the device origin
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  //!< device axes in the environment frame

  Eigen::Vector3d to_environment(const Eigen::Vector3d& device) const { return offset_m + scale * (rotation * device); }
  Eigen::Vector3d to_device(const Eigen::Vector3d& env) const { return rotation.conjugate() * ((env - offset_m) / scale); }
  Eigen::Vector3d force_to_device(const Eigen::Vector3d& f_env) const { return rotation.conjugate() * f_env; }
};

//! Throws ConfigError when the mapping or the stiffness do not suit the device (a device without force output
//! only needs a valid mapping).
void validate(const WorkspaceMapping& mapping, const ProxyConfig& proxy, const DeviceSpec& spec);

//! One tick's worth of telemetry (plain data for the lock-free ring).
struct TelemetrySample {
  std::uint64_t tick = 0;
  Nanos stamp_ns = 0;  //!< system clock
  Nanos gap_ns = 0;    //!< since the previous tick
  std::array<double, 3> device{};
  std::array<double, 3> proxy{};
  std::array<double, 3> force{};
  std::int32_t contact_id = -1;
  std::uint32_t buttons = 0;
  double correction_step_n = 0.0;  //!< the part of this tick's force change that a model correction caused, N
};

struct HapticStats {
  std::uint64_t ticks = 0;
  Histogram period_ns;                 //!< time between consecutive ticks (system-clock stamps), ns
  std::uint64_t contact_ticks = 0;
  std::uint64_t device_faults = 0;
  std::uint64_t telemetry_dropped = 0;
  std::uint64_t corrections_applied = 0;
  std::uint64_t corrections_refused = 0;  //!< non-finite targets PhysicsWorld refused (validated upstream: 0)
  std::uint64_t bodies_refused = 0;       //!< new bodies PhysicsWorld refused (validated upstream: 0)
  std::uint64_t seqlock_gave_up = 0;      //!< pose reads given up after kSeqLockAttempts (retried next tick)
  std::uint64_t low_quality_held = 0;     //!< poses below kMinQuality: the body was held, not corrected
  std::uint64_t model_updates_applied = 0;  //!< learned mass/friction updates handed to the model (ramped in)
  std::uint64_t faces_applied = 0;          //!< faces the slave met, handed to the model (PhysicsWorld::set_face)
  std::uint64_t stale_events = 0;      //!< times a body went stale (its poses stopped arriving)
  std::uint64_t slip_ticks = 0;        //!< contact ticks with the proxy sliding (dynamic friction)
  double max_force_n = 0.0;
  double max_force_step_n = 0.0;       //!< largest |F(t) − F(t−1)| between consecutive ticks, N
  double max_correction_step_n = 0.0;  //!< largest force change a model correction caused in one tick, N
};

class HapticLoop {
 public:
  //! Torn SeqLock reads tolerated per slot and tick before the loop keeps its last value.
  static constexpr int kSeqLockAttempts = 16;
  //! A tracked pose with lower quality says "lost": the body is held still and goes stale.
  static constexpr float kMinQuality = 0.05f;
  //! The most the felt force changes in one tick, N.
  static constexpr double kMaxForceStepN = 0.5;
  //! Ticks over which the force ramps out (or back in) when pushing in the model turns off (on) in contact.
  static constexpr int kReleaseTicks = 500;

  HapticLoop(PhysicsWorld& world, GodObjectProxy& proxy, HapticDevice& device, ModelMailbox& mailbox,
             const WorkspaceMapping& mapping);

  //! One haptic cycle; `now_ns` is the system-clock stamp for telemetry. Returns false on a device fault, a
  //! failed read or write (the force has then been set to zero).
  bool tick(Nanos now_ns);

  //! Runs tick() at `rate_hz` on absolute deadlines of CLOCK_MONOTONIC until `stop` becomes true; sets its
  //! thread's scheduling first (see realtime_status()).
  void run(double rate_hz, int rt_priority, const std::atomic<bool>& stop);
  //! The same on any clock; tick stamps are clock time + wall_offset_ns (the system clock for a real clock).
  void run(Clock& clock, Nanos wall_offset_ns, double rate_hz, int rt_priority, const std::atomic<bool>& stop);

  const HapticStats& stats() const { return stats_; }
  //! Valid after run(): period and compute statistics of the loop.
  const RateLoopStats& loop_stats() const { return realtime_.loop; }
  //! Valid after run(): the real-time loop's report (scheduling, memory lock, period statistics).
  const RealtimeRun& realtime_run() const { return realtime_; }
  //! Empty when SCHED_FIFO was granted, else why not.
  const std::string& realtime_status() const { return realtime_.realtime_status; }
  //! Valid after run() started: the process memory was locked resident (mlockall), as real time asks.
  bool memory_locked() const { return realtime_.memory_locked; }
  SpscRing<TelemetrySample, 4096>& telemetry() { return telemetry_; }
  //! run() stopped by itself: a device fault or an exception (any thread). The force was zeroed.
  bool failed() const { return failed_.load(std::memory_order_acquire); }
  //! After failed(): whether the device reported the fault (else an exception), and why, in words.
  bool device_failed() const { return failed() && device_fault_; }
  const std::string& fault_reason() const { return fault_reason_; }
  //! Lets the operator push bodies from the next tick on (any thread: the network thread, once a slave exists).
  void request_pushable(bool pushable) { push_request_.store(pushable ? 1 : 0, std::memory_order_relaxed); }
  bool pushable() const { return pushable_.load(std::memory_order_relaxed); }
  //! Whether this station's commands move the slave (any thread: the telemetry thread, from mmt/slave); the
  //! device is told each tick (a simulated operator waits until it commands).
  void set_in_command(bool in_command) { in_command_.store(in_command, std::memory_order_relaxed); }
  //! The commands' one-way delay to the slave, s (any thread: the telemetry thread measures it from mmt/slave).
  void set_command_delay(double delay_s) { command_delay_s_.store(delay_s, std::memory_order_relaxed); }
  //! The object the device is shown as its target (HapticDevice::show_target: the simulated operator pushes it),
  //! by object id; 0 (the default) is the first slot's (any thread).
  void aim_at(std::uint32_t object_id) { aim_id_.store(object_id, std::memory_order_relaxed); }
  //! Bodies currently stale (any thread).
  int stale_objects() const { return stale_count_.load(std::memory_order_relaxed); }
  //! Whether the body in this mailbox slot is stale (the haptic thread, or after run()).
  bool slot_stale(int slot) const { return stale_[static_cast<std::size_t>(slot)]; }

 private:
  PhysicsWorld& world_;
  GodObjectProxy& proxy_;
  HapticDevice& device_;
  ModelMailbox& mailbox_;
  WorkspaceMapping mapping_;
  std::atomic<bool> pushable_;
  std::atomic<bool> in_command_{true};
  std::atomic<double> command_delay_s_{0.0};
  std::array<int, ModelMailbox::kMaxObjects> body_of_slot_{};
  std::array<std::uint64_t, ModelMailbox::kMaxObjects> applied_version_{};
  std::array<std::uint64_t, ModelMailbox::kMaxObjects> applied_parameters_{};
  std::array<std::uint64_t, ModelMailbox::kMaxObjects> applied_faces_{};
  std::array<bool, ModelMailbox::kMaxObjects> stale_{};
  std::atomic<int> stale_count_{0};
  void apply_corrections(Nanos now_ns);
  void apply_parameters();
  void apply_faces(Nanos now_ns);
  template <typename T, typename Lock, typename Apply>
  void apply_new(Lock lock, std::array<std::uint64_t, ModelMailbox::kMaxObjects>& applied, Apply apply);
  void show_target(int body);
  void fail(std::string reason, bool device);
  std::atomic<int> push_request_{-1};  // -1 none, else 0/1
  std::atomic<std::uint32_t> aim_id_{0};  // aim_at()
  std::atomic<bool> failed_{false};
  bool device_fault_ = false;  // written before failed_ (release), read after it (acquire)
  std::string fault_reason_;
  Eigen::Vector3d last_force_ = Eigen::Vector3d::Zero();
  double release_gain_ = 1.0;   // 1: rendered in full; ramps to 0 while a contact is let go
  bool releasing_ = false;      // pushing turned off during the current contact
  Eigen::Vector3d shape_force(const Eigen::Vector3d& rendered, bool in_contact);
  int slots_ = 0;
  DeviceState state_{};
  Nanos last_tick_ns_ = 0;
  HapticStats stats_;
  RealtimeRun realtime_ = not_started();
  SpscRing<TelemetrySample, 4096> telemetry_;
};

}  // namespace mmt::master
