#include "domains/controlled/tracking/pcl_tracker.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "common/error.hpp"
#include "domains/controlled/sensing/preprocess.hpp"
#include "domains/controlled/tracking/object_likelihood.hpp"
#include "domains/controlled/sim/synthetic_scene.hpp"
#include "tests/support/alloc_counter.hpp"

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

// Two boxes side by side, 1 cm apart: each tracker's input keeps its own box's surface and loses the other's.
// The hot loop's float distance and the one in common/geometry agree (inside, outside, on edges and corners).
TEST(BoxModel, FloatSurfaceDistanceIsTheGeometryOne) {
  const Eigen::Vector3d h(0.105, 0.045, 0.03);
  for (double x = -0.15; x <= 0.15; x += 0.0137)
    for (double y = -0.08; y <= 0.08; y += 0.0113)
      for (double z = -0.06; z <= 0.06; z += 0.0091) {
        const float d = box_surface_distance(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z),
                                             h.cast<float>());
        ASSERT_NEAR(d, std::abs(signed_box_distance(Eigen::Vector3d(x, y, z), h)), 1e-6) << x << " " << y << " " << z;
      }
}

// The vectorised, padded data term is Eq. 3.3 summed over the points, whatever their count (here not a multiple
// of the 16-point block), and the refinement's reach pulls in a start the likelihood's own reach cannot.
TEST(ObjectLikelihood, DataTermIsTheSumOverPointsAndTheReachPullsInAFarStart) {
  ObjectLikelihoodConfig c;
  ObjectLikelihood l(c);
  Pose truth;
  truth.position = {0.02, -0.03, 1.0};
  truth.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, 1.0, 0.3).normalized()));
  Cloud scene;
  const auto samples = sample_box_surface(c.box_size_m, 0.006);
  for (const auto& p : *samples) {
    if (p.z < 0.5f * static_cast<float>(c.box_size_m.z()) - 1e-4f) continue;  // the top face, as a camera sees it
    const Eigen::Vector3d q = truth * Eigen::Vector3d(p.x, p.y, p.z);
    scene.push_back(pcl::PointXYZ(static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z())));
  }
  scene.resize(std::min<std::size_t>(scene.size(), 187));  // 187 = 11 blocks of 16 and 11 points
  l.set_frame(scene, nullptr, nullptr);
  ASSERT_EQ(l.scene_points(), 187u);
  Pose guess = truth;
  guess.position += Eigen::Vector3d(0.004, -0.002, 0.003);
  double expected = 0;
  for (const auto& p : scene) {
    const Eigen::Vector3d q = guess.inverse() * Eigen::Vector3d(p.x, p.y, p.z);
    const double d = std::min(std::abs(signed_box_distance(q, 0.5 * c.box_size_m)), c.max_distance_m);
    expected -= std::log1p(c.coherence_weight * d * d);
  }
  EXPECT_NEAR(l.log_likelihood(guess.isometry().cast<float>()), expected, 1e-3 * std::abs(expected));

  Pose far = truth;
  far.position += truth.orientation * Eigen::Vector3d(0.0, 0.0, -0.035);  // the top face 3.5 cm below its points
  EXPECT_GT(translation_distance(l.refine(far, 8), truth), 0.01);       // beyond the 2 cm outlier distance
  EXPECT_LT(std::abs((truth.inverse() * l.refine(far, 8, 0.05)).position.z()), 0.002);  // the face's normal
}

// A box on the floor seen from above and in front, each point moved along its camera ray by the sensor's noise
// (±4 mm, as many each way), then the floor cut (11 mm): what the cut leaves of the front face's bottom is what
// the noise moved up, toward the camera. The fit leaves out the band above the floor by the ray's entry height
// (noise-free), so it stays nearer the truth; without the floor it is pulled toward the camera and tilts.
TEST(ObjectLikelihood, TheFitLeavesOutTheBandAboveTheFloorCut) {
  const Eigen::Vector3d size(0.21, 0.09, 0.06), h = 0.5 * size;
  const Eigen::Vector3d camera(0.05, -0.75, 0.65);  // world: the floor z = 0, the box's centre above the origin
  Pose sensor_in_world;  // looking at the box: z along the view, y down the image
  const Eigen::Vector3d zc = (Eigen::Vector3d(0, 0, h.z()) - camera).normalized();
  const Eigen::Vector3d xc = zc.cross(Eigen::Vector3d::UnitZ()).normalized(), yc = zc.cross(xc);
  Eigen::Matrix3d r;
  r << xc, yc, zc;
  sensor_in_world.orientation = Eigen::Quaterniond(r);
  sensor_in_world.position = camera;
  Pose box_in_world;
  box_in_world.position = {0.0, 0.0, h.z()};
  const Pose truth = sensor_in_world.inverse() * box_in_world;
  constexpr double kCutM = 0.011, kNoiseM = 0.004;
  Cloud scene;
  int parity = 0;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = -1; side <= 1; side += 2) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[axis] = side;
      const Eigen::Vector3d centre = box_in_world.position + n.cwiseProduct(h);
      if (n.dot(camera - centre) <= 0.0) continue;  // a face the camera does not see
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      for (double u = -h[a]; u <= h[a]; u += 0.003)
        for (double v = -h[b]; v <= h[b]; v += 0.003) {
          Eigen::Vector3d p = centre;
          p[a] += u, p[b] += v;
          p += (++parity % 2 ? kNoiseM : -kNoiseM) * (p - camera).normalized();
          if (p.z() < kCutM) continue;  // the floor cut, on the noisy point
          const Eigen::Vector3d q = sensor_in_world.inverse() * p;
          scene.push_back(pcl::PointXYZ(static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z())));
        }
    }
  Plane floor;  // z = 0 in the sensor frame, its normal toward the sensor
  floor.normal = sensor_in_world.orientation.conjugate() * Eigen::Vector3d::UnitZ();
  floor.d = camera.z();
  ObjectLikelihoodConfig c;
  c.box_size_m = size;
  c.max_scene_points = scene.size();
  ObjectLikelihood without(c);
  c.floor = floor;
  ObjectLikelihood with(c);
  without.set_frame(scene, nullptr, nullptr);
  with.set_frame(scene, nullptr, nullptr);
  const Pose fit = with.refine(truth, 10), biased = without.refine(truth, 10);
  const auto deg = [&](const Pose& p) { return rotation_angle(p, truth) * 180.0 / M_PI; };
  const double fit_mm = translation_distance(fit, truth) * 1e3, biased_mm = translation_distance(biased, truth) * 1e3;
  // What stays with the floor is the nearest face's own bias at the edges (0.35 mm, 0.11° here); the band halves
  // the offset and takes most of the tilt (0.73 mm, 0.38° without it).
  EXPECT_LT(fit_mm, 0.5);
  EXPECT_LT(deg(fit), 0.15);
  EXPECT_LT(fit_mm, 0.6 * biased_mm) << "without the floor " << biased_mm << " mm";
  EXPECT_LT(deg(fit), 0.4 * deg(biased)) << "without the floor " << deg(biased) << " deg";
}

TEST(BoxModel, PointsOutsideOthersKeepsEachBoxItsOwnPoints) {
  const Eigen::Vector3d a_size(0.21, 0.09, 0.06), b_size(0.12, 0.08, 0.05);
  Pose a_pose, b_pose;
  a_pose.position = {0.0, 0.0, 1.0};
  b_pose.position = {0.21 / 2 + 0.01 + 0.12 / 2, 0.0, 1.0};
  b_pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  Cloud both;
  const auto add = [&](const Eigen::Vector3d& size, const Pose& pose) {
    std::size_t n = 0;
    const auto samples = sample_box_surface(size, 0.005);  // named: `*f()` in a range-for would dangle
    for (const auto& p : *samples) {
      const Eigen::Vector3d x = pose * Eigen::Vector3d(p.x, p.y, p.z);
      both.push_back(pcl::PointXYZ(static_cast<float>(x.x()), static_cast<float>(x.y()), static_cast<float>(x.z())));
      ++n;
    }
    return n;
  };
  const std::size_t a_points = add(a_size, a_pose);
  const std::size_t b_points = add(b_size, b_pose);
  const std::vector<BoxRegion> regions{{a_pose.inverse(), a_size}, {b_pose.inverse(), b_size}};
  Cloud out;
  points_outside_others(both, regions, 0, 0.002, out);
  // All of A's own points but the few near B's turned corner, and none of B's: all lie on A.
  EXPECT_GE(out.size(), a_points - a_points / 50);
  EXPECT_LE(out.size(), a_points);
  EXPECT_GT(box_surface_fit(out, a_size, a_pose, 1e-4), 0.999);
  points_outside_others(both, regions, 1, 0.002, out);
  EXPECT_GE(out.size(), b_points - b_points / 50);
  EXPECT_LE(out.size(), b_points);
  EXPECT_GT(box_surface_fit(out, b_size, b_pose, 1e-4), 0.999);
  // Warm: the output's capacity is reused, nothing is allocated.
  test::AllocationCounter allocations;
  points_outside_others(both, regions, 0, 0.002, out);
  EXPECT_EQ(allocations.count(), 0u);
}



// The preprocessing window of a tracked box (object_window) holds every point of the box that the whole frame's
// preprocessing finds, and a tenth of the image at most; a box moving at 1.5 m/s is swept into it.
TEST(BoxModel, TheObjectsWindowKeepsEveryPointOfTheBox) {
  SyntheticConfig sc;
  sc.scenario = Scenario::Fast;
  const SyntheticScene scene(sc);
  Preprocessor pre(PreprocessConfig{0.01, Roi{}, FloorRemovalConfig{}});
  const Frame first = scene.render(0);
  ASSERT_TRUE(pre.learn(*first.cloud));
  const Eigen::Vector3d h = 0.5 * sc.box_size_m;
  const auto near_box = [&](const Cloud& c, const Pose& pose) {
    return std::lround(box_surface_fit(c, sc.box_size_m, pose, 0.02) * static_cast<double>(c.size()));
  };
  for (std::uint64_t i : {1u, 20u, 38u}) {  // 38: mid-move, at speed
    const Frame previous = scene.render(i - 1), frame = scene.render(i);
    const Eigen::Vector3d v = (frame.truth_in_sensor->position - previous.truth_in_sensor->position) * sc.intrinsics.fps;
    const PixelWindow w = object_window(sc.intrinsics, *previous.truth_in_sensor, Eigen::AlignedBox3d(-h, h), v,
                                        1.0 / sc.intrinsics.fps, 0.05);
    ASSERT_FALSE(w.empty());
    EXPECT_LT(w.area(), sc.intrinsics.width * sc.intrinsics.height / 10) << i;
    Cloud whole, windowed;
    StageTimes t;
    pre.process(*frame.cloud, whole, t);
    pre.process(*frame.cloud, w, windowed, t);
    EXPECT_GT(near_box(whole, *frame.truth_in_sensor), 100) << i;
    EXPECT_EQ(near_box(windowed, *frame.truth_in_sensor), near_box(whole, *frame.truth_in_sensor)) << i;
    EXPECT_LE(windowed.size(), whole.size()) << i;
  }
  EXPECT_TRUE(window_union(PixelWindow{0, 0, 10, 10}, PixelWindow{}).empty());  // with the whole image, the whole image
}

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
