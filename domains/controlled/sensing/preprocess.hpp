#pragma once
// Per-frame preprocessing (thesis §3.5): fixed-width voxel downsampling (the centroid of the points in each
// leaf) and floor removal — RANSAC once, on the first frame, for the floor plane, then on every frame a cheap
// height cut along its normal at the height of the floor's highest inliers. An optional region of interest (an
// axis-aligned box in the sensor frame) is cropped first. Preprocessor chains the three stages and times each.
// All buffers are reused across frames, so after the first frames nothing here allocates. Deterministic for a
// given seed.
#include <cstdint>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "common/geometry.hpp"
#include "domains/controlled/sensing/frame.hpp"

namespace mmt::controlled {

//! Hash-grid voxel downsampling: one output point per occupied leaf, at the centroid of its input points.
//! NaN/inf points are ignored. Output order is deterministic for a given input.
class VoxelGrid {
 public:
  explicit VoxelGrid(double leaf_m, std::size_t expected_voxels = 1 << 15);
  //! Downsamples `in` into `out` (cleared first; unorganized).
  void filter(const Cloud& in, Cloud& out);
  //! Downsamples the points of `in` selected by `keep` (one flag per point).
  void filter(const Cloud& in, const std::vector<std::uint8_t>& keep, Cloud& out);
  //! Downsamples the points of the organized `in` inside `window` selected by `keep` (one flag per window pixel,
  //! row by row).
  void filter(const Cloud& in, const PixelWindow& window, const std::vector<std::uint8_t>& keep, Cloud& out);
  double leaf_m() const { return leaf_; }

 private:
  struct Cell {
    std::uint64_t key;
    float sx, sy, sz;
    std::uint32_t n;
  };
  void clear();
  void add(const pcl::PointXYZ& p);
  void emit(Cloud& out) const;
  void grow();

  double leaf_;
  float inv_leaf_;
  std::vector<Cell> cells_;
  std::vector<std::uint32_t> used_;  // slots in insertion order, for deterministic output
  std::size_t last_ = 0;             // the slot of the latest point's leaf (valid while used_ is not empty)
};

struct PlaneFitConfig {
  double inlier_distance_m = 0.01;  //!< RANSAC inlier threshold
  int iterations = 1000;
  std::uint64_t seed = 1;
};

struct PlaneFit {
  Plane plane;
  std::size_t inliers = 0;
};

//! Seeded RANSAC plane fit with a least-squares refit on the inliers. Returns nothing when `cloud` has fewer
//! than 3 finite points or no plane has at least `min_inlier_fraction` of them.
std::optional<PlaneFit> fit_plane_ransac(const Cloud& cloud, const PlaneFitConfig& config,
                                         double min_inlier_fraction = 0.2);

struct FloorRemovalConfig {
  PlaneFitConfig ransac;
  double cut_quantile = 0.98;       //!< height of the floor's "highest point", robust to outliers
  double cut_margin_m = 0.004;      //!< extra height above it that still counts as floor
  //! Depth noise grows with range (σ(z) = a + b·z²), so far floor points scatter above a fixed cut. The cut at a
  //! point is therefore max(fixed cut, noise_sigmas · σ(z) projected on the floor normal) — near the object it is
  //! the thesis's fixed cut, at the back of the room it follows the sensor's noise.
  double noise_sigmas = 4.0;
  double axial_noise_a_m = 1.5e-3;       //!< Kinect v1
  double axial_noise_b_per_m = 2.85e-3;  //!< Kinect v1, σ in m = a + b·z² with z in m
  double quantization_per_m = 3.17e-3;   //!< Kinect v1 depth step q·z² (1/8 px disparity, f 525 px, 7.5 cm baseline)
};

//! Learns the floor from the first frame, then removes it from every frame by a height cut along its normal.
class FloorRemoval {
 public:
  explicit FloorRemoval(const FloorRemovalConfig& config);
  //! Fits the floor (RANSAC) on `downsampled_first_frame`; false when no floor plane was found.
  bool learn(const Cloud& downsampled_first_frame);
  bool learned() const { return floor_.has_value(); }
  //! The floor plane in the sensor frame, normal towards the sensor.
  const Plane& floor() const { return *floor_; }
  //! Height above the floor plane below which a point counts as floor, m.
  double cut_height_m() const { return cut_height_; }
  //! Flags the points of `cloud` that lie above the (range-aware) cut and are finite; returns how many.
  std::size_t mark_above(const Cloud& cloud, std::vector<std::uint8_t>& keep) const;
  //! The same for `n` points from `points`, one flag each into `keep`.
  std::size_t mark_above(const pcl::PointXYZ* points, std::size_t n, std::uint8_t* keep) const;

 private:
  FloorRemovalConfig config_;
  std::optional<Plane> floor_;
  double cut_height_ = 0.0;
};

//! Axis-aligned crop box in the sensor frame, m; the default keeps everything. Invariant: min <= max per axis.
struct Roi {
  Eigen::Vector3f min = Eigen::Vector3f::Constant(-std::numeric_limits<float>::infinity());
  Eigen::Vector3f max = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
  bool contains(const pcl::PointXYZ& p) const {
    return p.x >= min.x() && p.x <= max.x() && p.y >= min.y() && p.y <= max.y() && p.z >= min.z() && p.z <= max.z();
  }
};
//! "XMIN,XMAX,YMIN,YMAX,ZMIN,ZMAX" (m, sensor frame) → Roi; ConfigError naming the fix.
Roi parse_roi(const std::string& spec);

struct PreprocessConfig {
  double leaf_m = 0.015;  //!< voxel leaf
  Roi roi;
  FloorRemovalConfig floor;
};

//! Wall time of each stage of one Preprocessor::process() call, ns.
struct StageTimes {
  std::int64_t roi_ns = 0;
  std::int64_t floor_ns = 0;
  std::int64_t voxel_ns = 0;
};

//! ROI crop → floor height cut → voxel grid. learn() fits the floor on the (cropped, downsampled) first frame.
class Preprocessor {
 public:
  explicit Preprocessor(const PreprocessConfig& config);
  //! False when no floor plane was found in `first_frame`.
  bool learn(const Cloud& first_frame);
  //! The object points of `frame` (floor removed, downsampled) into `out`; the time of each stage into `times`.
  void process(const Cloud& frame, Cloud& out, StageTimes& times);
  //! The same within `window` of the organized `frame` only (where the tracked objects can be: a tenth of the
  //! image for one box, so a tenth of the cost); the whole frame when the window is empty or `frame` is not
  //! organized. The window is clipped to the image.
  void process(const Cloud& frame, PixelWindow window, Cloud& out, StageTimes& times);
  const FloorRemoval& floor() const { return floor_; }
  const PreprocessConfig& config() const { return config_; }

 private:
  PreprocessConfig config_;
  VoxelGrid grid_;
  FloorRemoval floor_;
  void crop(const pcl::PointXYZ* points, std::size_t n, std::uint8_t* flags) const;

  std::vector<std::uint8_t> in_roi_, keep_;
  Cloud cropped_;  // first frame only
};

}  // namespace mmt::controlled
