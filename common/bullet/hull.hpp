#pragma once
// A convex hull shape whose surface is its points' hull: Bullet puts a hull's collision margin outside its points,
// so the hull is shrunk by the margin first (each face moved in along its normal), as a box's surface is its
// edges. For the two Bullet worlds (the master's local model and the controlled side's remote world), so that a
// mesh's parts are the same surfaces in both. Header-only: it includes Bullet, so only those two libraries'
// sources include it (each links Bullet privately, in double precision).
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <LinearMath/btConvexHullComputer.h>

#include <Eigen/Core>
#include <memory>
#include <vector>

namespace mmt::bullet {

//! The hull of `points` (>= 4, not flat) shrunk by `margin_m`, with that margin; null when it encloses too little
//! volume (the shrink is clamped to half the distance from the centre to the nearest face: a thin part keeps a
//! volume).
inline std::unique_ptr<btConvexHullShape> shrunk_hull_shape(const std::vector<Eigen::Vector3d>& points,
                                                            double margin_m) {
  btConvexHullComputer shrunk;
  if (shrunk.compute(points.front().data(), static_cast<int>(sizeof(Eigen::Vector3d)), static_cast<int>(points.size()),
                     static_cast<btScalar>(margin_m), 0.5) < 0.0 ||
      shrunk.vertices.size() < 4)
    return nullptr;
  auto shape = std::make_unique<btConvexHullShape>();
  for (int i = 0; i < shrunk.vertices.size(); ++i) shape->addPoint(shrunk.vertices[i], false);
  shape->recalcLocalAabb();
  shape->setMargin(static_cast<btScalar>(margin_m));
  return shape;
}

}  // namespace mmt::bullet
