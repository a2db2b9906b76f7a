#include "common/dds/validate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tests/support/wire_samples.hpp"

namespace mmt::dds {
namespace {

using test::valid_box;
using test::valid_compound;
using test::valid_pose;
using test::vec;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(Validate, AcceptsTheSamplesMmtWrites) {
  EXPECT_EQ(check(valid_box()), nullptr);
  EXPECT_EQ(check(valid_pose(1, 1, 1000)), nullptr);
  EXPECT_EQ(check(test::valid_operator(1, 1000)), nullptr);
}

// The samples of the issue that aborted mmt-master, and one per range the model's constructors demand.
TEST(Validate, RefusesEveryObjectTheModelCouldNotBuild) {
  auto d = valid_box();
  d.restitution(5.0);
  EXPECT_NE(check(d), nullptr);
  d = valid_box();
  d.box_size(vec(0.0005, 0.0005, 0.0005));  // passes "positive", fails the model's 2 × margin
  EXPECT_NE(check(d), nullptr);
  d = valid_box(0);  // the floor's id
  EXPECT_NE(check(d), nullptr);
  d = valid_box(1u << 31);
  EXPECT_NE(check(d), nullptr);
  d = valid_box();
  d.mass(0.0);
  EXPECT_NE(check(d), nullptr);
  d.mass(kNaN);
  EXPECT_NE(check(d), nullptr);
  d = valid_box();
  d.friction(-0.1);
  EXPECT_NE(check(d), nullptr);
  d = valid_box();
  auto t = d.initial_pose();
  t.orientation().w(2.0);  // not unit
  d.initial_pose(t);
  EXPECT_NE(check(d), nullptr);
  d = valid_box();
  t = d.initial_pose();
  t.position().x(kNaN);
  d.initial_pose(t);
  EXPECT_NE(check(d), nullptr);
  d = valid_box();
  d.shape(mmt::msg::SHAPE_CONVEX_HULL);  // a hull without points
  EXPECT_NE(check(d), nullptr);
  d = valid_box();
  d.hull_points().push_back(vec(0, 0, 0));  // a box with points
  EXPECT_NE(check(d), nullptr);
}

TEST(Validate, AcceptsACompoundWhosePartsAddUp) { EXPECT_EQ(check(valid_compound()), nullptr); }

TEST(Validate, RefusesCompoundsWhosePartsDoNotAddUpOrAreTooSmall) {
  auto d = valid_compound();
  d.part_sizes({8, 7});  // one point short
  EXPECT_NE(check(d), nullptr);
  d = valid_compound();
  d.part_sizes({16});  // one part is a hull, not a compound
  EXPECT_NE(check(d), nullptr);
  d = valid_compound();
  d.part_sizes({2, 14});  // a part of two points encloses nothing
  EXPECT_NE(check(d), nullptr);
  d = valid_compound();
  d.shape(mmt::msg::SHAPE_CONVEX_HULL);  // a hull carrying part sizes
  EXPECT_NE(check(d), nullptr);
}

TEST(Validate, RefusesAbsurdPoses) {
  auto p = valid_pose(1, 1, 1000);
  p.linear_velocity(vec(30.0, 0, 0));
  EXPECT_NE(check(p), nullptr);
  p = valid_pose(1, 1, 1000);
  p.angular_velocity(vec(kNaN, 0, 0));
  EXPECT_NE(check(p), nullptr);
  p = valid_pose(1, 1, 1000);
  p.quality(1.5f);
  EXPECT_NE(check(p), nullptr);
  p.quality(std::numeric_limits<float>::quiet_NaN());
  EXPECT_NE(check(p), nullptr);
  p = valid_pose(1, 1, 0);
  EXPECT_NE(check(p), nullptr);
  p = valid_pose(1, 1, 1000);
  p.pose(test::pose_at(1e6, 0, 0));
  EXPECT_NE(check(p), nullptr);
  p = valid_pose(0, 1, 1000);
  EXPECT_NE(check(p), nullptr);
}

TEST(Validate, RefusesNonFiniteOperatorCommandsAndBrokenStatus) {
  auto o = test::valid_operator(1, 1000);
  o.device_position(vec(kNaN, 0, 0));
  EXPECT_NE(check(o), nullptr);
  o = test::valid_operator(1, 1000);
  o.force(vec(1e9, 0, 0));
  EXPECT_NE(check(o), nullptr);
  o = test::valid_operator(1, 0);
  EXPECT_NE(check(o), nullptr);
  mmt::msg::NodeStatus s;
  EXPECT_NE(check(s), nullptr);  // no node name
  s.node("master");
  EXPECT_EQ(check(s), nullptr);
  s.uptime_s(kNaN);
  EXPECT_NE(check(s), nullptr);
}

}  // namespace
}  // namespace mmt::dds
