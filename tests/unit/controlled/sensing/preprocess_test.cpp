#include "domains/controlled/sensing/preprocess.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/error.hpp"
#include "domains/controlled/sim/synthetic_scene.hpp"
#include "tests/support/alloc_counter.hpp"

namespace mmt::controlled {
namespace {

TEST(VoxelGrid, OutputsTheCentroidOfEachLeaf) {
  Cloud in;
  in.push_back({0.001f, 0.001f, 0.001f});
  in.push_back({0.009f, 0.009f, 0.009f});   // same 1 cm leaf as the first
  in.push_back({0.015f, 0.001f, 0.001f});   // next leaf along x
  in.push_back({NAN, 0.0f, 0.0f});          // ignored
  Cloud out;
  VoxelGrid grid(0.01);
  grid.filter(in, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_NEAR(out[0].x, 0.005f, 1e-7);
  EXPECT_NEAR(out[0].z, 0.005f, 1e-7);
  EXPECT_NEAR(out[1].x, 0.015f, 1e-7);
}

TEST(VoxelGrid, NegativeCoordinatesFallInTheirOwnLeaves) {
  Cloud in;
  in.push_back({-0.001f, 0.0f, 1.0f});
  in.push_back({0.001f, 0.0f, 1.0f});
  Cloud out;
  VoxelGrid(0.01).filter(in, out);
  EXPECT_EQ(out.size(), 2u);  // straddles x = 0: floor(), not truncation
}

TEST(VoxelGrid, ReducesADenseCloudToOnePointPerLeafAndGrowsWhenNeeded) {
  Cloud in;
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0.0f, 0.5f);
  for (int i = 0; i < 200000; ++i) in.push_back({u(rng), u(rng), u(rng)});
  Cloud out;
  VoxelGrid grid(0.05, 16);  // tiny initial table: must grow
  grid.filter(in, out);
  EXPECT_EQ(out.size(), 1000u);  // 10 x 10 x 10 leaves, all occupied
}

TEST(VoxelGrid, RepeatedFilteringDoesNotAllocateAfterWarmUp) {
  const Frame f = SyntheticScene(SyntheticConfig{}).render(0);
  VoxelGrid grid(0.015);
  Cloud out;
  grid.filter(*f.cloud, out);
  test::AllocationCounter allocations;
  for (int i = 0; i < 5; ++i) grid.filter(*f.cloud, out);
  EXPECT_EQ(allocations.count(), 0u);
}

TEST(PlaneRansac, RecoversAKnownPlaneDespiteOutliers) {
  Cloud in;
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 0.002f);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const Eigen::Vector3d n = Eigen::Vector3d(0.1, -0.8, -0.5).normalized();
  const double d = 0.9;
  for (int i = 0; i < 3000; ++i) {
    // A point on the plane: solve for y given x, z.
    const double x = u(rng), z = 1.5 + u(rng);
    const double y = -(n.x() * x + n.z() * z + d) / n.y();
    in.push_back({static_cast<float>(x), static_cast<float>(y) + noise(rng), static_cast<float>(z)});
  }
  for (int i = 0; i < 1000; ++i) in.push_back({u(rng), u(rng), 1.5f + u(rng)});  // 25 % outliers
  const auto fit = fit_plane_ransac(in, PlaneFitConfig{});
  ASSERT_TRUE(fit.has_value());
  const Plane p = fit->plane.normal.dot(n) > 0 ? fit->plane : Plane{-fit->plane.normal, -fit->plane.d};
  EXPECT_LT(std::acos(std::min(1.0, p.normal.dot(n))) * 180 / M_PI, 0.5);
  EXPECT_NEAR(p.d, d, 0.003);
}

TEST(PlaneRansac, NoPlaneInTooFewPoints) {
  Cloud in;
  in.push_back({0, 0, 1});
  EXPECT_FALSE(fit_plane_ransac(in, PlaneFitConfig{}).has_value());
}

TEST(FloorRemoval, KeepsTheBoxAndRemovesTheFloorOfASyntheticFrame) {
  const SyntheticScene scene(SyntheticConfig{});
  const Frame f = scene.render(0);
  VoxelGrid grid(0.015);
  Cloud down;
  grid.filter(*f.cloud, down);
  FloorRemoval floor(FloorRemovalConfig{});
  ASSERT_TRUE(floor.learn(down));
  // The learned floor is the true one: z = 0 in the world.
  const Pose sensor_pose = scene.sensor_in_world();
  const Eigen::Vector3d n_world = sensor_pose.orientation * floor.floor().normal;
  EXPECT_GT(n_world.z(), 0.9999);
  EXPECT_GT(floor.cut_height_m(), 0.0);
  EXPECT_LT(floor.cut_height_m(), 0.02);

  std::vector<std::uint8_t> keep;
  floor.mark_above(*f.cloud, keep);
  const Pose box = *f.truth_in_sensor;
  std::size_t kept = 0, on_box = 0, box_points = 0;
  for (std::size_t i = 0; i < f.cloud->size(); ++i) {
    const auto& p = (*f.cloud)[i];
    if (!std::isfinite(p.z)) continue;
    const Eigen::Vector3d q = (box.inverse() * Eigen::Vector3d(p.x, p.y, p.z)).cwiseAbs();
    const bool in_box = (q.array() < Eigen::Array3d(0.115, 0.055, 0.045)).all();
    box_points += in_box && q.z() < 0.035;
    if (keep[i]) {
      ++kept;
      on_box += in_box;
    }
  }
  EXPECT_GT(kept, 1000u);
  EXPECT_GT(static_cast<double>(on_box) / static_cast<double>(kept), 0.99);  // what is kept is the box
  EXPECT_GT(static_cast<double>(kept) / static_cast<double>(box_points), 0.7);  // most of the box survives the cut
}

// The branch-free, squared form of the range-aware cut keeps exactly the points the written-out rule keeps:
// height > max(cut, k·σ(z)·|n·p|/|p|), with σ(z)² = (a + b·z²)² + (q·z²)²/12.
TEST(FloorRemoval, TheVectorisedCutIsTheRangeAwareRule) {
  SyntheticConfig sc;
  sc.scenario = Scenario::Translate;
  const SyntheticScene scene(sc);
  const Frame f = scene.render(40);
  VoxelGrid grid(0.015);
  Cloud down;
  grid.filter(*f.cloud, down);
  const FloorRemovalConfig c;
  FloorRemoval floor(c);
  ASSERT_TRUE(floor.learn(down));
  std::vector<std::uint8_t> keep;
  const std::size_t kept = floor.mark_above(*f.cloud, keep);
  const Eigen::Vector3d n = floor.floor().normal;
  std::size_t expected = 0;
  for (std::size_t i = 0; i < f.cloud->size(); ++i) {
    const auto& p = (*f.cloud)[i];
    bool above = false;
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) {
      const Eigen::Vector3d x(p.x, p.y, p.z);
      const double h = floor.floor().signed_distance(x);
      const double z2 = x.z() * x.z();
      const double sigma = std::hypot(c.axial_noise_a_m + c.axial_noise_b_per_m * z2,
                                      c.quantization_per_m / std::sqrt(12.0) * z2);
      above = h > std::max(floor.cut_height_m(), c.noise_sigmas * sigma * std::abs(n.dot(x)) / x.norm());
    }
    expected += above;
    // Float against double: a point within a micrometre of the cut may go either way.
    if (above != (keep[i] != 0)) {
      const Eigen::Vector3d x(p.x, p.y, p.z);
      EXPECT_LT(std::abs(floor.floor().signed_distance(x) - floor.cut_height_m()), 1e-4) << i;
    }
  }
  EXPECT_GT(kept, 1000u);
  EXPECT_NEAR(static_cast<double>(kept), static_cast<double>(expected), 3.0);
}

}  // namespace
}  // namespace mmt::controlled
