#pragma once
// The slave's impedance controller (controller model C'): the tool is pulled toward a reference by a spring and
// a damper on the velocity error,
//   F = K·(x_ref − x) + D·(v_ref − v),   |F| ≤ max_force,
// where the reference follows the commanded position at most max_speed (so a jump in the command, e.g. after a
// hold, never flings the tool). With K the master's rendering stiffness, a tool resting against a surface pushes
// with K·(x_cmd − x_tool), which is what the operator feels when the proxy rests on the same surface in an exact
// model. Damping on the velocity error (not on v alone) adds no force while the tool follows a steady push.
// The tool's own mass m makes it a slow spring (K 500 N/m on 0.5 kg: 5 Hz), where the master's proxy, which the
// operator feels, is massless; with the wrist sensor's force F_env fed back the tool behaves as a lighter one
// (impedance control with a desired inertia M_d):
//   F = (m/M_d)·(K·(x_ref − x) + D·(v_ref − v) + F_env) − F_env,   D critical for M_d,
// so the same spring answers a change of the command or of the contact M_d/m times faster.
// Pure computation: the caller passes dt.
#include <Eigen/Core>

namespace mmt::controlled {

struct ImpedanceConfig {
  double stiffness_n_per_m = 500.0;  //!< K: the master's --stiffness by default, N/m (> 0)
  double damping_n_s_per_m = 0.0;    //!< D; 0 = critical damping of the tool's mass, 2·sqrt(K·m), N·s/m (>= 0)
  double max_force_n = 10.0;         //!< saturation, N (> 0)
  double max_speed_m_s = 0.5;        //!< how fast the reference may move, m/s (> 0)
  double tool_mass_kg = 0.5;         //!< the tool's moving mass m, kg (> 0)
  //! M_d: the mass the tool behaves as with its force sensor fed back, kg (> 0, <= tool_mass_kg); 0 or the tool's
  //! mass = no force feedback (F = K·e + D·ė). The default damping is critical for it.
  //! Off by default: a 0.05 kg tool with a 10 Hz command filter brings the force error against the master from
  //! 0.22 to 0.14 N at 40 ms each way, but the slave's friction-and-mass estimator, built around the heavy tool's
  //! dynamics, then diverged in one run of four (with 0.1 kg and 20 Hz in the first run): README, transparency.
  double apparent_mass_kg = 0.0;
  //! Commands arrive at the master's operator rate with the device's quantisation and the hand's tremor; the
  //! reference follows them through a first-order low-pass of this cut-off (command interpolation), Hz; 0 = off.
  //! 20 Hz: 8 ms of lag, and the force error against the master halves (README, transparency).
  double command_filter_hz = 20.0;
};

class ImpedanceController {
 public:
  //! Throws ConfigError on an invalid config.
  explicit ImpedanceController(const ImpedanceConfig& config);
  //! Starts (or restarts) the reference at `position` at rest.
  void reset(const Eigen::Vector3d& position);
  //! One control step toward `command` from the tool's state and the sensed force the environment exerts on it
  //! (used only with an apparent mass); returns the actuation force, N.
  Eigen::Vector3d update(const Eigen::Vector3d& command, const Eigen::Vector3d& position,
                         const Eigen::Vector3d& velocity, double dt,
                         const Eigen::Vector3d& contact_force = Eigen::Vector3d::Zero());
  //! Caps the reference's speed below max_speed from now on (a hand-over's catch-up), m/s; <= 0 lifts the cap.
  void cap_speed(double m_s) { speed_cap_m_s_ = m_s; }
  //! How far the reference is behind the (filtered) command, m: 0 once it caught up.
  double lag_m() const { return (filtered_ - reference_).norm(); }
  const Eigen::Vector3d& reference() const { return reference_; }
  const Eigen::Vector3d& reference_velocity() const { return reference_velocity_; }
  //! The last update() was clipped to max_force.
  bool saturated() const { return saturated_; }
  double damping() const { return damping_; }

 private:
  ImpedanceConfig config_;
  double damping_;
  double feedback_gain_ = 1.0;  // m / M_d
  Eigen::Vector3d reference_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d filtered_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d reference_velocity_ = Eigen::Vector3d::Zero();
  bool saturated_ = false;
  double speed_cap_m_s_ = 0.0;
};

}  // namespace mmt::controlled
