#include "domains/master/node/network_input.hpp"

#include <gtest/gtest.h>

#include "common/time.hpp"
#include "domains/master/model/haptic_loop.hpp"
#include "tests/support/wire_samples.hpp"

namespace mmt::master {
namespace {

struct Input {
  ModelMailbox mailbox;
  TruthBoard truth;
  NetworkCounters counters;
  NetworkInput input{mailbox, &truth, counters};
};

TEST(NetworkInput, HostileObjectsAreCountedAndNeverModelled) {
  Input in;
  auto d = test::valid_box();
  d.restitution(5.0);  // aborted mmt-master before validation
  in.input.on_object(d);
  d = test::valid_box();
  d.box_size(test::vec(0.0005, 0.0005, 0.0005));  // threw inside PhysicsWorld::add on the haptic thread
  in.input.on_object(d);
  in.input.on_object(test::valid_box(0));          // the floor's id
  EXPECT_EQ(in.counters.objects_rejected.load(), 3u);
  EXPECT_EQ(in.mailbox.object_count(), 0);
  EXPECT_FALSE(in.mailbox.take_new_body().has_value());
  in.input.on_object(test::valid_box());
  EXPECT_EQ(in.mailbox.object_count(), 1);
  EXPECT_TRUE(in.counters.detected_start.load());
  EXPECT_TRUE(in.mailbox.take_new_body().has_value());
}

// A compound (the L bracket's arms) becomes a body of two parts, drawn as two boxes; one with a flat part is refused
// and counted, never modelled.
TEST(NetworkInput, ACompoundIsModelledAsItsPartsAndAFlatPartIsRefused) {
  Input in;
  auto flat = test::valid_compound(2);
  for (std::size_t k = 8; k < 16; ++k) flat.hull_points()[k].z(0.0);  // the second arm squashed into a plane
  in.input.on_object(flat);
  EXPECT_EQ(in.counters.objects_rejected.load(), 1u);
  EXPECT_EQ(in.mailbox.object_count(), 0);
  in.input.on_object(test::valid_compound(1));
  ASSERT_EQ(in.mailbox.object_count(), 1);
  const DrawnShape& drawn = in.mailbox.drawn(0);
  ASSERT_EQ(drawn.parts, 2);
  EXPECT_NEAR(drawn.size[0][0], 0.14, 1e-12);  // the x arm
  EXPECT_NEAR(drawn.size[1][1], 0.09, 1e-12);  // the y arm
  EXPECT_NEAR(drawn.centre[1][0], -0.0525, 1e-12);
  auto body = in.mailbox.take_new_body();
  ASSERT_TRUE(body.has_value());
  PhysicsWorld world;
  world.add(std::move(body->body));
  // Down into the notch (object frame (0.02, 0.02)): the floor, not the hull's top.
  const SweepHit down = world.sweep_sphere(0.005, Eigen::Vector3d(0.22, 0.02, 0.2), Eigen::Vector3d(0.22, 0.02, 0.0));
  ASSERT_TRUE(down.hit);
  EXPECT_EQ(down.contact_id, kFloorContact);
}

// A flood of invalid poses with ever larger frame numbers and newer stamps must not move the stream's gate:
// the real stream's next pose is still accepted.
TEST(NetworkInput, InvalidPosesNeverAdvanceTheStream) {
  Input in;
  in.input.on_object(test::valid_box());
  const Nanos now = wall_now_ns();
  in.input.on_pose(test::valid_pose(1, 10, now - 50'000'000), false);
  ASSERT_EQ(in.mailbox.target(0).load()->seq, 10u);
  for (std::uint64_t k = 0; k < 100; ++k) {
    auto bad = test::valid_pose(1, 1'000'000 + k, now - 1'000'000);
    bad.quality(2.0f);
    in.input.on_pose(bad, false);
  }
  EXPECT_EQ(in.counters.poses_rejected.load(), 100u);
  in.input.on_pose(test::valid_pose(1, 11, now - 20'000'000), false);
  EXPECT_EQ(in.mailbox.target(0).load()->seq, 11u);
  EXPECT_EQ(in.counters.poses_out_of_order.load() + in.counters.poses_duplicate.load(), 0u);
}

TEST(NetworkInput, LostPosesReachTheModelMarkedLost) {
  Input in;
  in.input.on_object(test::valid_box());
  auto p = test::valid_pose(1, 1, wall_now_ns() - 10'000'000);
  p.quality(0.0f);
  in.input.on_pose(p, false);
  EXPECT_EQ(in.counters.poses_lost.load(), 1u);
  EXPECT_LT(in.mailbox.target(0).load()->quality, HapticLoop::kMinQuality);
}

TEST(NetworkInput, TruthGoesOnlyToTheTruthBoard) {
  Input in;
  in.input.on_object(test::valid_box());
  in.input.on_pose(test::valid_pose(1, 1, wall_now_ns() - 10'000'000), true);
  EXPECT_TRUE(in.truth.slot(0).load().has_value());
  EXPECT_FALSE(in.mailbox.target(0).load().has_value());
  ModelMailbox mailbox;
  NetworkCounters counters;
  NetworkInput no_truth(mailbox, nullptr, counters);  // without --evaluate the truth is dropped
  no_truth.on_object(test::valid_box());
  no_truth.on_pose(test::valid_pose(1, 1, wall_now_ns() - 10'000'000), true);
  EXPECT_FALSE(mailbox.target(0).load().has_value());
}

}  // namespace
}  // namespace mmt::master
