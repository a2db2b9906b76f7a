#include "domains/controlled/tracking/distance_field.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "common/geometry.hpp"
#include "tests/unit/controlled/sensing/sensing_support.hpp"

namespace mmt::controlled {
namespace {

// Brute force over every triangle, signed by the box's own inside test: the field must agree to the
// interpolation's error (a fraction of a cell) within the band, and hold the band beyond it.
TEST(DistanceField, AgreesWithBruteForceOnABox) {
  const Eigen::Vector3d size(0.12, 0.08, 0.05);
  const TriangleMesh box = box_mesh(size);
  const DistanceField field(box, 0.0025, 0.02);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  int within = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    double brute = 1e9;
    for (const auto& f : box.faces)
      brute = std::min(brute, point_triangle_distance(p, box.vertices[static_cast<std::size_t>(f[0])],
                                                     box.vertices[static_cast<std::size_t>(f[1])],
                                                     box.vertices[static_cast<std::size_t>(f[2])]));
    const double exact = signed_box_distance(p, 0.5 * size);
    ASSERT_NEAR(std::abs(exact), brute, 1e-9);  // the brute force itself
    const float d = field.signed_distance(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
    if (std::abs(exact) < 0.018) {
      EXPECT_NEAR(d, exact, 0.0015) << p.transpose();  // trilinear across a corner's kink: under a cell
      ++within;
    } else {
      EXPECT_GE(std::abs(d), 0.015f) << p.transpose();
    }
  }
  EXPECT_GT(within, 500);
}

TEST(DistanceField, GradientPointsAwayFromTheSurface) {
  const TriangleMesh box = box_mesh({0.12, 0.08, 0.05});
  const DistanceField field(box, 0.0025, 0.02);
  Eigen::Vector3f g;
  const float above = field.signed_distance(Eigen::Vector3f(0.01f, 0.0f, 0.035f), g);
  EXPECT_NEAR(above, 0.01f, 0.001f);
  EXPECT_NEAR(g.z(), 1.0f, 0.05f);
  const float inside = field.signed_distance(Eigen::Vector3f(0.0f, 0.035f, 0.0f), g);
  EXPECT_NEAR(inside, -0.005f, 0.001f);
  EXPECT_NEAR(g.y(), 1.0f, 0.05f);  // towards the nearest face, out of the box
}

// The non-convex bracket: the inner corner's cells are outside, its arms' inside (the sign from row parity).
TEST(DistanceField, SignsTheBracketsInnerCornerAsOutside) {
  SKIP_WITHOUT_DATA("meshes");
  const TriangleMesh bracket = load_mesh(test_support::shared_data("meshes/l_bracket.obj"));
  const DistanceField field(bracket, 0.0025, 0.02);
  const Eigen::AlignedBox3d b = bracket.bounds();
  // The L's two arms meet at the bounding box's min x, min y corner (its README: arms along x and y).
  const Eigen::Vector3d in_arm = b.min() + Eigen::Vector3d(0.07, 0.0175, 0.025);
  const Eigen::Vector3d in_notch = b.max() - Eigen::Vector3d(0.02, 0.02, 0.025);
  EXPECT_LT(field.signed_distance(static_cast<float>(in_arm.x()), static_cast<float>(in_arm.y()),
                                  static_cast<float>(in_arm.z())), 0.0f);
  EXPECT_GT(field.signed_distance(static_cast<float>(in_notch.x()), static_cast<float>(in_notch.y()),
                                  static_cast<float>(in_notch.z())), 0.0f);
}

}  // namespace
}  // namespace mmt::controlled

namespace mmt::controlled {
namespace {

// The batched read the likelihood uses is the scalar one's magnitude, point for point: inside the grid, outside
// it (band), and for a NaN point (band, and no read outside the grid).
TEST(DistanceField, BatchedReadsEqualTheScalarOnesAndMeetNaNWithTheBand) {
  const TriangleMesh m = bracket_mesh();
  const DistanceField f(m, 0.0025, 0.02);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-0.15f, 0.15f);
  std::vector<float> x(DistanceField::kMaxBatch), y(x.size()), z(x.size()), out(x.size());
  for (int round = 0; round < 50; ++round) {
    for (std::size_t k = 0; k < x.size(); ++k) x[k] = u(rng), y[k] = u(rng), z[k] = 0.5f * u(rng);
    if (round == 0) x[3] = std::numeric_limits<float>::quiet_NaN(), y[7] = std::numeric_limits<float>::infinity();
    const std::size_t n = round == 1 ? 5 : x.size();  // a short batch too
    f.abs_distances(x.data(), y.data(), z.data(), n, out.data());
    for (std::size_t k = 0; k < n; ++k) {
      const float scalar = std::abs(f.signed_distance(x[k], y[k], z[k]));
      ASSERT_NEAR(out[k], std::isfinite(x[k] + y[k]) ? scalar : f.band(), 1e-6f) << round << " " << k;
    }
  }
}

}  // namespace
}  // namespace mmt::controlled
