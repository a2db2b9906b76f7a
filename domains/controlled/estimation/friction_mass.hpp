#pragma once
// FrictionMassEstimator: the box–floor Coulomb coefficient μ and the mass m of one pushed box, by recursive least
// squares with forgetting (Xu et al., IEEE TIM 2014, estimate the environment at the slave). While the box
// slides, the push along the motion u balances friction and inertia:
//     F·u = μ·(m·g + F_down) + m·a_u        (F on the box, F_down = −F_z, a_u the acceleration along u)
// which is linear in θ = (μ·m, m) once μ·F_down uses the current μ (a small term when pushing sideways):
//     y = F·u − μ̂·F_down = [g, a_u]·θ.
// Friction is not a constant: Bullet's (and a real floor's) fluctuates by ±10 % as contacts come and go, and each
// dip lets the box speed up while the push force drops, so ordinary least squares would find a small or even
// negative mass. The estimator is therefore an instrumental-variable RLS: the instrument is the slave's own
// reference acceleration (what it was commanded to do), correlated with the box's acceleration but not with the
// floor's noise.
// Samples are normalised by the measurement noise σ so that P is the covariance of θ; the standard deviation of
// μ = θ₀/θ₁ follows by the delta method. The floor's noise is neither as small nor as white as σ says: the
// covariance is scaled by the residuals' own variance (in units of σ²) and by the AR(1) inflation (1 + ρ)/(1 − ρ)
// of their lag-one correlation ρ, both tracked over the same memory, so the confidence stays honest. A parameter's confidence is 1 − σ_rel/0.1 clamped to [0, 1]: 1 with no
// doubt left, 0 at a relative standard deviation of 10 % (the perceptual deadband's default). The prior is the
// object library's values with a broad covariance. Pure computation, no allocation; SI units.
#include <Eigen/Core>
#include <cstdint>

namespace mmt::controlled {

struct FrictionMassConfig {
  double prior_friction = 0.5;       //!< the library's μ (>= 0)
  double prior_mass_kg = 0.3;        //!< the library's mass, kg (> 0)
  double prior_sigma_rel = 1.0;      //!< prior standard deviation of μ·m and m, relative to the prior (> 0)
  double noise_n = 0.1;              //!< standard deviation of one sample's force residual (floor noise), N (> 0)
  double memory_s = 30.0;            //!< forgetting: weight e^(−t/memory) after t seconds of samples (> 0)
  double gravity = 9.81;             //!< m/s² (> 0)
};

struct ParameterEstimate {
  double friction = 0.0;
  double mass_kg = 0.0;
  double friction_sigma = 0.0;       //!< standard deviation, dimensionless
  double mass_sigma_kg = 0.0;
  double friction_confidence = 0.0;  //!< [0, 1], see the header
  double mass_confidence = 0.0;
  //! μ·m, kg: the friction force over g, what a push mostly feels. Far better identified than its split into μ
  //! and m (which rests on the small inertial term), so it has a confidence of its own.
  double friction_force_kg = 0.0;
  double friction_force_confidence = 0.0;
  std::uint64_t samples = 0;         //!< sliding samples taken
};

class FrictionMassEstimator {
 public:
  //! Throws ConfigError on an invalid config.
  explicit FrictionMassEstimator(const FrictionMassConfig& config = {});
  //! One sliding sample, `dt_s` after the previous one taken: the push along the motion `push_n` (N, > 0 while
  //! pushing), the box's acceleration along it `accel_m_s2`, the reference acceleration along it
  //! `instrument_m_s2` (the slave's command) and the downward push `down_n` (N; negative lifts).
  void add(double push_n, double accel_m_s2, double instrument_m_s2, double down_n, double dt_s);
  ParameterEstimate estimate() const;
  const FrictionMassConfig& config() const { return config_; }

 private:
  FrictionMassConfig config_;
  Eigen::Vector2d theta_;  // (μ·m, m)
  Eigen::Matrix2d p_;
  Eigen::Matrix2d p_max_;  // the prior: forgetting never makes the estimate less certain than it started
  std::uint64_t samples_ = 0;
  double residual_var_ = 1.0;  // of the normalised a-priori residuals (1: as σ says)
  double residual_cov1_ = 0.0; // their lag-one covariance
  double last_residual_ = 0.0;
};

}  // namespace mmt::controlled
