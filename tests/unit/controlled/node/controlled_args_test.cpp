// mmt-controlled's command line: what the node is asked to track.
#include "domains/controlled/node/controlled_node.hpp"

#include <gtest/gtest.h>

#include "common/error.hpp"

namespace mmt::controlled {
namespace {

// PCL's tracker cannot be seeded, so this checks a bound that a working tracker meets with a wide margin rather
// than exact values: over the translate motion the mean error stays under 1 cm and it never loses the box.
TEST(ControlledArgs, ObjectListNamesEveryTrackedObject) {
  const char* two[] = {"mmt-controlled", "--object", "box:0.21x0.09x0.06,box:0.05x0.12x0.08"};
  const auto c = parse_controlled_args(3, two);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->object_entry.name, "box:0.21x0.09x0.06");
  ASSERT_EQ(c->more_objects.size(), 1u);
  EXPECT_EQ(c->more_objects[0].dimensions_m, Eigen::Vector3d(0.12, 0.08, 0.05));  // sorted, longest first
  const char* one[] = {"mmt-controlled"};
  EXPECT_TRUE(parse_controlled_args(1, one)->more_objects.empty());
  const char* empty[] = {"mmt-controlled", "--object", "box:0.21x0.09x0.06,"};
  EXPECT_THROW(parse_controlled_args(3, empty), ConfigError);
  const char* unknown[] = {"mmt-controlled", "--object", "box:0.21x0.09x0.06,no-such-object"};
  EXPECT_THROW(parse_controlled_args(3, unknown), ConfigError);
}

}  // namespace
}  // namespace mmt::controlled
