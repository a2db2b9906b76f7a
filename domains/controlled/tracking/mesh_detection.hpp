#pragma once
// Detection of a mesh object: the box detection (sensing/detection.hpp) finds the cluster resting on the floor and
// its oriented box; the mesh is then rested on the floor there (its bounding-box centre on the cluster's) with the
// axis standing up whose extent is the cluster's height — its z (upright) or, for a mesh lying on its side (a can
// rolling on the floor), its x or y —, tried at eight turns about the normal, each refined by Gauss–Newton on the
// frame's points, and the one the likelihood prefers is kept. A box's own detection needs none of this.
#include "domains/controlled/sensing/detection.hpp"
#include "domains/controlled/tracking/object_likelihood.hpp"

namespace mmt::controlled {

struct MeshPlacement {
  Pose pose;               //!< the mesh frame in the sensor frame
  double log_likelihood = 0;
  double fit = 0;          //!< ObjectLikelihood::local_fit at 1 cm / 3 cm
};

//! `points`: the frame's points above the floor (sensor frame); `organized`/`intrinsics` for the negative evidence.
MeshPlacement place_mesh(std::shared_ptr<const MeshShape> shape, const OrientedBox& detected, const Plane& floor,
                         const Cloud& points, const Cloud* organized, const Intrinsics* intrinsics);

}  // namespace mmt::controlled
