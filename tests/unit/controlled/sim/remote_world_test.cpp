#include "domains/controlled/sim/remote_world.hpp"

#include <gtest/gtest.h>

#include "domains/controlled/sensing/convex_parts.hpp"
#include "domains/controlled/sensing/mesh.hpp"
#include "domains/controlled/slave/impedance.hpp"
#include "domains/controlled/slave/slave_control.hpp"
#include "tests/support/alloc_counter.hpp"
#include "tests/support/wire_samples.hpp"

namespace mmt::controlled {
namespace {

constexpr double kG = 9.81;

RemoteObject box_at_origin(double mass = 0.3, double friction = 0.5) {
  RemoteObject b;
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
  const double x0 = w.object_pose(0).position.x();
  for (int i = 0; i < 1000; ++i) w.step(Eigen::Vector3d(force_n, 0.0, 0.0));
  return {w.object_pose(0).position.x() - x0, w.tool().contact_force, w.tool().contact_id};
}

TEST(RemoteWorld, ABoxRestsOnTheFloorUntouched) {
  RemoteWorld w(RemoteWorldConfig{}, {box_at_origin()});
  for (int i = 0; i < 2000; ++i) w.step(Eigen::Vector3d::Zero());
  EXPECT_NEAR(w.object_pose(0).position.x(), 0.0, 1e-4);
  EXPECT_NEAR(w.object_pose(0).position.z(), 0.03, 1e-3);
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
      w.step(ctrl.update(cmd + Eigen::Vector3d(0.003, 0, 0), w.tool().position, w.tool().velocity, 0.001, w.tool().contact_force));
      if (i >= 1000) {
        sum += -w.tool().contact_force.x();
        ++n;
      }
    }
    EXPECT_NEAR(sum / n, 0.5 * 0.3 * kG, 0.15 * 0.5 * 0.3 * kG) << "push " << push;
    const Eigen::Vector3d back = w.tool().position - Eigen::Vector3d(0.01, 0, 0);  // release, rest 0.5 s
    for (int i = 0; i < 500; ++i) w.step(ctrl.update(back, w.tool().position, w.tool().velocity, 0.001, w.tool().contact_force));
  }
}

TEST(RemoteWorld, SnapshotCopiesTheBoxesAndTheTool) {
  RemoteWorld w(RemoteWorldConfig{}, {box_at_origin()});
  w.step(Eigen::Vector3d::Zero());
  const WorldSnapshot s = w.snapshot();
  ASSERT_EQ(s.objects, 1);
  EXPECT_NEAR(s.object(0).position.z(), 0.03, 1e-3);
  EXPECT_NEAR((s.tool_position() - w.tool().position).norm(), 0.0, 1e-12);
}

// The slave's controller drives the tool along `dir` (unit) at 5 cm/s for `distance_m` (its reference 3 mm ahead
// of the command, as a pushing hand is), then holds 0.5 s. Returns the largest contact force met before the
// tool had gone `free_m`.
double push_along(RemoteWorld& w, const Eigen::Vector3d& dir, double distance_m, double free_m = 0.0) {
  ImpedanceController ctrl(ImpedanceConfig{});
  ctrl.reset(w.tool().position);
  Eigen::Vector3d cmd = w.tool().position;
  const int steps = static_cast<int>(distance_m / (0.05 * 0.001));
  double early_n = 0.0;
  for (int i = 0; i < steps; ++i) {
    cmd += dir * (0.05 * 0.001);
    w.step(ctrl.update(cmd + 0.003 * dir, w.tool().position, w.tool().velocity, 0.001, w.tool().contact_force));
    if (i * 0.05 * 0.001 < free_m) early_n = std::max(early_n, w.tool().contact_force.norm());
  }
  for (int i = 0; i < 500; ++i) w.step(ctrl.update(cmd, w.tool().position, w.tool().velocity, 0.001, w.tool().contact_force));
  return early_n;
}
void push_along_x(RemoteWorld& w, double distance_m) { push_along(w, Eigen::Vector3d::UnitX(), distance_m); }

double yaw_deg(const Pose& p) { return so3_log(p.orientation).z() * 180.0 / M_PI; }

// The tool's compliant contact acts at the contact point: a push 3 cm beside the face's middle turns the box
// (clockwise seen from above: the torque of +x force at +y), one through the middle does not.
// (Bullet's own pyramid friction held this box straight: 0.3°; bullet::ConeFrictionSolver turns it, 11°.)
TEST(RemoteWorld, AnOffCentrePushYawsTheBoxAndACentredOneDoesNot) {
  for (const double offset : {0.0, 0.03}) {
    RemoteWorldConfig c;
    c.tool_start_m = {-0.105 - c.tool_radius_m - 0.01, offset, 0.03};
    RemoteWorld w(c, {box_at_origin()});
    push_along_x(w, 0.12);
    const Pose end = w.object_pose(0);
    EXPECT_GT(end.position.x(), 0.05) << "offset " << offset;
    if (offset == 0.0)
      EXPECT_LT(std::abs(yaw_deg(end)), 1.0);
    else
      EXPECT_LT(yaw_deg(end), -5.0);
  }
}

// The slave's tool with its wrist sensor fed back (ImpedanceConfig::apparent_mass_kg) against Bullet's compliant
// contact: resting on a box that friction holds (μ 3), the command goes 4 mm in at 5 cm/s. Returns how long after
// the command stopped the sensed force first came within 5 % of its final value, the final force, and its
// scatter over the last 0.5 s.
struct Press {
  double settle_s = -1.0, final_n = 0.0, scatter_n = 0.0, spring_n = 0.0;
};
Press press_held_box(double apparent_mass_kg) {
  RemoteWorldConfig c;
  c.tool_start_m = {-0.105 - c.tool_radius_m, 0.0, 0.03};
  RemoteWorld w(c, {box_at_origin(0.3, 3.0)});
  ImpedanceConfig ic;
  ic.apparent_mass_kg = apparent_mass_kg;
  ic.command_filter_hz = 0.0;
  ImpedanceController ctrl(ic);
  ctrl.reset(w.tool().position);
  const Eigen::Vector3d start = w.tool().position;
  std::vector<double> force;
  for (int i = 0; i < 1500; ++i) {
    const Eigen::Vector3d cmd = start + Eigen::Vector3d(std::min(0.004, 0.05 * 0.001 * i), 0, 0);
    w.step(ctrl.update(cmd, w.tool().position, w.tool().velocity, 0.001, w.tool().contact_force));
    force.push_back(-w.tool().contact_force.x());
  }
  Press p;
  p.final_n = force.back();
  p.spring_n = ic.stiffness_n_per_m * (start.x() + 0.004 - w.tool().position.x());
  for (std::size_t i = 80; i < force.size() && p.settle_s < 0.0; ++i)
    if (std::abs(force[i] - p.final_n) <= 0.05 * p.final_n) p.settle_s = (static_cast<double>(i) - 80) * 0.001;
  double mean = 0.0, sq = 0.0;
  for (std::size_t i = 1000; i < force.size(); ++i) mean += force[i] / 500.0;
  for (std::size_t i = 1000; i < force.size(); ++i) sq += (force[i] - mean) * (force[i] - mean) / 500.0;
  p.scatter_n = std::sqrt(sq);
  return p;
}

// With its force fed back the 0.5 kg tool presses as a 0.1 kg one would: the same spring force at
// rest (what the operator feels from the massless proxy), settled several times sooner, and steady (the loop
// through the sensor's 200 Hz bandwidth is stable against the contact).
TEST(RemoteWorld, AToolWithItsForceFedBackPressesAsItsApparentMass) {
  const Press heavy = press_held_box(0.0), light = press_held_box(0.1);
  EXPECT_NEAR(heavy.final_n, heavy.spring_n, 0.01);
  EXPECT_NEAR(light.final_n, light.spring_n, 0.01);
  EXPECT_NEAR(light.final_n, heavy.final_n, 0.02);
  ASSERT_GE(heavy.settle_s, 0.0);
  ASSERT_GE(light.settle_s, 0.0);
  EXPECT_LT(light.settle_s, 0.5 * heavy.settle_s) << heavy.settle_s << " s against " << light.settle_s << " s";
  EXPECT_LT(light.scatter_n, 0.001);
}

// Pushed into a second box resting 3 cm ahead, the first box drives it on its own contact: both move, the second
// less (it started later), and they end apart by no less than touching.
TEST(RemoteWorld, TheFirstBoxPushedIntoTheSecondMovesIt) {
  RemoteWorldConfig c;
  c.tool_start_m = {-0.105 - c.tool_radius_m - 0.01, 0.0, 0.03};
  RemoteObject second = box_at_origin();
  second.id = 2;
  second.size_m = {0.12, 0.08, 0.05};
  second.pose.position = {0.105 + 0.03 + 0.06, 0.0, 0.025};
  RemoteWorld w(c, {box_at_origin(), second});
  push_along_x(w, 0.12);
  const double first_dx = w.object_pose(0).position.x();
  const double second_dx = w.object_pose(1).position.x() - second.pose.position.x();
  EXPECT_GT(first_dx, 0.07);
  EXPECT_GT(second_dx, 0.04);
  EXPECT_LT(second_dx, first_dx);
  EXPECT_GT(w.object_pose(1).position.x() - w.object_pose(0).position.x(), 0.105 + 0.06 - 0.002);
  EXPECT_EQ(w.object_count(), 2);
  EXPECT_EQ(w.object_id(1), 2u);
}

// A mesh object as the master models it: its hull (the can, standing: it slides) or its convex parts (the L
// bracket). Each rests where it was put, then moves when pushed.
RemoteObject mesh_object(const TriangleMesh& mesh) {
  RemoteObject o;
  o.size_m = mesh.bounds().sizes();
  o.parts = convex_parts(mesh, 1024, 16).parts;
  o.pose.position = {0.0, 0.0, -mesh.bounds().min().z()};
  return o;
}

TEST(RemoteWorld, AStandingCanRestsAndSlidesWhenPushed) {
  const RemoteObject can = mesh_object(can_mesh());
  ASSERT_EQ(can.parts.size(), 1u);  // one hull
  RemoteWorldConfig c;
  c.tool_start_m = {-0.033 - c.tool_radius_m - 0.01, 0.0, 0.03};
  RemoteWorld w(c, {can});
  for (int i = 0; i < 500; ++i) w.step(Eigen::Vector3d::Zero());
  EXPECT_LT((w.object_pose(0).position - can.pose.position).norm(), 5e-4);
  push_along_x(w, 0.10);
  EXPECT_GT(w.object_pose(0).position.x(), 0.05);
  EXPECT_LT(std::abs(w.object_pose(0).position.y()), 0.01);
}

// The L's inner corner is where the bracket is, not where its hull would bridge it: the tool starts inside the
// hull but outside the bracket, meets nothing until the short arm's inner wall (x = −35 mm), then pushes it.
TEST(RemoteWorld, TheBracketIsPushedAtItsInnerCornerNotAtItsHull) {
  const RemoteObject bracket = mesh_object(bracket_mesh());
  ASSERT_GE(bracket.parts.size(), 2u);
  RemoteWorldConfig c;
  c.tool_start_m = {0.0, 0.0, 0.0};  // inside the L (x > −35 mm, y > −10 mm), in the hull; the wall 35 mm away
  c.tool_start_m.z() = 0.02;
  RemoteWorld w(c, {bracket});
  for (int i = 0; i < 500; ++i) w.step(Eigen::Vector3d::Zero());
  EXPECT_LT((w.object_pose(0).position - bracket.pose.position).norm(), 5e-4);
  EXPECT_EQ(w.tool().contact_id, -1);
  const double early_n = push_along(w, -Eigen::Vector3d::UnitX(), 0.10, 0.025);
  EXPECT_LT(early_n, 0.01);  // nothing met inside the L
  EXPECT_LT(w.object_pose(0).position.x(), -0.03);
}
// The slave's 1 kHz tick over the simulated plant it runs on (the remote world with a box, a can's hull and the
// bracket's convex parts), commands pushing the box along +x: after a warm-up neither the control nor the world's
// step allocates, while the tool pushes and every object rests on the floor.
TEST(RemoteWorld, TheSlavesTickOverItDoesNotAllocateWithABoxAHullAndACompound) {
  RemoteWorldConfig c;
  c.tool_start_m = {-0.105 - c.tool_radius_m - 0.01, 0.0, 0.03};
  RemoteObject can = mesh_object(can_mesh());
  can.id = 2;
  can.pose.position += Eigen::Vector3d(0.0, 0.2, 0.0);
  RemoteObject bracket = mesh_object(bracket_mesh());
  bracket.id = 3;
  bracket.pose.position += Eigen::Vector3d(0.0, -0.2, 0.0);
  RemoteWorld world(c, {box_at_origin(), can, bracket});
  SlaveConfig config;
  config.estimation = false;
  SlaveChannels channels;
  SlaveControl control(config, world, channels);
  constexpr Nanos kT0 = 1'800'000'000'000'000'000, kMs = 1'000'000;
  const WriterId writer{1, 15, 1};
  Nanos now = kT0;
  std::uint64_t seq = 0;
  const auto tick = [&](double x) {
    mmt::msg::OperatorState s = mmt::test::valid_operator(++seq, kT0);
    s.device_position(mmt::test::vec(x, 0.0, 0.03));
    ASSERT_TRUE(channels.commands.push({s, writer}));
    control.tick(now);
    now += kMs;
    while (channels.states.pop()) {
    }
  };
  double x = c.tool_start_m.x();
  for (int i = 0; i < 1000; ++i) tick(x);  // warm-up: the gate settles, the tool rests against the face
  mmt::test::AllocationCounter allocations;
  for (int i = 0; i < 3000; ++i) tick(x += 0.00003);  // 3 cm/s for 3 s: the box slides 9 cm
  EXPECT_EQ(allocations.count(), 0u);
  EXPECT_GT(world.object_pose(0).position.x(), 0.03) << "the box was not pushed";
}

}  // namespace
}  // namespace mmt::controlled
