#include "domains/controlled/estimation/friction_mass.hpp"

#include <algorithm>
#include <cmath>

#include "common/error.hpp"

namespace mmt::controlled {
namespace {
double confidence(double sigma, double value) {
  if (!(std::abs(value) > 0.0)) return 0.0;
  return std::clamp(1.0 - (sigma / std::abs(value)) / 0.1, 0.0, 1.0);
}
}  // namespace

FrictionMassEstimator::FrictionMassEstimator(const FrictionMassConfig& c) : config_(c) {
  MMT_THROW_UNLESS(c.prior_friction >= 0.0 && c.prior_mass_kg > 0.0 && std::isfinite(c.prior_friction) &&
                       std::isfinite(c.prior_mass_kg),
                   "estimation: the prior needs friction >= 0 and mass > 0");
  MMT_THROW_UNLESS(c.prior_sigma_rel > 0.0 && c.noise_n > 0.0 && c.memory_s > 0.0 && c.gravity > 0.0,
                   "estimation: prior sigma, noise, memory and gravity must be > 0");
  theta_ = {c.prior_friction * c.prior_mass_kg, c.prior_mass_kg};
  // A friction-free prior still needs room to learn friction: its μ·m spread is that of a μ of 1.
  const double sc = c.prior_sigma_rel * std::max(theta_.x(), c.prior_mass_kg);
  const double sm = c.prior_sigma_rel * c.prior_mass_kg;
  p_ = Eigen::Vector2d(sc * sc, sm * sm).asDiagonal();
  p_max_ = p_;
}

void FrictionMassEstimator::add(double push_n, double accel_m_s2, double instrument_m_s2, double down_n,
                                double dt_s) {
  if (!std::isfinite(push_n) || !std::isfinite(accel_m_s2) || !std::isfinite(instrument_m_s2) ||
      !std::isfinite(down_n) || !(dt_s > 0.0))
    return;
  const double mu = theta_.y() > 0.0 ? std::max(0.0, theta_.x() / theta_.y()) : config_.prior_friction;
  const Eigen::Vector2d phi = Eigen::Vector2d(config_.gravity, accel_m_s2) / config_.noise_n;
  const Eigen::Vector2d z = Eigen::Vector2d(config_.gravity, instrument_m_s2) / config_.noise_n;
  const double y = (push_n - mu * down_n) / config_.noise_n;
  const double lambda = std::exp(-dt_s / config_.memory_s);
  const Eigen::Vector2d pz = p_ * z;
  const double denominator = lambda + phi.dot(pz);
  if (!(std::abs(denominator) > 1e-12)) return;
  const Eigen::Vector2d k = pz / denominator;
  const double residual = y - phi.dot(theta_);
  const double w = std::max(1.0 / static_cast<double>(samples_ + 1), 1.0 - lambda);
  residual_var_ += w * (residual * residual - residual_var_);
  if (samples_ > 0) residual_cov1_ += w * (residual * last_residual_ - residual_cov1_);
  last_residual_ = residual;
  theta_ += k * residual;
  p_ = (p_ - k * (phi.transpose() * p_)) / lambda;
  // Without excitation (a ≈ 0 while sliding steadily) forgetting would inflate P along m without bound.
  for (int i = 0; i < 2; ++i)
    if (std::abs(p_(i, i)) > p_max_(i, i)) {
      const double s = std::sqrt(p_max_(i, i) / std::abs(p_(i, i)));
      p_.row(i) *= s;
      p_.col(i) *= s;
    }
  theta_.y() = std::max(theta_.y(), 1e-3);  // a mass is positive
  theta_.x() = std::max(theta_.x(), 0.0);
  ++samples_;
}

ParameterEstimate FrictionMassEstimator::estimate() const {
  ParameterEstimate e;
  const double m = theta_.y();
  e.mass_kg = m;
  e.friction = theta_.x() / m;
  const Eigen::Vector2d j(1.0 / m, -theta_.x() / (m * m));  // ∂μ/∂θ
  // The IV recursion's P is not symmetric; its symmetric part stands in for the covariance, scaled by what the
  // residuals say of the noise (see the header).
  const double rho = residual_var_ > 0.0 ? std::clamp(residual_cov1_ / residual_var_, 0.0, 0.95) : 0.0;
  const double inflation = std::max(residual_var_, 1e-6) * (1.0 + rho) / (1.0 - rho);
  const Eigen::Matrix2d cov = 0.5 * (p_ + p_.transpose()) * (samples_ > 1 ? inflation : 1.0);
  e.friction_sigma = std::sqrt(std::abs(j.dot(cov * j)));
  e.mass_sigma_kg = std::sqrt(std::abs(cov(1, 1)));
  // A friction near 0 has no meaningful relative spread: judge it against the prior's scale instead.
  e.friction_confidence = confidence(e.friction_sigma, std::max(e.friction, 0.1));
  e.mass_confidence = confidence(e.mass_sigma_kg, m);
  e.friction_force_kg = theta_.x();
  e.friction_force_confidence = confidence(std::sqrt(std::abs(cov(0, 0))), std::max(theta_.x(), 0.1 * m));
  e.samples = samples_;
  return e;
}

}  // namespace mmt::controlled
