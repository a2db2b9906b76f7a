#pragma once
// The tracking seam: a tracker follows one known object's 6-DoF pose (and its velocity) from frame to frame,
// given the points left after preprocessing (sensor frame). Implementations: ParticleFilterTracker (the
// project's family: basic, KLD, WA, KLD+WA, Kalman-inspired; particle_filter.hpp) and PclKldTracker (PCL's
// KLDAdaptiveParticleFilterOMPTracker, the thesis's own baseline); tracker_factory.hpp picks one by name.
#include <cstddef>
#include <memory>
#include <span>
#include <string>

#include "common/geometry.hpp"
#include "domains/controlled/sensing/frame.hpp"

namespace mmt::controlled {

//! What a tracker sees of one frame.
struct TrackerInput {
  const Cloud& object_points;        //!< preprocessed points (floor removed, downsampled), sensor frame
  const Cloud* frame = nullptr;      //!< the full organized frame (for visibility tests), when available
  const Intrinsics* intrinsics = nullptr;
  Nanos capture_ns = 0;              //!< capture stamp (motion models use the time between frames)
  //! The slave's own force sensor says its tool touches this object: it may start moving at any moment, so a
  //! tracker must not hold it still (the IMM leaves its still mode out while this is set).
  bool touched = false;
};

struct TrackResult {
  Pose pose_in_sensor;   //!< object centre frame in the sensor frame
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  //!< of the object centre, sensor frame, m/s: the tracker's state
  Eigen::Vector3d spin = Eigen::Vector3d::Zero();      //!< angular velocity, sensor frame, rad/s
  double quality = 0.0;  //!< the tracker: fraction of the input points within 1 cm of the surface at the estimate;
                         //!< after the track set's LossMonitor, the quality published (that fit weighed by the
                         //!< points' support, 0 once lost)
  int particles = 0;     //!< particles used in this update
};

class Tracker {
 public:
  virtual ~Tracker() = default;
  //! Starts tracking from `initial_in_sensor`.
  virtual void reset(const Pose& initial_in_sensor) = 0;
  //! One update with a new frame.
  virtual TrackResult update(const TrackerInput& input) = 0;
  virtual std::string name() const = 0;
};

//! Fraction of `points` within `tolerance_m` of the surface of a box (full edges `size_m`) at `pose_in_sensor`.
double box_surface_fit(const Cloud& points, const Eigen::Vector3d& size_m, const Pose& pose_in_sensor,
                       double tolerance_m = 0.01);

//! Where another tracked box is: the inverse of its pose in the sensor frame, and its full edges.
struct BoxRegion {
  Pose sensor_in_object;
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
};

//! Several objects in one frame: the points of `all` outside every box of `regions` but `regions[self]`, each box
//! grown by `margin_m`, into `out` (cleared; its capacity is reused, so it does not allocate once warm).
void points_outside_others(const Cloud& all, std::span<const BoxRegion> regions, std::size_t self, double margin_m,
                           Cloud& out);

//! The slave's tool as the camera sees it (sensor frame): a sphere on a rod going up from it along `up`.
struct ToolRegion {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  //!< unit: the environment's z in the sensor frame
  double radius_m = 0.005;
  double rod_half_width_m = 0.004;
};

//! The points of `all` farther than `margin_m` from the tool into `out` (cleared; capacity reused): the tool's
//! pose is the robot's own knowledge of its end effector, so its points never reach a tracker.
void points_outside_tool(const Cloud& all, const ToolRegion& tool, double margin_m, Cloud& out);

//! Where an object can be seen in the next frame: the image rectangle of its bounding box (`bounds`, its own
//! frame) at `pose_in_sensor`, grown by `margin_m` on every side and swept by `velocity` (m/s, sensor frame) over
//! `dt_s` — the projection of the hull of the box and of its moved copy, so it holds the object wherever it goes
//! on that path. Empty (the whole image) when that hull comes within 10 cm of the camera plane.
PixelWindow object_window(const Intrinsics& intrinsics, const Pose& pose_in_sensor, const Eigen::AlignedBox3d& bounds,
                          const Eigen::Vector3d& velocity, double dt_s, double margin_m);
//! The smallest window holding both; an empty window is the whole image, so the union with one is too.
PixelWindow window_union(const PixelWindow& a, const PixelWindow& b);

//! Points on all six faces of a box (full edges `size_m`), centred on the box frame, spaced about `spacing_m`.
Cloud::Ptr sample_box_surface(const Eigen::Vector3d& size_m, double spacing_m);

}  // namespace mmt::controlled
