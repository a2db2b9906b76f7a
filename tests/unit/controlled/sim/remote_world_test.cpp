#include "domains/controlled/sim/remote_world.hpp"

#include <gtest/gtest.h>

#include "domains/controlled/slave/impedance.hpp"

namespace mmt::controlled {
namespace {

constexpr double kG = 9.81;

RemoteBox box_at_origin(double mass = 0.3, double friction = 0.5) {
  RemoteBox b;
  b.size_m = {0.21, 0.09, 0.06};
  b.mass_kg = mass;
  b.friction = friction;
  b.pose.position = {0.0, 0.0, 0.03};
  return b;
}

// The tool rests against the middle of the box's −x face and pushes along +x with a constant actuation force
// for 1 s; returns how far the box moved and the contact force the tool measured at the end.
struct PushResult {
  double moved_m;
  Eigen::Vector3d contact_n;
  int contact_id;
};
PushResult push_with(double force_n, double mass = 0.3, double friction = 0.5) {
  RemoteWorldConfig c;
  c.tool_start_m = {-0.105 - c.tool_radius_m - 0.0005, 0.0, 0.03};
  RemoteWorld w(c, {box_at_origin(mass, friction)});
  for (int i = 0; i < 200; ++i) w.step(Eigen::Vector3d::Zero());  // settle
  const double x0 = w.box_pose(0).position.x();
  for (int i = 0; i < 1000; ++i) w.step(Eigen::Vector3d(force_n, 0.0, 0.0));
  return {w.box_pose(0).position.x() - x0, w.tool().contact_force, w.tool().contact_id};
}

TEST(RemoteWorld, ABoxRestsOnTheFloorUntouched) {
  RemoteWorld w(RemoteWorldConfig{}, {box_at_origin()});
  for (int i = 0; i < 2000; ++i) w.step(Eigen::Vector3d::Zero());
  EXPECT_NEAR(w.box_pose(0).position.x(), 0.0, 1e-4);
  EXPECT_NEAR(w.box_pose(0).position.z(), 0.03, 1e-3);
  EXPECT_EQ(w.tool().contact_id, -1);
}

// Coulomb friction of the world's own coefficient: below μ·m·g the box sticks and the tool measures the push
// back; above it the box slides.
TEST(RemoteWorld, BoxSticksBelowAndSlidesAboveCoulombFriction) {
  const double mu_mg = 0.5 * 0.3 * kG;
  const PushResult below = push_with(0.8 * mu_mg);
  EXPECT_LT(std::abs(below.moved_m), 0.002);
  EXPECT_EQ(below.contact_id, 1);
  EXPECT_NEAR(below.contact_n.x(), -0.8 * mu_mg, 0.1 * mu_mg);  // the environment pushes the tool back
  const PushResult above = push_with(1.3 * mu_mg);
  EXPECT_GT(above.moved_m, 0.05);
}

// A heavier box or a rougher floor (the mismatch experiments) needs proportionally more force.
TEST(RemoteWorld, FrictionAndMassScaleTheBreakawayForce) {
  const double mu_mg = 0.5 * 0.3 * kG;
  EXPECT_LT(std::abs(push_with(1.3 * mu_mg, 0.6).moved_m), 0.002);       // twice the mass
  EXPECT_LT(std::abs(push_with(1.3 * mu_mg, 0.3, 0.8).moved_m), 0.002);  // μ 0.8
}

// Pushed at a steady 5 cm/s by the slave's controller, the box slides against kinetic friction: the tool meets
// μ·m·g (what the master's model renders for a matched world), twice in a row (the second push starts from
// wherever the first left the box).
TEST(RemoteWorld, ASteadyPushMeetsCoulombFriction) {
  RemoteWorldConfig c;
  c.tool_start_m = {-0.105 - c.tool_radius_m - 0.01, 0.0, 0.03};
  RemoteWorld w(c, {box_at_origin()});
  ImpedanceController ctrl(ImpedanceConfig{});
  ctrl.reset(c.tool_start_m);
  for (int push = 0; push < 2; ++push) {
    Eigen::Vector3d cmd = w.tool().position;
    double sum = 0.0;
    int n = 0;
    for (int i = 0; i < 2000; ++i) {  // 10 cm at 5 cm/s
      cmd.x() += 0.05 * 0.001;
      w.step(ctrl.update(cmd + Eigen::Vector3d(0.003, 0, 0), w.tool().position, w.tool().velocity, 0.001));
      if (i >= 1000) {
        sum += -w.tool().contact_force.x();
        ++n;
      }
    }
    EXPECT_NEAR(sum / n, 0.5 * 0.3 * kG, 0.15 * 0.5 * 0.3 * kG) << "push " << push;
    const Eigen::Vector3d back = w.tool().position - Eigen::Vector3d(0.01, 0, 0);  // release, rest 0.5 s
    for (int i = 0; i < 500; ++i) w.step(ctrl.update(back, w.tool().position, w.tool().velocity, 0.001));
  }
}

TEST(RemoteWorld, SnapshotCopiesTheBoxesAndTheTool) {
  RemoteWorld w(RemoteWorldConfig{}, {box_at_origin()});
  w.step(Eigen::Vector3d::Zero());
  const WorldSnapshot s = w.snapshot();
  ASSERT_EQ(s.boxes, 1);
  EXPECT_NEAR(s.box(0).position.z(), 0.03, 1e-3);
  EXPECT_NEAR((s.tool_position() - w.tool().position).norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace mmt::controlled
