#include "domains/master/devices/sim_device.hpp"

#include <algorithm>
#include <cmath>

#include "common/error.hpp"

namespace mmt::master {
namespace {

constexpr double kArrive_m = 1e-3;  // hand within this of the approach point ends Approach/Lift

// Moves `from` toward `to` by at most step; returns true once there.
bool move_toward(Eigen::Vector3d& from, const Eigen::Vector3d& to, double step) {
  const Eigen::Vector3d d = to - from;
  const double len = d.norm();
  if (len <= step) {
    from = to;
    return true;
  }
  from += d * (step / len);
  return false;
}

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

}  // namespace

const char* to_string(SimPhase phase) {
  switch (phase) {
    case SimPhase::Approach: return "approach";
    case SimPhase::Press: return "press";
    case SimPhase::Hold: return "hold";
    case SimPhase::Slide: return "slide";
    case SimPhase::Lift: return "lift";
    case SimPhase::Reach: return "reach";
    case SimPhase::Descend: return "descend";
    case SimPhase::Push: return "push";
    case SimPhase::Release: return "release";
    case SimPhase::Retreat: return "retreat";
    case SimPhase::Rest: return "rest";
    case SimPhase::Done: return "done";
  }
  return "?";
}

SimOperatorDevice::SimOperatorDevice(const SimOperatorConfig& config, const DeviceSpec& spec)
    : config_(config),
      spec_(spec),
      script_rng_(config.seed),
      // A separate stream, so how often read() is called never changes the script.
      noise_rng_(config.seed ^ 0x9e3779b97f4a7c15ULL) {
  const auto& c = config;
  MMT_THROW_UNLESS(spec.max_force_n > 0.0, "DeviceSpec.max_force_n must be > 0");
  MMT_THROW_UNLESS((spec.workspace_max - spec.workspace_min).minCoeff() > 0.0,
                   "DeviceSpec.workspace_min must be below workspace_max on every axis");
  MMT_THROW_UNLESS(spec.position_resolution_m >= 0.0, "DeviceSpec.position_resolution_m must be >= 0");
  MMT_THROW_UNLESS(c.tick_s > 0.0 && std::isfinite(c.tick_s), "SimOperatorConfig.tick_s must be > 0");
  MMT_THROW_UNLESS(c.press_force_n > 0.0 && c.press_force_n * (1.0 + c.variation) < spec.max_force_n,
                   "SimOperatorConfig.press_force_n must be > 0 and, with its variation, below max_force_n");
  MMT_THROW_UNLESS(c.approach_height_m >= 0.0, "SimOperatorConfig.approach_height_m must be >= 0");
  MMT_THROW_UNLESS(c.approach_speed_m_s > 0.0 && c.press_speed_m_s > 0.0 && c.slide_speed_m_s > 0.0,
                   "SimOperatorConfig speeds must be > 0");
  MMT_THROW_UNLESS(c.slide_distance_m >= 0.0, "SimOperatorConfig.slide_distance_m must be >= 0");
  MMT_THROW_UNLESS(c.hold_s >= 0.0, "SimOperatorConfig.hold_s must be >= 0");
  MMT_THROW_UNLESS(c.hand_mass_kg > 0.0 && c.hand_stiffness_n_per_m > 0.0 && c.hand_damping_n_s_per_m >= 0.0,
                   "SimOperatorConfig hand mass and stiffness must be > 0, damping >= 0");
  // Semi-implicit Euler is stable for ω·dt < 2; keep a wide margin for the added rendering stiffness.
  MMT_THROW_UNLESS(c.tick_s * std::sqrt(c.hand_stiffness_n_per_m / c.hand_mass_kg) < 0.5,
                   "SimOperatorConfig: hand too stiff (or too light) for tick_s");
  MMT_THROW_UNLESS(c.position_noise_m >= 0.0, "SimOperatorConfig.position_noise_m must be >= 0");
  MMT_THROW_UNLESS(c.force_gain_m_s_per_n > 0.0, "SimOperatorConfig.force_gain_m_s_per_n must be > 0");
  MMT_THROW_UNLESS(c.variation >= 0.0 && c.variation <= 0.5, "SimOperatorConfig.variation must be in [0, 0.5]");
  MMT_THROW_UNLESS(c.target_jitter_m >= 0.0, "SimOperatorConfig.target_jitter_m must be >= 0");
  MMT_THROW_UNLESS(c.press_travel_m > 0.0, "SimOperatorConfig.press_travel_m must be > 0");

  const Eigen::Vector3d centre = 0.5 * (spec.workspace_min + spec.workspace_max);
  target_ = Eigen::Vector3d(centre.x(), centre.y(), spec.workspace_min.z());
  hand_x_ = centre;
  set_point_ = centre;
  // The operator may push beyond the workspace (to press on a surface at its edge), but not without bound.
  set_point_min_ = spec.workspace_min - Eigen::Vector3d::Constant(c.press_travel_m);
  set_point_max_ = spec.workspace_max + Eigen::Vector3d::Constant(c.press_travel_m);
  start_cycle();
  if (c.script == SimScript::Push) {
    MMT_THROW_UNLESS(c.push_speed_variation >= 0.0 && c.push_speed_variation <= 0.9 && c.push_speed_hz > 0.0,
                     "SimOperatorConfig: push speed variation must be in [0, 0.9] and its rate > 0");
    MMT_THROW_UNLESS(c.push_distance_m > 0.0 && c.push_speed_m_s > 0.0 && c.push_gap_m > 0.0 && c.rest_s >= 0.0 &&
                         c.push_height_m > 0.0,
                     "SimOperatorConfig: push distance, speed, gap and height must be > 0, rest >= 0");
    phase_ = SimPhase::Reach;
  }
}

void SimOperatorDevice::show_target(const Eigen::Vector3d& target_device_frame) {
  if (!target_device_frame.allFinite()) return;
  target_ = target_device_frame;
  target_shown_ = true;
}

void SimOperatorDevice::show_extent(const Eigen::Vector3d& half_extent_device_frame) {
  if (half_extent_device_frame.allFinite()) half_extent_ = half_extent_device_frame;
}

bool SimOperatorDevice::read(DeviceState& state) {
  if (config_.fault_at_tick != 0 && ticks_ + 1 >= config_.fault_at_tick) return false;
  const double q = spec_.position_resolution_m;
  for (int i = 0; i < 3; ++i) {
    double v = hand_x_[i] + config_.position_noise_m * noise_(noise_rng_);
    if (q > 0.0) v = std::round(v / q) * q;
    state.position[i] = std::clamp(v, spec_.workspace_min[i], spec_.workspace_max[i]);
  }
  state.velocity = hand_v_;
  state.buttons = 0;
  return true;
}

bool SimOperatorDevice::write(const Eigen::Vector3d& force_n) {
  if (config_.fault_at_tick != 0 && ticks_ + 1 >= config_.fault_at_tick) return false;
  bool ok = true;
  Eigen::Vector3d f = force_n;
  if (!f.allFinite()) {
    f.setZero();
    ok = false;
  }
  const double magnitude = f.norm();
  if (magnitude > spec_.max_force_n) {
    f *= spec_.max_force_n / magnitude;
    ++saturations_;
  }
  felt_ = f;

  const double dt = config_.tick_s;
  const Eigen::Vector3d previous_set_point = set_point_;
  if (in_command_) run_script(dt);
  set_point_ = set_point_.cwiseMax(set_point_min_).cwiseMin(set_point_max_);
  const Eigen::Vector3d set_point_velocity = (set_point_ - previous_set_point) / dt;
  const Eigen::Vector3d accel = (config_.hand_stiffness_n_per_m * (set_point_ - hand_x_) +
                                 config_.hand_damping_n_s_per_m * (set_point_velocity - hand_v_) + felt_) /
                                config_.hand_mass_kg;
  hand_v_ += accel * dt;
  hand_x_ += hand_v_ * dt;
  ++ticks_;
  return ok;
}

Eigen::Vector3d SimOperatorDevice::approach_point() const {
  return target_ + Eigen::Vector3d(cycle_offset_.x(), cycle_offset_.y(), config_.approach_height_m);
}

void SimOperatorDevice::start_cycle() {
  const double v = config_.variation;
  const double j = config_.target_jitter_m;
  cycle_offset_ = Eigen::Vector2d(uniform(script_rng_, -j, j), uniform(script_rng_, -j, j));
  cycle_force_ = config_.press_force_n * uniform(script_rng_, 1.0 - v, 1.0 + v);
  cycle_press_speed_ = config_.press_speed_m_s * uniform(script_rng_, 1.0 - v, 1.0 + v);
  cycle_slide_ = config_.slide_distance_m * uniform(script_rng_, 1.0 - v, 1.0 + v);
  phase_ = SimPhase::Approach;
  phase_time_s_ = 0.0;
}

// Integral force control on z: the set-point sinks while the push-back is below the cycle's force.
void SimOperatorDevice::z_force_control(double dt) {
  const double error = cycle_force_ - felt_.z();
  const double speed = std::clamp(config_.force_gain_m_s_per_n * error, -config_.approach_speed_m_s,
                                  config_.approach_speed_m_s);
  set_point_.z() -= speed * dt;
}

void SimOperatorDevice::run_script(double dt) {
  if (config_.script == SimScript::Push) return run_push_script(dt);
  // An operator looks before pressing: until the master shows the first object (or, in a scene without one,
  // for kTargetWaitS), the hand stays put. Pressing at once went down through where the box was about to appear:
  // its model then sprang up around the proxy, which met its side, and the slave pressed the real top at its limit.
  if (!target_shown_ && (waited_s_ += dt) < kTargetWaitS) return;
  phase_time_s_ += dt;
  const double floor_z = std::max(approach_point().z() - config_.press_travel_m, set_point_min_.z());
  auto enter = [this](SimPhase next) {
    phase_ = next;
    phase_time_s_ = 0.0;
  };
  switch (phase_) {
    case SimPhase::Approach: {
      const Eigen::Vector3d goal = approach_point();
      const bool there = move_toward(set_point_, goal, config_.approach_speed_m_s * dt);
      if (there && (hand_x_ - goal).norm() < kArrive_m) enter(SimPhase::Press);
      break;
    }
    case SimPhase::Press:
      set_point_.z() -= cycle_press_speed_ * dt;
      if (felt_.z() >= cycle_force_) {
        enter(SimPhase::Hold);
      } else if (set_point_.z() <= floor_z) {
        ++aborted_;
        enter(SimPhase::Lift);
      }
      break;
    case SimPhase::Hold:
      z_force_control(dt);
      if (phase_time_s_ >= config_.hold_s) {
        slide_start_x_ = set_point_.x();
        enter(SimPhase::Slide);
      }
      break;
    case SimPhase::Slide:
      set_point_.x() = std::min(set_point_.x() + config_.slide_speed_m_s * dt, slide_start_x_ + cycle_slide_);
      z_force_control(dt);
      if (set_point_.x() >= slide_start_x_ + cycle_slide_) {
        enter(SimPhase::Lift);
      } else if (set_point_.z() <= floor_z) {
        ++aborted_;
        enter(SimPhase::Lift);
      }
      break;
    case SimPhase::Lift: {
      const Eigen::Vector3d goal(set_point_.x(), set_point_.y(), approach_point().z());
      const bool there = move_toward(set_point_, goal, config_.approach_speed_m_s * dt);
      if (there && std::abs(hand_x_.z() - goal.z()) < kArrive_m) {
        ++cycles_;
        start_cycle();
      }
      break;
    }
    default:  // the push script's phases (run_push_script)
      break;
  }
}

Eigen::Vector3d SimOperatorDevice::direction_of(std::uint64_t push) const {
  if (config_.push_pattern == PushPattern::Forward) return Eigen::Vector3d::UnitX();
  return push % 2 == 0 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d(-Eigen::Vector3d::UnitX());
}

Eigen::Vector3d SimOperatorDevice::face() const {
  const Eigen::Vector3d d = direction_of(pushes_);
  const Eigen::Vector3d left(-d.y(), d.x(), 0.0);
  Eigen::Vector3d f = target_ - half_extent_.cwiseProduct(d.cwiseAbs()).norm() * d + config_.push_offset_m * left;
  // At its middle, or lower on a tall body (a standing can pushed at half its height tips over at μ 0.5).
  f.z() = target_.z() - half_extent_.z() + std::min(half_extent_.z(), config_.push_height_m);
  return f;
}

// Above the point push_gap before the face, at the height the press script approaches from.
Eigen::Vector3d SimOperatorDevice::reach_point() const {
  const Eigen::Vector3d f = face() - config_.push_gap_m * direction_of(pushes_);
  return Eigen::Vector3d(f.x(), f.y(), f.z() + half_extent_.z() + config_.approach_height_m);
}

void SimOperatorDevice::run_push_script(double dt) {
  phase_time_s_ += dt;
  auto enter = [this](SimPhase next) {
    phase_ = next;
    phase_time_s_ = 0.0;
  };
  if (!half_extent_.allFinite() || !target_shown_) return;  // nothing to push seen yet: stay put
  const double step = config_.approach_speed_m_s * dt;
  const Eigen::Vector3d d = direction_of(pushes_);
  const Eigen::Vector3d f = face();
  switch (phase_) {
    case SimPhase::Reach: {
      const Eigen::Vector3d goal = reach_point();
      if ((goal.array() < spec_.workspace_min.array()).any() || (goal.array() > spec_.workspace_max.array()).any()) {
        enter(SimPhase::Done);  // the box is out of reach now
        break;
      }
      // Up first, then across: a hand lifts clear before it moves over what stands in between (from the rest
      // point, a straight line would cut through the top of an object taller than the box).
      if (set_point_.z() < goal.z()) {
        move_toward(set_point_, Eigen::Vector3d(set_point_.x(), set_point_.y(), goal.z()), step);
        break;
      }
      if (move_toward(set_point_, goal, step) && (hand_x_ - goal).norm() < kArrive_m) enter(SimPhase::Descend);
      break;
    }
    case SimPhase::Descend: {
      const Eigen::Vector3d start = f - config_.push_gap_m * d;
      if (move_toward(set_point_, start, step) && (hand_x_ - start).norm() < kArrive_m) {
        push_start_ = f.dot(d);
        push_set_start_ = set_point_.dot(d);
        enter(SimPhase::Push);
      }
      break;
    }
    case SimPhase::Push: {
      // Along d at push speed; across it, the set-point follows the face's middle (the box may drift sideways).
      const Eigen::Vector3d across = (f - set_point_) - (f - set_point_).dot(d) * d;
      // A hand does not push at one speed: it surges and eases (push_speed_variation at push_speed_hz).
      const double speed = config_.push_speed_m_s *
                           (1.0 + config_.push_speed_variation * std::sin(2.0 * M_PI * config_.push_speed_hz * phase_time_s_));
      set_point_ += speed * dt * d + Eigen::Vector3d(across.x(), across.y(), 0.0);
      // Alternating, the first push goes half as far: the box then shuttles ±distance/2 about where it started.
      const double distance = config_.push_pattern == PushPattern::Alternate && pushes_ == 0
                                  ? 0.5 * config_.push_distance_m
                                  : config_.push_distance_m;
      if (f.dot(d) - push_start_ >= distance) {
        ++pushes_;
        enter(SimPhase::Release);
      } else if (set_point_.dot(d) - push_set_start_ > distance + 4.0 * config_.push_gap_m) {
        ++aborted_;  // the box did not follow: stop pushing
        ++pushes_;   // and push from the other side next (alternating), as after a push
        enter(SimPhase::Release);
      }
      break;
    }
    case SimPhase::Release:
      set_point_ -= step * direction_of(pushes_ - 1);  // back along the push just made (pushes_ counts it)
      if (phase_time_s_ * config_.approach_speed_m_s >= config_.push_gap_m) enter(SimPhase::Retreat);
      break;
    case SimPhase::Retreat: {
      const Eigen::Vector3d goal(set_point_.x(), set_point_.y(), reach_point().z());
      if (move_toward(set_point_, goal, step)) enter(SimPhase::Rest);
      break;
    }
    case SimPhase::Rest:
      if (phase_time_s_ >= config_.rest_s) {
        ++cycles_;
        enter(SimPhase::Reach);
      }
      break;
    default: break;  // Done, or a press-script phase (never entered with this script)
  }
}

}  // namespace mmt::master
