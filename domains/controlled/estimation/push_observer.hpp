#pragma once
// PushObserver: turns the slave's 1 kHz measurements of one box into the sliding samples FrictionMassEstimator
// learns from. Per tick: the wrist sensor's force on the tool (the box feels its opposite), the tool's velocity
// from the robot's kinematics (in contact the tool moves with the box's face: the compliant contact gives
// 0.05 mm per N), whether the tool touches this box, and whether the tracker sees the box moving. Force and
// velocity pass the same low-pass (two first-order stages at filter_hz, so their lags match); the acceleration
// is the filtered velocity's difference (the reference's likewise: the estimator's instrument) — differentiating the tracker's 30 Hz poses twice would bury m·a under
// millimetre noise. A sample is taken every 1/sample_hz (filtered data is correlated at the tick rate) while
//   the raw signals said "sliding" (touching this box, pushing with more than min_force_n along a motion
//   faster than min_speed_m_s) without a break for settle_s (the filters forgot the free motion and hold no
//   stick), the filtered push says so too, and the tracker saw the box move within motion_window_s (so a tool
//   sliding along a still face teaches nothing).
// Pure computation; no allocation; SI units, environment frame.
#include <Eigen/Core>
#include <cstdint>

#include "domains/controlled/estimation/friction_mass.hpp"

namespace mmt::controlled {

struct PushObserverConfig {
  double filter_hz = 6.0;         //!< cut-off of each of the two low-pass stages, Hz (> 0)
  double sample_hz = 100.0;       //!< samples handed to the estimator, Hz (> 0)
  double settle_s = 0.05;         //!< unbroken sliding before a sample, s (>= 0): the filters' memory
  double min_force_n = 0.2;       //!< horizontal push below this is no evidence, N (> 0)
  double min_speed_m_s = 0.005;   //!< slower is sticking, not sliding, m/s (> 0)
  double motion_window_s = 0.3;   //!< the tracker's "it moves" stays valid this long, s (> 0)
};

class PushObserver {
 public:
  //! Throws ConfigError on an invalid config.
  PushObserver(const PushObserverConfig& config, const FrictionMassConfig& estimator);
  //! One slave tick of dt_s: `tool_force_n` the sensed force on the tool, `tool_velocity` its velocity,
  //! `touching` whether the tool's contact is this box, `tracked_moving_age_s` seconds since the tracker last saw
  //! the box move (negative: never). Returns whether a sample was taken.
  //! `reference_velocity` is the slave controller's reference velocity (the instrument's source).
  bool update(const Eigen::Vector3d& tool_force_n, const Eigen::Vector3d& tool_velocity,
              const Eigen::Vector3d& reference_velocity, bool touching, double tracked_moving_age_s, double dt_s);
  const FrictionMassEstimator& estimator() const { return estimator_; }
  double sliding_s() const { return sliding_s_; }  //!< time covered by the samples taken, s
  //! The latest sample's inputs (for the log): push along the motion, acceleration along it, downward push.
  double last_push_n() const { return last_push_n_; }
  double last_accel_m_s2() const { return last_accel_; }
  double last_down_n() const { return last_down_n_; }
  double last_instrument_m_s2() const { return last_instrument_; }

 private:
  PushObserverConfig config_;
  FrictionMassEstimator estimator_;
  Eigen::Vector3d f1_ = Eigen::Vector3d::Zero(), f2_ = Eigen::Vector3d::Zero();  // force on the box, filtered
  Eigen::Vector3d v1_ = Eigen::Vector3d::Zero(), v2_ = Eigen::Vector3d::Zero();  // tool velocity, filtered
  Eigen::Vector3d v_prev_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d r1_ = Eigen::Vector3d::Zero(), r2_ = Eigen::Vector3d::Zero(), r_prev_ = Eigen::Vector3d::Zero();
  bool primed_ = false;
  double contact_s_ = 0.0;   // how long the raw signals have said "sliding" without a break
  double since_sample_s_ = 0.0;
  double sliding_s_ = 0.0;
  double last_push_n_ = 0.0, last_accel_ = 0.0, last_down_n_ = 0.0, last_instrument_ = 0.0;
};

}  // namespace mmt::controlled
