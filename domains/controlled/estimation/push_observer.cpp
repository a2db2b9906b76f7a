#include "domains/controlled/estimation/push_observer.hpp"

#include <cmath>

#include "common/error.hpp"

namespace mmt::controlled {

PushObserver::PushObserver(const PushObserverConfig& c, const FrictionMassConfig& estimator)
    : config_(c), estimator_(estimator) {
  MMT_THROW_UNLESS(c.filter_hz > 0.0 && c.sample_hz > 0.0 && c.settle_s >= 0.0 && c.min_force_n > 0.0 &&
                       c.min_speed_m_s > 0.0 && c.motion_window_s > 0.0,
                   "estimation: filter and sample rates, force, speed and window must be > 0, settle >= 0");
}

bool PushObserver::update(const Eigen::Vector3d& tool_force_n, const Eigen::Vector3d& tool_velocity,
                          const Eigen::Vector3d& reference_velocity, bool touching, double tracked_moving_age_s,
                          double dt_s) {
  if (!(dt_s > 0.0) || !tool_force_n.allFinite() || !tool_velocity.allFinite() || !reference_velocity.allFinite())
    return false;
  const Eigen::Vector3d on_box = -tool_force_n;
  if (!primed_) {
    f1_ = f2_ = on_box;
    v1_ = v2_ = v_prev_ = tool_velocity;
    r1_ = r2_ = r_prev_ = reference_velocity;
    primed_ = true;
  }
  const double a = 1.0 - std::exp(-2.0 * M_PI * config_.filter_hz * dt_s);
  f1_ += a * (on_box - f1_);
  f2_ += a * (f1_ - f2_);
  v1_ += a * (tool_velocity - v1_);
  v2_ += a * (v1_ - v2_);
  r1_ += a * (reference_velocity - r1_);
  r2_ += a * (r1_ - r2_);
  const Eigen::Vector3d accel = (v2_ - v_prev_) / dt_s;
  const Eigen::Vector3d reference_accel = (r2_ - r_prev_) / dt_s;
  v_prev_ = v2_;
  r_prev_ = r2_;
  // Sliding as the raw signals say, without a break: the filters' memory then holds sliding only (a sample
  // mixing the stick at a push's end into its filters would break the Coulomb balance it is fitted to).
  const double raw_speed = std::hypot(tool_velocity.x(), tool_velocity.y());
  const double raw_push = -tool_force_n.head<2>().dot(tool_velocity.head<2>()) / std::max(raw_speed, 1e-12);
  const bool sliding = touching && raw_speed >= config_.min_speed_m_s && raw_push >= config_.min_force_n;
  contact_s_ = sliding ? contact_s_ + dt_s : 0.0;
  since_sample_s_ += dt_s;
  if (since_sample_s_ < 1.0 / config_.sample_hz) return false;
  const double period = since_sample_s_;
  since_sample_s_ = 0.0;

  const Eigen::Vector3d v_h(v2_.x(), v2_.y(), 0.0);
  const double speed = v_h.norm();
  if (contact_s_ < config_.settle_s || speed < config_.min_speed_m_s) return false;
  if (tracked_moving_age_s < 0.0 || tracked_moving_age_s > config_.motion_window_s) return false;
  const Eigen::Vector3d u = v_h / speed;
  const double push = f2_.dot(u);
  if (push < config_.min_force_n) return false;
  last_push_n_ = push;
  last_accel_ = accel.dot(u);
  last_down_n_ = -f2_.z();  // signed: a push that lifts lightens the box
  last_instrument_ = reference_accel.dot(u);
  estimator_.add(last_push_n_, last_accel_, last_instrument_, last_down_n_, period);
  sliding_s_ += period;
  return true;
}

}  // namespace mmt::controlled
