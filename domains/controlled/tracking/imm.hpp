#pragma once
// Interacting multiple model (Blom & Bar-Shalom 1988) over a 6-DoF pose: three Kalman filters per axis — "still"
// (no velocity, a slow random-walk drift: the estimate averages many frames), "moving" (constant velocity, a
// hand-paced random acceleration: smooth velocities, which the master dead-reckons with) and "manoeuvring"
// (constant velocity, up to 15 m/s²: it follows the measurement) — mixed every frame by the probability of each mode. It answers the thesis's Inference 9: steady
// when still, without lag when moving. The still mode must have no velocity: a constant-velocity model with a
// small acceleration explains slow motion as well as the moving one does, wins, and trails it.
//  - Axes: position (m) and rotation (rad) in the tangent space around the latest estimate, re-centred each frame.
//  - Translation and rotation have their own mode probabilities (a box spun in place has a still centre), each
//    shared by its three axes: a mode's likelihood is the product of its innovation likelihoods over them.
//  - Computation only: no clock (dt is given), no allocation, no randomness.
#include <algorithm>
#include <array>

#include "common/geometry.hpp"

namespace mmt::controlled {

inline constexpr int kImmModes = 3;

struct ImmConfig {
  //! Process noise of each mode (still, moving, manoeuvring), increasing: for the still mode the σ of its drift
  //! velocity (m/s, rad/s), for the others the σ of the random acceleration (m/s², rad/s²).
  std::array<double, kImmModes> accel_position{0.003, 0.15, 10.0};
  std::array<double, kImmModes> accel_rotation{0.02, 3.0, 60.0};
  double measurement_position_m = 0.002;  //!< σ of one frame's pose measurement
  double measurement_rotation_rad = 0.006;
  double switch_probability = 0.03;      //!< per frame, from a mode to each other one
};

class ImmPoseFilter {
 public:
  explicit ImmPoseFilter(const ImmConfig& config);  //!< ConfigError when a parameter is out of range
  void reset(const Pose& initial);

  //! Mixes the modes and predicts them `dt` seconds ahead; returns the combined prediction. Call once per frame,
  //! then either update() with a measurement or coast(). `may_be_still` false (something is pushing the object)
  //! gives the still mode no weight this frame: the switching is conditioned on what the robot knows.
  Pose predict(double dt, bool may_be_still = true);
  //! σ of the combined prediction on axis k (0–2 position m, 3–5 rotation rad) after predict().
  double predicted_sigma(int axis) const;
  //! Fuses the measured pose into the predicted modes; returns the combined estimate.
  Pose update(const Pose& measured);
  //! No measurement this frame: the prediction becomes the estimate.
  Pose coast();

  Eigen::Vector3d velocity() const;  //!< combined, m/s (sensor frame)
  Eigen::Vector3d spin() const;      //!< combined, rad/s
  //! Probability that the object translates or rotates (the moving and manoeuvring modes), the larger of the two.
  double moving_probability() const { return 1.0 - std::min(mu_[0][0], mu_[1][0]); }

 private:
  struct Axis {
    double x = 0, v = 0, pxx = 1, pxv = 0, pvv = 1;
  };
  using Modes = std::array<std::array<Axis, 6>, kImmModes>;
  using Weights = std::array<double, kImmModes>;
  static Axis combined(int axis, const Modes& modes, const Weights& mu);
  static Axis predict_axis(Axis a, double q, double dt, bool still);
  Pose pose_of(const Modes& modes, const std::array<Weights, 2>& mu) const;
  void recentre(const Pose& estimate);

  ImmConfig config_;
  Modes modes_{}, predicted_{};
  std::array<Weights, 2> mu_{}, predicted_mu_{};  // [translation, rotation][mode]
  Pose origin_;  // tangent-space origin of the rotation axes
};

}  // namespace mmt::controlled
