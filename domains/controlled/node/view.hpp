#pragma once
// mmt-controlled --view: the sensor-frame scene seen from the camera — the acquired cloud (downsampled, grey),
// the points left after the floor cut (green), the model points at the tracked pose (orange), the ground truth
// as a wireframe when the source knows it, and an overlay (frame rate, tracking time, particles, error). The
// tracking thread only offers shared pointers and a few numbers (offer never waits); the conversion to
// drawables happens on the view thread.
#include <optional>

#include "common/view/scene_view.hpp"
#include "domains/controlled/sensing/frame.hpp"

namespace mmt::controlled {

//! What the tracking thread hands over after each frame. The clouds are never modified once acquired.
struct ControlledViewState {
  Cloud::ConstPtr frame;    //!< organized frame, sensor frame
  Cloud::ConstPtr object;   //!< after ROI, floor cut and voxel grid
  Pose pose_in_sensor;      //!< tracked
  std::optional<Pose> truth_in_sensor;
  Nanos capture_ns = 0;
  double frame_rate_hz = 0;  //!< frames tracked per second so far
  double tracking_ms = 0;
  int particles = 0;
  std::optional<double> error_mm;
};

class ControlledView {
 public:
  ControlledView(const view::ViewOptions& options, const Intrinsics& in, const Eigen::Vector3d& box_size_m,
                 double leaf_m);
  //! Tracking thread: never waits (a state offered while the view is taking the previous one is dropped).
  void offer(ControlledViewState state) { latest_.offer(std::move(state)); }
  //! Writes the screenshot and joins the view thread.
  view::ViewStats stop() { return view_.stop(); }

 private:
  bool fill(view::Scene& scene);

  Eigen::Vector3d box_size_m_;
  std::vector<Eigen::Vector3f> model_points_;  // the box surface in its own frame, at the voxel leaf
  view::LatestValue<ControlledViewState> latest_;
  view::SceneView view_;  // last: its thread reads the members above
};

}  // namespace mmt::controlled
