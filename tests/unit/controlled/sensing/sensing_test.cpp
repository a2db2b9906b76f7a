// Preprocessing stages (ROI, timing), the floor/object split against a full RANSAC segmentation on real Kinect
// frames, the synthetic scenarios, and the environment frame's round trips.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/segmentation/sac_segmentation.h>

#include "common/error.hpp"
#include "domains/controlled/sensing/preprocess.hpp"
#include "domains/controlled/sim/synthetic_scene.hpp"
#include "tests/unit/controlled/sensing/sensing_support.hpp"

namespace mmt::controlled {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(Preprocessor, RoiCropKeepsOnlyPointsInsideAndTimesEveryStage) {
  const Frame f = SyntheticScene(SyntheticConfig{}).render(0);
  PreprocessConfig c;
  Preprocessor all(c);
  ASSERT_TRUE(all.learn(*f.cloud));
  c.roi = parse_roi("-0.05,0.5,-1,1,0,3");
  Preprocessor cropped(c);
  ASSERT_TRUE(cropped.learn(*f.cloud));
  Cloud a, b;
  StageTimes t;
  all.process(*f.cloud, a, t);
  cropped.process(*f.cloud, b, t);
  EXPECT_GT(t.roi_ns, 0);
  EXPECT_GT(t.floor_ns, 0);
  EXPECT_GT(t.voxel_ns, 0);
  ASSERT_GT(b.size(), 10u);
  EXPECT_LT(b.size(), a.size());
  for (const auto& p : b.points) EXPECT_GE(p.x, -0.05f - 0.015f);  // centroids of leaves cut at the ROI edge
}

TEST(Preprocessor, RoiSpecsAreValidated) {
  EXPECT_THROW(parse_roi("1,2,3"), ConfigError);
  EXPECT_THROW(parse_roi("0,1,0,1,2,1"), ConfigError);  // z max below z min
  EXPECT_THROW(parse_roi("0,1,0,1,0,x"), ConfigError);
  EXPECT_THROW(parse_roi("0,1,0,1,0,1,5"), ConfigError);
  const Roi r = parse_roi("-1,1,-2,2,0.4,3");
  EXPECT_FLOAT_EQ(r.min.y(), -2.0f);
  EXPECT_FLOAT_EQ(r.max.z(), 3.0f);
}

// The pipeline's floor (RANSAC on the downsampled first frame, then the range-aware height cut at full
// resolution) against PCL's RANSAC plane segmentation on every point of the frame: the planes agree and the
// split agrees point by point.
void expect_split_matches_full_ransac(const std::string& file) {
  SKIP_WITHOUT_DATA(file);
  auto frame = std::make_shared<Cloud>();
  ASSERT_EQ(pcl::io::loadPCDFile(test_support::shared_data(file).string(), *frame), 0);
  Preprocessor pre(PreprocessConfig{});
  ASSERT_TRUE(pre.learn(*frame)) << file;

  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setModelType(pcl::SACMODEL_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(0.01);
  seg.setMaxIterations(500);
  seg.setOptimizeCoefficients(true);
  Cloud::Ptr finite = std::make_shared<Cloud>();
  for (const auto& p : frame->points)
    if (std::isfinite(p.z)) finite->push_back(p);
  seg.setInputCloud(finite);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients model;
  seg.segment(inliers, model);
  ASSERT_GT(inliers.indices.size(), finite->size() / 5) << file;
  Plane ref{Eigen::Vector3d(model.values[0], model.values[1], model.values[2]), model.values[3]};
  ref.d /= ref.normal.norm();
  ref.normal.normalize();
  ref = ref.facing(Eigen::Vector3d::Zero());
  const Plane& ours = pre.floor().floor();
  EXPECT_LT(std::acos(std::min(1.0, ours.normal.dot(ref.normal))), 2 * kDeg) << file;
  EXPECT_NEAR(ours.d, ref.d, 0.01) << file;

  std::vector<std::uint8_t> above;
  pre.floor().mark_above(*finite, above);
  std::vector<std::uint8_t> inlier(finite->size(), 0);
  for (int i : inliers.indices) inlier[static_cast<std::size_t>(i)] = 1;
  std::size_t floor_kept = 0, high = 0, high_kept = 0;
  for (std::size_t i = 0; i < finite->size(); ++i) {
    floor_kept += inlier[i] && above[i];
    const double h = ref.signed_distance((*finite)[i].getVector3fMap().cast<double>());
    if (h > 0.03) {
      ++high;
      high_kept += above[i];
    }
  }
  EXPECT_LT(static_cast<double>(floor_kept) / static_cast<double>(inliers.indices.size()), 0.01)
      << file << ": RANSAC floor points kept as object";
  ASSERT_GT(high, 0u) << file << ": nothing above the floor";
  EXPECT_GT(static_cast<double>(high_kept) / static_cast<double>(high), 0.99)
      << file << ": points 3 cm above the floor removed";
}

TEST(FloorSplitOnRealFrames, MatchesFullRansacOnTheMilkScene) {
  expect_split_matches_full_ransac("pcl-milk-scene/milk_cartoon_all_small_clorox.pcd");
}
TEST(FloorSplitOnRealFrames, MatchesFullRansacOnTheGrabberSequence) {
  expect_split_matches_full_ransac("pcl-grabber-sequence/pcd/frame_20121214T142255.814212.pcd");
}
TEST(FloorSplitOnRealFrames, MatchesFullRansacOnTheMosdTable) { expect_split_matches_full_ransac("mosd-boxes/test0.pcd"); }

SyntheticScene scene_for(Scenario s) {
  SyntheticConfig c;
  c.scenario = s;
  return SyntheticScene(c);
}

TEST(SyntheticScenarios, CombinedTranslates15cmWhileYawing40Degrees) {
  const SyntheticScene s = scene_for(Scenario::Combined);
  const Pose a = s.box_in_world(0.0), b = s.box_in_world(s.config().hold_s + s.config().move_s + 0.1);
  EXPECT_NEAR(translation_distance(a, b), 0.15, 1e-6);
  EXPECT_NEAR(rotation_angle(a, b), 40 * kDeg, 1e-6);
}

TEST(SyntheticScenarios, FastMoves30cmInHalfASecond) {
  const SyntheticScene s = scene_for(Scenario::Fast);
  const double t0 = s.config().hold_s;
  EXPECT_NEAR(translation_distance(s.box_in_world(t0), s.box_in_world(t0 + 0.5)), 0.30, 1e-6);
}

TEST(SyntheticScenarios, FasterMoves30cmInAThirdOfASecondAtUpTo1point5MetresPerSecond) {
  const SyntheticScene s = scene_for(Scenario::Faster);
  const double t0 = s.config().hold_s, move = s.config().faster_move_s, dt = 1e-3;
  EXPECT_NEAR(translation_distance(s.box_in_world(t0), s.box_in_world(t0 + move)), 0.30, 1e-6);
  const double mid = t0 + 0.5 * move;
  const double v = translation_distance(s.box_in_world(mid - dt), s.box_in_world(mid + dt)) / (2 * dt);
  EXPECT_NEAR(v, 1.47, 0.01);
}

TEST(SyntheticScenarios, OcclusionBarHidesUpToAboutFortyPercentOfTheBox) {
  SyntheticConfig c;
  c.scenario = Scenario::Occlusion;
  c.noise_scale = 0;
  c.dropout_probability = 0;
  const SyntheticScene occluded(c);
  c.scenario = Scenario::Static;
  const SyntheticScene clear(c);
  const auto box_pixels = [](const SyntheticScene& s, std::uint64_t i) {
    const Frame f = s.render(i);
    const Pose to_box = f.truth_in_sensor->inverse();
    const Eigen::Vector3d half = 0.5 * s.config().box_size_m + Eigen::Vector3d::Constant(0.003);
    int n = 0;
    for (const auto& p : f.cloud->points)
      if (std::isfinite(p.z)) n += ((to_box * p.getVector3fMap().cast<double>()).cwiseAbs().array() < half.array()).all();
    return n;
  };
  const double visible = box_pixels(clear, 0);
  double most_hidden = 0;
  for (std::uint64_t i = 0; i < 150; i += 5)
    most_hidden = std::max(most_hidden, 1.0 - box_pixels(occluded, i) / visible);
  EXPECT_GT(most_hidden, 0.25);
  EXPECT_LT(most_hidden, 0.45);
  EXPECT_NEAR(1.0 - box_pixels(occluded, 0) / visible, 0.0, 0.02) << "the bar starts beside the box";
}

TEST(SyntheticScenarios, TwoObjectsRendersASecondStaticBox) {
  const SyntheticScene s = scene_for(Scenario::TwoObjects);
  ASSERT_TRUE(s.second_box_in_world().has_value());
  EXPECT_FALSE(scene_for(Scenario::Static).second_box_in_world().has_value());
  const Frame f = s.render(0);
  const Pose second = s.sensor_in_world().inverse() * *s.second_box_in_world();
  const Eigen::Vector3d half = 0.5 * s.config().second_box_size_m + Eigen::Vector3d::Constant(0.01);
  int on_second = 0;
  for (const auto& p : f.cloud->points)
    if (std::isfinite(p.z))
      on_second += ((second.inverse() * p.getVector3fMap().cast<double>()).cwiseAbs().array() < half.array()).all();
  EXPECT_GT(on_second, 300);
}

TEST(SyntheticScenarios, EdgeHolesOpenAtDepthDiscontinuitiesOnly) {
  SyntheticConfig c;
  c.dropout_probability = 0;
  c.edge_hole_jump_m = 0;
  const Frame without = SyntheticScene(c).render(0);
  c.edge_hole_jump_m = 0.02;
  const Frame with = SyntheticScene(c).render(0);
  int holes = 0, holes_off_edges = 0;
  const int w = 640;
  for (int v = 1; v < 479; ++v)
    for (int u = 1; u < w - 1; ++u) {
      const auto i = static_cast<std::size_t>(v * w + u);
      if (!std::isfinite((*without.cloud)[i].z) || std::isfinite((*with.cloud)[i].z)) continue;
      ++holes;
      float step = 0;
      for (std::size_t j : {i - 1, i + 1, i - w, i + w})
        if (std::isfinite((*without.cloud)[j].z)) step = std::max(step, (*without.cloud)[i].z - (*without.cloud)[j].z);
      holes_off_edges += step < 0.01f;
    }
  EXPECT_GT(holes, 50);
  EXPECT_EQ(holes_off_edges, 0);
}

TEST(SyntheticScenarios, UnknownNamesListTheValidOnes) {
  try {
    parse_scenario("wobble");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("two-objects"), std::string::npos) << e.what();
  }
  for (const char* n : {"static", "translate", "rotate", "combined", "fast", "faster", "occlusion", "two-objects"})
    EXPECT_STREQ(scenario_name(parse_scenario(n)), n);
}

// §3.5.5: the environment frame from the floor normal and a chosen origin — floor points land on z = 0, the
// chosen origin (projected onto the floor) at 0, and sensor → environment → sensor is the identity.
TEST(EnvironmentFrame, ConfigurableOriginRoundTrips) {
  const SyntheticScene s(SyntheticConfig{});
  Preprocessor pre(PreprocessConfig{});
  ASSERT_TRUE(pre.learn(*s.render(0).cloud));
  const Plane floor = pre.floor().floor();
  const Eigen::Vector3d origin(0.1, 0.3, 1.2);
  const Pose env = sensor_in_environment(floor, origin);
  const Eigen::Vector3d o = env * origin;
  EXPECT_NEAR(o.x(), 0.0, 1e-9);
  EXPECT_NEAR(o.y(), 0.0, 1e-9);
  EXPECT_NEAR(o.z(), floor.signed_distance(origin), 1e-9);
  const Eigen::Vector3d on_floor = origin - floor.signed_distance(origin) * floor.normal + Eigen::Vector3d(0.2, 0, 0);
  EXPECT_NEAR((env * (on_floor - floor.signed_distance(on_floor) * floor.normal)).z(), 0.0, 1e-9);
  const Eigen::Vector3d p(0.3, -0.1, 0.8);
  EXPECT_LT((env.inverse() * (env * p) - p).norm(), 1e-12);
  // Without an origin it is where the optical axis meets the floor; in the synthetic scene that is the world
  // origin, so the estimated environment frame reproduces the world frame the scene was built in.
  const Pose env0 = sensor_in_environment(floor);
  const Pose sensor_pose = s.sensor_in_world();
  const Eigen::Vector3d q(0.05, 0.02, 1.0);
  EXPECT_LT((env0 * q - sensor_pose * q).norm(), 0.01);
}

}  // namespace
}  // namespace mmt::controlled
