#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "domains/controlled/estimation/deadband.hpp"
#include "domains/controlled/estimation/friction_mass.hpp"
#include "domains/controlled/estimation/push_observer.hpp"

namespace mmt::controlled {
namespace {

// A synthetic push as a floor gives it: the commanded acceleration surges at 2 Hz, friction fluctuates (an AR(1)
// process of 0.07 N, 0.1 s) and every dip speeds the box up (a = a_cmd − dip / m), the sensor adds 0.05 N.
struct Trace {
  double mu = 0.8, mass = 0.6;
  std::mt19937_64 rng{7};
  std::normal_distribution<double> unit{0.0, 1.0};
  double t = 0.0, dip = 0.0;
  void step(FrictionMassEstimator& e, double dt) {
    t += dt;
    const double a_cmd = 0.3 * std::sin(2.0 * M_PI * 2.0 * t);
    dip = 0.9 * dip + 0.03 * unit(rng);  // correlated friction noise, N
    const double friction = mu * mass * 9.81 + dip;
    const double a = a_cmd - dip / mass;  // less friction: the box runs ahead of the command
    const double push = friction + mass * a + 0.05 * unit(rng);
    e.add(push, a, a_cmd, 0.0, dt);
  }
};

TEST(FrictionMassEstimator, LearnsFrictionAndMassFromNoisyPushesWithFrictionNoise) {
  FrictionMassEstimator e(FrictionMassConfig{.prior_friction = 0.5, .prior_mass_kg = 0.3});
  const ParameterEstimate prior = e.estimate();
  EXPECT_DOUBLE_EQ(prior.friction, 0.5);
  EXPECT_DOUBLE_EQ(prior.mass_kg, 0.3);
  EXPECT_EQ(prior.friction_confidence, 0.0);
  Trace trace;
  for (int i = 0; i < 600; ++i) trace.step(e, 0.01);  // three pushes of 2 s at 100 Hz
  const ParameterEstimate got = e.estimate();
  EXPECT_NEAR(got.friction, 0.8, 0.08);
  EXPECT_NEAR(got.mass_kg, 0.6, 0.09);
  EXPECT_GT(got.friction_confidence, DeadbandConfig{}.min_confidence);  // enough to be sent
  EXPECT_GT(got.mass_confidence, DeadbandConfig{}.min_confidence);
  EXPECT_NEAR(got.friction_force_kg, got.friction * got.mass_kg, 1e-12);
  EXPECT_GT(got.friction_force_confidence, got.mass_confidence);  // the product is the better known
  EXPECT_EQ(got.samples, 600u);
}

// The same trace through ordinary least squares (the instrument = the measured acceleration) finds too small a
// mass: this is why the estimator uses the command as its instrument.
TEST(FrictionMassEstimator, WithoutTheInstrumentFrictionNoiseBiasesTheMassLow) {
  FrictionMassEstimator iv(FrictionMassConfig{.prior_friction = 0.5, .prior_mass_kg = 0.3});
  FrictionMassEstimator ols(FrictionMassConfig{.prior_friction = 0.5, .prior_mass_kg = 0.3});
  Trace a, b;
  for (int i = 0; i < 600; ++i) {
    a.step(iv, 0.01);
    b.t += 0.01;
    const double a_cmd = 0.3 * std::sin(2.0 * M_PI * 2.0 * b.t);
    b.dip = 0.9 * b.dip + 0.03 * b.unit(b.rng);
    const double acc = a_cmd - b.dip / b.mass;
    ols.add(b.mu * b.mass * 9.81 + b.dip + b.mass * acc + 0.05 * b.unit(b.rng), acc, acc, 0.0, 0.01);
  }
  EXPECT_LT(ols.estimate().mass_kg, 0.6 * 0.8);
  EXPECT_NEAR(iv.estimate().mass_kg, 0.6, 0.09);
  EXPECT_GT(std::abs(ols.estimate().mass_kg - 0.6), 2.0 * std::abs(iv.estimate().mass_kg - 0.6));
}

TEST(FrictionMassEstimator, IgnoresNonFiniteSamplesAndRefusesABadPrior) {
  FrictionMassEstimator e;
  e.add(std::nan(""), 0.0, 0.0, 0.0, 0.01);
  e.add(1.0, 0.0, 0.0, 0.0, 0.0);
  EXPECT_EQ(e.estimate().samples, 0u);
  EXPECT_THROW(FrictionMassEstimator(FrictionMassConfig{.prior_mass_kg = 0.0}), std::exception);
}

TEST(PerceptualDeadband, SendsOnlyConfidentChangesAboveTheFraction) {
  PerceptualDeadband d(DeadbandConfig{}, 0.5, 0.3);
  ParameterEstimate e;
  e.friction = 0.8;
  e.mass_kg = 0.6;
  e.friction_confidence = e.mass_confidence = 0.2;  // not yet an estimate
  EXPECT_FALSE(d.offer(e));
  EXPECT_EQ(d.suppressed(), 0u);
  e.friction_confidence = e.mass_confidence = 0.9;
  EXPECT_TRUE(d.offer(e));
  EXPECT_DOUBLE_EQ(d.sent_friction(), 0.8);
  e.friction = 0.85;  // +6 %: not felt
  e.mass_kg = 0.63;   // +5 %
  EXPECT_FALSE(d.offer(e));
  EXPECT_EQ(d.suppressed(), 1u);
  e.mass_kg = 0.70;  // +17 %
  EXPECT_TRUE(d.offer(e));
  EXPECT_EQ(d.sent(), 2u);
  EXPECT_THROW(PerceptualDeadband(DeadbandConfig{.fraction = 0.0}, 0.5, 0.3), std::exception);
}

// The friction force μ·m is known long before its split into μ and m: confident alone, it goes out as
// μ = μ·m / (the mass last sent), that mass unchanged, so the felt friction force is right at once.
TEST(PerceptualDeadband, AConfidentFrictionForceGoesOutBeforeItsSplit) {
  PerceptualDeadband d(DeadbandConfig{}, 0.5, 0.3);
  ParameterEstimate e;
  e.friction = 1.06;  // a wrong split of the right product
  e.mass_kg = 0.45;
  e.friction_confidence = e.mass_confidence = 0.1;
  e.friction_force_kg = 0.48;
  e.friction_force_confidence = 0.2;
  EXPECT_FALSE(d.offer(e));  // nothing confident yet
  e.friction_force_confidence = 0.8;
  ASSERT_TRUE(d.offer(e));
  EXPECT_DOUBLE_EQ(d.sent_mass_kg(), 0.3);
  EXPECT_DOUBLE_EQ(d.sent_friction(), 0.48 / 0.3);
  EXPECT_FALSE(d.sent_split());
  EXPECT_FALSE(d.offer(e));  // the same product again: nothing felt
  e.friction = 0.8;  // the split is known now: both go out
  e.mass_kg = 0.6;
  e.friction_confidence = e.mass_confidence = 0.9;
  ASSERT_TRUE(d.offer(e));
  EXPECT_DOUBLE_EQ(d.sent_friction(), 0.8);
  EXPECT_DOUBLE_EQ(d.sent_mass_kg(), 0.6);
  EXPECT_TRUE(d.sent_split());
}

// The observer learns only while the tool slides the box and the tracker sees it move.
TEST(PushObserver, SamplesOnlyWhileTouchingSlidingAndSeenMoving) {
  PushObserver o(PushObserverConfig{}, FrictionMassConfig{});
  const Eigen::Vector3d on_tool(-2.0, 0.0, 0.0);  // the box pushes back on the tool
  const Eigen::Vector3d v(0.05, 0.0, 0.0);
  int taken = 0;
  for (int i = 0; i < 1000; ++i) taken += o.update(on_tool, v, v, false, 0.0, 0.001);  // not touching
  for (int i = 0; i < 1000; ++i) taken += o.update(on_tool, v, v, true, -1.0, 0.001);  // tracker: never moved
  for (int i = 0; i < 1000; ++i) taken += o.update(on_tool, v, v, true, 1.0, 0.001);   // seen moving 1 s ago
  for (int i = 0; i < 1000; ++i)
    taken += o.update(on_tool, Eigen::Vector3d::Zero(), v, true, 0.0, 0.001);  // stuck
  EXPECT_EQ(taken, 0);
  for (int i = 0; i < 1000; ++i) taken += o.update(on_tool, v, v, true, 0.0, 0.001);
  // 1 s at 100 Hz, less the settling time after the gate opened (50 ms) and the filters' memory of the stick.
  EXPECT_GT(taken, 80);
  EXPECT_LE(taken, 100);
  EXPECT_NEAR(o.last_push_n(), 2.0, 0.05);
  EXPECT_NEAR(o.sliding_s(), taken * 0.01, 1e-6);
}

}  // namespace
}  // namespace mmt::controlled
