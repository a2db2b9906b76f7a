#include "domains/controlled/tracking/imm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/error.hpp"

namespace mmt::controlled {
namespace {

constexpr double kDt = 1.0 / 30.0;
constexpr double kDeg = M_PI / 180.0;

Pose pose_at(double x, double yaw) {
  Pose p;
  p.position = Eigen::Vector3d(x, 0.1, 1.0);
  p.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()));
  return p;
}

// A measurement of `truth` with the noise of one tracked frame (σ 1 mm per axis, 0.3° per axis).
Pose noisy(const Pose& truth, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Pose m = truth;
  m.position += 0.001 * Eigen::Vector3d(g(rng), g(rng), g(rng));
  m.orientation = (so3_exp(0.3 * kDeg * Eigen::Vector3d(g(rng), g(rng), g(rng))) * truth.orientation).normalized();
  return m;
}

struct Trace {
  double mean_error_mm = 0, max_error_mm = 0, mean_error_deg = 0, step_rms_mm = 0, step_rms_deg = 0;
  double moving_probability = 0;
};

// Runs the filter on noisy measurements of truth(t) for `frames` frames; errors over the frames after `settle`.
template <typename Truth>
Trace run(ImmPoseFilter& f, Truth truth, int frames, int settle = 15) {
  std::mt19937_64 rng(7);
  f.reset(truth(0.0));
  Trace t;
  Pose previous = truth(0.0);
  int counted = 0;
  for (int i = 1; i <= frames; ++i) {
    const double time = i * kDt;
    f.predict(kDt);
    const Pose e = f.update(noisy(truth(time), rng));
    if (i > settle) {
      const double err = translation_distance(e, truth(time)) * 1e3;
      t.mean_error_mm += err;
      t.max_error_mm = std::max(t.max_error_mm, err);
      t.mean_error_deg += rotation_angle(e, truth(time)) / kDeg;
      const double step = translation_distance(e, previous) * 1e3, turn = rotation_angle(e, previous) / kDeg;
      t.step_rms_mm += step * step;
      t.step_rms_deg += turn * turn;
      ++counted;
    }
    previous = e;
  }
  t.mean_error_mm /= counted;
  t.mean_error_deg /= counted;
  t.step_rms_mm = std::sqrt(t.step_rms_mm / counted);
  t.step_rms_deg = std::sqrt(t.step_rms_deg / counted);
  t.moving_probability = f.moving_probability();
  return t;
}

TEST(Imm, AStillObjectsNoiseIsAveragedDown) {
  ImmPoseFilter f{ImmConfig{}};
  const Trace t = run(f, [](double) { return pose_at(0.0, 0.2); }, 240);
  // One measurement's frame-to-frame change is √2·√3·1 mm ≈ 2.4 mm and √6·0.3° ≈ 0.73° RMS: at least fivefold less.
  EXPECT_LT(t.step_rms_mm, 0.49);
  EXPECT_LT(t.step_rms_deg, 0.15);
  EXPECT_LT(t.mean_error_mm, 0.6);
  EXPECT_LT(t.moving_probability, 0.2);
}

TEST(Imm, ConstantVelocityIsFollowedWithoutLag) {
  ImmPoseFilter f{ImmConfig{}};
  const Trace t = run(f, [](double time) { return pose_at(0.5 * time, 0.2); }, 90);
  // The still mode alone would trail by centimetres; the mixed estimate stays within the measurement noise.
  EXPECT_LT(t.mean_error_mm, 1.5);
  EXPECT_GT(t.moving_probability, 0.9);
  EXPECT_NEAR(f.velocity().x(), 0.5, 0.05);
}

TEST(Imm, AFifteenMetrePerSecondSquaredManoeuvreIsFollowed) {
  // The faster scenario's move: 30 cm over 0.32 s with a cosine profile (peaks 1.47 m/s, 14.5 m/s²), after a hold.
  const auto truth = [](double time) {
    const double u = std::clamp((time - 0.5) / 0.32, 0.0, 1.0);
    return pose_at(0.15 * (1 - std::cos(M_PI * u)), 0.2);
  };
  ImmPoseFilter f{ImmConfig{}};
  const Trace t = run(f, truth, 45);
  EXPECT_LT(t.max_error_mm, 6.0);  // 1.6 cm is how far the box goes in a frame at the peak
  EXPECT_LT(t.mean_error_mm, 2.0);
}

TEST(Imm, SpinningInPlaceFollowsTheRotationAndKeepsTheCentreStill) {
  ImmPoseFilter f{ImmConfig{}};
  const Trace t = run(f, [](double time) { return pose_at(0.0, 0.2 + 0.3 * time); }, 120);
  // Below a single measurement's own mean error (≈ 0.48°); a frame of lag behind the spin would add 0.57°.
  EXPECT_LT(t.mean_error_deg, 0.45);
  EXPECT_LT(t.mean_error_mm, 0.6);   // the centre keeps its still-mode averaging
}

// A push that starts slowly (3 cm/s, a millimetre a frame: the measurement's own noise) is held back by the still
// mode for a while; told that the slave touches the object, the filter follows it from the first frame.
TEST(Imm, ATouchedObjectIsNotHeldStill) {
  const auto truth = [](double time) { return pose_at(time < 0.5 ? 0.0 : 0.03 * (time - 0.5), 0.2); };
  const auto lag_mm = [&](bool told) {
    ImmPoseFilter f{ImmConfig{}};
    std::mt19937_64 rng(3);
    f.reset(truth(0.0));
    double worst = 0;
    for (int i = 1; i <= 45; ++i) {
      const double time = i * kDt;
      f.predict(kDt, !(told && time >= 0.5));
      const Pose e = f.update(noisy(truth(time), rng));
      if (time > 0.5) worst = std::max(worst, (truth(time).position.x() - e.position.x()) * 1e3);
    }
    return worst;
  };
  const double untold = lag_mm(false), told = lag_mm(true);
  EXPECT_LT(told, 0.75 * untold) << told << " vs " << untold;  // 1.4 against 2.1 mm
  EXPECT_LT(told, 2.0);
}

TEST(Imm, CoastingCarriesTheVelocityForward) {
  ImmPoseFilter f{ImmConfig{}};
  run(f, [](double time) { return pose_at(0.5 * time, 0.2); }, 60);
  const double before = f.predict(kDt).position.x();
  const Pose coasted = f.coast();
  EXPECT_NEAR(coasted.position.x(), before, 1e-12);
  EXPECT_GT(f.predict(kDt).position.x(), coasted.position.x() + 0.5 * 0.5 * kDt);
}

TEST(Imm, RejectsBadConfiguration) {
  ImmConfig c;
  c.accel_position = {1.0, 0.5, 30.0};  // not increasing
  EXPECT_THROW(ImmPoseFilter{c}, ConfigError);
  c = ImmConfig{};
  c.switch_probability = 0.4;  // a mode would be left more often than kept
  EXPECT_THROW(ImmPoseFilter{c}, ConfigError);
  c = ImmConfig{};
  c.measurement_rotation_rad = 0;
  EXPECT_THROW(ImmPoseFilter{c}, ConfigError);
}

}  // namespace
}  // namespace mmt::controlled
