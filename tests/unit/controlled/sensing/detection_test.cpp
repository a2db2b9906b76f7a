#include "domains/controlled/sensing/detection.hpp"

#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/kdtree/kdtree_flann.h>

#include "domains/controlled/sensing/object_library.hpp"
#include "domains/controlled/sensing/preprocess.hpp"
#include "domains/controlled/sim/synthetic_scene.hpp"
#include "tests/unit/controlled/sensing/sensing_support.hpp"

namespace mmt::controlled {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Floor learned as the pipeline does: RANSAC on the downsampled first frame.
FloorRemoval learn_floor(const Cloud& frame) {
  Preprocessor pre(PreprocessConfig{});
  EXPECT_TRUE(pre.learn(frame));
  return pre.floor();
}

std::optional<Detection> detect(const Cloud& frame, const DetectionConfig& config = {}) {
  const FloorRemoval floor = learn_floor(frame);
  return detect_box(frame, floor.floor(), floor.cut_height_m(), config);
}

TEST(Detection, FindsTheSyntheticBoxWithin5mmAnd3Degrees) {
  for (double yaw : {15.0, -40.0, 70.0}) {
    SyntheticConfig c;
    c.box_start_yaw_deg = yaw;
    const Frame f = SyntheticScene(c).render(0);
    DetectionConfig dc;
    dc.expected_size = c.box_size_m;
    const auto d = detect(*f.cloud, dc);
    ASSERT_TRUE(d.has_value()) << yaw;
    EXPECT_LT(translation_distance(d->box.pose, *f.truth_in_sensor), 0.005) << yaw << ": " << d->describe();
    EXPECT_LT(box_rotation_angle(d->box.pose, *f.truth_in_sensor), 3 * kDeg) << yaw;
    EXPECT_TRUE(d->size_matches) << d->describe();
  }
}

TEST(Detection, FindsEveryLibraryBoxAndItsSize) {
  const ObjectLibrary lib = ObjectLibrary::load(std::filesystem::path(MMT_SOURCE_DIR) / "domains/controlled/sensing/objects.yaml");
  for (const ObjectEntry& e : lib.entries()) {
    SyntheticConfig c;
    c.box_size_m = e.dimensions_m;
    const Frame f = SyntheticScene(c).render(0);
    DetectionConfig dc;
    dc.expected_size = e.dimensions_m;
    const auto d = detect(*f.cloud, dc);
    ASSERT_TRUE(d.has_value()) << e.name;
    EXPECT_LT(translation_distance(d->box.pose, *f.truth_in_sensor), 0.005) << e.name << ": " << d->describe();
    EXPECT_LT(box_rotation_angle(d->box.pose, *f.truth_in_sensor), 3 * kDeg) << e.name;
    EXPECT_LT((d->box.size - e.dimensions_m).cwiseAbs().maxCoeff(), 0.012) << e.name << ": " << d->describe();
  }
}

// Re-detection is tried every frame while an object is lost: the hidden scenario's panel (70 x 60 cm, the box
// behind it) is passed over before any fit, and the box is found as before once it shows again.
TEST(Detection, ReDetectionPassesOverAClusterThatCannotBeTheObject) {
  SyntheticConfig c;
  c.scenario = Scenario::Hidden;
  const SyntheticScene scene(c);
  const FloorRemoval floor = learn_floor(*scene.render(0).cloud);
  DetectionConfig dc;
  dc.expected_size = c.box_size_m;
  const Frame hidden = scene.render(75);
  const auto panel = detect_box(*hidden.cloud, floor.floor(), floor.cut_height_m(), dc);
  ASSERT_TRUE(panel.has_value());
  EXPECT_FALSE(panel->size_matches) << panel->describe();
  dc.skip_unlike_clusters = true;
  EXPECT_FALSE(detect_box(*hidden.cloud, floor.floor(), floor.cut_height_m(), dc).has_value());
  const Frame shown = scene.render(95);
  const auto box = detect_box(*shown.cloud, floor.floor(), floor.cut_height_m(), dc);
  ASSERT_TRUE(box.has_value());
  EXPECT_TRUE(box->size_matches) << box->describe();
  EXPECT_LT(translation_distance(box->box.pose, *shown.truth_in_sensor), 0.005) << box->describe();
}

TEST(Detection, ReportsASizeMismatchWithTheLibraryEntry) {
  const Frame f = SyntheticScene(SyntheticConfig{}).render(0);
  DetectionConfig dc;
  dc.expected_size = Eigen::Vector3d(0.30, 0.20, 0.10);
  const auto d = detect(*f.cloud, dc);
  ASSERT_TRUE(d.has_value());
  EXPECT_FALSE(d->size_matches);
  EXPECT_GT(d->size_error_m, 0.05);
  // The message names what was sought, the candidates with their sizes, and the fixes.
  const std::string why = d->mismatch("ycb-x", *dc.expected_size);
  EXPECT_NE(why.find("'ycb-x' (0.300 x 0.200 x 0.100 m)"), std::string::npos) << why;
  ASSERT_FALSE(d->best.empty());
  EXPECT_NEAR(d->best.front().size.x(), 0.21, 0.02);
  EXPECT_NE(why.find("0.2"), std::string::npos) << why;
  EXPECT_NE(why.find("--accept-size-mismatch"), std::string::npos) << why;
}

TEST(Detection, PrefersTheClusterNearTheExpectedPlace) {
  SyntheticConfig c;
  c.scenario = Scenario::TwoObjects;
  const SyntheticScene scene(c);
  const Frame f = scene.render(0);
  const Pose second = scene.sensor_in_world().inverse() * *scene.second_box_in_world();
  DetectionConfig dc;
  dc.expected_position_in_sensor = second.position;
  dc.search_radius_m = 0.1;
  const auto d = detect(*f.cloud, dc);
  ASSERT_TRUE(d.has_value());
  EXPECT_LT(translation_distance(d->box.pose, second), 0.005) << d->describe();
  dc.expected_position_in_sensor = f.truth_in_sensor->position;
  EXPECT_LT(translation_distance(detect(*f.cloud, dc)->box.pose, *f.truth_in_sensor), 0.005);
}

TEST(Detection, NothingAboveAnEmptyFloor) {
  SyntheticConfig c;
  c.box_start_m = {5.0, 5.0, 0.0};  // out of view
  EXPECT_FALSE(detect(*SyntheticScene(c).render(0).cloud).has_value());
}

TEST(OrientedBox, PcaBoxOfABoxSurfaceIsTheBox) {
  ObjectEntry e;
  e.dimensions_m = {0.2, 0.1, 0.05};
  Cloud::Ptr model = sample_model_cloud(e, 0.003);
  const Eigen::Isometry3d t = Eigen::Translation3d(0.1, -0.2, 1.0) * Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 1, 0).normalized());
  for (auto& p : model->points) p.getVector3fMap() = (t * p.getVector3fMap().cast<double>()).cast<float>();
  const OrientedBox box = fit_oriented_box(*model);
  EXPECT_LT((box.size - e.dimensions_m).cwiseAbs().maxCoeff(), 3e-3) << box.size.transpose();
  EXPECT_LT(translation_distance(box.pose, Pose::from_isometry(t)), 2e-3);
  EXPECT_LT(box_rotation_angle(box.pose, Pose::from_isometry(t)), 1 * kDeg);
}

Cloud load(const std::string& relative) {
  Cloud c;
  EXPECT_EQ(pcl::io::loadPCDFile(test_support::shared_data(relative).string(), c), 0) << relative;
  return c;
}

// The milk crop is an exact cut of the scene frame: detection, told only the carton's size, must land on it.
TEST(DetectionOnRealFrames, LandsOnTheMilkCartonCrop) {
  SKIP_WITHOUT_DATA("pcl-milk-scene/milk_cartoon_all_small_clorox.pcd");
  const Cloud scene = load("pcl-milk-scene/milk_cartoon_all_small_clorox.pcd");
  const Cloud::Ptr crop = std::make_shared<Cloud>(load("pcl-milk-scene/milk.pcd"));
  const FloorRemoval floor = learn_floor(scene);
  DetectionConfig dc;
  dc.expected_size = fit_box_on_floor(*crop, floor.floor()).size;
  const auto d = detect_box(scene, floor.floor(), floor.cut_height_m(), dc);
  ASSERT_TRUE(d.has_value());
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(crop);
  std::vector<int> idx(1);
  std::vector<float> d2(1);
  std::size_t on_crop = 0;
  for (const auto& p : d->points->points) on_crop += tree.nearestKSearch(p, 1, idx, d2) == 1 && d2[0] < 1e-6f;
  const double precision = static_cast<double>(on_crop) / static_cast<double>(d->points->size());
  const double recall = static_cast<double>(on_crop) / static_cast<double>(crop->size());
  EXPECT_GT(precision, 0.9) << d->describe();
  EXPECT_GT(recall, 0.7) << d->describe();
  EXPECT_TRUE(d->size_matches) << d->describe();
}

// mOSD test0–test3: the same cereal box (label 20) in four poses. Its size is measured once from the labelled
// points of test0; detection must then find that box in every frame with consistent dimensions.
TEST(DetectionOnRealFrames, FindsTheSameMosdBoxInEveryPoseWithConsistentSize) {
  SKIP_WITHOUT_DATA("mosd-boxes/test0.pcd");
  const auto load_labelled = [](int i) {
    pcl::PointCloud<pcl::PointXYZL> c;
    EXPECT_EQ(pcl::io::loadPCDFile(test_support::shared_data("mosd-boxes/test" + std::to_string(i) + ".pcd").string(), c), 0);
    return c;
  };
  const auto xyz = [](const pcl::PointCloud<pcl::PointXYZL>& in, int label) {
    Cloud out;
    for (const auto& p : in.points)
      if (label < 0 || static_cast<int>(p.label) == label) out.push_back(pcl::PointXYZ(p.x, p.y, p.z));
    return out;
  };
  const auto first = load_labelled(0);
  const Cloud first_scene = xyz(first, -1);
  const FloorRemoval first_floor = learn_floor(first_scene);
  DetectionConfig dc;
  dc.expected_size = fit_box_on_floor(xyz(first, 20), first_floor.floor()).size;
  std::vector<Eigen::Vector3d> sizes;
  for (int i = 0; i < 4; ++i) {
    const auto labelled = load_labelled(i);
    const Cloud scene = xyz(labelled, -1);
    const FloorRemoval floor = learn_floor(scene);
    const auto d = detect_box(scene, floor.floor(), floor.cut_height_m(), dc);
    ASSERT_TRUE(d.has_value()) << "test" << i;
    // The box found is the labelled box: its centre lies inside the labelled points' bounding box.
    const OrientedBox truth = fit_box_on_floor(xyz(labelled, 20), floor.floor());
    EXPECT_LT(translation_distance(d->box.pose, truth.pose), 0.03) << "test" << i << ": " << d->describe();
    sizes.push_back(d->box.size);
  }
  for (const auto& s : sizes)
    EXPECT_LT((s - sizes[0]).cwiseAbs().maxCoeff(), 0.02) << s.transpose() << " vs " << sizes[0].transpose();
}

}  // namespace
}  // namespace mmt::controlled
