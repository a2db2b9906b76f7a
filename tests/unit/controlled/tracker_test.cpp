#include "domains/controlled/pcl_tracker.hpp"

#include <gtest/gtest.h>

#include "common/error.hpp"
#include "domains/controlled/controlled_node.hpp"
#include "domains/controlled/preprocess.hpp"
#include "domains/controlled/synthetic_scene.hpp"

namespace mmt::controlled {
namespace {

TEST(BoxModel, SurfaceSamplesLieOnTheFaces) {
  const Eigen::Vector3d size(0.21, 0.09, 0.06);
  const auto cloud = sample_box_surface(size, 0.005);
  ASSERT_GT(cloud->size(), 1000u);
  Cloud shifted = *cloud;
  EXPECT_DOUBLE_EQ(box_surface_fit(shifted, size, Pose{}, 1e-6), 1.0);
  Pose off;
  off.position = {0.0, 0.0, 0.02};
  EXPECT_LT(box_surface_fit(shifted, size, off, 0.005), 0.9);
}

TEST(BoxObject, ParsesAndSortsEdges) {
  const Eigen::Vector3d s = parse_box_object("box:0.06x0.21x0.09");
  EXPECT_DOUBLE_EQ(s.x(), 0.21);
  EXPECT_DOUBLE_EQ(s.y(), 0.09);
  EXPECT_DOUBLE_EQ(s.z(), 0.06);
  EXPECT_THROW(parse_box_object("box:0.2x0.1"), ConfigError);
  EXPECT_THROW(parse_box_object("box:0.2x0.1xabc"), ConfigError);
  EXPECT_THROW(parse_box_object("box:0.2x0.1x-3"), ConfigError);
  EXPECT_THROW(parse_box_object("teapot"), ConfigError);
}

// PCL's tracker cannot be seeded, so this checks a bound that a working tracker meets with a wide margin rather
// than exact values: over the translate motion the mean error stays under 1 cm and it never loses the box.
TEST(PclKldTracker, FollowsTheTranslatingBox) {
  SyntheticConfig sc;
  sc.scenario = Scenario::Translate;
  const SyntheticScene scene(sc);
  PclKldConfig tc;
  VoxelGrid grid(tc.leaf_m);
  FloorRemoval floor(FloorRemovalConfig{});
  const Frame first = scene.render(0);
  Cloud down;
  grid.filter(*first.cloud, down);
  ASSERT_TRUE(floor.learn(down));
  PclKldTracker tracker(tc);
  tracker.reset(*first.truth_in_sensor);
  std::vector<std::uint8_t> keep;
  double sum = 0, worst = 0;
  int n = 0;
  for (std::uint64_t i = 30; i < 150; i += 1) {  // the movement: 1 s .. 5 s
    const Frame f = scene.render(i);
    floor.mark_above(*f.cloud, keep);
    Cloud obj;
    grid.filter(*f.cloud, keep, obj);
    const TrackResult r = tracker.update(TrackerInput{obj, f.cloud.get(), &sc.intrinsics, 0});
    const double e = translation_distance(r.pose_in_sensor, *f.truth_in_sensor);
    sum += e;
    worst = std::max(worst, e);
    ++n;
    EXPECT_GT(r.particles, 0);
  }
  EXPECT_LT(sum / n, 0.010);
  EXPECT_LT(worst, 0.040);
}

}  // namespace
}  // namespace mmt::controlled
