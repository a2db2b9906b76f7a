#include "domains/controlled/sensing/convex_parts.hpp"

#include <HACD/hacdHACD.h>
#include <HACD/hacdICHull.h>

#include <algorithm>

#include "common/error.hpp"

namespace mmt::controlled {
namespace {

using HVec = HACD::Vec3<HACD::Real>;

HVec to_hacd(const Eigen::Vector3d& p) { return HVec(p.x(), p.y(), p.z()); }
Eigen::Vector3d from_hacd(const HVec& p) { return {p.X(), p.Y(), p.Z()}; }

// HACD's concavity is measured on its own normalised scale (the mesh fitted to 1000 units): 20 splits the bracket
// into its two arms and keeps the can whole (both hold from 0.002 to 100; at 1000 the bracket stays whole too).
constexpr double kConcavity = 20.0;

// One HACD run: the hull points of each cluster, or nothing when HACD fails.
std::vector<std::vector<Eigen::Vector3d>> hacd(const TriangleMesh& mesh, double concavity) {
  std::vector<HVec> points;
  points.reserve(mesh.vertices.size());
  for (const auto& v : mesh.vertices) points.push_back(to_hacd(v));
  std::vector<HACD::Vec3<long>> triangles;
  triangles.reserve(mesh.faces.size());
  for (const auto& f : mesh.faces) triangles.emplace_back(f[0], f[1], f[2]);
  HACD::HACD h;
  h.SetPoints(points.data());  // scaled in place while it runs, restored after
  h.SetNPoints(points.size());
  h.SetTriangles(triangles.data());
  h.SetNTriangles(triangles.size());
  h.SetCompacityWeight(0.1);
  h.SetVolumeWeight(0.0);
  h.SetNClusters(1);  // the fewest parts the concavity allows
  h.SetNVerticesPerCH(100);
  h.SetConcavity(concavity);
  // Sample points inside faces and across clusters: a coarse mesh (the bracket has 12 vertices) has no vertex
  // where its concavity is, and without them HACD sees none.
  h.SetAddExtraDistPoints(true);
  h.SetAddNeighboursDistPoints(true);
  h.SetAddFacesPoints(true);
  h.SetConnectDist(30);
  std::vector<std::vector<Eigen::Vector3d>> out;
  if (!h.Compute()) return out;
  for (std::size_t c = 0; c < h.GetNClusters(); ++c) {
    std::vector<HVec> p(h.GetNPointsCH(c));
    std::vector<HACD::Vec3<long>> t(h.GetNTrianglesCH(c));
    if (p.size() < 4 || !h.GetCH(c, p.data(), t.data())) return {};
    auto& part = out.emplace_back();
    for (const auto& q : p) part.push_back(from_hacd(q));
  }
  return out;
}

// A part fit for Bullet: at least 4 points spanning a volume.
bool solid(const std::vector<Eigen::Vector3d>& part) { return part.size() >= 4 && hull_volume(part) > 1e-12; }

}  // namespace

double hull_volume(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 4) return 0.0;
  std::vector<HVec> p;
  p.reserve(points.size());
  for (const auto& v : points) p.push_back(to_hacd(v));
  HACD::ICHull hull;
  hull.AddPoints(p.data(), p.size());
  if (hull.Process() != HACD::ICHullErrorOK || hull.IsFlat()) return 0.0;
  HACD::TMMesh& m = hull.GetMesh();
  std::vector<HVec> vertices(m.GetNVertices());
  std::vector<HACD::Vec3<long>> triangles(m.GetNTriangles());
  m.GetIFS(vertices.data(), triangles.data());
  TriangleMesh tm;
  for (const auto& v : vertices) tm.vertices.push_back(from_hacd(v));
  for (const auto& t : triangles) tm.faces.push_back({static_cast<int>(t.X()), static_cast<int>(t.Y()), static_cast<int>(t.Z())});
  return std::abs(tm.volume());  // the hull's winding is its own: the magnitude is the volume
}

ConvexParts convex_parts(const TriangleMesh& mesh, std::size_t max_points, std::size_t max_parts) {
  MMT_THROW_UNLESS(max_parts >= 1 && max_points >= 4 * max_parts, "convex_parts: at least 4 points per part");
  ConvexParts out;
  const std::vector<Eigen::Vector3d> hull = hull_points(mesh, max_points);
  const double hull_v = hull_volume(hull);
  out.fill = hull_v > 0.0 ? std::clamp(mesh.volume() / hull_v, 0.0, 1.0) : 1.0;
  if (out.fill >= kConvexFill || max_parts == 1) {
    out.parts.push_back(hull);
    return out;
  }
  for (double concavity = kConcavity; concavity <= 1e5; concavity *= 2.0) {
    auto parts = hacd(mesh, concavity);
    if (parts.empty()) break;  // HACD failed: the hull is the model
    if (parts.size() > max_parts) continue;
    if (!std::all_of(parts.begin(), parts.end(), solid)) break;
    const std::size_t budget = max_points / parts.size();
    for (auto& part : parts)
      if (part.size() > budget) part = support_points(part, budget);
    out.parts = std::move(parts);
    return out;
  }
  out.parts.push_back(hull);
  return out;
}

}  // namespace mmt::controlled
