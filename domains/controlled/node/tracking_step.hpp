#pragma once
// The controlled node's stage 4 (internal to mmt::controlled): one tracking step over every object of a frame,
// on the tracking thread. The slave's tool is cut out first; each object's track steps (tracking/track_set.hpp),
// its pose is corrected by the slave's touches, published (environment frame) and, when the truth is known,
// evaluated. With --log DIR one CSV row per object and frame.
#include <optional>
#include <string>

#include "common/csv_log.hpp"
#include "domains/controlled/node/preprocess_window.hpp"
#include "domains/controlled/node/tracked_scene.hpp"

namespace mmt::controlled::node {

//! Stage 4: one tracking step over every object of a frame; publishes poses and (when known) the truth, and
//! tells the acquisition (`window`, when given) where to preprocess the next frames.
class TrackingStep {
 public:
  TrackingStep(TrackedScene& st, const Intrinsics& in, Writers& out, double tool_radius_m, Slave* slave,
               const std::string& log_dir, PreprocessWindow* window = nullptr)
      : st_(st), in_(in), out_(out), tool_radius_m_(tool_radius_m), slave_(slave), window_(window),
        log_(log_dir, "tracking",
             "frame,capture_ns,object_id,x,y,z,qw,qx,qy,qz,vx,vy,vz,quality,particles,points,track_ms,lost") {}

  //! Returns the first object's result (the view, the status and the particle statistics follow it).
  TrackResult run(const Prepared& item, std::optional<double>& error_mm);

 private:
  // One object of a frame: its track's step (re-detection while lost, else the tracker, and loss monitoring);
  // then contact fusion, publishing, evaluation.
  TrackResult track_one(std::size_t k, const Prepared& item, const Cloud& all, std::optional<double>* error_mm);

  // Evaluation only: the truth goes out on its own topic and into the error statistics, never into a tracker.
  // While the object is lost its held pose is no estimate: the truth still goes out, no error is recorded. The
  // rotation error leaves out what the object's symmetry hides (a can's spin), as the master's evaluation does.
  void evaluate(const Track& t, NodeTrack& n, const Prepared& item, const Pose& pose_env, const Pose& truth_in_sensor,
                std::optional<double>* error_mm, bool record);

  // The horizontal speed between the oldest kept position and this one, m/s (0 until the window has filled).
  static double horizontal_speed(NodeTrack& t, const Eigen::Vector3d& p, Nanos stamp);

  static constexpr double kToolMarginM = 0.01;  // the tool's points: within this of its sphere or rod
  static constexpr double kMovingSpeedMPerS = 0.01;  // a tracked box slower than this is not sliding

  TrackedScene& st_;
  const Intrinsics& in_;
  Writers& out_;
  double tool_radius_m_;
  Slave* slave_;
  PreprocessWindow* window_;
  CsvLog log_;
  Cloud without_tool_;
};

}  // namespace mmt::controlled::node
