#include "domains/controlled/sim/synthetic_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "common/error.hpp"

namespace mmt::controlled {
namespace {

SyntheticConfig noiseless(Scenario s = Scenario::Static) {
  SyntheticConfig c;
  c.scenario = s;
  c.noise_scale = 0.0;
  c.quantize_disparity = false;
  c.dropout_probability = 0.0;
  return c;
}

// Projects a sensor-frame point to its pixel index.
std::size_t pixel_of(const Intrinsics& in, const Eigen::Vector3d& p) {
  const int u = static_cast<int>(std::lround(in.fx * p.x() / p.z() + in.cx));
  const int v = static_cast<int>(std::lround(in.fy * p.y() / p.z() + in.cy));
  return static_cast<std::size_t>(v * in.width + u);
}

TEST(SyntheticScene, FrameIsAnOrganizedKinectV1Cloud) {
  const SyntheticScene scene(SyntheticConfig{});
  const Frame f = scene.render(0);
  EXPECT_EQ(f.cloud->width, 640u);
  EXPECT_EQ(f.cloud->height, 480u);
  EXPECT_FALSE(f.cloud->is_dense);
  ASSERT_TRUE(f.truth_in_sensor.has_value());
}

TEST(SyntheticScene, PixelOnTheBoxTopSeesTheTopFace) {
  const SyntheticScene scene(noiseless());
  const Frame f = scene.render(0);
  const Pose& box = *f.truth_in_sensor;
  const Eigen::Vector3d top_centre = box * Eigen::Vector3d(0, 0, 0.03);  // box frame z is up, half height 3 cm
  const auto& pt = (*f.cloud)[pixel_of(scene.config().intrinsics, top_centre)];
  ASSERT_TRUE(std::isfinite(pt.z));
  // The returned point lies on the box's top plane (within the pixel footprint).
  const Eigen::Vector3d in_box = box.inverse() * Eigen::Vector3d(pt.x, pt.y, pt.z);
  EXPECT_NEAR(in_box.z(), 0.03, 1e-6);
  EXPECT_LT(std::abs(in_box.x()), 0.01);
  EXPECT_LT(std::abs(in_box.y()), 0.01);
}

TEST(SyntheticScene, PixelBesideTheBoxSeesTheFloor) {
  const SyntheticScene scene(noiseless());
  const Frame f = scene.render(0);
  const Pose sensor_pose = scene.sensor_in_world();
  const Pose box_world = sensor_pose * *f.truth_in_sensor;
  const Eigen::Vector3d floor_point = box_world.position + Eigen::Vector3d(0, 0.25, -0.03);  // 25 cm behind, on z=0
  const auto& pt = (*f.cloud)[pixel_of(scene.config().intrinsics, sensor_pose.inverse() * floor_point)];
  ASSERT_TRUE(std::isfinite(pt.z));
  EXPECT_NEAR((sensor_pose * Eigen::Vector3d(pt.x, pt.y, pt.z)).z(), 0.0, 1e-6);
}

TEST(SyntheticScene, NoiseMatchesTheAxialModel) {
  SyntheticConfig c = noiseless();
  c.noise_scale = 1.0;
  const SyntheticScene noisy(c), clean(noiseless());
  // Depth differences on the floor near the image centre: σ(z) = 1.5 mm + 2.85e-3·z².
  double sum2 = 0, z_mean = 0;
  int n = 0;
  for (std::uint64_t k = 0; k < 4; ++k) {
    const Frame a = noisy.render(k), b = clean.render(k);
    for (int v = 400; v < 470; ++v)
      for (int u = 200; u < 440; ++u) {
        const auto& pa = (*a.cloud)[static_cast<std::size_t>(v * 640 + u)];
        const auto& pb = (*b.cloud)[static_cast<std::size_t>(v * 640 + u)];
        if (!std::isfinite(pa.z) || !std::isfinite(pb.z)) continue;
        sum2 += (pa.z - pb.z) * (pa.z - pb.z);
        z_mean += pb.z;
        ++n;
      }
  }
  ASSERT_GT(n, 1000);
  z_mean /= n;
  const double expected = 1.5e-3 + 2.85e-3 * z_mean * z_mean;
  EXPECT_NEAR(std::sqrt(sum2 / n), expected, 0.1 * expected);
}

TEST(SyntheticScene, DisparityQuantisationPutsDepthsOnTheKinectLattice) {
  SyntheticConfig c = noiseless();
  c.quantize_disparity = true;
  const Frame f = SyntheticScene(c).render(0);
  const double k = 0.125 / (525.0 * 0.075);
  for (std::size_t i = 0; i < f.cloud->size(); i += 997) {
    const float z = (*f.cloud)[i].z;
    if (!std::isfinite(z)) continue;
    const double steps = 1.0 / (k * z);
    EXPECT_NEAR(steps, std::round(steps), 1e-3) << "pixel " << i;
  }
}

TEST(SyntheticScene, SameSeedSameFrameDifferentSeedDifferentNoise) {
  SyntheticConfig c;
  const Frame a = SyntheticScene(c).render(5), b = SyntheticScene(c).render(5);
  c.seed = 2;
  const Frame d = SyntheticScene(c).render(5);
  int same = 0, differ = 0;
  for (std::size_t i = 0; i < a.cloud->size(); i += 101) {
    const float za = (*a.cloud)[i].z, zb = (*b.cloud)[i].z, zd = (*d.cloud)[i].z;
    if (std::isfinite(za)) same += (za == zb);
    if (std::isfinite(za) && std::isfinite(zd)) differ += (za != zd);
  }
  EXPECT_GT(same, 1000);
  for (std::size_t i = 0; i < a.cloud->size(); i += 101) {
    if (std::isfinite((*a.cloud)[i].z)) {
      ASSERT_EQ((*a.cloud)[i].z, (*b.cloud)[i].z);
    }
  }
  EXPECT_GT(differ, 100);
}

TEST(SyntheticScene, TranslateMovesTwentyFiveCentimetresAlongTheFloor) {
  const SyntheticScene scene(noiseless(Scenario::Translate));
  const auto& c = scene.config();
  const Pose start = scene.box_in_world(0.0), far = scene.box_in_world(c.hold_s + c.move_s + 0.1);
  EXPECT_NEAR((far.position - start.position).norm(), 0.25, 1e-9);
  EXPECT_NEAR(far.position.z(), 0.03, 1e-12);  // resting on the floor
  EXPECT_LT(rotation_angle(start, far), 1e-12);
  // Smooth: no jump between consecutive 30 Hz frames larger than the peak speed allows (π/2 · 25 cm / 3 s).
  for (int i = 1; i < 300; ++i)
    EXPECT_LT(translation_distance(scene.box_in_world(i / 30.0), scene.box_in_world((i - 1) / 30.0)),
              M_PI / 2 * 0.25 / 3.0 / 30.0 + 1e-9);
}

TEST(SyntheticScene, RotateTurnsTwentyFiveDegreesAboutTheFloorNormal) {
  const SyntheticScene scene(noiseless(Scenario::Rotate));
  const auto& c = scene.config();
  const Pose start = scene.box_in_world(0.0), far = scene.box_in_world(c.hold_s + c.move_s + 0.1);
  EXPECT_NEAR(rotation_angle(start, far) * 180 / M_PI, 25.0, 1e-9);
  EXPECT_LT(translation_distance(start, far), 1e-12);
  const Eigen::AngleAxisd aa(far.orientation * start.orientation.conjugate());
  EXPECT_NEAR(std::abs(aa.axis().z()), 1.0, 1e-9);
}

TEST(SyntheticScene, UnknownScenarioNamesTheChoices) {
  EXPECT_THROW(parse_scenario("wobble"), ConfigError);
  EXPECT_EQ(parse_scenario("rotate"), Scenario::Rotate);
}

}  // namespace
}  // namespace mmt::controlled
