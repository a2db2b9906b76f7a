#include "domains/controlled/slave/impedance.hpp"

#include <algorithm>
#include <cmath>

#include "common/error.hpp"

namespace mmt::controlled {

ImpedanceController::ImpedanceController(const ImpedanceConfig& c) : config_(c) {
  MMT_THROW_UNLESS(c.stiffness_n_per_m > 0.0 && std::isfinite(c.stiffness_n_per_m), "slave stiffness must be > 0");
  MMT_THROW_UNLESS(c.damping_n_s_per_m >= 0.0 && std::isfinite(c.damping_n_s_per_m), "slave damping must be >= 0");
  MMT_THROW_UNLESS(c.max_force_n > 0.0 && std::isfinite(c.max_force_n), "--slave-max-force must be > 0");
  MMT_THROW_UNLESS(c.max_speed_m_s > 0.0 && std::isfinite(c.max_speed_m_s), "slave speed limit must be > 0");
  MMT_THROW_UNLESS(c.tool_mass_kg > 0.0, "slave tool mass must be > 0");
  MMT_THROW_UNLESS(c.command_filter_hz >= 0.0 && std::isfinite(c.command_filter_hz), "slave command filter >= 0 Hz");
  MMT_THROW_UNLESS(c.apparent_mass_kg >= 0.0 && c.apparent_mass_kg <= c.tool_mass_kg,
                   "slave apparent mass must lie in [0, the tool's mass] kg (0: no force feedback)");
  const double mass = c.apparent_mass_kg > 0.0 ? c.apparent_mass_kg : c.tool_mass_kg;
  feedback_gain_ = c.tool_mass_kg / mass;
  damping_ = c.damping_n_s_per_m > 0.0 ? c.damping_n_s_per_m : 2.0 * std::sqrt(c.stiffness_n_per_m * mass);
}

void ImpedanceController::reset(const Eigen::Vector3d& position) {
  reference_ = position;
  filtered_ = position;
  reference_velocity_.setZero();
}

Eigen::Vector3d ImpedanceController::update(const Eigen::Vector3d& command, const Eigen::Vector3d& position,
                                            const Eigen::Vector3d& velocity, double dt,
                                            const Eigen::Vector3d& contact_force) {
  const double a = config_.command_filter_hz > 0.0 ? 1.0 - std::exp(-2.0 * M_PI * config_.command_filter_hz * dt) : 1.0;
  filtered_ += a * (command - filtered_);
  const Eigen::Vector3d to_go = filtered_ - reference_;
  const double speed = speed_cap_m_s_ > 0.0 ? std::min(speed_cap_m_s_, config_.max_speed_m_s) : config_.max_speed_m_s;
  const double step = speed * dt;
  const Eigen::Vector3d move = to_go.norm() > step ? Eigen::Vector3d(to_go.normalized() * step) : to_go;
  reference_ += move;
  reference_velocity_ = dt > 0.0 ? Eigen::Vector3d(move / dt) : Eigen::Vector3d::Zero();
  Eigen::Vector3d f = config_.stiffness_n_per_m * (reference_ - position) + damping_ * (reference_velocity_ - velocity);
  if (feedback_gain_ != 1.0) f = feedback_gain_ * (f + contact_force) - contact_force;
  saturated_ = f.norm() > config_.max_force_n;
  if (saturated_) f *= config_.max_force_n / f.norm();
  return f;
}

}  // namespace mmt::controlled
