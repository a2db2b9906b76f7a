#include "domains/controlled/sim/mesh_raycaster.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace mmt::controlled {
namespace {

// Against the analytic slab test of the same box, from random outside origins in random directions.
TEST(MeshRaycaster, HitsABoxMeshWhereTheAnalyticBoxIs) {
  const Eigen::Vector3d h(0.06, 0.04, 0.025);
  const MeshRaycaster rc(box_mesh(2 * h));
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g(0.0, 1.0);
  int hits = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d o = 0.3 * Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const Eigen::Vector3d d = (Eigen::Vector3d(0.05 * g(rng), 0.05 * g(rng), 0.05 * g(rng)) - o);
    double t0 = 0, t1 = 1e9;
    for (int k = 0; k < 3; ++k) {
      double a = (-h[k] - o[k]) / d[k], b = (h[k] - o[k]) / d[k];
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a);
      t1 = std::min(t1, b);
    }
    const double expected = t0 <= t1 ? t0 : std::numeric_limits<double>::infinity();
    const double got = rc.intersect(o, d);
    if (std::isfinite(expected)) {
      ++hits;
      EXPECT_NEAR(got, expected, 1e-9);
    } else {
      EXPECT_FALSE(std::isfinite(got));
    }
  }
  EXPECT_GT(hits, 500);
}

}  // namespace
}  // namespace mmt::controlled
