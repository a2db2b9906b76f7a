#include "domains/controlled/slave/impedance.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "common/error.hpp"

namespace mmt::controlled {
namespace {

// Against a wall (the tool cannot move), the controller settles on K·(x_cmd − x): the force the operator feels
// from a proxy resting on the same wall with the same stiffness.
TEST(Impedance, RestingOnASurfacePushesWithTheMastersSpringForce) {
  ImpedanceController c(ImpedanceConfig{.stiffness_n_per_m = 500.0, .apparent_mass_kg = 0.0});
  c.reset(Eigen::Vector3d::Zero());
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (int i = 0; i < 2000; ++i)
    f = c.update(Eigen::Vector3d(0.004, 0, 0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.001);
  EXPECT_NEAR(f.x(), 500.0 * 0.004, 1e-9);
  EXPECT_FALSE(c.saturated());
}

TEST(Impedance, SaturatesAtTheForceLimit) {
  ImpedanceController c(ImpedanceConfig{.max_force_n = 3.0});
  c.reset(Eigen::Vector3d::Zero());
  Eigen::Vector3d f;
  for (int i = 0; i < 2000; ++i) f = c.update(Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.001);
  EXPECT_NEAR(f.norm(), 3.0, 1e-9);
  EXPECT_TRUE(c.saturated());
}

// A command that jumps 30 cm moves the reference at the speed limit only.
TEST(Impedance, TheReferenceFollowsAJumpAtTheSpeedLimit) {
  ImpedanceController c(ImpedanceConfig{.max_speed_m_s = 0.5});
  c.reset(Eigen::Vector3d::Zero());
  for (int i = 0; i < 100; ++i) c.update(Eigen::Vector3d(0.3, 0, 0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.001);
  EXPECT_NEAR(c.reference().x(), 0.05, 1e-9);  // 0.1 s at 0.5 m/s
}

// A free tool of the configured mass follows a step and settles on it (critical damping by default). The
// reference ramps at the speed limit and stops at once, which a critically damped tool follows with a lag of
// about v·2/ω (2.2 mm here) that it carries past the end: the overshoot stays below that lag.
TEST(Impedance, AFreeToolSettlesOnTheCommand) {
  ImpedanceController c(ImpedanceConfig{.stiffness_n_per_m = 500.0, .tool_mass_kg = 0.5, .apparent_mass_kg = 0.0});
  c.reset(Eigen::Vector3d::Zero());
  Eigen::Vector3d x = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
  double overshoot = 0.0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d f = c.update(Eigen::Vector3d(0.02, 0, 0), x, v, 0.001);
    v += f / 0.5 * 0.001;
    x += v * 0.001;
    overshoot = std::max(overshoot, x.x() - 0.02);
  }
  EXPECT_NEAR(x.x(), 0.02, 1e-4);
  const double lag = 0.5 * 2.0 / std::sqrt(500.0 / 0.5);
  EXPECT_LT(overshoot, 1.2 * lag);
}

TEST(Impedance, AnApparentMassAboveTheToolsIsRefused) {
  EXPECT_THROW(ImpedanceController(ImpedanceConfig{.tool_mass_kg = 0.5, .apparent_mass_kg = 0.6}), ConfigError);
}

}  // namespace
}  // namespace mmt::controlled
