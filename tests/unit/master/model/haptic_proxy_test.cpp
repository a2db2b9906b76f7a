// GodObjectProxy against a PhysicsWorld: resting, sliding and releasing on the floor, edges and corners, bodies
// moved into the proxy, saturation, damping, and no allocation on the haptic path.
#include "tests/unit/master/model/world_helpers.hpp"
#include "domains/master/model/haptic_proxy.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <random>

#include "common/error.hpp"
#include "tests/support/alloc_counter.hpp"

namespace mmt::master {
namespace {

const ProxyConfig kCfg{};
const double kR = kCfg.radius_m;
const double kK = kCfg.stiffness_n_per_m;
const double kEps = kCfg.epsilon_m;

using fixtures::add_box;
using fixtures::at;

// Moves the device in a straight line in `n` equal ticks; returns the last output.
ProxyOutput move(GodObjectProxy& proxy, const PhysicsWorld& world, const Eigen::Vector3d& from,
                 const Eigen::Vector3d& to, int n) {
  ProxyOutput out;
  for (int i = 1; i <= n; ++i) out = proxy.update(world, from + (to - from) * (double(i) / n));
  return out;
}

void expect_force_is_spring(const ProxyOutput& out) {
  const Eigen::Vector3d spring = kK * (out.proxy_position - out.device_position);
  EXPECT_LT((out.force - spring).norm(), 1e-9) << out.force.transpose() << " vs " << spring.transpose();
}

TEST(HapticProxy, ProxyStaysOnFloorWhenDevicePenetrates) {
  PhysicsWorld world;
  GodObjectProxy proxy;
  const double depth = 0.002;
  // 20 µm per tick: slow enough that Bullet's 1 mm sweep tolerance would stop a naive proxy early.
  const ProxyOutput out =
      move(proxy, world, Eigen::Vector3d(0.01, 0.02, 0.02), Eigen::Vector3d(0.01, 0.02, kR - depth), 1000);
  EXPECT_TRUE(out.in_contact);
  EXPECT_EQ(out.constraints, 1);
  EXPECT_EQ(out.contact_id, kFloorContact);
  EXPECT_NEAR(out.proxy_position.z(), kR + kEps, 1e-6);
  EXPECT_NEAR(out.proxy_position.x(), 0.01, 1e-6);
  EXPECT_NEAR(out.proxy_position.y(), 0.02, 1e-6);
  expect_force_is_spring(out);
  EXPECT_NEAR(out.force.z(), kK * (depth + kEps), kK * 1e-6);  // k·depth, with depth measured from the ε skin
  EXPECT_LT(out.force.head<2>().norm(), 1e-3);
  EXPECT_GT(out.contact_normal.z(), 1.0 - 1e-6);
  EXPECT_NEAR(out.contact_point.z(), 0.0, 1e-6);
}

TEST(HapticProxy, ContactStartsAtTheSurfaceNotEarly) {
  PhysicsWorld world;
  GodObjectProxy proxy;
  // Descend at 10 µm per tick and note where the first force appears.
  double first_contact_z = -1.0;
  for (int i = 0; i <= 3000; ++i) {
    const double z = 0.02 - 1e-5 * i;
    const ProxyOutput out = proxy.update(world, Eigen::Vector3d(0.0, 0.0, z));
    if (out.in_contact && first_contact_z < 0.0) first_contact_z = z;
    if (z > kR + kEps + 1e-5) {
      ASSERT_EQ(out.force.norm(), 0.0) << "force above the surface at z = " << z;
    }
  }
  EXPECT_NEAR(first_contact_z, kR + kEps, 2e-5);
}

TEST(HapticProxy, StartsInsideGeometryPushedOut) {
  PhysicsWorld world;
  GodObjectProxy proxy;
  const ProxyOutput out = proxy.update(world, Eigen::Vector3d(0.0, 0.0, kR - 0.003));
  EXPECT_NEAR(out.proxy_position.z(), kR + kEps, 1e-6);
  EXPECT_GT(out.push_out_m, 0.0);
  EXPECT_TRUE(out.in_contact);
  EXPECT_NEAR(out.force.z(), kK * (0.003 + kEps), kK * 1e-6);
}

TEST(HapticProxy, ForceSaturatesAtMaxForce) {
  PhysicsWorld world;
  GodObjectProxy proxy;
  move(proxy, world, Eigen::Vector3d(0, 0, 0.02), Eigen::Vector3d(0, 0, kR), 100);
  const ProxyOutput out = move(proxy, world, Eigen::Vector3d(0, 0, kR), Eigen::Vector3d(0, 0, kR - 0.03), 300);
  ASSERT_GT(kK * 0.03, kCfg.max_force_n);
  EXPECT_TRUE(out.saturated);
  EXPECT_NEAR(out.force.norm(), kCfg.max_force_n, 1e-9);
  EXPECT_GT(out.force.normalized().z(), 1.0 - 1e-6);
  EXPECT_GT(proxy.saturation_count(), 0u);
  const ProxyOutput light =
      move(proxy, world, Eigen::Vector3d(0, 0, kR - 0.03), Eigen::Vector3d(0, 0, kR - 0.001), 100);
  EXPECT_FALSE(light.saturated);
  EXPECT_NEAR(light.force.z(), kK * (0.001 + kEps), kK * 1e-6);
}

TEST(HapticProxy, ReleasesWhenDeviceLeavesSurface) {
  PhysicsWorld world;
  GodObjectProxy proxy;
  move(proxy, world, Eigen::Vector3d(0, 0, 0.02), Eigen::Vector3d(0, 0, kR - 0.002), 200);
  const ProxyOutput up = move(proxy, world, Eigen::Vector3d(0, 0, kR - 0.002), Eigen::Vector3d(0.003, 0, 0.02), 200);
  EXPECT_FALSE(up.in_contact);
  EXPECT_EQ(up.constraints, 0);
  EXPECT_EQ(up.contact_id, kNoContact);
  EXPECT_EQ(up.force, Eigen::Vector3d::Zero());
  EXPECT_EQ(up.proxy_position, up.device_position);
  // Leaving sideways-up at a shallow angle also frees it at once.
  move(proxy, world, Eigen::Vector3d(0.003, 0, 0.02), Eigen::Vector3d(0.003, 0, kR - 0.002), 200);
  const ProxyOutput out = proxy.update(world, Eigen::Vector3d(0.013, 0, kR + kEps + 1e-4));
  EXPECT_FALSE(out.in_contact);
  EXPECT_EQ(out.force, Eigen::Vector3d::Zero());
}

TEST(HapticProxy, SlidesAlongSurfaceWithoutFriction) {
  PhysicsWorld world;
  GodObjectProxy proxy;
  const double depth = 0.002;
  move(proxy, world, Eigen::Vector3d(-0.02, 0, 0.02), Eigen::Vector3d(-0.02, 0, kR - depth), 200);
  for (int i = 0; i <= 2000; ++i) {
    const Eigen::Vector3d device(-0.02 + 2e-5 * i, 0.005 * std::sin(0.003 * i), kR - depth);
    const ProxyOutput out = proxy.update(world, device);
    ASSERT_EQ(out.constraints, 1) << i;
    ASSERT_NEAR(out.proxy_position.z(), kR + kEps, 1e-6) << i;
    ASSERT_LT((out.proxy_position.head<2>() - device.head<2>()).norm(), 1e-6) << i;  // no friction: no lag
    ASSERT_LT(out.force.head<2>().norm(), 1e-3) << i;
    ASSERT_NEAR(out.force.z(), kK * (depth + kEps), kK * 2e-6) << i;
  }
}

TEST(HapticProxy, TwoPlaneCornerConstrainsToEdge) {
  PhysicsWorld world;
  // Box on the floor, its −x face at x = 0.03: with the floor it makes a concave edge along y.
  add_box(world, 4, Eigen::Vector3d(0.04, 0.08, 0.04), at(0.05, 0.0, 0.02));
  GodObjectProxy proxy;
  const double wall = 0.03 - kR - kEps;
  const double floor = kR + kEps;
  const Eigen::Vector3d inside(0.03 - kR + 0.002, -0.02, kR - 0.002);  // 2 mm into both
  move(proxy, world, Eigen::Vector3d(0.0, -0.02, 0.02), inside, 400);
  for (int i = 0; i <= 1000; ++i) {
    const Eigen::Vector3d device = inside + Eigen::Vector3d(0.0, 4e-5 * i, 0.0);  // along the edge
    const ProxyOutput out = proxy.update(world, device);
    ASSERT_EQ(out.constraints, 2) << i;
    ASSERT_NEAR(out.proxy_position.x(), wall, 2e-6) << i;
    ASSERT_NEAR(out.proxy_position.z(), floor, 2e-6) << i;
    ASSERT_NEAR(out.proxy_position.y(), device.y(), 2e-6) << i;  // free along the edge
    expect_force_is_spring(out);
    ASSERT_LT(out.force.x(), 0.0);
    ASSERT_GT(out.force.z(), 0.0);
  }
  // Pulled out of the floor only: the floor releases, the wall still pushes.
  const ProxyOutput wall_only = proxy.update(world, Eigen::Vector3d(0.03 - kR + 0.002, 0.02, 0.01));
  EXPECT_EQ(wall_only.constraints, 1);
  EXPECT_EQ(wall_only.contact_id, 4);
  EXPECT_NEAR(wall_only.proxy_position.z(), 0.01, 1e-6);
}

TEST(HapticProxy, ThreePlaneCornerFixesProxy) {
  PhysicsWorld world;
  add_box(world, 1, Eigen::Vector3d(0.04, 0.08, 0.04), at(0.05, 0.0, 0.02));   // face at x = 0.03
  add_box(world, 2, Eigen::Vector3d(0.08, 0.04, 0.04), at(0.0, 0.06, 0.02));   // face at y = 0.04
  GodObjectProxy proxy;
  const Eigen::Vector3d corner(0.03 - kR - kEps, 0.04 - kR - kEps, kR + kEps);
  const Eigen::Vector3d inside = corner + Eigen::Vector3d(0.002, 0.003, -0.001);
  move(proxy, world, Eigen::Vector3d(0.0, 0.0, 0.02), inside, 500);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d device = inside + 0.0005 * Eigen::Vector3d(std::sin(0.05 * i), std::cos(0.07 * i), 0.0);
    const ProxyOutput out = proxy.update(world, device);
    ASSERT_EQ(out.constraints, 3) << i;
    ASSERT_LT((out.proxy_position - corner).norm(), 3e-6) << i;
    expect_force_is_spring(out);
  }
}

// A 45° ramp rising out of the floor: once the device is under the ramp, the floor's multiplier turns negative
// and the floor must be released within the tick, or the proxy sticks in the junction.
TEST(HapticProxy, ReleasesFloorAndClimbsRampWhenDeviceIsUnderIt) {
  PhysicsWorld world;
  Pose ramp = at(0.03, 0.0, 0.0);  // cube rotated 45° about y, half below the floor; its −x face is the ramp
  ramp.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 4.0, Eigen::Vector3d::UnitY()));
  add_box(world, 8, Eigen::Vector3d::Constant(0.04), ramp);
  const Eigen::Vector3d n_ramp = Eigen::Vector3d(-1.0, 0.0, 1.0).normalized();
  const double ramp_offset = n_ramp.dot(ramp.position) + 0.02 + kR + kEps;  // proxy centres on the ramp: n·q = offset
  GodObjectProxy proxy;
  const double depth = 0.002;
  const Eigen::Vector3d under(0.012, 0.0, kR - depth);
  // The god-object optimum: the device projected onto the ramp plane (which lies above the floor there).
  const Eigen::Vector3d optimum = under - n_ramp * (n_ramp.dot(under) - ramp_offset);
  ASSERT_GT(optimum.z(), kR + kEps);
  auto expect_on_ramp = [&](const ProxyOutput& out) {
    EXPECT_EQ(out.constraints, 1);
    EXPECT_EQ(out.contact_id, 8);
    EXPECT_LT((out.proxy_position - optimum).norm(), 1e-5);
    EXPECT_GT(out.force.normalized().dot(n_ramp), 1.0 - 1e-6);
  };
  // Pressing the floor left of the junction, then one tick under the ramp: the first sweep meets the floor,
  // the second the ramp, and only releasing the floor lets the third climb the ramp within the same tick.
  move(proxy, world, Eigen::Vector3d(-0.02, 0, 0.02), Eigen::Vector3d(-0.02, 0, kR - depth), 200);
  expect_on_ramp(proxy.update(world, under));
  // Sliding there slowly along the floor ends in the same place.
  GodObjectProxy slow;
  move(slow, world, Eigen::Vector3d(-0.02, 0, 0.02), Eigen::Vector3d(-0.02, 0, kR - depth), 200);
  move(slow, world, Eigen::Vector3d(-0.02, 0, kR - depth), under, 800);
  expect_on_ramp(slow.update(world, under));
}

TEST(HapticProxy, SlidesOverBoxEdgeWithoutPenetrating) {
  PhysicsWorld world;
  add_box(world, 3, Eigen::Vector3d(0.04, 0.04, 0.02), at(0.0, 0.0, 0.01));  // top at z = 0.02
  GodObjectProxy proxy;
  move(proxy, world, Eigen::Vector3d(-0.01, 0, 0.04), Eigen::Vector3d(-0.01, 0, 0.02 + kR - 0.002), 300);
  // Drag across the top and over the +x edge, keeping the device 2 mm below the top.
  int on_floor = 0;
  for (int i = 0; i <= 3000; ++i) {
    const Eigen::Vector3d device(-0.01 + 2e-5 * i, 0.0, 0.02 + kR - 0.002 - (i > 1500 ? 2e-5 * (i - 1500) : 0.0));
    const ProxyOutput out = proxy.update(world, device);
    ASSERT_EQ(world.penetration(kR - 1e-5, out.proxy_position).depth_m, 0.0) << i;
    expect_force_is_spring(out);
    if (out.contact_id == kFloorContact) ++on_floor;
  }
  const ProxyOutput last = proxy.update(world, Eigen::Vector3d(0.05, 0.0, kR - 0.001));
  EXPECT_EQ(last.contact_id, kFloorContact);
  EXPECT_NEAR(last.proxy_position.z(), kR + kEps, 1e-6);
  EXPECT_GT(on_floor, 0);
}

TEST(HapticProxy, PushedOutWhenBodyMovesIntoProxy) {
  PhysicsWorld world;
  const int box = add_box(world, 6, Eigen::Vector3d(0.04, 0.04, 0.04), at(0.06, 0.0, 0.02));  // −x face at 0.04
  GodObjectProxy proxy;
  const Eigen::Vector3d device(0.0, 0.0, 0.02);
  proxy.update(world, device);
  world.step();
  // A correction slides the box over the (still) device: its face ends at x = −0.01.
  world.set_target(box, at(0.01, 0.0, 0.02), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  double previous_force = 0.0;
  double max_jump = 0.0;
  bool pushed = false;
  for (int i = 0; i < 600; ++i) {
    const double face_before = world.body_pose(box).position.x() - 0.02;
    world.step();
    const double face = world.body_pose(box).position.x() - 0.02;
    const ProxyOutput out = proxy.update(world, device);
    pushed = pushed || out.push_out_m > 0.0;
    ASSERT_LE(out.proxy_position.x(), face - kR + 1e-6) << i;  // never inside the box
    ASSERT_EQ(world.penetration(kR - 1e-6, out.proxy_position).depth_m, 0.0) << i;
    expect_force_is_spring(out);
    ASSERT_LE(out.force.x(), 0.0) << i;  // pushes the operator along the box's motion
    // The force follows the face: per tick it changes by at most k·(face motion) (+ the ε skin on first touch).
    max_jump = std::max(max_jump, std::abs(out.force.norm() - previous_force) - kK * std::abs(face - face_before));
    previous_force = out.force.norm();
  }
  EXPECT_TRUE(pushed);
  EXPECT_LE(max_jump, kK * kEps + 1e-6);
  const ProxyOutput final_out = proxy.update(world, device);
  EXPECT_EQ(final_out.contact_id, 6);
  EXPECT_NEAR(final_out.proxy_position.x(), -0.01 - kR - kEps, 1e-5);
  EXPECT_NEAR(final_out.force.x(), -kK * (0.01 + kR + kEps), kK * 1e-5);
}

TEST(HapticProxy, DampingOpposesApproachButNeverPulls) {
  PhysicsWorld world;
  ProxyConfig cfg;
  cfg.damping_n_s_per_m = 2.0;
  GodObjectProxy proxy(cfg);
  move(proxy, world, Eigen::Vector3d(0, 0, 0.02), Eigen::Vector3d(0, 0, kR - 0.002), 200);
  const Eigen::Vector3d x(0, 0, kR - 0.002);
  auto spring = [&](const ProxyOutput& o) { return kK * (o.proxy_position - x).z(); };
  const ProxyOutput in = proxy.update(world, x, Eigen::Vector3d(0, 0, -0.1));
  EXPECT_NEAR(in.force.z(), spring(in) + 0.2, 1e-9);  // pressing in: b·0.1 m/s more
  EXPECT_NEAR(spring(in), kK * (0.002 + kEps), 1e-6);
  const ProxyOutput out = proxy.update(world, x, Eigen::Vector3d(0, 0, 0.1));
  EXPECT_NEAR(out.force.z(), spring(out) - 0.2, 1e-9);  // backing out: less
  const ProxyOutput fast_out = proxy.update(world, x, Eigen::Vector3d(0, 0, 10.0));
  EXPECT_EQ(fast_out.force.z(), 0.0);  // clipped at zero, never a pull
  const ProxyOutput slide = proxy.update(world, x, Eigen::Vector3d(0.3, 0, 0));
  EXPECT_NEAR(slide.force.norm(), spring(slide), 1e-9);  // sliding is not damped
}

TEST(HapticProxy, NonFiniteDevicePositionGivesZeroForce) {
  PhysicsWorld world;
  GodObjectProxy proxy;
  move(proxy, world, Eigen::Vector3d(0, 0, 0.02), Eigen::Vector3d(0, 0, kR - 0.002), 100);
  const Eigen::Vector3d before = proxy.proxy_position();
  const ProxyOutput out = proxy.update(world, Eigen::Vector3d(0, std::nan(""), 0));
  EXPECT_EQ(out.force, Eigen::Vector3d::Zero());
  EXPECT_EQ(proxy.proxy_position(), before);
}

TEST(HapticProxy, ConfigIsValidated) {
  ProxyConfig c;
  c.radius_m = 0.0;
  EXPECT_THROW(GodObjectProxy{c}, ConfigError);
  c = {};
  c.stiffness_n_per_m = -1.0;
  EXPECT_THROW(GodObjectProxy{c}, ConfigError);
  c = {};
  c.max_force_n = 0.0;
  EXPECT_THROW(GodObjectProxy{c}, ConfigError);
  c = {};
  c.epsilon_m = c.radius_m;
  EXPECT_THROW(GodObjectProxy{c}, ConfigError);
  c = {};
  c.damping_n_s_per_m = -0.1;
  EXPECT_THROW(GodObjectProxy{c}, ConfigError);
  c = ProxyConfig{};
  c.static_friction = 0.2;
  c.dynamic_friction = 0.3;  // μd > μs: no hysteresis possible
  EXPECT_THROW(GodObjectProxy{c}, ConfigError);
}

// Seeded random device paths through a cluttered scene with a box that corrections keep moving: after every
// update the proxy overlaps nothing (beyond 20 µm) and the force is always the coupling spring, saturated. The
// moving box displaces the proxy by carrying it (while touched) or pushing it out (when it moves into it).
TEST(HapticProxy, RandomTrajectoriesNeverPenetrate) {
  PhysicsWorld world;
  // Gaps between boxes stay wider than the proxy (2·(r + ε)) wherever box 1 moves, so the scene is always
  // feasible: a gap narrower than the proxy would force an overlap whatever the algorithm.
  add_box(world, 1, Eigen::Vector3d(0.04, 0.04, 0.03), at(0.0, 0.0, 0.015));
  Pose tilted = at(0.08, 0.02, 0.02);
  tilted.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.6, Eigen::Vector3d(1, 1, 0).normalized()));
  add_box(world, 2, Eigen::Vector3d(0.03, 0.03, 0.03), tilted);
  add_box(world, 3, Eigen::Vector3d(0.02, 0.06, 0.05), at(-0.07, 0.03, 0.025));
  std::array<int, 4> contact_ticks{};  // floor, box 1, box 2, box 3
  int pushed_ticks = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0.0, 1.0);
    std::uniform_real_distribution<double> gx(-0.09, 0.11), gy(-0.03, 0.06), gz(-0.01, 0.05);
    std::uniform_real_distribution<double> jump(-0.005, 0.005);
    GodObjectProxy proxy;
    Eigen::Vector3d x(0.0, -0.06, 0.05);
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    Eigen::Vector3d goal = x;
    for (int i = 0; i < 4000; ++i) {
      // The device heads for a random goal (a new one every 0.6 s) with a wobble, at most 0.2 m/s.
      if (i % 600 == 0) goal = Eigen::Vector3d(gx(rng), gy(rng), gz(rng));
      v = 0.9 * v + 0.1 * (5.0 * (goal - x) + 0.05 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
      if (v.norm() > 0.2) v *= 0.2 / v.norm();
      x += v * 1e-3;
      // Every 250 ticks a correction moves box 1 (up to 5 mm and 0.3 rad) while the proxy may be touching it.
      if (i % 250 == 0) {
        Pose target = at(jump(rng), jump(rng), 0.015);
        target.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(60.0 * jump(rng), Eigen::Vector3d::UnitZ()));
        world.set_target(0, target, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
      }
      const ProxyOutput out = proxy.update(world, x);
      if (out.contact_id >= 0) ++contact_ticks[static_cast<std::size_t>(out.contact_id)];
      if (out.push_out_m > 0.0 || out.carried_m > 0.0) ++pushed_ticks;  // box 1 moved the proxy
      ASSERT_EQ(world.penetration(kR - 2e-5, out.proxy_position).depth_m, 0.0) << "seed " << seed << " tick " << i;
      Eigen::Vector3d spring = kK * (out.proxy_position - x);
      if (spring.norm() > kCfg.max_force_n) spring *= kCfg.max_force_n / spring.norm();
      ASSERT_LT((out.force - spring).norm(), 1e-9) << "seed " << seed << " tick " << i;
      world.step();  // moves box 1 for the next tick: the next update must push the proxy out
    }
  }
  // The paths really explored the scene.
  for (std::size_t id = 0; id < contact_ticks.size(); ++id) EXPECT_GT(contact_ticks[id], 200) << "contact id " << id;
  EXPECT_GT(pushed_ticks, 20);
  RecordProperty("contact_ticks", std::to_string(contact_ticks[0]) + "/" + std::to_string(contact_ticks[1]) + "/" +
                                      std::to_string(contact_ticks[2]) + "/" + std::to_string(contact_ticks[3]));
}

// Friction cone on the floor: pressing 2 mm deep (1 N), the device moves sideways. The proxy sticks while the
// tangential offset stays within μs·depth, slips at μd·depth beyond, and sticks again only inside μd (hysteresis).
TEST(HapticProxy, FrictionSticksThenSlipsOnTheDynamicCone) {
  PhysicsWorld world;
  GodObjectProxy proxy(ProxyConfig{.static_friction = 0.5, .dynamic_friction = 0.3});
  const double z = kR + kEps - 0.002;  // depth 2 mm below the resting proxy
  move(proxy, world, Eigen::Vector3d(0, 0, 0.02), Eigen::Vector3d(0, 0, z), 500);
  // Within the static cone (0.9 mm < 0.5 · 2 mm): the proxy stays put, the spring pulls back tangentially.
  ProxyOutput out = move(proxy, world, Eigen::Vector3d(0, 0, z), Eigen::Vector3d(0.0009, 0, z), 100);
  EXPECT_NEAR(out.proxy_position.x(), 0.0, 1e-9);
  EXPECT_FALSE(out.slipping);
  EXPECT_NEAR(out.force.x(), -kK * 0.0009, 1e-6);
  // Beyond it: slipping, the proxy trails the device by exactly μd·depth, so |F_t| = μd·|F_n|.
  out = move(proxy, world, Eigen::Vector3d(0.0009, 0, z), Eigen::Vector3d(0.01, 0, z), 500);
  EXPECT_TRUE(out.slipping);
  EXPECT_NEAR(out.device_position.x() - out.proxy_position.x(), 0.3 * 0.002, 1e-7);
  EXPECT_NEAR(-out.force.x() / out.force.z(), 0.3, 1e-4);
  expect_force_is_spring(out);
  // Stopping: the goal is on the dynamic cone, so it sticks at once; moving back a little stays stuck.
  out = proxy.update(world, Eigen::Vector3d(0.01, 0, z));
  EXPECT_FALSE(out.slipping);
  const double stuck_x = out.proxy_position.x();
  out = move(proxy, world, Eigen::Vector3d(0.01, 0, z), Eigen::Vector3d(0.0095, 0, z), 50);
  EXPECT_NEAR(out.proxy_position.x(), stuck_x, 1e-9);
  // Leaving the surface frees the proxy: no friction pulls it along in the air.
  out = move(proxy, world, Eigen::Vector3d(0.0095, 0, z), Eigen::Vector3d(0.0095, 0, 0.03), 100);
  EXPECT_FALSE(out.in_contact);
  EXPECT_LT((out.proxy_position - out.device_position).norm(), 1e-12);
}

TEST(HapticProxy, FrictionLimitsTangentialForceOnRandomSlides) {
  PhysicsWorld world;
  const ProxyConfig config{.static_friction = 0.6, .dynamic_friction = 0.4};
  GodObjectProxy proxy(config);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> step(-2e-4, 2e-4), depth(0.0005, 0.008);
  Eigen::Vector3d x(0, 0, kR - 0.002);
  int slipping = 0;
  for (int i = 0; i < 20000; ++i) {
    if (i % 500 == 0) x.z() = kR + kEps - depth(rng);
    x.x() += step(rng) + 1e-4;  // drift along x, wobble in y
    x.y() += step(rng);
    const ProxyOutput out = proxy.update(world, x);
    ASSERT_TRUE(out.in_contact);
    const double normal = out.force.z();
    const double tangential = out.force.head<2>().norm();
    ASSERT_LE(tangential, config.static_friction * normal * (1 + 1e-9) + 1e-12) << "tick " << i;
    if (out.slipping) {
      ++slipping;
      ASSERT_NEAR(tangential, config.dynamic_friction * normal, 1e-6) << "tick " << i;
    }
    ASSERT_NEAR(out.proxy_position.z(), kR + kEps, 1e-6);  // friction never lifts or sinks the proxy
  }
  EXPECT_GT(slipping, 1000);
}

// Force = k·depth on a flat face within 1 %, over seeded random presses at random places on a box top.
TEST(HapticProxy, ForceIsStiffnessTimesDepthOnBoxFaces) {
  PhysicsWorld world;
  add_box(world, 1, Eigen::Vector3d(0.2, 0.1, 0.06), at(0.0, 0.0, 0.03));
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> ux(-0.08, 0.08), uy(-0.035, 0.035), ud(0.0005, 0.01);
  for (int trial = 0; trial < 200; ++trial) {
    GodObjectProxy proxy;
    const double px = ux(rng), py = uy(rng), d = ud(rng);
    const ProxyOutput out = move(proxy, world, Eigen::Vector3d(px, py, 0.09),
                                 Eigen::Vector3d(px, py, 0.06 + kR + kEps - d), 300);
    ASSERT_EQ(out.contact_id, 1);
    EXPECT_NEAR(out.force.norm(), kK * d, 0.01 * kK * d) << "trial " << trial;
  }
}

// A box moving sideways under a resting, stuck proxy carries it along (no slide-through, no push-out needed).
TEST(HapticProxy, MovingBodyCarriesTheTouchingProxy) {
  PhysicsWorld world;
  add_box(world, 1, Eigen::Vector3d(0.2, 0.1, 0.06), at(0.0, 0.0, 0.03));
  world.set_target(0, at(0.0, 0.0, 0.03), Eigen::Vector3d(0.05, 0.0, 0.0), Eigen::Vector3d::Zero());
  GodObjectProxy proxy(ProxyConfig{.static_friction = 1.0, .dynamic_friction = 0.8});
  Eigen::Vector3d x(0.0, 0.0, 0.06 + kR + kEps - 0.004);
  ProxyOutput out = move(proxy, world, Eigen::Vector3d(0.0, 0.0, 0.09), x, 300);
  const double start_x = out.proxy_position.x();
  double carried = 0.0;
  for (int i = 0; i < 100; ++i) {  // the box moves 5 mm; the device follows it (the hand rides along)
    world.step();
    x.x() += 0.05e-3;
    out = proxy.update(world, x);
    carried += out.carried_m;
    ASSERT_TRUE(out.in_contact);
  }
  EXPECT_NEAR(out.proxy_position.x() - start_x, world.body_pose(0).position.x(), 2e-4);
  EXPECT_GT(carried, 0.004);
  EXPECT_NEAR(out.proxy_position.z(), 0.06 + kR + kEps, 1e-5);
}

TEST(HapticProxy, UpdateDoesNotAllocateAfterWarmUp) {
  PhysicsWorld world;
  const int moving = add_box(world, 1, Eigen::Vector3d::Constant(0.04), at(0.0, 0.0, 0.02));
  add_box(world, 2, Eigen::Vector3d(0.04, 0.08, 0.04), at(0.06, 0.0, 0.02));
  world.set_target(moving, at(0.0, 0.0, 0.02), Eigen::Vector3d(0.002, 0, 0), Eigen::Vector3d(0, 0, 0.05));
  GodObjectProxy proxy;
  // A path that presses the floor, the box top and the concave edge, and leaves them.
  auto device = [](int i) {
    const double s = 0.002 * i;
    return Eigen::Vector3d(0.045 * std::sin(s), 0.02 * std::cos(0.7 * s), 0.02 + 0.025 * std::sin(1.3 * s));
  };
  int contacts = 0;
  auto tick = [&](int i) {
    const ProxyOutput out = proxy.update(world, device(i));
    if (out.in_contact) ++contacts;
    world.apply_force(out.contact_id, -out.force, out.contact_point);
    world.step();
  };
  for (int i = 0; i < 500; ++i) tick(i);
  test::AllocationCounter counter;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 500; i < 1500; ++i) tick(i);
  const auto t1 = std::chrono::steady_clock::now();
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_GT(contacts, 100);  // the path really was in contact
  const double us = std::chrono::duration<double, std::micro>(t1 - t0).count() / 1000.0;
  RecordProperty("update_plus_step_us", std::to_string(us));
  std::cout << "[ info ] update()+step(): " << us << " us per tick (mean of 1000)\n";
}

// The L bracket as a compound: the device pressed into its inner corner (the notch's two walls, halfway up)
// holds the proxy on the edge where the walls meet, pushed out of both; the hull would hold it on its slanted face
// 2 cm out. Then slid up the edge with friction: it sticks in the static cone and slides on the dynamic one.
TEST(HapticProxy, MeetsTheInnerCornerOfACompoundAndSlidesAlongItWithFriction) {
  PhysicsWorld world;
  world.add(PhysicsWorld::prepare_compound(5, fixtures::bracket_parts(), 0.3, 0.5, 0.0, at(0.0, 0.0, 0.025)));
  GodObjectProxy proxy(ProxyConfig{.static_friction = 0.5, .dynamic_friction = 0.3});
  const Eigen::Vector3d edge(-0.035 + kR + kEps, -0.010 + kR + kEps, 0.02);
  const Eigen::Vector3d inside = edge + Eigen::Vector3d(-0.002, -0.002, 0.0);  // 2 mm into both walls
  ProxyOutput out = move(proxy, world, Eigen::Vector3d(0.03, 0.03, 0.02), inside, 600);
  ASSERT_TRUE(out.in_contact);
  EXPECT_EQ(out.contact_id, 5);
  EXPECT_EQ(out.constraints, 2);
  EXPECT_LT((out.proxy_position - edge).norm(), 1e-5) << out.proxy_position.transpose();
  EXPECT_GT(out.force.x(), 0.0);
  EXPECT_GT(out.force.y(), 0.0);
  EXPECT_NEAR(out.force.x(), out.force.y(), 1e-3 * out.force.norm());  // both walls, equally deep
  expect_force_is_spring(out);
  // Along the edge (z): within μs·|F_n| it sticks, beyond it slips with |F_t| = μd·|F_n|.
  out = move(proxy, world, inside, inside + Eigen::Vector3d(0, 0, 0.0005), 50);
  EXPECT_NEAR(out.proxy_position.z(), 0.02, 1e-9);
  out = move(proxy, world, inside + Eigen::Vector3d(0, 0, 0.0005), inside + Eigen::Vector3d(0, 0, 0.01), 400);
  EXPECT_TRUE(out.slipping);
  const double normal = std::hypot(out.force.x(), out.force.y());
  EXPECT_NEAR(-out.force.z() / normal, 0.3, 2e-3);
  EXPECT_NEAR(out.proxy_position.x(), edge.x(), 1e-5);  // still on the edge
  EXPECT_NEAR(out.proxy_position.y(), edge.y(), 1e-5);
}

// Along the bracket's top, across the seam where its two parts meet (x = -0.035): the proxy stays on the one
// plane they share, at the same height and with the same force, and never snags on the seam.
TEST(HapticProxy, SlidesAcrossTheSeamBetweenTwoPartsAsOnOneFace) {
  PhysicsWorld world;
  world.add(PhysicsWorld::prepare_compound(5, fixtures::bracket_parts(), 0.3, 0.5, 0.0, at(0.0, 0.0, 0.025)));
  GodObjectProxy proxy;
  const double top = 0.05 + kR + kEps, depth = 0.002;
  move(proxy, world, Eigen::Vector3d(0.05, -0.03, 0.08), Eigen::Vector3d(0.05, -0.03, top - depth), 400);
  for (int i = 0; i <= 1000; ++i) {  // from x = 0.05 to x = -0.06, over the seam at -0.035
    const Eigen::Vector3d device(0.05 - 1.1e-4 * i, -0.03, top - depth);
    const ProxyOutput out = proxy.update(world, device);
    ASSERT_TRUE(out.in_contact) << i;
    ASSERT_EQ(out.contact_id, 5) << i;
    ASSERT_NEAR(out.proxy_position.z(), top, 1e-6) << i;
    ASSERT_NEAR(out.proxy_position.x(), device.x(), 1e-6) << i;  // frictionless: no lag, no snag
    ASSERT_NEAR(out.force.z(), kK * depth, kK * 1e-6) << i;  // the height within a micrometre
  }
}

TEST(HapticProxy, UpdateAgainstACompoundDoesNotAllocateAfterWarmUp) {
  PhysicsWorld world;
  const int bracket =
      world.add(PhysicsWorld::prepare_compound(5, fixtures::bracket_parts(), 0.3, 0.5, 0.0, at(0.0, 0.0, 0.025)));
  world.set_target(bracket, at(0.0, 0.0, 0.025), Eigen::Vector3d(0.002, 0, 0), Eigen::Vector3d(0, 0, 0.05));
  GodObjectProxy proxy;
  // Circles through the notch, into its inner corner and over the arms' tops.
  auto device = [](int i) {
    const double s = 0.004 * i;
    return Eigen::Vector3d(-0.01 + 0.03 * std::sin(s), 0.01 + 0.025 * std::cos(0.7 * s), 0.03 + 0.03 * std::sin(1.3 * s));
  };
  int contacts = 0;
  auto tick = [&](int i) {
    const ProxyOutput out = proxy.update(world, device(i));
    if (out.in_contact && out.contact_id == 5) ++contacts;
    world.apply_force(out.contact_id, -out.force, out.contact_point);
    world.step();
  };
  // Warm-up: the path once, touching and pushing the (then dynamic) bracket, so Bullet's contact and island
  // arrays reach the scene's high-water mark; then the same path again.
  for (int i = 0; i < 2500; ++i) tick(i);
  test::AllocationCounter counter;
  for (int i = 0; i < 2500; ++i) tick(i);
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_GT(contacts, 200);  // the path really touched the bracket
}

// A learned update arrives while the operator pushes the box: its friction force is ramped in, so the felt force
// changes smoothly. The case that would step: friction drops (μ·m·g from 2.4 to 0.9 N) under a steady push — at
// once, the excess would slide the face 0.75 mm in one tick and the force would drop by k times that.
TEST(HapticProxy, LearnedParametersInContactDoNotStepTheFeltForce) {
  PhysicsConfig config;
  config.pushable = true;
  PhysicsWorld world(config);
  const int box = add_box(world, 6, Eigen::Vector3d(0.04, 0.04, 0.04), at(0.06, 0.0, 0.02), 0.6, 0.4);
  GodObjectProxy proxy;
  Eigen::Vector3d device(0.04 - kR + 0.0, 0.0, 0.02);
  double previous = -1.0, max_step = 0.0;
  bool updated = false;
  for (int i = 0; i < 3000; ++i) {
    if (i == 1500) updated = world.set_parameters(box, 0.3, 0.3);
    device.x() += 0.02 * config.step_s;  // the hand keeps pushing at 2 cm/s
    const ProxyOutput out = proxy.update(world, device);
    if (out.in_contact) world.apply_force(out.contact_id, -out.force, out.contact_point);
    world.step();
    if (i > 1000 && previous >= 0.0) max_step = std::max(max_step, std::abs(out.force.norm() - previous));
    previous = out.force.norm();
  }
  ASSERT_TRUE(updated);
  EXPECT_NEAR(world.body_mass_kg(box), 0.3, 1e-12);
  EXPECT_NEAR(world.body_friction(box), 0.3, 1e-12);
  EXPECT_GT(previous, 0.5);  // still pushing, now against 0.3·0.3·9.81 N of friction
  // The correction-step limit of teleoperation (README): 0.05 N per tick.
  EXPECT_LE(max_step, 0.05);
}

// The ramp itself: μ·m·g changes by at most parameter_force_rate_n_per_s per step and ends at the new values.
TEST(PhysicsWorldParameters, RampBoundsTheFrictionForceRateAndRefusesNonsense) {
  PhysicsConfig config;
  PhysicsWorld world(config);
  const int box = add_box(world, 6, Eigen::Vector3d(0.04, 0.04, 0.04), at(0.06, 0.0, 0.02), 0.3, 0.5);
  EXPECT_FALSE(world.set_parameters(box, -1.0, 0.5));
  EXPECT_FALSE(world.set_parameters(box, 0.3, std::nan("")));
  ASSERT_TRUE(world.set_parameters(box, 0.6, 0.8));
  double before = world.body_mass_kg(box) * world.body_friction(box) * 9.81, max_rate = 0.0;
  int steps = 0;
  while (std::abs(world.body_mass_kg(box) - 0.6) > 1e-12 && steps < 10000) {
    world.step();
    const double now = world.body_mass_kg(box) * world.body_friction(box) * 9.81;
    max_rate = std::max(max_rate, std::abs(now - before) / config.step_s);
    before = now;
    ++steps;
  }
  EXPECT_NEAR(world.body_friction(box), 0.8, 1e-12);
  EXPECT_LE(max_rate, config.parameter_force_rate_n_per_s * (1.0 + 1e-9));
  EXPECT_GT(steps, 100);  // (4.71 − 1.47) N at 20 N/s: about 160 steps
}
}  // namespace
}  // namespace mmt::master
