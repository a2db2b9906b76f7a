#include "domains/controlled/tracking/imm.hpp"

#include <algorithm>
#include <cmath>

#include "common/error.hpp"

namespace mmt::controlled {

ImmPoseFilter::ImmPoseFilter(const ImmConfig& c) : config_(c) {
  for (std::size_t j = 0; j < kImmModes; ++j) {
    MMT_THROW_UNLESS(c.accel_position[j] > 0 && c.accel_rotation[j] > 0, "IMM: accelerations must be > 0");
    MMT_THROW_UNLESS(j == 0 || (c.accel_position[j] > c.accel_position[j - 1] &&
                                c.accel_rotation[j] > c.accel_rotation[j - 1]),
                     "IMM: each mode's accelerations must exceed the previous mode's");
  }
  MMT_THROW_UNLESS(c.measurement_position_m > 0 && c.measurement_rotation_rad > 0, "IMM: measurement sigmas > 0");
  MMT_THROW_UNLESS(c.switch_probability > 0 && c.switch_probability * (kImmModes - 1) < 0.5,
                   "IMM: switch probability in (0, 0.5 / (modes - 1))");
}

void ImmPoseFilter::reset(const Pose& initial) {
  origin_ = initial;
  for (auto& mode : modes_)
    for (int k = 0; k < 6; ++k) {
      const double r = k < 3 ? config_.measurement_position_m : config_.measurement_rotation_rad;
      mode[static_cast<std::size_t>(k)] = Axis{k < 3 ? initial.position[k] : 0.0, 0.0, r * r, 0.0, k < 3 ? 1.0 : 4.0};
    }
  for (auto& group : mu_) group.fill(1.0 / kImmModes);
  predicted_ = modes_;
  predicted_mu_ = mu_;
}

ImmPoseFilter::Axis ImmPoseFilter::predict_axis(Axis a, double q, double dt, bool still) {
  const double q2 = q * q;
  if (still) return Axis{a.x, 0.0, a.pxx + q2 * dt * dt, 0.0, 0.0};  // no velocity, a random-walk drift
  // Constant velocity, white-noise acceleration.
  const double pxx = a.pxx + 2 * dt * a.pxv + dt * dt * a.pvv + q2 * dt * dt * dt * dt / 4;
  const double pxv = a.pxv + dt * a.pvv + q2 * dt * dt * dt / 2;
  return Axis{a.x + a.v * dt, a.v, pxx, pxv, a.pvv + q2 * dt * dt};
}

ImmPoseFilter::Axis ImmPoseFilter::combined(int k, const Modes& modes, const Weights& mu) {
  const auto idx = static_cast<std::size_t>(k);
  Axis out{0, 0, 0, 0, 0};
  for (std::size_t j = 0; j < kImmModes; ++j) {
    out.x += mu[j] * modes[j][idx].x;
    out.v += mu[j] * modes[j][idx].v;
  }
  for (std::size_t j = 0; j < kImmModes; ++j) {
    const Axis& a = modes[j][idx];
    const double dx = a.x - out.x, dv = a.v - out.v;
    out.pxx += mu[j] * (a.pxx + dx * dx);
    out.pxv += mu[j] * (a.pxv + dx * dv);
    out.pvv += mu[j] * (a.pvv + dv * dv);
  }
  return out;
}

Pose ImmPoseFilter::pose_of(const Modes& modes, const std::array<Weights, 2>& mu) const {
  Eigen::Vector3d p, r;
  for (int k = 0; k < 3; ++k) {
    p[k] = combined(k, modes, mu[0]).x;
    r[k] = combined(k + 3, modes, mu[1]).x;
  }
  Pose out;
  out.position = p;
  out.orientation = (so3_exp(r) * origin_.orientation).normalized();
  return out;
}

Pose ImmPoseFilter::predict(double dt, bool may_be_still) {
  const double s = config_.switch_probability;
  const auto pi = [s](std::size_t from, std::size_t to) { return from == to ? 1 - s * (kImmModes - 1) : s; };
  for (std::size_t g = 0; g < 2; ++g)  // translation, rotation
    for (std::size_t j = 0; j < kImmModes; ++j) {
      double& c = predicted_mu_[g][j];
      c = 0;
      for (std::size_t i = 0; i < kImmModes; ++i) c += pi(i, j) * mu_[g][i];
      Weights mix{};  // the share of each mode i in mode j's start
      for (std::size_t i = 0; i < kImmModes; ++i) mix[i] = pi(i, j) * mu_[g][i] / c;
      const double q = g == 0 ? config_.accel_position[j] : config_.accel_rotation[j];
      for (int k = static_cast<int>(3 * g); k < static_cast<int>(3 * g + 3); ++k)
        predicted_[j][static_cast<std::size_t>(k)] = predict_axis(combined(k, modes_, mix), q, dt, j == 0);
    }
  if (!may_be_still)
    for (auto& c : predicted_mu_) {  // the still mode's share goes to the moving one (it cannot vanish: see update)
      c[1] += c[0] - 1e-6;
      c[0] = 1e-6;
    }
  return pose_of(predicted_, predicted_mu_);
}

double ImmPoseFilter::predicted_sigma(int axis) const {
  return std::sqrt(combined(axis, predicted_, predicted_mu_[axis < 3 ? 0 : 1]).pxx);
}

Pose ImmPoseFilter::update(const Pose& measured) {
  const Eigen::Vector3d meas_rot = so3_log(measured.orientation * origin_.orientation.conjugate());
  std::array<Weights, 2> log_l{};
  for (std::size_t j = 0; j < kImmModes; ++j)
    for (int k = 0; k < 6; ++k) {
      Axis& a = predicted_[j][static_cast<std::size_t>(k)];
      const double r = k < 3 ? config_.measurement_position_m : config_.measurement_rotation_rad;
      const double z = k < 3 ? measured.position[k] : meas_rot[k - 3];
      const double s = a.pxx + r * r;
      const double innovation = z - a.x;
      log_l[k < 3 ? 0 : 1][j] += -0.5 * (innovation * innovation / s + std::log(s));
      const double kx = a.pxx / s, kv = a.pxv / s;
      a.x += kx * innovation;
      a.v += kv * innovation;
      a.pvv -= kv * a.pxv;
      a.pxv *= 1 - kx;
      a.pxx *= 1 - kx;
    }
  for (std::size_t g = 0; g < 2; ++g) {
    const double top = *std::max_element(log_l[g].begin(), log_l[g].end());
    double sum = 0;
    for (std::size_t j = 0; j < kImmModes; ++j) sum += mu_[g][j] = predicted_mu_[g][j] * std::exp(log_l[g][j] - top);
    // No mode may vanish: a probability stuck at 0 could never come back through the mixing.
    double renorm = 0;
    for (auto& m : mu_[g]) renorm += m = std::max(m / sum, 1e-6);
    for (auto& m : mu_[g]) m /= renorm;
  }
  modes_ = predicted_;
  const Pose estimate = pose_of(modes_, mu_);
  recentre(estimate);
  return estimate;
}

Pose ImmPoseFilter::coast() {
  modes_ = predicted_;
  mu_ = predicted_mu_;
  const Pose estimate = pose_of(modes_, mu_);
  recentre(estimate);
  return estimate;
}

void ImmPoseFilter::recentre(const Pose& estimate) {
  for (int k = 3; k < 6; ++k) {
    const double centre = combined(k, modes_, mu_[1]).x;
    for (auto& mode : modes_) mode[static_cast<std::size_t>(k)].x -= centre;
  }
  origin_.orientation = estimate.orientation;
}

Eigen::Vector3d ImmPoseFilter::velocity() const {
  return {combined(0, modes_, mu_[0]).v, combined(1, modes_, mu_[0]).v, combined(2, modes_, mu_[0]).v};
}

Eigen::Vector3d ImmPoseFilter::spin() const {
  return {combined(3, modes_, mu_[1]).v, combined(4, modes_, mu_[1]).v, combined(5, modes_, mu_[1]).v};
}

}  // namespace mmt::controlled
