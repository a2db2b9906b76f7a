#include "domains/master/model/haptic_loop.hpp"

#include <cmath>
#include <cstdio>

#include "common/error.hpp"
#include "common/realtime_loop.hpp"

namespace mmt::master {
namespace {
std::array<double, 3> arr(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// What the tracker cannot see of an axial body (a can: its spin about its axis, which end is which) is the model's
// own: the target takes the model's spin and end (the axis and the position stay the tracker's), and its angular
// velocity loses its part along the axis. A rolling can's corrections and dead reckoning then move only its axis
// and its position, never its roll, which the model's own contacts decide.
void leave_spin_to_the_model(Pose& target, Eigen::Vector3d& angular_velocity, const Pose& model, const Pose& frame) {
  target = closest_symmetric(target, model, Symmetry::Axial, frame);
  const Eigen::Vector3d axis = target.orientation * (frame.orientation * Eigen::Vector3d::UnitZ());
  angular_velocity -= axis * axis.dot(angular_velocity);
}

// A box-shaped object's target among the poses that look the same (its half-turns about `frame`), the closest
// to the model: the tracker may report either, and the other would turn the body half a turn. The velocity is
// of the object frame's origin, which the turn may move: v + ω × (new − old).
void closest_to_the_model(Pose& target, Eigen::Vector3d& velocity, const Eigen::Vector3d& angular_velocity,
                          const Pose& model, const Pose& frame) {
  const Pose same = closest_symmetric(target, model, Symmetry::Box, frame);
  velocity += angular_velocity.cross(same.position - target.position);
  target = same;
}
}  // namespace

void validate(const WorkspaceMapping& m, const ProxyConfig& proxy, const DeviceSpec& spec) {
  MMT_THROW_UNLESS(m.scale > 0.0 && m.scale <= 100.0, "workspace scale must be in (0, 100]");
  MMT_THROW_UNLESS(std::abs(m.rotation.norm() - 1.0) < 1e-6, "workspace rotation must be a unit quaternion");
  MMT_THROW_UNLESS(m.offset_m.allFinite(), "workspace offset must be finite");
  if (!spec.force_output) return;  // an input-only device renders nothing: its stiffness limits do not apply
  const double felt = proxy.stiffness_n_per_m * m.scale;
  // %g: "1000", not std::to_string's "1000.000000"; each message names the option and the value that fits.
  char text[400];
  if (felt > spec.max_stiffness_n_per_m) {
    std::snprintf(text, sizeof text,
                  "--stiffness %g N/m at --workspace-scale %g is felt as %g N/m, above the %s device's maximum of "
                  "%g N/m; give --stiffness %g or less (or a smaller --workspace-scale)",
                  proxy.stiffness_n_per_m, m.scale, felt, spec.name.c_str(), spec.max_stiffness_n_per_m,
                  std::floor(spec.max_stiffness_n_per_m / m.scale));
    throw ConfigError(text);
  }
  if (proxy.max_force_n > spec.max_force_n) {
    std::snprintf(text, sizeof text, "--max-force %g N exceeds the %s device's maximum of %g N; give --max-force %g "
                  "or less", proxy.max_force_n, spec.name.c_str(), spec.max_force_n, spec.max_force_n);
    throw ConfigError(text);
  }
}

HapticLoop::HapticLoop(PhysicsWorld& world, GodObjectProxy& proxy, HapticDevice& device, ModelMailbox& mailbox,
                       const WorkspaceMapping& mapping)
    : world_(world), proxy_(proxy), device_(device), mailbox_(mailbox), mapping_(mapping),
      pushable_(world.config().pushable) {
  body_of_slot_.fill(-1);
}

bool HapticLoop::tick(Nanos now_ns) {
  // Structural changes first: bodies were built off this thread, inserting them is cheap. A body the world
  // refuses (the network thread validated it, so this is a broken invariant) is counted, never thrown.
  while (auto nb = mailbox_.take_new_body()) {
    if (world_.refusal(nb->body.get()) != nullptr) {
      ++stats_.bodies_refused;
      continue;
    }
    body_of_slot_[static_cast<std::size_t>(nb->slot)] = world_.add(std::move(nb->body));
    slots_ = std::max(slots_, nb->slot + 1);
  }
  world_.set_command_delay(command_delay_s_.load(std::memory_order_relaxed));
  apply_corrections(now_ns);
  apply_faces(now_ns);
  apply_parameters();
  if (const int push = push_request_.exchange(-1, std::memory_order_relaxed); push >= 0) {
    world_.set_pushable(push == 1);
    // Turned off while the operator touches a body: the robot no longer follows, the touch is let go.
    if (push == 0 && pushable_.load(std::memory_order_relaxed) && last_force_.squaredNorm() > 0.0) releasing_ = true;
    if (push == 1) releasing_ = false;
    pushable_.store(push == 1, std::memory_order_relaxed);
  }

  const bool ok = device_.read(state_);
  if (!ok) {
    ++stats_.device_faults;
    device_.write(Eigen::Vector3d::Zero());
    return false;
  }
  int aim = 0;  // the aimed-at object's slot, or the first
  if (const std::uint32_t id = aim_id_.load(std::memory_order_relaxed); id != 0)
    for (int k = 0; k < slots_; ++k)
      if (mailbox_.object_id(k) == id) aim = k;
  if (slots_ > 0 && body_of_slot_[static_cast<std::size_t>(aim)] >= 0)
    show_target(body_of_slot_[static_cast<std::size_t>(aim)]);
  device_.show_in_command(in_command_.load(std::memory_order_relaxed));

  const Eigen::Vector3d device_env = mapping_.to_environment(state_.position);
  const Eigen::Vector3d device_velocity_env = mapping_.scale * (mapping_.rotation * state_.velocity);
  ProxyOutput out = proxy_.update(world_, device_env, device_velocity_env);
  out.force = shape_force(out.force, out.in_contact);
  if (!device_.write(mapping_.force_to_device(out.force))) {
    ++stats_.device_faults;
    device_.write(Eigen::Vector3d::Zero());
    return false;
  }
  if (out.in_contact) world_.apply_force(out.contact_id, -out.force, out.contact_point);  // the reaction on the body
  world_.step();
  // Corrections moved the touched point by this much: times k, the force change they caused (README, transparency).
  double correction_step = 0.0;
  if (out.in_contact && out.contact_id > 0) {
    const int touched = world_.find(static_cast<std::uint32_t>(out.contact_id));
    if (touched >= 0) correction_step = proxy_.config().stiffness_n_per_m * world_.correction_shift_m(touched);
  }
  stats_.max_correction_step_n = std::max(stats_.max_correction_step_n, correction_step);

  int stale = 0;
  for (int s = 0; s < slots_; ++s) {
    const auto i = static_cast<std::size_t>(s);
    const int body = body_of_slot_[i];
    if (body < 0) continue;
    mailbox_.model(s).store(PoseSample::from(world_.body_pose(body)));
    const bool now_stale = world_.stale(body);
    if (now_stale && !stale_[i]) ++stats_.stale_events;
    stale_[i] = now_stale;
    stale += now_stale ? 1 : 0;
  }
  stale_count_.store(stale, std::memory_order_relaxed);

  ++stats_.ticks;
  const double f = out.force.norm();
  if (out.in_contact) ++stats_.contact_ticks;
  if (out.slipping) ++stats_.slip_ticks;
  stats_.max_force_n = std::max(stats_.max_force_n, f);
  stats_.max_force_step_n = std::max(stats_.max_force_step_n, (out.force - last_force_).norm());
  last_force_ = out.force;
  TelemetrySample t;
  t.tick = stats_.ticks;
  t.stamp_ns = now_ns;
  t.gap_ns = last_tick_ns_ > 0 ? now_ns - last_tick_ns_ : 0;
  if (t.gap_ns > 0) stats_.period_ns.record(t.gap_ns);
  last_tick_ns_ = now_ns;
  t.device = arr(device_env);
  t.proxy = arr(out.proxy_position);
  t.force = arr(out.force);
  t.contact_id = out.contact_id;
  t.buttons = state_.buttons;
  t.correction_step_n = correction_step;
  if (!telemetry_.push(t)) ++stats_.telemetry_dropped;
  return true;
}

Eigen::Vector3d HapticLoop::shape_force(const Eigen::Vector3d& rendered, bool in_contact) {
  if (releasing_ && !in_contact) releasing_ = false;  // the operator left the contact: render in full again
  const double step = 1.0 / kReleaseTicks;
  release_gain_ = releasing_ ? std::max(0.0, release_gain_ - step) : std::min(1.0, release_gain_ + step);
  if (!in_contact && !releasing_) release_gain_ = 1.0;  // a new contact starts in full
  Eigen::Vector3d f = release_gain_ * rendered;
  const Eigen::Vector3d change = f - last_force_;
  const double n = change.norm();
  if (n > kMaxForceStepN) f = last_force_ + change * (kMaxForceStepN / n);
  return f;
}

// Where the operator looks: the aimed-at body's centre and its axis-aligned half extents (device frame).
void HapticLoop::show_target(int body) {
  const Pose pose = world_.body_pose(body);
  const Eigen::Vector3d half = 0.5 * world_.body_size(body);
  const Eigen::Vector3d half_env = pose.orientation.toRotationMatrix().cwiseAbs() * half;
  device_.show_target(mapping_.to_device(world_.body_centre(body)));  // a mesh's origin may be off its centre
  if (mapping_.scale > 0.0)
    device_.show_extent(mapping_.rotation.conjugate().toRotationMatrix().cwiseAbs() * half_env / mapping_.scale);
}

void HapticLoop::apply_corrections(Nanos now_ns) {
  for (int s = 0; s < slots_; ++s) {
    const auto i = static_cast<std::size_t>(s);
    const int body = body_of_slot_[i];
    if (body < 0) continue;
    auto& target = mailbox_.target(s);
    const std::uint64_t version = target.version();
    if (version == applied_version_[i]) continue;
    // Bounded: a network thread preempted mid-store must not stall this tick; the next tick tries again.
    PoseSample t;
    const auto read = target.try_load(t, kSeqLockAttempts);
    if (read == SeqLock<PoseSample>::Read::kBusy) {
      ++stats_.seqlock_gave_up;
      continue;
    }
    applied_version_[i] = version;
    if (read != SeqLock<PoseSample>::Read::kValue) continue;
    const double age_s = t.capture_ns > 0 ? to_seconds(now_ns - t.capture_ns) : 0.0;
    if (t.quality < kMinQuality) {
      // The tracker does not know where the body is: hold it where it is, rather than extrapolate a guess.
      world_.hold(body);
      ++stats_.low_quality_held;
      continue;
    }
    Pose pose = t.pose();
    Eigen::Vector3d spin = t.spin(), axis = Eigen::Vector3d::Zero(), velocity = t.velocity();
    const Pose& frame = mailbox_.symmetry_frame(s);
    if (mailbox_.symmetry(s) == Symmetry::Axial) {
      leave_spin_to_the_model(pose, spin, world_.body_pose(body), frame);
      axis = pose.orientation * (frame.orientation * Eigen::Vector3d::UnitZ());
    } else if (mailbox_.symmetry(s) == Symmetry::Box) {
      closest_to_the_model(pose, velocity, spin, world_.body_pose(body), frame);
    }
    if (world_.set_target(body, pose, velocity, spin, age_s, axis)) ++stats_.corrections_applied;
    else ++stats_.corrections_refused;
  }
}

// Each slot's newest value of one kind (`lock(slot)`) not yet applied goes to `apply(body, value)`; a read that
// would wait for a writer preempted mid-store is tried again next tick.
template <typename T, typename Lock, typename Apply>
void HapticLoop::apply_new(Lock lock, std::array<std::uint64_t, ModelMailbox::kMaxObjects>& applied, Apply apply) {
  for (int s = 0; s < slots_; ++s) {
    const auto i = static_cast<std::size_t>(s);
    const int body = body_of_slot_[i];
    SeqLock<T>& slot = lock(s);
    const std::uint64_t version = slot.version();
    if (body < 0 || version == applied[i]) continue;
    T value;
    const auto read = slot.try_load(value, kSeqLockAttempts);
    if (read == SeqLock<T>::Read::kBusy) {
      ++stats_.seqlock_gave_up;
      continue;
    }
    applied[i] = version;
    if (read == SeqLock<T>::Read::kValue) apply(body, value);
  }
}

// Where the slave met a face: its offset from where the model had it then (PhysicsWorld::set_face).
void HapticLoop::apply_faces(Nanos now_ns) {
  apply_new<FaceSample>([this](int s) -> SeqLock<FaceSample>& { return mailbox_.face(s); }, applied_faces_,
                        [&](int body, const FaceSample& f) {
                          const Eigen::Vector3d n(f.normal[0], f.normal[1], f.normal[2]);
                          if (world_.set_face(body, n, f.offset_m, to_seconds(now_ns - f.model_ns))) ++stats_.faces_applied;
                        });
}

// Learned mass and friction: the world ramps them in (no force step while the operator pushes).
void HapticLoop::apply_parameters() {
  apply_new<BodyParameters>([this](int s) -> SeqLock<BodyParameters>& { return mailbox_.parameters(s); },
                            applied_parameters_, [&](int body, const BodyParameters& p) {
                              if (world_.set_parameters(body, p.mass_kg, p.friction)) ++stats_.model_updates_applied;
                            });
}

void HapticLoop::run(double rate_hz, int rt_priority, const std::atomic<bool>& stop) {
  MonotonicClock clock;
  run(clock, wall_now_ns() - clock.now_ns(), rate_hz, rt_priority, stop);
}

void HapticLoop::run(Clock& clock, Nanos wall_offset_ns, double rate_hz, int rt_priority,
                     const std::atomic<bool>& stop) {
  MMT_THROW_UNLESS(rate_hz > 0.0 && std::isfinite(rate_hz), "HapticLoop::run: rate_hz must be > 0");
  // Resident memory matters here: a first touch of a page (the telemetry ring, the histograms) would fault, and
  // a fault waits while another thread maps memory (Fast DDS maps a segment per discovered peer): measured 100 ms
  // stalls without it.
  realtime_ = run_realtime("mmt-haptic", clock, wall_offset_ns, rate_hz, rt_priority, stop,
                                     [this](Nanos stamp) { return tick(stamp); });
  // A faulty device gets zero force and the loop stops cleanly rather than rendering blind.
  if (realtime_.stopped_by_tick)
    fail("the haptic device reported a fault; the force was zeroed and the loop stopped", true);
  if (!realtime_.fault.empty())
    fail("haptic loop: " + realtime_.fault + "; the force was zeroed and the loop stopped", false);
  device_.write(Eigen::Vector3d::Zero());
}

void HapticLoop::fail(std::string reason, bool device) {
  device_.write(Eigen::Vector3d::Zero());
  fault_reason_ = std::move(reason);
  device_fault_ = device;
  failed_.store(true, std::memory_order_release);
}

}  // namespace mmt::master
