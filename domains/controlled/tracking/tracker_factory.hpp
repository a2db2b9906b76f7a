#pragma once
// One place that turns user-facing tracker settings (shared by mmt-controlled and mmt-track-eval) into a tracker:
// the project's particle filters (basic|kld|wa|kld-wa|kalman) or PCL's baseline (pcl-kld).
#include "domains/controlled/sensing/library_box.hpp"
#include <memory>
#include <optional>
#include <string>

#include "domains/controlled/tracking/particle_filter.hpp"
#include "domains/controlled/tracking/pcl_tracker.hpp"

namespace mmt::controlled {

struct TrackerSettings {
  std::string filter = "kalman";                 //!< basic|kld|wa|kld-wa|kalman|pcl-kld
  Eigen::Vector3d box_size_m = library_box_size_m();  //!< full edges
  double leaf_m = 0.010;                         //!< voxel leaf of the scene (and of PCL's model cloud)
  int particles = 2000;                          //!< particle count (the maximum for the KLD variants)
  double covariance_m = 0.015;                   //!< sampling σ of the position per axis (thesis §5.1: 15 mm)
  int refine_iterations = 5;                     //!< robust Gauss–Newton steps on our filters' estimate
  std::uint64_t seed = 1;
  int threads = 2;
  std::shared_ptr<const MeshShape> mesh;         //!< a mesh object (box_size_m is then its bounding box); null: the box
  Symmetry symmetry = Symmetry::Box;             //!< what of its pose cannot be seen
  Pose symmetry_frame;                           //!< where that symmetry lies in the object's frame
  std::optional<Plane> floor;                    //!< the floor (sensor frame): a box's fit leaves out a band above it
};

inline constexpr const char* kFilterNames = "basic|kld|wa|kld-wa|kalman|pcl-kld";

//! ConfigError naming the bad setting.
std::unique_ptr<Tracker> make_tracker(const TrackerSettings& settings);

}  // namespace mmt::controlled
