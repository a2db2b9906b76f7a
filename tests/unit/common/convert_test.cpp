// The wire mappings both nodes share (common/dds/convert.hpp): what the controlled node writes, the master reads
// back unchanged.
#include "common/dds/convert.hpp"

#include <gtest/gtest.h>

#include "tests/support/wire_samples.hpp"

namespace mmt::dds {
namespace {

TEST(WireConvert, SymmetryRoundTrips) {
  for (const Symmetry s : {Symmetry::None, Symmetry::Box, Symmetry::Axial}) EXPECT_EQ(from_wire(to_wire(s)), s);
  EXPECT_EQ(to_wire(Symmetry::Axial), mmt::msg::SYMMETRY_AXIAL);
}

TEST(WireConvert, ConvexPartsRoundTrip) {
  const mmt::msg::ObjectDescriptor compound = test::valid_compound();
  const auto parts = parts_from_wire(compound);
  ASSERT_EQ(parts.size(), 2u);
  EXPECT_EQ(parts[1].size(), 8u);
  EXPECT_EQ(parts[1][1], Eigen::Vector3d(-0.035, -0.045, -0.025));
  mmt::msg::ObjectDescriptor again;
  set_parts(again, parts);
  EXPECT_EQ(again.shape(), mmt::msg::SHAPE_COMPOUND);
  EXPECT_EQ(again.hull_points(), compound.hull_points());
  EXPECT_EQ(again.part_sizes(), compound.part_sizes());

  mmt::msg::ObjectDescriptor hull;  // one part: a hull, no part sizes
  set_parts(hull, {parts[0]});
  EXPECT_EQ(hull.shape(), mmt::msg::SHAPE_CONVEX_HULL);
  EXPECT_TRUE(hull.part_sizes().empty());
  EXPECT_EQ(parts_from_wire(hull), std::vector<std::vector<Eigen::Vector3d>>{parts[0]});

  mmt::msg::ObjectDescriptor box;  // none: a box
  set_parts(box, {});
  EXPECT_EQ(box.shape(), mmt::msg::SHAPE_BOX);
  EXPECT_TRUE(parts_from_wire(box).empty());
}

}  // namespace
}  // namespace mmt::dds
