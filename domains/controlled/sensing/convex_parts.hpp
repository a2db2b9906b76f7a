#pragma once
// A mesh as convex parts, for the master's physics model: Bullet collides convex shapes, and a compound of convex
// parts is any shape (the L bracket's inner corner is felt where it is, not bridged by its hull).
// A mesh that fills its convex hull to within kConvexFill is one part, its hull (the can, a scanned box: their
// small dents are below what the proxy should feel, and one hull is the cheapest shape to sweep). Otherwise HACD
// (hierarchical approximate convex decomposition, Mamou & Ghorbel 2009; Debian's libbullet-extras) splits it, and
// each part is the hull of its cluster. Parts overlap where HACD's hulls do; their union covers the mesh.
// Units: metres, the object's own frame. Deterministic: no randomness in either path.
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "domains/controlled/sensing/mesh.hpp"

namespace mmt::controlled {

//! Mesh volume over hull volume at or above which a mesh is modelled as its hull.
inline constexpr double kConvexFill = 0.97;

struct ConvexParts {
  std::vector<std::vector<Eigen::Vector3d>> parts;  //!< hull vertices of each part (>= 4 each, not flat)
  double fill = 1.0;                                //!< the mesh's volume over its hull's, (0, 1]
};

//! At most `max_parts` parts (>= 1) and `max_points` points in all (>= 4 per part): the IDL's bounds. HACD is run
//! again with a coarser concavity until it yields few enough parts; should it fail, the hull alone is returned.
ConvexParts convex_parts(const TriangleMesh& mesh, std::size_t max_points, std::size_t max_parts);

//! The volume of the convex hull of `points`, m³ (0 for fewer than 4 points or a flat set).
double hull_volume(const std::vector<Eigen::Vector3d>& points);

}  // namespace mmt::controlled
