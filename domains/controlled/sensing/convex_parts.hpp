#pragma once
// A mesh as convex parts, for the master's physics model: Bullet collides convex shapes, and a set of convex parts
// is any shape (the L bracket's inner corner is felt where it is, not bridged by its hull).
// A mesh that fills its convex hull to within kConvexFill is one part, its hull (the can, a scanned box: their
// small dents are below what the proxy should feel, and one hull is the cheapest shape to sweep). Otherwise the
// mesh is voxelised (kVoxelsAcross cells along its longest edge, inside by the parity of crossings along each
// row) and split, most concave region first, by the axis-aligned cut that leaves the least bounding-box volume
// around the two sides (an L's cut runs along its inner wall), until every region fills its own hull to within
// kPartFill or the part budget is spent. Each part is the hull of the mesh's vertices and surface samples in its
// region and of the region's inside on its cut faces: the parts meet at the cuts and cover the mesh.
// Deterministic, and bounded in time by the grid (HACD, tried first, split a finely tessellated bracket into
// anything from 1 to 23 parts and crashed on one).
// Units: metres, the object's own frame.
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "domains/controlled/sensing/mesh.hpp"

namespace mmt::controlled {

inline constexpr double kConvexFill = 0.97;  //!< mesh volume over hull volume at or above which it is one hull
inline constexpr double kPartFill = 0.93;    //!< a region's voxels over the grid cells inside their hull
inline constexpr int kVoxelsAcross = 48;

struct ConvexParts {
  std::vector<std::vector<Eigen::Vector3d>> parts;  //!< hull vertices of each part (>= 4 each, not flat)
  double fill = 1.0;                                //!< the mesh's volume over its hull's, (0, 1]
};

//! At most `max_parts` parts (>= 1) and `max_points` points in all (>= 4 per part): the IDL's bounds.
ConvexParts convex_parts(const TriangleMesh& mesh, std::size_t max_points, std::size_t max_parts);

//! The volume of the convex hull of `points`, m³ (0 for fewer than 4 points or a flat set).
double hull_volume(const std::vector<Eigen::Vector3d>& points);

}  // namespace mmt::controlled
