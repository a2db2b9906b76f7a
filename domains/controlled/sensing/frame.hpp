#pragma once
// What a depth source hands to the pipeline: one organized cloud in the sensor frame (x right, y down, z forward,
// metres; invalid pixels are NaN) with its capture stamp and, when the source knows it, the true object pose.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/geometry.hpp"
#include "common/time.hpp"

namespace mmt::controlled {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

//! A valid depth sample (invalid pixels are NaN).
inline bool finite(const pcl::PointXYZ& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

//! Pinhole intrinsics of the depth camera; Kinect v1 defaults.
struct Intrinsics {
  int width = 640;       //!< px
  int height = 480;      //!< px
  double fx = 525.0;     //!< px
  double fy = 525.0;     //!< px
  double cx = 319.5;     //!< px
  double cy = 239.5;     //!< px
  double fps = 30.0;     //!< Hz
};

//! A rectangle of an organized image: columns [u0, u1), rows [v0, v1), px. Empty (the default): no window, the
//! whole image.
struct PixelWindow {
  int u0 = 0, v0 = 0, u1 = 0, v1 = 0;
  bool empty() const { return u1 <= u0 || v1 <= v0; }
  int area() const { return empty() ? 0 : (u1 - u0) * (v1 - v0); }
};

struct Frame {
  std::uint64_t seq = 0;                 //!< frame number from 0, as the source numbers them
  Nanos capture_ns = 0;                  //!< system-clock capture stamp
  Cloud::Ptr cloud;                      //!< organized width x height, sensor frame
  std::optional<Pose> truth_in_sensor;   //!< object pose (box centre frame) in the sensor frame, when known
  //! A live world's other objects' truth (teleop), in the world's order after the first; evaluation only.
  std::vector<Pose> more_truth_in_sensor;
};

}  // namespace mmt::controlled
