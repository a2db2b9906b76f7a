#pragma once
// Initial-pose detection (thesis §3.4, §4.1) on one frame, before tracking starts: the points above the floor
// (the floor learned by RANSAC, preprocess.hpp) are downsampled and split into Euclidean clusters; the cluster
// near the expected place (and, when a library size is given, of the most similar size) is refit at full
// resolution with a floor-aligned oriented bounding box — z along the floor normal, the footprint the
// minimum-area rectangle of the points seen from above (PCA gives the starting angle), the height the median
// height of the top surface — giving the box pose (box frame: centre, x longest edge, z shortest) and size.
// Extents use robust quantiles so Kinect flying pixels at the edges do not inflate them. Deterministic.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "common/geometry.hpp"
#include "domains/controlled/sensing/frame.hpp"

namespace mmt::controlled {

//! A box: pose of its centre frame (x along the longest edge, z along the shortest) and full edges, m.
struct OrientedBox {
  Pose pose;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  //!< sorted: x >= y >= z
};

//! 3-D PCA box of `cloud` (finite points; at least 4): axes from the covariance, extents min..max along them.
OrientedBox fit_oriented_box(const Cloud& cloud);

//! Box resting on `floor`: z along the floor normal, footprint the minimum-area rectangle of the points'
//! floor projections between the `quantile` and 1 − `quantile` extents, height the top surface's median height.
//! Axes are then ordered by edge length (a box standing on end gets x along the normal). At least 4 points.
OrientedBox fit_box_on_floor(const Cloud& cloud, const Plane& floor, double quantile = 0.005);

struct DetectionConfig {
  double leaf_m = 0.01;                   //!< clustering resolution
  double cluster_tolerance_m = 0.02;      //!< Euclidean clustering distance
  int min_cluster_points = 20;            //!< at leaf_m
  double max_height_m = 0.6;              //!< ignore points higher above the floor (walls, people)
  std::optional<Eigen::Vector3d> expected_position_in_sensor;  //!< where the object should be; none = anywhere
  double search_radius_m = 0.35;          //!< around the expected position, along the floor
  std::optional<Eigen::Vector3d> expected_size;                //!< library edges (sorted); prefer clusters like it
  double size_tolerance_m = 0.02;         //!< per edge; beyond it the detection reports a mismatch
  bool accept_size_mismatch = false;      //!< --accept-size-mismatch: track the closest cluster anyway
  //! Re-detection: a cluster that cannot be the expected box (higher than its longest edge, or wider along the
  //! floor than its footprint's diagonal, each by more than two tolerances) is passed over before it is fitted,
  //! so a large occluder in view costs a pass over its points, not a box fit.
  bool skip_unlike_clusters = false;
};

//! A cluster detection weighed, for the message when none is the object sought.
struct DetectionCandidate {
  Eigen::Vector3d size = Eigen::Vector3d::Zero();      //!< fitted edges, sorted, m
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  //!< centre, sensor frame, m
  std::size_t points = 0;                              //!< at the clustering leaf
};

struct Detection {
  OrientedBox box;                //!< in the sensor frame
  Cloud::Ptr points;              //!< the full-resolution points the box was fitted to
  std::size_t candidates = 0;     //!< clusters considered
  double size_error_m = 0.0;      //!< max per-edge |detected − expected|; 0 without an expected size
  bool size_matches = true;       //!< size_error_m <= size_tolerance_m
  std::vector<DetectionCandidate> best;  //!< the best three clusters, best first
  std::string describe() const;   //!< one line for the log
  //! "the closest: L x W x H m at [X Y Z] (N points); ..." of the best candidates.
  std::string closest() const;
  //! Why this is not the object `name` of edges `expected`: the best candidates and their sizes, and the fixes.
  std::string mismatch(const std::string& name, const Eigen::Vector3d& expected) const;
};

//! Detects the object in `frame` (organized or not, sensor frame) resting on `floor`; points at most
//! `floor_cut_m` above the floor count as floor. Nothing when no cluster qualifies.
std::optional<Detection> detect_box(const Cloud& frame, const Plane& floor, double floor_cut_m,
                                    const DetectionConfig& config);

}  // namespace mmt::controlled
