// PhysicsWorld: floor geometry, fixed stepping, smooth kinematic corrections, the proxy queries, and the
// no-allocation contract of the real-time calls.
#include "tests/unit/master/model/world_helpers.hpp"
#include "domains/master/model/physics_world.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "common/error.hpp"
#include "tests/support/alloc_counter.hpp"

namespace mmt::master {
namespace {

constexpr double kR = 0.005;

using fixtures::add_box;
using fixtures::at;

TEST(PhysicsWorld, FloorTopIsAtZero) {
  PhysicsWorld world;
  const Eigen::Vector3d from(0.01, 0.02, 0.05);
  const Eigen::Vector3d to(0.01, 0.02, -0.01);
  const SweepHit hit = world.sweep_sphere(kR, from, to);
  ASSERT_TRUE(hit.hit);
  EXPECT_EQ(hit.contact_id, kFloorContact);
  const Eigen::Vector3d centre = from + hit.fraction * (to - from);
  EXPECT_NEAR(centre.z(), kR, 1e-6);  // sphere rests with its centre one radius above z = 0
  EXPECT_NEAR(hit.point.z(), 0.0, 1e-6);
  EXPECT_GT(hit.normal.dot(Eigen::Vector3d::UnitZ()), 1.0 - 1e-8);  // out of the floor, toward the sphere
}

TEST(PhysicsWorld, FloorIsHitAtZeroFromAnyHeightAndAngle) {
  PhysicsWorld world;
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d from(-0.3 + 0.03 * i, 0.01 * i, 0.01 + 0.02 * i);
    const Eigen::Vector3d to = from + Eigen::Vector3d(0.05, -0.02, -(from.z() + 0.01));
    const SweepHit hit = world.sweep_sphere(kR, from, to);
    ASSERT_TRUE(hit.hit) << i;
    EXPECT_NEAR((from + hit.fraction * (to - from)).z(), kR, 2e-6) << i;
  }
}

// Characterises Bullet's sweep (the proxy relies on it): a hit needs the segment to reach the surface, and the
// reported fraction never lies past the contact but may be early by up to 1 mm of travel.
TEST(PhysicsWorld, SweepHitNeedsContactAndItsFractionIsConservative) {
  PhysicsWorld world;
  for (const double gap : {0.002, 0.0009, 0.0004, 0.0001, 0.00001}) {
    const Eigen::Vector3d from(0.0, 0.0, kR + gap);
    EXPECT_FALSE(world.sweep_sphere(kR, from, from - Eigen::Vector3d(0, 0, 0.9 * gap)).hit) << gap;
    const Eigen::Vector3d to = from - Eigen::Vector3d(0, 0, gap + 0.003);
    const SweepHit hit = world.sweep_sphere(kR, from, to);
    ASSERT_TRUE(hit.hit) << gap;
    const double centre_z = (from + hit.fraction * (to - from)).z();
    EXPECT_GE(centre_z, kR - 1e-9) << gap;
    EXPECT_LE(centre_z, kR + 1e-3) << gap;
    EXPECT_NEAR(hit.point.z(), 0.0, 1e-9) << gap;
    EXPECT_GT(hit.normal.z(), 1.0 - 1e-9) << gap;
  }
}

// A convex hull is met where its surface is, not at its bounding box: an octagonal prism (a can's hull, radius
// 3 cm, 10 cm tall) swept at 22.5°, where its face lies 5 mm inside the bounding box; its top at its height.
TEST(PhysicsWorld, AConvexHullIsMetOnItsSurfaceNotItsBoundingBox) {
  PhysicsWorld world;
  std::vector<Eigen::Vector3d> hull;
  for (int k = 0; k < 8; ++k)
    for (double z : {-0.05, 0.05})
      hull.emplace_back(0.03 * std::cos(k * M_PI / 4), 0.03 * std::sin(k * M_PI / 4), z);
  world.add(PhysicsWorld::prepare_hull(7, hull, 0.3, 0.5, 0.0, at(0.0, 0.0, 0.05)));
  const Eigen::Vector3d dir(std::cos(M_PI / 8), std::sin(M_PI / 8), 0.0);
  const Eigen::Vector3d from = Eigen::Vector3d(0, 0, 0.05) + 0.12 * dir, to = Eigen::Vector3d(0, 0, 0.05);
  const SweepHit side = world.sweep_sphere(kR, from, to);
  ASSERT_TRUE(side.hit);
  EXPECT_EQ(side.contact_id, 7);
  const double reach = (from + side.fraction * (to - from) - to).norm();
  EXPECT_NEAR(reach, 0.03 * std::cos(M_PI / 8) + kR, 1.2e-3);  // the face at 27.7 mm (the box's would be 32.5)
  const SweepHit top = world.sweep_sphere(kR, Eigen::Vector3d(0.005, 0, 0.2), Eigen::Vector3d(0.005, 0, 0.05));
  ASSERT_TRUE(top.hit);
  EXPECT_NEAR(top.point.z(), 0.1, 1e-3);
  EXPECT_NEAR(world.body_size(0).z(), 0.1, 1e-12);
}

// A compound of convex parts is met as the union of its parts: the L bracket's notch is open (a sweep down into
// it reaches the floor, a sweep along it the inner wall), where the hull of the same points would stop both.
TEST(PhysicsWorld, ACompoundIsMetOnItsPartsNotAcrossItsNotch) {
  const auto parts = fixtures::bracket_parts();
  std::vector<Eigen::Vector3d> all;
  for (const auto& p : parts) all.insert(all.end(), p.begin(), p.end());
  for (const bool compound : {true, false}) {
    PhysicsWorld world;
    world.add(compound ? PhysicsWorld::prepare_compound(7, parts, 0.3, 0.5, 0.0, at(0.0, 0.0, 0.025))
                       : PhysicsWorld::prepare_hull(7, all, 0.3, 0.5, 0.0, at(0.0, 0.0, 0.025)));
    EXPECT_NEAR(world.body_size(0).x(), 0.14, 1e-12);
    EXPECT_NEAR(world.body_size(0).y(), 0.09, 1e-12);
    const SweepHit down = world.sweep_sphere(kR, Eigen::Vector3d(0.02, 0.02, 0.2), Eigen::Vector3d(0.02, 0.02, 0.0));
    ASSERT_TRUE(down.hit);
    const SweepHit along = world.sweep_sphere(kR, Eigen::Vector3d(0.1, 0.02, 0.025), Eigen::Vector3d(-0.1, 0.02, 0.025));
    ASSERT_TRUE(along.hit);
    if (compound) {
      EXPECT_EQ(along.part, 1);  // the y arm, the compound's second part
      // Skipping the x arm alone, a sweep along it meets the y arm's face inside it.
      const std::array<Surface, 1> skip_x_arm{Surface{7, 0}};
      const SweepHit past = world.sweep_sphere(kR, Eigen::Vector3d(0.1, -0.03, 0.025),
                                               Eigen::Vector3d(-0.1, -0.03, 0.025), skip_x_arm);
      EXPECT_EQ(past.part, 1);
      EXPECT_NEAR(past.point.x(), -0.035, 1e-3);
      EXPECT_EQ(down.contact_id, kFloorContact);
      EXPECT_NEAR(down.point.z(), 0.0, 1e-3);
      EXPECT_EQ(along.contact_id, 7);
      EXPECT_NEAR(along.point.x(), -0.035, 1e-3);  // the inner wall of the y arm
      EXPECT_GT(along.normal.x(), 0.99);
    } else {
      EXPECT_EQ(down.contact_id, 7);  // the hull's top bridges the notch
      EXPECT_NEAR(down.point.z(), 0.05, 1e-3);
      EXPECT_GT(along.point.x(), 0.0);  // its slanted face across the notch
    }
  }
}

TEST(PhysicsWorld, ACompoundOfOnePartOrOfAFlatPartIsRefused) {
  auto parts = fixtures::bracket_parts();
  EXPECT_THROW(PhysicsWorld::prepare_compound(1, {parts[0]}, 0.3, 0.5, 0.0, at(0, 0, 0.05)), ConfigError);
  parts[1] = {{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}, {0.1, 0.1, 0}};
  EXPECT_THROW(PhysicsWorld::prepare_compound(1, parts, 0.3, 0.5, 0.0, at(0, 0, 0.05)), ConfigError);
}

TEST(PhysicsWorld, AHullOfTooFewOrFlatPointsIsRefused) {
  std::vector<Eigen::Vector3d> flat{{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}, {0.1, 0.1, 0}};
  EXPECT_THROW(PhysicsWorld::prepare_hull(1, flat, 0.3, 0.5, 0.0, at(0, 0, 0.05)), ConfigError);
  flat.pop_back();
  EXPECT_THROW(PhysicsWorld::prepare_hull(1, flat, 0.3, 0.5, 0.0, at(0, 0, 0.05)), ConfigError);
  std::vector<Eigen::Vector3d> bad{{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}, {0, 0, std::nan("")}};
  EXPECT_THROW(PhysicsWorld::prepare_hull(1, bad, 0.3, 0.5, 0.0, at(0, 0, 0.05)), ConfigError);
}

TEST(PhysicsWorld, StepPassesAllThreeArgumentsAndCountsNoDropsAtNominalRate) {
  for (const double step : {0.001, 0.0005}) {
    PhysicsConfig cfg;
    cfg.step_s = step;
    cfg.max_extrapolation_s = 2.0;  // dead-reckon through the whole run
    PhysicsWorld world(cfg);
    const int box = add_box(world, 1, Eigen::Vector3d(0.04, 0.04, 0.04), at(0.0, 0.0, 0.02));
    world.set_target(box, at(0.0, 0.0, 0.02), Eigen::Vector3d(0.1, 0.0, 0.0), Eigen::Vector3d::Zero());
    EXPECT_EQ(world.bullet_substep_s(), 0.0);
    for (int i = 0; i < 1000; ++i) {
      ASSERT_EQ(world.step(), 0);
      // Bullet integrated exactly one substep of step_s: with its default fixed step (1/60 s) it would run
      // none for most calls and the box it collides with would lag behind.
      ASSERT_NEAR(world.bullet_substep_s(), step, 1e-9);
      const double face = world.body_pose(box).position.x() + 0.02;
      const Eigen::Vector3d from(face + 0.02, 0.0, 0.02);
      const SweepHit hit = world.sweep_sphere(kR, from, from - Eigen::Vector3d(0.04, 0, 0));
      ASSERT_TRUE(hit.hit);
      ASSERT_NEAR(hit.point.x(), face, 1e-5) << "step " << i;
    }
    EXPECT_EQ(world.steps(), 1000u);
    EXPECT_EQ(world.dropped_substeps(), 0u);
    EXPECT_NEAR(world.body_pose(box).position.x(), 0.1 * 1000 * step, 1e-9);
  }
}

TEST(PhysicsWorld, BodyStaysAtInitialPoseBeforeFirstTarget) {
  PhysicsWorld world;
  Pose initial = at(0.1, -0.05, 0.02);
  initial.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  const int box = add_box(world, 3, Eigen::Vector3d(0.04, 0.03, 0.04), initial);
  for (int i = 0; i < 100; ++i) world.step();
  EXPECT_FALSE(world.has_target(box));
  EXPECT_EQ(world.body_pose(box).position, initial.position);
  EXPECT_LT(rotation_angle(world.body_pose(box), initial), 1e-12);
}

TEST(PhysicsWorld, CorrectionMovesBodySmoothlyTowardTarget) {
  PhysicsWorld world;
  const double dt = world.config().step_s;
  const double tau = world.config().correction_time_constant_s;
  const int box = add_box(world, 1, Eigen::Vector3d(0.04, 0.04, 0.04), at(0.0, 0.0, 0.02));
  Pose target = at(0.02, -0.01, 0.02);
  target.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(10.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ()));
  world.set_target(box, target, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  const double e0 = translation_distance(world.body_pose(box), target);
  const double a0 = rotation_angle(world.body_pose(box), target);
  const double blend = 1.0 - std::exp(-dt / tau);
  Pose previous = world.body_pose(box);
  for (int i = 1; i <= 300; ++i) {
    world.step();
    const Pose now = world.body_pose(box);
    // No step moves more than the blend fraction of the initial error: a 22 mm correction moves ≤ 0.74 mm/ms.
    ASSERT_LE(translation_distance(now, previous), blend * e0 + 1e-12) << i;
    ASSERT_LE(rotation_angle(now, previous), blend * a0 + 1e-7) << i;  // acos resolution
    // First-order decay: error(t) = e0·exp(−t/τ).
    const double decay = std::exp(-i * dt / tau);
    ASSERT_NEAR(translation_distance(now, target), e0 * decay, 1e-9) << i;
    ASSERT_NEAR(rotation_angle(now, target), a0 * decay, 1e-6) << i;
    previous = now;
  }
  EXPECT_LT(translation_distance(world.body_pose(box), target), 1e-4 * e0);  // converged after 10 τ
}

TEST(PhysicsWorld, TargetVelocityIsTrackedWithoutLag) {
  PhysicsConfig config;
  config.max_extrapolation_s = 1.0;  // longer than the run: pure dead reckoning
  PhysicsWorld world(config);
  const int box = add_box(world, 1, Eigen::Vector3d(0.04, 0.04, 0.04), at(0.0, 0.0, 0.02));
  const Eigen::Vector3d v(0.05, -0.02, 0.0);
  const Eigen::Vector3d w(0.0, 0.0, 0.5);
  world.set_target(box, at(0.0, 0.0, 0.02), v, w);
  for (int i = 0; i < 500; ++i) world.step();
  const double t = 500 * world.config().step_s;
  EXPECT_NEAR((world.body_pose(box).position - (Eigen::Vector3d(0, 0, 0.02) + v * t)).norm(), 0.0, 1e-12);
  Pose expected;
  expected.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * t, Eigen::Vector3d::UnitZ()));
  EXPECT_LT(rotation_angle(world.body_pose(box), expected), 1e-9);
}

TEST(PhysicsWorld, DeadReckoningStopsWhenTargetsStopArriving) {
  PhysicsConfig config;
  config.max_extrapolation_s = 0.1;
  PhysicsWorld world(config);
  const int box = add_box(world, 1, Eigen::Vector3d(0.04, 0.04, 0.04), at(0.0, 0.0, 0.02));
  world.set_target(box, at(0.0, 0.0, 0.02), Eigen::Vector3d(0.1, 0.0, 0.0), Eigen::Vector3d::Zero());
  for (int i = 0; i < 2000; ++i) world.step();  // 2 s with no new target
  // The body went 0.1 s × 0.1 m/s = 1 cm and then stopped, instead of 20 cm.
  EXPECT_NEAR(world.body_pose(box).position.x(), 0.01, 1e-3);
  const double x = world.body_pose(box).position.x();
  for (int i = 0; i < 100; ++i) world.step();
  EXPECT_NEAR(world.body_pose(box).position.x(), x, 1e-9);
  // A fresh target restarts dead reckoning.
  world.set_target(box, at(0.01, 0.0, 0.02), Eigen::Vector3d(0.1, 0.0, 0.0), Eigen::Vector3d::Zero());
  for (int i = 0; i < 50; ++i) world.step();
  EXPECT_GT(world.body_pose(box).position.x(), x + 0.004);
}

TEST(PhysicsWorld, SweepReportsObjectIdAndOutwardNormal) {
  PhysicsWorld world;
  add_box(world, 7, Eigen::Vector3d(0.04, 0.04, 0.04), at(0.1, 0.0, 0.02));
  const Eigen::Vector3d from(0.0, 0.0, 0.02);
  const Eigen::Vector3d to(0.2, 0.0, 0.02);
  const SweepHit hit = world.sweep_sphere(kR, from, to);
  ASSERT_TRUE(hit.hit);
  EXPECT_EQ(hit.contact_id, 7);
  EXPECT_NEAR((from + hit.fraction * (to - from)).x(), 0.08 - kR, 1e-6);
  EXPECT_NEAR(hit.point.x(), 0.08, 1e-6);
  EXPECT_GT(hit.normal.dot(-Eigen::Vector3d::UnitX()), 1.0 - 1e-8);
  EXPECT_FALSE(world.sweep_sphere(kR, Eigen::Vector3d(0, 0, 0.02), Eigen::Vector3d(0, 0.05, 0.02)).hit);
}

TEST(PhysicsWorld, SweepAllReturnsEveryBodyClosestFirstAndHonoursIgnore) {
  PhysicsWorld world;
  add_box(world, 2, Eigen::Vector3d(0.02, 0.02, 0.02), at(0.20, 0.0, 0.05));
  add_box(world, 1, Eigen::Vector3d(0.02, 0.02, 0.02), at(0.10, 0.0, 0.05));
  const Eigen::Vector3d from(0.0, 0.0, 0.05);
  const Eigen::Vector3d to(0.3, 0.0, 0.05);
  std::array<SweepHit, 4> hits;
  ASSERT_EQ(world.sweep_sphere_all(kR, from, to, {}, hits), 2);
  EXPECT_EQ(hits[0].contact_id, 1);
  EXPECT_EQ(hits[1].contact_id, 2);
  EXPECT_LT(hits[0].fraction, hits[1].fraction);
  const std::array<Surface, 1> skip_first{Surface{1, -1}};
  ASSERT_EQ(world.sweep_sphere_all(kR, from, to, skip_first, hits), 1);
  EXPECT_EQ(hits[0].contact_id, 2);
  EXPECT_EQ(world.sweep_sphere(kR, from, to, skip_first).contact_id, 2);
  // A one-element buffer keeps the closest.
  ASSERT_EQ(world.sweep_sphere_all(kR, from, to, {}, std::span<SweepHit>(hits.data(), 1)), 1);
  EXPECT_EQ(hits[0].contact_id, 1);
}

TEST(PhysicsWorld, PenetrationReportsDepthAndOutwardDirection) {
  PhysicsWorld world;
  add_box(world, 5, Eigen::Vector3d(0.04, 0.04, 0.04), at(0.1, 0.0, 0.02));
  const Penetration floor = world.penetration(kR, Eigen::Vector3d(-0.1, 0.0, 0.003));
  EXPECT_EQ(floor.contact_id, kFloorContact);
  EXPECT_NEAR(floor.depth_m, kR - 0.003, 1e-6);
  EXPECT_GT(floor.direction.z(), 1.0 - 1e-8);
  // Overlapping the box's −x face by 1.5 mm, well away from its other faces.
  const Penetration box = world.penetration(kR, Eigen::Vector3d(0.08 - kR + 0.0015, 0.0, 0.02));
  EXPECT_EQ(box.contact_id, 5);
  EXPECT_NEAR(box.depth_m, 0.0015, 1e-6);
  EXPECT_GT(box.direction.dot(-Eigen::Vector3d::UnitX()), 1.0 - 1e-6);
  const Penetration none = world.penetration(kR, Eigen::Vector3d(-0.1, 0.0, kR + 1e-4));
  EXPECT_EQ(none.contact_id, kNoContact);
  EXPECT_EQ(none.depth_m, 0.0);
}

TEST(PhysicsWorld, ApplyForceIsStoredForBodiesAndIgnoredForFloor) {
  PhysicsWorld world;
  const int box = add_box(world, 9, Eigen::Vector3d(0.04, 0.04, 0.04), at(0.1, 0.0, 0.02));
  world.apply_force(kFloorContact, Eigen::Vector3d(1, 2, 3), Eigen::Vector3d::Zero());
  world.apply_force(kNoContact, Eigen::Vector3d(1, 2, 3), Eigen::Vector3d::Zero());
  EXPECT_EQ(world.applied_force(box), Eigen::Vector3d::Zero());
  world.apply_force(9, Eigen::Vector3d(0, 0, -2), Eigen::Vector3d(0.1, 0, 0.04));
  EXPECT_EQ(world.applied_force(box), Eigen::Vector3d(0, 0, -2));
  EXPECT_EQ(world.applied_force_point(box), Eigen::Vector3d(0.1, 0, 0.04));
  world.step();
  EXPECT_LT((world.body_pose(box).position - Eigen::Vector3d(0.1, 0, 0.02)).norm(), 1e-6);  // pressed onto the floor
}

TEST(PhysicsWorld, AddRejectsMisuseAndHonoursCapacity) {
  PhysicsConfig cfg;
  cfg.max_bodies = 2;
  PhysicsWorld world(cfg);
  EXPECT_EQ(add_box(world, 1, Eigen::Vector3d::Constant(0.02), at(0, 0, 0.01)), 0);
  EXPECT_THROW(add_box(world, 1, Eigen::Vector3d::Constant(0.02), at(0, 0, 0.01)), ConfigError);  // duplicate
  EXPECT_THROW(world.add(nullptr), ConfigError);
  EXPECT_THROW(add_box(world, 4, Eigen::Vector3d(0.02, 0.02, 0.0008), at(0, 0, 0.01)), ConfigError);  // < 2·margin
  EXPECT_EQ(add_box(world, 2, Eigen::Vector3d::Constant(0.02), at(0, 0, 0.01)), 1);
  EXPECT_THROW(add_box(world, 3, Eigen::Vector3d::Constant(0.02), at(0, 0, 0.01)), ConfigError);  // full
  EXPECT_EQ(world.body_count(), 2);
  EXPECT_EQ(world.find(2), 1);
  EXPECT_EQ(world.find(3), -1);
  EXPECT_EQ(world.object_id(1), 2u);
}

// An index no add() returned is the caller's broken invariant, not a user's mistake: it aborts (also on the
// haptic thread, where nothing may throw).
TEST(PhysicsWorldDeathTest, AnIndexOutOfRangeAborts) {
  PhysicsWorld world;
  add_box(world, 1, Eigen::Vector3d::Constant(0.02), at(0, 0, 0.01));
  EXPECT_DEATH(world.body_pose(1), "body index out of range");
  EXPECT_DEATH(world.set_target(-1, Pose{}, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()), "out of range");
}

TEST(PhysicsWorld, PrepareBoxAndConfigRejectBadValues) {
  const Eigen::Vector3d s = Eigen::Vector3d::Constant(0.02);
  EXPECT_THROW(PhysicsWorld::prepare_box(0, s, 1.0, 0.5, 0.0, Pose{}), ConfigError);  // 0 is the floor
  EXPECT_THROW(PhysicsWorld::prepare_box(1, Eigen::Vector3d(0.02, -0.01, 0.02), 1.0, 0.5, 0.0, Pose{}), ConfigError);
  EXPECT_THROW(PhysicsWorld::prepare_box(1, s, 0.0, 0.5, 0.0, Pose{}), ConfigError);
  EXPECT_THROW(PhysicsWorld::prepare_box(1, s, 1.0, -0.1, 0.0, Pose{}), ConfigError);
  EXPECT_THROW(PhysicsWorld::prepare_box(1, s, 1.0, 0.5, 1.5, Pose{}), ConfigError);
  EXPECT_THROW(PhysicsWorld::prepare_box(1u << 31, s, 1.0, 0.5, 0.0, Pose{}), ConfigError);
  PhysicsConfig bad;
  bad.step_s = 0.0;
  EXPECT_THROW(PhysicsWorld{bad}, ConfigError);
  bad = {};
  bad.collision_margin_m = 0.04;
  EXPECT_THROW(PhysicsWorld{bad}, ConfigError);
  bad = {};
  bad.correction_time_constant_s = -1.0;
  EXPECT_THROW(PhysicsWorld{bad}, ConfigError);
  bad = {};
  bad.max_bodies = 0;
  EXPECT_THROW(PhysicsWorld{bad}, ConfigError);
}

TEST(PhysicsWorld, AddDoesNotGrowOurContainers) {
  PhysicsWorld world;
  std::vector<std::unique_ptr<PreparedBody>> prepared;
  for (std::uint32_t id = 1; id <= 64; ++id)
    prepared.push_back(PhysicsWorld::prepare_box(id, Eigen::Vector3d::Constant(0.02), 0.1, 0.5, 0.0,
                                                 at(0.03 * id, 0.0, 0.01)));
  test::AllocationCounter counter;  // every allocation, Bullet's included (malloc is interposed)
  for (auto& body : prepared) world.add(std::move(body));
  // A bounded few per body (what physics_world.hpp documents for a body added on the haptic thread): Bullet's
  // broadphase proxy and tree node for the carrier, plus Bullet's own arrays growing by doubling (at most
  // log2(64) + 1 more); none of our containers grows.
  const std::uint64_t allocations = counter.count();
  EXPECT_LE(allocations, 4u * 64u + 7u);
  RecordProperty("allocations_per_add", std::to_string(allocations / 64));
  EXPECT_EQ(world.body_count(), 64);
}

TEST(PhysicsWorld, StepAndQueriesDoNotAllocateAfterWarmUp) {
  PhysicsWorld world;
  const int moving = add_box(world, 1, Eigen::Vector3d::Constant(0.04), at(0.0, 0.0, 0.02));
  add_box(world, 2, Eigen::Vector3d::Constant(0.04), at(0.1, 0.0, 0.02));
  world.set_target(moving, at(0.0, 0.0, 0.02), Eigen::Vector3d(0.01, 0, 0), Eigen::Vector3d(0, 0, 0.2));
  std::array<SweepHit, 8> hits;
  const std::array<Surface, 1> ignore{Surface{2, -1}};
  auto tick = [&](int i) {
    const Eigen::Vector3d p(0.05 * std::sin(0.01 * i), 0.0, 0.01 + 0.005 * std::cos(0.013 * i));
    (void)world.sweep_sphere(kR, p + Eigen::Vector3d(0, 0, 0.03), p);
    (void)world.sweep_sphere_all(kR, p + Eigen::Vector3d(0.03, 0, 0.0), p, ignore, hits);
    (void)world.penetration(kR, p);
    world.apply_force(1, Eigen::Vector3d(0, 0, -1), p);
    world.step();
  };
  for (int i = 0; i < 200; ++i) tick(i);
  test::AllocationCounter counter;
  for (int i = 200; i < 1200; ++i) tick(i);
  EXPECT_EQ(counter.count(), 0u);
}

}  // namespace
}  // namespace mmt::master

namespace mmt::master {
namespace {

Pose pose_at(double x, double y, double z) {
  Pose p;
  p.position = Eigen::Vector3d(x, y, z);
  return p;
}

// While touched, a 20 mm correction moves the touched point at most contact_correction_speed_m_s; untouched,
// the same correction blends at the free time constant.
TEST(PhysicsWorldPolicy, TouchedBodyCorrectsNoFasterThanTheContactSpeed) {
  PhysicsConfig c;
  c.contact_correction_speed_m_s = 0.05;
  c.pushable = false;
  PhysicsWorld world(c);
  world.add(PhysicsWorld::prepare_box(1, Eigen::Vector3d(0.2, 0.1, 0.06), 0.3, 0.5, 0.0, pose_at(0, 0, 0.03)));
  world.set_target(0, pose_at(0.0, 0.0, 0.05), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  const Eigen::Vector3d touch(0.05, 0.0, 0.06);
  double previous_z = world.body_pose(0).position.z();
  for (int i = 0; i < 200; ++i) {
    world.apply_force(1, Eigen::Vector3d(0, 0, -3.0), touch);
    world.step();
    const double z = world.body_pose(0).position.z();
    ASSERT_LE(z - previous_z, 0.05 * c.step_s + 1e-12) << "tick " << i;
    previous_z = z;
  }
  EXPECT_NEAR(world.body_pose(0).position.z(), 0.03 + 0.05 * 0.2, 1e-6);  // 10 of the 20 mm in 200 ms
  for (int i = 0; i < 300; ++i) world.step();  // released: the rest at the free blend
  EXPECT_NEAR(world.body_pose(0).position.z(), 0.05, 1e-4);
}

// Where the slave met a face places it along its normal: within the contact deadband, where a tracked pose (the
// tracker's noise) is left alone under the hand, the touch is not; and a pose that arrives while the face is
// fresh corrects only across its normal.
TEST(PhysicsWorldPolicy, AFaceTheSlaveMetCorrectsAlongItsNormalWhereAPoseWouldNot) {
  const auto x_after = [](bool face, bool pose_after) {
    PhysicsConfig c;
    c.pushable = false;
    PhysicsWorld world(c);
    world.add(PhysicsWorld::prepare_box(1, Eigen::Vector3d(0.2, 0.1, 0.06), 0.3, 0.5, 0.0, pose_at(0, 0, 0.03)));
    EXPECT_TRUE(world.set_target(0, pose_at(face ? 0.0 : -0.0006, 0.0, 0.03), Eigen::Vector3d::Zero(),
                                 Eigen::Vector3d::Zero()));
    const Eigen::Vector3d touch(-0.1, 0.0, 0.03);  // the -x face; its outward normal is -x
    // The slave meets that face 0.6 mm further out (toward the tool) than the model had it, and says so every
    // 4 ms about the model as it was 20 ms before (its offset shrinks as the model is corrected).
    std::vector<double> x(600, 0.0);
    for (int i = 0; i < 500; ++i) {
      x[static_cast<std::size_t>(i)] = world.body_pose(0).position.x();
      if (face && i % 4 == 0 && i > 20) {
        EXPECT_TRUE(world.set_face(0, Eigen::Vector3d(-1, 0, 0), 0.0006 + x[static_cast<std::size_t>(i - 20)], 0.02));
      }
      if (pose_after && i == 40) {
        EXPECT_TRUE(world.set_target(0, pose_at(0.0, 0.0, 0.03), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()));
      }
      world.apply_force(1, Eigen::Vector3d(1.0, 0, 0), touch);
      world.step();
    }
    return world.body_pose(0).position.x();
  };
  EXPECT_NEAR(x_after(false, false), 0.0, 1e-9);      // a 0.6 mm pose error is the tracker's noise: kept out
  EXPECT_NEAR(x_after(true, false), -0.0006, 2e-5);   // the face is not
  EXPECT_NEAR(x_after(true, true), -0.0006, 2e-5);    // and a pose right after it does not undo it
}

TEST(PhysicsWorldPolicy, AFaceIsRefusedWithoutATargetOrWithABadNormalOrAge) {
  PhysicsWorld world;
  world.add(PhysicsWorld::prepare_box(1, Eigen::Vector3d(0.2, 0.1, 0.06), 0.3, 0.5, 0.0, pose_at(0, 0, 0.03)));
  for (int i = 0; i < 10; ++i) world.step();
  EXPECT_FALSE(world.set_face(0, Eigen::Vector3d(-1, 0, 0), 0.001, 0.0));  // the tracker has not placed it yet
  ASSERT_TRUE(world.set_target(0, pose_at(0, 0, 0.03), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()));
  EXPECT_FALSE(world.set_face(0, Eigen::Vector3d(-2, 0, 0), 0.001, 0.0));
  EXPECT_FALSE(world.set_face(0, Eigen::Vector3d(-1, 0, 0), std::nan(""), 0.0));
  EXPECT_FALSE(world.set_face(0, Eigen::Vector3d(-1, 0, 0), 0.001, 5.0));  // older than the history
  EXPECT_TRUE(world.set_face(0, Eigen::Vector3d(-1, 0, 0), 0.001, 0.005));
}

TEST(PhysicsWorldPolicy, DelayedPoseIsExtrapolatedToThePresent) {
  PhysicsWorld world;
  world.add(PhysicsWorld::prepare_box(1, Eigen::Vector3d(0.1, 0.1, 0.1), 0.3, 0.5, 0.0, pose_at(0, 0, 0.05)));
  world.set_target(0, pose_at(0.0, 0.0, 0.05), Eigen::Vector3d(0.2, 0.0, 0.0), Eigen::Vector3d::Zero(), 0.05);
  EXPECT_NEAR(world.target_age_s(0), 0.05, 1e-12);
  for (int i = 0; i < 100; ++i) world.step();
  // Target at 0.2 m/s × (50 ms of delay + 100 ms since); the body tracks it up to the blend residual.
  EXPECT_NEAR(world.body_pose(0).position.x(), 0.2 * 0.15, 0.01 * std::exp(-100.0 / 30.0) + 1e-6);
}

TEST(PhysicsWorldPolicy, StaleAfterPosesStop) {
  PhysicsConfig c;
  c.stale_after_s = 0.1;
  PhysicsWorld world(c);
  world.add(PhysicsWorld::prepare_box(1, Eigen::Vector3d(0.1, 0.1, 0.1), 0.3, 0.5, 0.0, pose_at(0, 0, 0.05)));
  for (int i = 0; i < 200; ++i) world.step();
  EXPECT_FALSE(world.stale(0));  // never had a pose: unknown, not stale
  world.set_target(0, pose_at(0, 0, 0.05), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  for (int i = 0; i < 95; ++i) world.step();
  EXPECT_FALSE(world.stale(0));
  for (int i = 0; i < 10; ++i) world.step();
  EXPECT_TRUE(world.stale(0));
}

// The dynamic model (issue: the operator feels what the slave meets): a body is pushed as the remote one is.
// Below μ·(m·g + press) it stays put — no solver creep a resting hand would feel; beyond it the excess accelerates
// the mass (m·a = F − μ·N); released, friction stops it, and it stays where it stopped.
TEST(PhysicsWorldDynamics, APushBeyondFrictionAcceleratesTheMassAndFrictionStopsIt) {
  PhysicsConfig c;
  c.floor_friction = 0.5;
  PhysicsWorld world(c);
  world.add(PhysicsWorld::prepare_box(1, Eigen::Vector3d(0.1, 0.1, 0.1), 0.4, 0.6, 0.0, pose_at(0, 0, 0.05)));
  for (int i = 0; i < 200; ++i) world.step();  // settles on the floor
  const double x0 = world.body_pose(0).position.x();
  const double mu = 0.6 * 0.5, press = 2.0;
  const double threshold = mu * (0.4 * 9.81 + press);
  const Eigen::Vector3d face(-0.05, 0, 0.05);
  for (int i = 0; i < 10000; ++i) {  // 10 s at 90 % of friction
    world.apply_force(1, Eigen::Vector3d(threshold * 0.9, 0.0, -press), face);
    world.step();
  }
  EXPECT_LT(std::abs(world.body_pose(0).position.x() - x0), 5e-5) << "creep under a resting hand";
  const double excess = 0.4;
  for (int i = 0; i < 200; ++i) {  // 0.2 s at 0.4 N beyond friction: a = 1 m/s², 20 mm
    world.apply_force(1, Eigen::Vector3d(threshold + excess, 0.0, -press), face + Eigen::Vector3d(world.body_pose(0).position.x() - x0, 0, 0));
    world.step();
  }
  const double pushed = world.body_pose(0).position.x() - x0;
  EXPECT_NEAR(pushed, 0.5 * excess / 0.4 * 0.2 * 0.2, 0.003);
  for (int i = 0; i < 1000; ++i) world.step();  // released: μ·g stops it within 0.2 m/s / 2.9 m/s² ≈ 70 ms
  const double stopped = world.body_pose(0).position.x() - x0;
  EXPECT_GT(stopped, pushed);
  EXPECT_LT(stopped - pushed, 0.01);
  for (int i = 0; i < 1000; ++i) world.step();
  EXPECT_NEAR(world.body_pose(0).position.x() - x0, stopped, 5e-5);
  EXPECT_NEAR(world.body_pose(0).position.z(), 0.05, 1e-3);
}

// Pushed into a second body (untouched, so kinematic until then), the first drives it on its own contact, as in
// the remote world: the second turns dynamic and moves, and both end apart by no less than touching; released,
// both turn kinematic again (resting against each other does not keep them dynamic).
TEST(PhysicsWorldDynamics, ABodyPushedIntoAnotherMovesIt) {
  PhysicsConfig c;
  c.floor_friction = 1.0;
  PhysicsWorld world(c);
  world.add(PhysicsWorld::prepare_box(1, Eigen::Vector3d(0.2, 0.1, 0.06), 0.3, 0.5, 0.0, pose_at(0, 0, 0.03)));
  world.add(PhysicsWorld::prepare_box(2, Eigen::Vector3d(0.12, 0.08, 0.05), 0.3, 0.5, 0.0, pose_at(0.2, 0, 0.025)));
  for (int i = 0; i < 200; ++i) world.step();
  const double x1 = world.body_pose(1).position.x();
  for (int i = 0; i < 3000; ++i) {  // a hand's spring (500 N/m) to a point moving at 5 cm/s for 3 s: 15 cm
    const Pose p = world.body_pose(0);
    const Eigen::Vector3d face = p.position + Eigen::Vector3d(-0.1, 0, 0);
    const double f = std::max(0.0, 500.0 * (-0.1 + 0.05 * i * 1e-3 + 0.003 - face.x()));
    world.apply_force(1, Eigen::Vector3d(f, 0, 0), face);
    world.step();
  }
  const double pushed = world.body_pose(1).position.x() - x1;
  EXPECT_GT(world.body_pose(0).position.x(), 0.12);
  EXPECT_NEAR(pushed, 0.15 - 0.04, 0.015);  // the push less the gap between them
  EXPECT_GT(world.body_pose(1).position.x() - world.body_pose(0).position.x(), 0.16 - 0.002);
  for (int i = 0; i < 3000; ++i) world.step();  // released 3 s
  EXPECT_LT(std::abs(world.body_pose(1).position.x() - x1 - pushed), 0.005);
  EXPECT_FALSE(world.body_dynamic(0));
  EXPECT_FALSE(world.body_dynamic(1));
}

// A push off the centre line yaws the body; a push high on a tall one tips it — as in the remote world.
TEST(PhysicsWorldDynamics, AnOffCentrePushYawsTheBodyAndAHighPushTipsATallOne) {
  PhysicsWorld world;
  world.add(PhysicsWorld::prepare_box(1, Eigen::Vector3d(0.1, 0.2, 0.05), 0.3, 0.5, 0.0, pose_at(0, 0, 0.025)));
  world.add(PhysicsWorld::prepare_box(2, Eigen::Vector3d(0.04, 0.04, 0.2), 0.3, 0.8, 0.0, pose_at(0.5, 0, 0.1)));
  for (int i = 0; i < 200; ++i) {
    const Pose p = world.body_pose(0);
    world.apply_force(1, Eigen::Vector3d(2.0, 0, 0), p.position + p.orientation * Eigen::Vector3d(-0.05, 0.07, 0));
    const Pose q = world.body_pose(1);
    world.apply_force(2, Eigen::Vector3d(3.0, 0, 0), q.position + q.orientation * Eigen::Vector3d(-0.02, 0, 0.09));
    world.step();
  }
  const Eigen::Vector3d yaw = so3_log(world.body_pose(0).orientation);
  // Pushed along +x on its -x face, 7 cm to the +y side of its centre: it turns clockwise seen from above.
  EXPECT_LT(yaw.z(), -5.0 * M_PI / 180.0) << yaw.transpose();
  EXPECT_LT(std::abs(yaw.x()) + std::abs(yaw.y()), 0.01) << "it stays flat";
  const double tilt = rotation_angle(Pose{}, world.body_pose(1));
  EXPECT_GT(tilt, 20.0 * M_PI / 180.0) << "a push near the top tips a tall body";
}

// A push below the centre of mass holds a tall body up against the floor friction's tipping moment, as in the
// remote world: a can-sized box (6.6 x 6.6 x 11.5 cm, μ 0.55: friction's moment about the front edge is 96 % of
// what tips it) pushed at 3 cm height beyond friction slides upright. (Applied at the centre of mass, the push's
// own counter-moment was lost and a standing can tipped over in the local model while the remote one slid.)
TEST(PhysicsWorldDynamics, APushBelowTheCentreOfMassSlidesATallBodyUpright) {
  PhysicsWorld world;
  world.add(PhysicsWorld::prepare_box(1, Eigen::Vector3d(0.066, 0.066, 0.115), 0.3, 0.55, 0.0, pose_at(0, 0, 0.0575)));
  for (int i = 0; i < 100; ++i) world.step();
  const double x0 = world.body_pose(0).position.x();
  double tilt = 0.0;
  for (int i = 0; i < 1500; ++i) {
    const Pose p = world.body_pose(0);
    const Eigen::Vector3d point = p.position + p.orientation * Eigen::Vector3d(-0.033, 0, 0.03 - 0.0575);
    world.apply_force(1, Eigen::Vector3d(i < 1000 ? 2.0 : 0.0, 0, 0), point);
    world.step();
    tilt = std::max(tilt, rotation_angle(Pose{}, world.body_pose(0)));
  }
  EXPECT_GT(world.body_pose(0).position.x() - x0, 0.05) << "it slides";
  EXPECT_LT(tilt, 2.0 * M_PI / 180.0) << "it stays upright";
}

// A delayed pose is compared with the model as it was at its capture: the model's own motion since (here a push)
// is kept, and only the error at the capture is corrected.
TEST(PhysicsWorldDynamics, ADelayedPoseCorrectsTheErrorAtItsCaptureNotTheMotionSince) {
  PhysicsWorld world;
  world.add(PhysicsWorld::prepare_box(1, Eigen::Vector3d(0.1, 0.1, 0.1), 0.3, 0.5, 0.0, pose_at(0, 0, 0.05)));
  for (int i = 0; i < 100; ++i) world.step();
  const Pose before = world.body_pose(0);
  for (int i = 0; i < 100; ++i) {  // 0.1 s of pushing
    const Pose p = world.body_pose(0);
    world.apply_force(1, Eigen::Vector3d(3.0, 0, 0), p.position + Eigen::Vector3d(-0.05, 0, 0));
    world.step();
  }
  const Pose now = world.body_pose(0);
  ASSERT_GT(now.position.x() - before.position.x(), 0.005);
  // The tracker saw the body 1 mm beside where the model had it 0.1 s ago.
  Pose seen = before;
  seen.position.y() += 0.001;
  ASSERT_TRUE(world.set_target(0, seen, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.1));
  for (int i = 0; i < 400; ++i) world.step();
  const Pose after = world.body_pose(0);
  EXPECT_NEAR(after.position.y() - now.position.y(), 0.001, 1e-4);     // corrected by the error
  EXPECT_GT(after.position.x(), now.position.x() - 1e-4);               // not pulled back to the old pose
}

// On a body the operator pushes, a correction is a loop closed over the delay (the history cannot predict how the
// body's dynamics answer it): its blend is slowed to dynamic_correction_per_lookback × the pose's lookback. A
// tracked (untouched) body has no such loop and corrects at the configured rate whatever the pose's age.
TEST(PhysicsWorldDynamics, APushedBodyCorrectsADelayedPoseOverItsLookbackAnUntouchedOneAtOnce) {
  const auto removed = [](double factor, bool push) {
    PhysicsConfig config;
    config.dynamic_correction_per_lookback = factor;
    PhysicsWorld world(config);
    world.add(PhysicsWorld::prepare_box(1, Eigen::Vector3d(0.1, 0.1, 0.1), 0.3, 0.5, 0.0, pose_at(0, 0, 0.05)));
    for (int i = 0; i < 100; ++i) {
      const Pose p = world.body_pose(0);
      if (push) world.apply_force(1, Eigen::Vector3d(3.0, 0, 0), p.position + Eigen::Vector3d(-0.05, 0, 0));
      world.step();
    }
    const Pose now = world.body_pose(0);
    Pose seen = now;  // 2 mm beside the model, 0.25 s old (the model barely moved sideways since)
    seen.position.y() += 0.002;
    EXPECT_TRUE(world.set_target(0, seen, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.25));
    for (int i = 0; i < 20; ++i) world.step();  // still dynamic after the push: 0.25 + 0.1 s
    return (world.body_pose(0).position.y() - now.position.y()) / 0.002;
  };
  const double fast = 1.0 - std::exp(-0.020 / 0.03), slow = 1.0 - std::exp(-0.020 / (1.2 * 0.25));
  EXPECT_NEAR(removed(0.0, true), fast, 0.05);
  EXPECT_NEAR(removed(1.2, true), slow, 0.03);
  EXPECT_NEAR(removed(1.2, false), fast, 0.05);
}

TEST(PhysicsWorldPolicy, CarriedFollowsTheBodysLastStep) {
  PhysicsWorld world;
  world.add(PhysicsWorld::prepare_box(1, Eigen::Vector3d(0.1, 0.1, 0.1), 0.3, 0.5, 0.0, pose_at(0, 0, 0.05)));
  world.set_target(0, pose_at(0, 0, 0.05), Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0, 0, 1.0));
  world.step();
  const Eigen::Vector3d p(0.05, 0.0, 0.1);
  const Pose now = world.body_pose(0);
  const Eigen::Vector3d expected = now.position + now.orientation * (p - Eigen::Vector3d(0, 0, 0.05));
  EXPECT_LT((world.carried(1, p) - expected).norm(), 1e-12);  // previous pose was the identity at (0, 0, 0.05)
  EXPECT_EQ(world.carried(kFloorContact, p), p);
  EXPECT_EQ(world.carried(42, p), p);
}

}  // namespace
}  // namespace mmt::master
