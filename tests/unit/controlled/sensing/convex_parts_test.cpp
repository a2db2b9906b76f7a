// convex_parts: convex meshes stay one hull, the L bracket splits into its two arms however finely it is
// tessellated, the parts cover the mesh and leave its notch open, and the IDL's bounds hold.
#include "domains/controlled/sensing/convex_parts.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <numeric>

#include "common/error.hpp"

#include "tests/unit/controlled/sensing/sensing_support.hpp"

namespace mmt::controlled {
namespace {

// Inside (or within `tol` of) the hull of `part`: adding the point grows the hull's volume by almost nothing.
bool inside(const std::vector<Eigen::Vector3d>& part, const Eigen::Vector3d& p, double tol_m3) {
  auto with = part;
  with.push_back(p);
  return hull_volume(with) - hull_volume(part) < tol_m3;
}

bool covered(const ConvexParts& c, const Eigen::Vector3d& p) {
  for (const auto& part : c.parts)
    if (inside(part, p, 1e-9)) return true;  // 1e-9 m³: a point 0.1 mm outside a 1 dm² face
  return false;
}

std::size_t total_points(const ConvexParts& c) {
  return std::accumulate(c.parts.begin(), c.parts.end(), std::size_t{0},
                         [](std::size_t n, const auto& p) { return n + p.size(); });
}

TEST(ConvexParts, HullVolumeOfABoxIsItsVolumeAndOfAFlatSetZero) {
  const TriangleMesh box = box_mesh({0.2, 0.1, 0.05});
  EXPECT_NEAR(hull_volume(box.vertices), 0.2 * 0.1 * 0.05, 1e-12);
  EXPECT_EQ(hull_volume({{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}, {0.1, 0.1, 0}}), 0.0);
  EXPECT_EQ(hull_volume({{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}}), 0.0);
}

TEST(ConvexParts, ConvexMeshesAreOneHull) {
  for (const TriangleMesh& m : {box_mesh({0.2, 0.1, 0.05}), can_mesh()}) {
    const ConvexParts c = convex_parts(m, 1024, 16);
    ASSERT_EQ(c.parts.size(), 1u);
    EXPECT_GT(c.fill, 0.999);
    EXPECT_EQ(c.parts[0].size(), m.vertices.size());  // every vertex of a convex mesh is a hull vertex
  }
}

TEST(ConvexParts, TheBracketSplitsIntoItsTwoArmsThatCoverItAndLeaveTheNotchOpen) {
  const TriangleMesh bracket = bracket_mesh();
  const ConvexParts c = convex_parts(bracket, 1024, 16);
  EXPECT_LT(c.fill, kConvexFill);
  ASSERT_EQ(c.parts.size(), 2u);
  double volume = 0;
  for (const auto& part : c.parts) volume += hull_volume(part);
  EXPECT_NEAR(volume, bracket.volume(), 1e-3 * bracket.volume());  // they tile it: cut along the inner wall
  for (const auto& p : sample_mesh_surface(bracket, 0.005).points) ASSERT_TRUE(covered(c, p)) << p.transpose();
  const Eigen::Vector3d notch(-0.035 + 0.01, -0.010 + 0.01, 0.0);  // beyond the inner corner: outside the L, inside its hull
  EXPECT_FALSE(covered(c, notch));
  EXPECT_TRUE(inside(hull_points(bracket, 1024), notch, 1e-9));
}

// Each triangle in four (edge midpoints shared): the same surface, finer.
TriangleMesh subdivided(const TriangleMesh& m) {
  TriangleMesh out;
  out.vertices = m.vertices;
  std::map<std::pair<int, int>, int> mid;
  const auto at = [&](int a, int b) {
    const auto key = std::minmax(a, b);
    if (const auto it = mid.find(key); it != mid.end()) return it->second;
    out.vertices.push_back(0.5 * (m.vertices[static_cast<std::size_t>(a)] + m.vertices[static_cast<std::size_t>(b)]));
    return mid[key] = static_cast<int>(out.vertices.size()) - 1;
  };
  for (const auto& f : m.faces) {
    const int ab = at(f[0], f[1]), bc = at(f[1], f[2]), ca = at(f[2], f[0]);
    out.faces.push_back({f[0], ab, ca});
    out.faces.push_back({ab, f[1], bc});
    out.faces.push_back({ca, bc, f[2]});
    out.faces.push_back({ab, bc, ca});
  }
  return out;
}

// The split follows the shape, not its triangles: the bracket in 20 or 20480 triangles gives the same two arms,
// each exactly (the parts' volumes add up to the mesh's).
TEST(ConvexParts, AFinelyTessellatedBracketSplitsIntoTheSameTwoArms) {
  TriangleMesh m = bracket_mesh();
  for (int level = 0; level < 5; ++level) m = subdivided(m);
  ASSERT_EQ(m.faces.size(), 20u * 1024u);
  const ConvexParts c = convex_parts(m, 1024, 16);
  ASSERT_EQ(c.parts.size(), 2u);
  double volume = 0;
  for (const auto& part : c.parts) volume += hull_volume(part);
  EXPECT_NEAR(volume, m.volume(), 1e-3 * m.volume());
  std::vector<Eigen::AlignedBox3d> arms;
  for (const auto& part : c.parts) {
    Eigen::AlignedBox3d b;
    for (const auto& p : part) b.extend(p);
    arms.push_back(b);
  }
  std::sort(arms.begin(), arms.end(), [](const auto& a, const auto& b) { return a.min().x() < b.min().x(); });
  EXPECT_LT((arms[0].max() - Eigen::Vector3d(-0.035, 0.045, 0.025)).norm(), 1e-6);  // the y arm, whole
  EXPECT_LT((arms[1].min() - Eigen::Vector3d(-0.035, -0.045, -0.025)).norm(), 1e-6);  // the x arm beside it
  EXPECT_LT((arms[1].max() - Eigen::Vector3d(0.07, -0.010, 0.025)).norm(), 1e-6);
}

TEST(ConvexParts, TheSharedBracketSplitsInTwoAndTheSharedCanStaysWhole) {
  SKIP_WITHOUT_DATA("meshes");
  EXPECT_EQ(convex_parts(load_mesh(test_support::shared_data("meshes/l_bracket.obj")), 1024, 16).parts.size(), 2u);
  EXPECT_EQ(convex_parts(load_mesh(test_support::shared_data("meshes/can_330ml.obj")), 1024, 16).parts.size(), 1u);
}

TEST(ConvexParts, TheIdlBoundsHold) {
  const ConvexParts few = convex_parts(can_mesh(), 16, 1);  // 96 hull vertices, 16 allowed
  ASSERT_EQ(few.parts.size(), 1u);
  EXPECT_LE(total_points(few), 16u);
  EXPECT_GE(total_points(few), 4u);
  EXPECT_EQ(convex_parts(bracket_mesh(), 1024, 1).parts.size(), 1u);  // one part allowed: the hull
  const ConvexParts split = convex_parts(bracket_mesh(), 10, 2);        // 5 points per part at most
  for (const auto& part : split.parts) EXPECT_LE(part.size(), 5u);
  EXPECT_THROW(convex_parts(bracket_mesh(), 7, 2), mmt::ConfigError);  // fewer than 4 per part
}

}  // namespace
}  // namespace mmt::controlled
