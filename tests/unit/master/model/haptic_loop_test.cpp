// HapticLoop: no allocation per tick, absolute deadlines on a fake clock, force continuity while a large
// correction lands under a pressing operator, delay-aware corrections, stale bodies, and the mapping checks.
#include "tests/unit/master/model/world_helpers.hpp"
#include "domains/master/model/haptic_loop.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <vector>

#include "common/error.hpp"
#include "tests/support/alloc_counter.hpp"
#include "tests/support/expect_error.hpp"

namespace mmt::master {
namespace {

constexpr Nanos kPeriod = 1'000'000;
constexpr Nanos kStart = 1'700'000'000'000'000'000;  // a plausible system-clock stamp

// Holds the device where the test puts it and records the forces it is sent.
class HeldDevice final : public HapticDevice {
 public:
  explicit HeldDevice(DeviceSpec spec = {}) : spec_(spec) {}
  const DeviceSpec& spec() const override { return spec_; }
  bool read(DeviceState& state) override {
    state.position = position;
    state.velocity.setZero();
    ++reads;
    if (on_read) on_read(reads);
    return fail_from_read == 0 || reads < fail_from_read;
  }
  bool write(const Eigen::Vector3d& force_n) override {
    last_force = force_n;
    return true;
  }
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_force = Eigen::Vector3d::Zero();
  int reads = 0;
  int fail_from_read = 0;  // 0: never; else read() fails from this read on (a device fault)
  std::function<void(int)> on_read;

 private:
  DeviceSpec spec_;
};

// Identity mapping: device metres are environment metres.
WorkspaceMapping identity() {
  WorkspaceMapping m;
  m.scale = 1.0;
  m.offset_m.setZero();
  return m;
}

using fixtures::at;

// A 20 × 10 × 6 cm box on the floor (top at z = 0.06) behind the mailbox, and a loop on it.
struct Rig {
  explicit Rig(ProxyConfig proxy_config = {}, PhysicsConfig physics_config = {})
      : world(physics_config), proxy(proxy_config) {
    mailbox.add_object(1, PhysicsWorld::prepare_box(1, Eigen::Vector3d(0.2, 0.1, 0.06), 0.3, 0.5, 0.0, box_pose));
  }
  void correct(const Pose& pose, Nanos capture_ns, const Eigen::Vector3d& v = Eigen::Vector3d::Zero()) {
    mailbox.target(0).store(PoseSample::from(pose, v, Eigen::Vector3d::Zero(), capture_ns, ++seq));
  }
  bool tick() {
    now += kPeriod;
    return loop.tick(now);
  }
  Pose box_pose = at(0.0, 0.0, 0.03);
  ModelMailbox mailbox;
  PhysicsWorld world;
  GodObjectProxy proxy;
  HeldDevice device;
  HapticLoop loop{world, proxy, device, mailbox, identity()};
  Nanos now = kStart;
  std::uint64_t seq = 0;
};

TEST(HapticLoop, TickDoesNotAllocateAfterWarmUp) {
  Rig rig(ProxyConfig{.static_friction = 0.3, .dynamic_friction = 0.2});
  const ProxyConfig& pc = rig.proxy.config();
  rig.device.position = Eigen::Vector3d(0.02, 0.0, 0.06 + pc.radius_m - 0.004);  // pressing into the top
  auto script = [&rig](int i) {
    // Corrections every 30 ticks, a slide along x: contact, friction, pushing and blending all run.
    if (i % 30 == 0) rig.correct(at(0.002 * std::sin(i * 0.01), 0.0, 0.03), rig.now - 50'000'000);
    rig.device.position.x() = 0.02 + 0.01 * std::sin(i * 0.003);
    rig.tick();
  };
  for (int i = 0; i < 500; ++i) script(i);
  {
    test::AllocationCounter allocations;
    for (int i = 500; i < 2500; ++i) script(i);
    EXPECT_EQ(allocations.count(), 0u);
  }
  EXPECT_GT(rig.loop.stats().contact_ticks, 1500u);
  EXPECT_GT(rig.loop.stats().corrections_applied, 60u);
}

// A compound body in contact: the proxy pushes the L bracket (its two arms as convex parts, as the master models
// it) along +x into a box 1 mm ahead of it, so each tick sweeps the compound's parts, the bracket is dynamic, and
// Bullet's compound-versus-box and compound-versus-floor contacts are solved; past the warm-up (contact made, both
// moving), no tick allocates.
// (Bullet sized its broadphase traversal stack, 2071 bytes, the first time the bracket had moved some centimetres,
// until PhysicsWorld's constructor sized it.)
TEST(HapticLoop, TickDoesNotAllocateWhileACompoundIsPushedIntoAnotherBody) {
  ProxyConfig pc{.static_friction = 0.3, .dynamic_friction = 0.2};
  PhysicsWorld world;
  GodObjectProxy proxy(pc);
  HeldDevice device;
  ModelMailbox mailbox;
  const Pose bracket_start = at(0.0, 0.0, 0.025);  // the parts' frame is their bounding box's centre, 50 mm tall
  mailbox.add_object(1, PhysicsWorld::prepare_compound(1, fixtures::bracket_parts(), 0.3, 0.5, 0.0, bracket_start));
  // The push's line: through the bracket's centre of mass (y = -14.8 mm, its long arm's side), so it goes straight.
  const double line_y = -0.0148;
  const Pose box_start = at(0.070 + 0.001 + 0.04, line_y, 0.025);  // 8 × 8 × 5 cm, 1 mm ahead of the bracket
  mailbox.add_object(2, PhysicsWorld::prepare_box(2, Eigen::Vector3d(0.08, 0.08, 0.05), 0.3, 0.5, 0.0, box_start));
  HapticLoop loop{world, proxy, device, mailbox, identity()};
  Nanos now = kStart;
  // The device starts just behind the bracket's back face (x = -0.07) at mid height and advances at 5 cm/s, a
  // centimetre inside: the spring pushes with about 5 N, enough to slide both (μ 0.5, 0.6 kg in all: 2.9 N).
  const double back = -0.070 - pc.radius_m;
  auto script = [&](int i) {
    device.position = Eigen::Vector3d(back + 0.010 + 0.05 * i * 1e-3, line_y, 0.025);
    now += kPeriod;
    ASSERT_TRUE(loop.tick(now));
  };
  for (int i = 0; i < 500; ++i) script(i);
  ASSERT_GT(world.body_pose(1).position.x(), bracket_start.position.x() + 0.005) << "the bracket was not pushed";
  const std::uint64_t contact_before = loop.stats().contact_ticks;
  {
    test::AllocationCounter allocations;
    for (int i = 500; i < 2500; ++i) script(i);
    EXPECT_EQ(allocations.count(), 0u);
  }
  EXPECT_EQ(loop.stats().contact_ticks - contact_before, 2000u) << "the proxy let go of the bracket";
  EXPECT_EQ(world.find(1), 0);
  EXPECT_GT(world.body_pose(world.find(2)).position.x(), box_start.position.x() + 0.05)
      << "the bracket did not push the box";
}

// A can lying on its side (issue 29, item 3): its spin about its axis is unobservable to the tracker, so the
// poses this test corrects it with have the right axis and position (the model's own, 50 ms late) but always the
// spin it started with, as a tracker reports what it cannot see. Pushed along +x at a third of its height, the can
// rolls on its own contacts: the corrections leave its spin to the model (HapticLoop, axial bodies), so its roll
// is the distance over the radius and no correction moves the touched point.
// (Compared with the model at the capture, a pose given the model's spin *now* added the model's own roll over the
// lookback: 2.84 rad for 1.84 rad of distance, until set_target left the turn about the unobserved axis out.)
TEST(HapticLoop, ACanOnItsSideRollsWhenPushedAndCorrectionsLeaveItsSpinAlone) {
  constexpr double kR = 0.033, kH = 0.115;
  std::vector<Eigen::Vector3d> hull;  // the 330 ml can as the master gets it: its hull, z along its axis
  for (int k = 0; k < 48; ++k)
    for (double z : {-0.5 * kH, 0.5 * kH}) hull.emplace_back(kR * std::cos(k * M_PI / 24), kR * std::sin(k * M_PI / 24), z);
  Pose lying = at(0.0, 0.0, kR);
  lying.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * M_PI, Eigen::Vector3d::UnitX()));  // axis along -y
  ProxyConfig pc{.static_friction = 0.3, .dynamic_friction = 0.2};
  PhysicsWorld world;
  GodObjectProxy proxy(pc);
  HeldDevice device;
  ModelMailbox mailbox;
  mailbox.add_object(1, PhysicsWorld::prepare_hull(1, hull, 0.35, 0.5, 0.0, lying), {0.066, 0.066, kH}, Symmetry::Axial);
  HapticLoop loop{world, proxy, device, mailbox, identity()};
  Nanos now = kStart;
  std::vector<Pose> history;  // the model, tick by tick: what a perfect tracker would see, 50 ticks later
  std::uint64_t seq = 0;
  double roll = 0.0;  // the turn about the can's axis, summed tick by tick (rolling along +x turns it about +y)
  const double back = -kR - pc.radius_m;
  for (int i = 0; i < 2500; ++i) {
    // 1 s pushing at 5 cm/s, 5 mm inside the can's back at 11 mm height, then the hand stays where it is.
    device.position = Eigen::Vector3d(back + 0.005 + 0.05 * std::min(i, 1000) * 1e-3, 0.0, 0.011);
    if (i > 0 && i % 33 == 0 && history.size() > 50) {
      Pose seen = history[history.size() - 50];
      seen.orientation = closest_symmetric(seen, lying, Symmetry::Axial).orientation;  // the axis, the first spin
      mailbox.target(0).store(PoseSample::from(seen, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                               now - 50 * kPeriod, ++seq));
    }
    now += kPeriod;
    const Pose before = world.body_count() > 0 ? world.body_pose(0) : lying;
    ASSERT_TRUE(loop.tick(now));
    history.push_back(world.body_pose(0));
    roll += so3_log(history.back().orientation * before.orientation.conjugate()).y();
  }
  const Pose end = world.body_pose(0);
  const double moved = end.position.x() - lying.position.x();
  EXPECT_GT(moved, 0.03) << "the can was not pushed";
  EXPECT_NEAR(roll, moved / kR, 0.15 * moved / kR) << "it slid instead of rolling, or its corrections unrolled it";
  EXPECT_LT(symmetric_rotation_angle(end, lying, Symmetry::Axial) * 180.0 / M_PI, 2.0) << "its axis turned";
  EXPECT_GT(loop.stats().corrections_applied, 60u);
  EXPECT_LT(loop.stats().max_correction_step_n, 0.01) << "corrections moved the touched point";
}

// A box-shaped mesh whose origin is 23, 8 and 15 mm from its centre (issue 40): the tracker reports the other of
// its two equivalent poses, half a turn about its vertical axis through its centre (its origin then 49 mm away).
// The master takes the equivalent closest to its body: the body neither turns nor moves (it turned half a turn
// toward the target, and its origin with it, before).
TEST(HapticLoop, TheOtherOfTwoEquivalentPosesOfAnOffCentreMeshNeverTurnsTheBody) {
  const Eigen::Vector3d centre(0.023, 0.008, 0.015), half(0.047, 0.0365, 0.0145);
  std::vector<Eigen::Vector3d> hull;
  for (int i = 0; i < 8; ++i)
    hull.push_back(centre + Eigen::Vector3d((i & 1 ? 1 : -1) * half.x(), (i & 2 ? 1 : -1) * half.y(),
                                            (i & 4 ? 1 : -1) * half.z()));
  const Pose start = at(0.0, 0.0, half.z() - centre.z());  // resting on the floor
  Pose frame;
  frame.position = centre;
  Pose turn;
  turn.orientation = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ());
  const Pose other = start * frame * turn * frame.inverse();
  ASSERT_GT(translation_distance(other, start), 0.04);
  PhysicsWorld world;
  GodObjectProxy proxy(ProxyConfig{});
  HeldDevice device;
  device.position = Eigen::Vector3d(0.0, 0.0, 0.3);  // far above: no contact
  ModelMailbox mailbox;
  mailbox.add_object(1, PhysicsWorld::prepare_hull(1, hull, 0.1, 0.5, 0.0, start), {0.094, 0.073, 0.029},
                     Symmetry::Box, {}, frame);
  HapticLoop loop{world, proxy, device, mailbox, identity()};
  Nanos now = kStart;
  std::uint64_t seq = 0;
  for (int i = 0; i < 1000; ++i) {
    if (i % 33 == 0)
      mailbox.target(0).store(PoseSample::from(other, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), now, ++seq));
    now += kPeriod;
    ASSERT_TRUE(loop.tick(now));
  }
  const Pose end = world.body_pose(0);
  EXPECT_GT(loop.stats().corrections_applied, 20u);
  EXPECT_LT(rotation_angle(end, start) * 180.0 / M_PI, 1.0) << "the body turned toward the other equivalent";
  EXPECT_LT(translation_distance(end, start), 0.001);
}

// A fake monotonic clock: sleeping jumps to the deadline, the device's read() stands for the tick's work.
class FakeClock final : public Clock {
 public:
  Nanos now_ns() override { return now; }
  void sleep_until_ns(Nanos deadline) override { now = std::max(now, deadline); }
  Nanos now = 5'000'000'000;
};

TEST(HapticLoop, RunKeepsAbsoluteDeadlinesAndCountsOverruns) {
  Rig rig;
  FakeClock clock;
  std::atomic<bool> stop{false};
  const Nanos start = clock.now;
  rig.device.position = Eigen::Vector3d(0.0, 0.0, 0.2);
  rig.device.on_read = [&](int reads) {
    clock.now += reads == 10 ? 2'500'000 : 200'000;  // tick 10 stalls for 2.5 periods
    if (reads == 40) stop = true;
  };
  rig.loop.run(clock, 0, 1000.0, 0, stop);
  EXPECT_EQ(rig.loop.stats().ticks, 40u);
  EXPECT_GE(rig.loop.loop_stats().overruns, 1u);
  EXPECT_EQ(rig.loop.realtime_status(), "disabled by configuration");
  // After catching up, every tick starts on the original 1 ms grid: the stall did not shift the schedule.
  std::vector<Nanos> stamps;
  while (auto t = rig.loop.telemetry().pop()) stamps.push_back(t->stamp_ns);
  ASSERT_EQ(stamps.size(), 40u);
  for (std::size_t i = 0; i < 9; ++i) EXPECT_EQ(stamps[i], start + static_cast<Nanos>(i) * kPeriod) << i;
  for (std::size_t i = 14; i < stamps.size(); ++i) EXPECT_EQ(stamps[i], start + static_cast<Nanos>(i) * kPeriod) << i;
  EXPECT_GE(rig.loop.stats().period_ns.max(), 2 * kPeriod);  // the gap is visible in the period statistics
}

// The continuity target: while pressing at 3 N, a correction moving the box by 20 mm (along x, or up
// into the device) or 10° changes the rendered force by at most max(0.1 N, 10 % |F|) per tick, never beyond
// the maximum force, and the correction still completes while the operator keeps pressing.
struct CorrectionCase {
  const char* name;
  Pose target;
  bool keeps_contact;  // false: the surface moves away from the held device and contact ends
};

class ForceContinuity : public ::testing::TestWithParam<CorrectionCase> {};

TEST_P(ForceContinuity, PressingAt3NCorrectionChangesForceSmoothly) {
  // Pushing off, so the box ends where the correction says (pushing has its own tests).
  Rig rig(ProxyConfig{.static_friction = 0.3, .dynamic_friction = 0.2}, PhysicsConfig{.pushable = false});
  const ProxyConfig& pc = rig.proxy.config();
  // 3 N of push-back: the device sits 3/k below the proxy resting on the top face.
  rig.device.position = Eigen::Vector3d(0.05, 0.0, 0.06 + pc.radius_m + pc.epsilon_m - 3.0 / pc.stiffness_n_per_m);
  rig.correct(rig.box_pose, rig.now);
  for (int i = 0; i < 200; ++i) rig.tick();
  ASSERT_NEAR(rig.device.last_force.norm(), 3.0, 0.01);

  rig.correct(GetParam().target, rig.now);
  Eigen::Vector3d previous = rig.device.last_force;
  double worst_excess = -1.0;
  for (int i = 0; i < 1500; ++i) {
    rig.tick();
    const Eigen::Vector3d f = rig.device.last_force;
    const double allowed = std::max(0.1, 0.1 * previous.norm());
    worst_excess = std::max(worst_excess, (f - previous).norm() - allowed);
    ASSERT_LE(f.norm(), pc.max_force_n + 1e-9) << "tick " << i;
    previous = f;
  }
  EXPECT_LT(worst_excess, 0.0) << GetParam().name;
  // Slowed, not suppressed: the model reached the tracked pose while still touched.
  const Pose model = rig.world.body_pose(0);
  EXPECT_LT((model.position - GetParam().target.position).norm(), 1e-3) << GetParam().name;
  EXPECT_LT(model.orientation.angularDistance(GetParam().target.orientation), 0.01) << GetParam().name;
  if (GetParam().keeps_contact) {
    EXPECT_EQ(rig.loop.stats().contact_ticks, 1700u);
  }
}

Pose tilted(double degrees) {
  Pose p = at(0.0, 0.0, 0.03);
  p.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(degrees * M_PI / 180.0, Eigen::Vector3d::UnitY()));
  return p;
}

INSTANTIATE_TEST_SUITE_P(Corrections, ForceContinuity,
                         ::testing::Values(CorrectionCase{"20 mm along x", at(0.02, 0.0, 0.03), true},
                                           CorrectionCase{"20 mm up into the device", at(0.0, 0.0, 0.05), true},
                                           CorrectionCase{"20 mm down, away from the device", at(0.0, 0.0, 0.01), false},
                                           CorrectionCase{"10 degrees about y, away", tilted(10.0), false},
                                           CorrectionCase{"10 degrees about y, into the device", tilted(-10.0), true}),
                         [](const auto& p) { return "case" + std::to_string(p.index); });

TEST(HapticLoop, CorrectionOutOfContactIsFastAndDelayAware) {
  Rig rig;
  rig.device.position = Eigen::Vector3d(0.0, 0.0, 0.3);  // far above: no contact
  // A pose captured 100 ms ago of a box moving at 0.1 m/s: the model carries it to the present and dead-reckons
  // on until max_extrapolation_s (0.2 s) after the capture, then holds: it ends 20 mm ahead of the pose.
  rig.correct(at(0.05, 0.0, 0.03), rig.now - 100'000'000, Eigen::Vector3d(0.1, 0.0, 0.0));
  rig.tick();
  EXPECT_GT(rig.world.body_pose(0).position.x(), 0.06 * 0.03);  // the first blend step aims at x = 0.06
  for (int i = 0; i < 200; ++i) rig.tick();  // 6.7 blend time constants
  EXPECT_NEAR(rig.world.body_pose(0).position.x(), 0.05 + 0.1 * 0.2, 1e-4);
}

// The tracker says "lost" (quality 0) on a box it last saw moving: the model holds the body where it is
// instead of dead-reckoning it away, and flags it stale once no good pose came for stale_after_s.
TEST(HapticLoop, LostPosesHoldTheBodyAndTurnItStale) {
  Rig rig;
  rig.device.position = Eigen::Vector3d(0.0, 0.0, 0.3);
  rig.correct(rig.box_pose, rig.now, Eigen::Vector3d(0.1, 0.0, 0.0));
  for (int i = 0; i < 10; ++i) rig.tick();
  const double x0 = rig.world.body_pose(0).position.x();
  for (int k = 0; k < 20; ++k) {  // 30 Hz "lost" poses for 0.67 s, each a guess drifting on at 0.1 m/s
    auto lost = PoseSample::from(at(0.1 + 0.01 * k, 0.0, 0.03), Eigen::Vector3d(0.1, 0.0, 0.0),
                                 Eigen::Vector3d::Zero(), rig.now, ++rig.seq);
    lost.quality = 0.0f;
    rig.mailbox.target(0).store(lost);
    for (int i = 0; i < 33; ++i) rig.tick();
  }
  EXPECT_LT(std::abs(rig.world.body_pose(0).position.x() - x0), 0.01);
  EXPECT_EQ(rig.loop.stale_objects(), 1);
  EXPECT_EQ(rig.loop.stats().low_quality_held, 20u);
}

TEST(HapticLoop, ABodyTheWorldRefusesIsCountedNotThrown) {
  Rig rig;  // holds object 1 already
  rig.mailbox.add_object(1, PhysicsWorld::prepare_box(1, Eigen::Vector3d(0.2, 0.1, 0.06), 0.3, 0.5, 0.0, rig.box_pose));
  EXPECT_NO_THROW(rig.tick());
  EXPECT_EQ(rig.loop.stats().bodies_refused, 1u);
  EXPECT_EQ(rig.world.body_count(), 1);
}

TEST(HapticLoop, BodyTurnsStaleWhenPosesStopAndRecovers) {
  Rig rig;
  rig.device.position = Eigen::Vector3d(0.0, 0.0, 0.3);
  rig.correct(rig.box_pose, rig.now);
  for (int i = 0; i < 400; ++i) rig.tick();
  EXPECT_EQ(rig.loop.stale_objects(), 0);
  for (int i = 0; i < 200; ++i) rig.tick();  // 600 ms without a pose (stale after 500 ms)
  EXPECT_EQ(rig.loop.stale_objects(), 1);
  EXPECT_TRUE(rig.loop.slot_stale(0));
  rig.correct(rig.box_pose, rig.now);
  rig.tick();
  EXPECT_EQ(rig.loop.stale_objects(), 0);
  EXPECT_EQ(rig.loop.stats().stale_events, 1u);
}

// A sensor stall while the operator presses on a moving box: the body goes stale and stops where bounded dead
// reckoning left it, and the force neither drops (release) nor jumps (kick), during the stall or when the poses
// come back with the box 5 mm further on.
TEST(HapticLoop, SensorStallKeepsASteadyForceAndRecoversSmoothly) {
  Rig rig(ProxyConfig{.static_friction = 0.3, .dynamic_friction = 0.2}, PhysicsConfig{.pushable = false});
  const ProxyConfig& pc = rig.proxy.config();
  rig.device.position = Eigen::Vector3d(0.0, 0.0, 0.06 + pc.radius_m + pc.epsilon_m - 2.0 / pc.stiffness_n_per_m);
  const Eigen::Vector3d v(0.02, 0.0, 0.0);  // 2 cm/s along x
  Pose pose = rig.box_pose;
  for (int i = 0; i < 1000; ++i) {  // 1 s of poses at 30 Hz
    if (i % 33 == 0) {
      pose.position = rig.box_pose.position + v * (i * 1e-3);
      rig.correct(pose, rig.now, v);
    }
    rig.tick();
  }
  const double pressing = rig.device.last_force.norm();
  ASSERT_GT(pressing, 1.5);
  const double x_at_stall = rig.world.body_pose(0).position.x();

  // Ticks, feeding `frame` (if any) at 30 Hz; returns the largest force step, lowers min_force to the least force.
  auto worst_step = [&](int ticks, double& min_force, const Pose* frame) {
    double worst = 0.0;
    for (int i = 0; i < ticks; ++i) {
      if (frame != nullptr && i % 33 == 0) rig.correct(*frame, rig.now);
      const Eigen::Vector3d before = rig.device.last_force;
      rig.tick();
      worst = std::max(worst, (rig.device.last_force - before).norm());
      min_force = std::min(min_force, rig.device.last_force.norm());
    }
    return worst;
  };
  double min_force = pressing;
  const double stall_step = worst_step(1500, min_force, nullptr);  // 1.5 s without a frame
  EXPECT_TRUE(rig.loop.slot_stale(0));
  EXPECT_GT(min_force, 0.8 * pressing) << "the force was released during the stall";
  EXPECT_LT(stall_step, 0.1) << "the force kicked during the stall";
  // Dead reckoning is bounded (max_extrapolation_s): the stale box does not run off with the last velocity.
  EXPECT_LT(rig.world.body_pose(0).position.x() - x_at_stall,
            v.x() * (PhysicsConfig{}.max_extrapolation_s + 0.05));

  pose.position.x() += 0.005;  // frames return: the box was further on, and now rests
  min_force = pressing;
  const double recovery_step = worst_step(1000, min_force, &pose);
  EXPECT_FALSE(rig.loop.slot_stale(0));
  EXPECT_GT(min_force, 0.8 * pressing) << "the force was released on recovery";
  EXPECT_LT(recovery_step, std::max(0.1, 0.1 * pressing)) << "the force kicked on recovery";
  // Still pressed: corrected up to the contact deadband (the tracker's noise under the hand is not rendered).
  EXPECT_NEAR(rig.world.body_pose(0).position.x(), pose.position.x(), PhysicsConfig{}.contact_deadband_m + 1e-4);
}

// A device fault (read fails) mid-contact: the device is sent zero force and run() returns by itself.
TEST(HapticLoop, DeviceFaultZeroesTheForceAndStopsTheLoop) {
  Rig rig;
  const ProxyConfig& pc = rig.proxy.config();
  rig.device.position = Eigen::Vector3d(0.0, 0.0, 0.06 + pc.radius_m - 0.004);  // pressing into the top
  rig.correct(rig.box_pose, rig.now);
  FakeClock clock;
  std::atomic<bool> stop{false};
  double force_before_fault = 0.0;
  rig.device.fail_from_read = 300;
  rig.device.on_read = [&](int reads) {
    clock.now += 200'000;
    if (reads == 299) force_before_fault = rig.device.last_force.norm();
    if (reads == 1000) stop = true;  // not reached: the fault stops the loop first
  };
  rig.loop.run(clock, rig.now - clock.now, 1000.0, 0, stop);  // the same time base as the correction
  EXPECT_GT(force_before_fault, 1.0);
  EXPECT_EQ(rig.device.reads, 300);
  EXPECT_EQ(rig.loop.stats().device_faults, 1u);
  EXPECT_TRUE(rig.loop.device_failed());
  EXPECT_EQ(rig.device.last_force, Eigen::Vector3d::Zero());
}

// A device that jumps 2 cm into the box in one tick (a proxy popping free does the same to the force): the felt
// force changes by at most kMaxForceStepN a tick, and gets to the rendered one in a few ticks.
TEST(HapticLoop, ForceStepsBecomeRampsOfAtMostHalfANewtonATick) {
  Rig rig(ProxyConfig{}, PhysicsConfig{.pushable = false});
  const ProxyConfig& pc = rig.proxy.config();
  const double surface = 0.06 + pc.radius_m + pc.epsilon_m;
  rig.device.position = Eigen::Vector3d(0.05, 0.0, surface + 0.01);
  for (int i = 0; i < 10; ++i) rig.tick();
  rig.device.position.z() = surface - 4.0 / pc.stiffness_n_per_m;  // 4 N of push-back at once
  Eigen::Vector3d previous = rig.device.last_force;
  int ticks = 0;
  for (; ticks < 50 && std::abs(rig.device.last_force.norm() - 4.0) > 1e-6; ++ticks) {
    rig.tick();
    EXPECT_LE((rig.device.last_force - previous).norm(), HapticLoop::kMaxForceStepN + 1e-9) << ticks;
    previous = rig.device.last_force;
  }
  EXPECT_EQ(ticks, 8) << "4 N in 0.5 N steps";
  EXPECT_LE(rig.loop.stats().max_force_step_n, HapticLoop::kMaxForceStepN + 1e-9);
}

// Pushing in the model turns off while the operator presses on a body (the slave left mid-push): the force ramps
// out over kReleaseTicks and stays out while the contact lasts; once the operator has let go, a new contact is
// rendered in full again.
TEST(HapticLoop, PushingTurnedOffMidContactRampsTheForceOutUntilTheOperatorLetsGo) {
  Rig rig(ProxyConfig{}, PhysicsConfig{.pushable = false});
  const ProxyConfig& pc = rig.proxy.config();
  const double surface = 0.06 + pc.radius_m + pc.epsilon_m;
  rig.loop.request_pushable(true);
  rig.device.position = Eigen::Vector3d(0.05, 0.0, surface - 3.0 / pc.stiffness_n_per_m);
  for (int i = 0; i < 200; ++i) rig.tick();
  ASSERT_NEAR(rig.device.last_force.norm(), 3.0, 0.05);
  rig.loop.request_pushable(false);
  double previous = rig.device.last_force.norm();
  for (int i = 0; i < HapticLoop::kReleaseTicks; ++i) {
    rig.tick();
    EXPECT_LE(rig.device.last_force.norm(), previous + 1e-9) << "tick " << i << ": the force must only go down";
    EXPECT_LE(previous - rig.device.last_force.norm(), 3.0 / HapticLoop::kReleaseTicks + 0.01) << "a ramp, not a step";
    previous = rig.device.last_force.norm();
  }
  EXPECT_LT(rig.device.last_force.norm(), 1e-6);
  for (int i = 0; i < 300; ++i) rig.tick();  // still pressing: still nothing
  EXPECT_LT(rig.device.last_force.norm(), 1e-6);
  rig.device.position.z() = surface + 0.01;  // lets go
  for (int i = 0; i < 5; ++i) rig.tick();
  rig.device.position.z() = surface - 2.0 / pc.stiffness_n_per_m;  // a new touch
  for (int i = 0; i < 50; ++i) rig.tick();
  EXPECT_NEAR(rig.device.last_force.norm(), 2.0, 0.05);
}

TEST(HapticLoop, ValidateChecksFeltStiffnessAndForceAgainstTheDevice) {
  ProxyConfig proxy;
  WorkspaceMapping m;
  DeviceSpec falcon;  // 3000 N/m, 8 N
  proxy.stiffness_n_per_m = 500.0;
  m.scale = 3.0;
  EXPECT_NO_THROW(validate(m, proxy, falcon));
  m.scale = 7.0;  // felt 3500 N/m: the message names the option and the most that fits (3000 / 7 = 428.6)
  test::expect_config_error([&] { validate(m, proxy, falcon); },
                            "--stiffness 500 N/m at --workspace-scale 7 is felt as 3500 N/m");
  test::expect_config_error([&] { validate(m, proxy, falcon); }, "maximum of 3000 N/m; give --stiffness 428 or less");
  m.scale = 3.0;
  proxy.max_force_n = 9.0;
  test::expect_config_error([&] { validate(m, proxy, falcon); }, "maximum of 8 N; give --max-force 8 or less");
  DeviceSpec input_only;
  input_only.force_output = false;
  input_only.max_force_n = 0.0;
  EXPECT_NO_THROW(validate(m, proxy, input_only));  // renders nothing: no stiffness limit
  m.rotation = Eigen::Quaterniond(2.0, 0.0, 0.0, 0.0);
  EXPECT_THROW(validate(m, proxy, input_only), ConfigError);
}

TEST(HapticLoop, MappingRoundTripsAndRotatesForcesBack) {
  WorkspaceMapping m;
  m.scale = 2.5;
  m.offset_m = Eigen::Vector3d(0.1, -0.2, 0.05);
  m.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  const Eigen::Vector3d d(0.01, -0.02, 0.03);
  EXPECT_LT((m.to_device(m.to_environment(d)) - d).norm(), 1e-12);
  const Eigen::Vector3d f(1.0, 2.0, -3.0);
  // The force is only rotated (never scaled): its magnitude is what the model computed.
  EXPECT_NEAR(m.force_to_device(f).norm(), f.norm(), 1e-12);
  EXPECT_LT((m.rotation * m.force_to_device(f) - f).norm(), 1e-12);
}

}  // namespace
}  // namespace mmt::master
