#pragma once
// Offline tracking experiments (mmt-track-eval, thesis chapter 5 with absolute ground truth): run a tracker over
// every frame of a source as fast as it goes — the same preprocessing as mmt-controlled (floor learned on the
// first frame, range-aware height cut, voxel grid: the shared Preprocessor) — and score it with metrics.hpp.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/histogram.hpp"
#include "domains/controlled/eval/metrics.hpp"
#include "domains/controlled/sensing/preprocess.hpp"
#include "domains/controlled/sensing/source.hpp"
#include "domains/controlled/tracking/tracker_factory.hpp"

namespace mmt::controlled {

struct EvalConfig {
  TrackerSettings tracker;
  FloorRemovalConfig floor;
  bool init_detect = false;   //!< start from detection (§3.4) instead of the first frame's truth
  int frames = 0;             //!< frames to run (0 = until the source ends)
  std::string source_name;    //!< for the report
};

struct EvalRun {
  std::vector<Pose> estimates;   //!< box in the camera frame, per frame
  std::vector<Pose> truths;
  std::vector<Nanos> stamps_ns;
  TrackingMetrics metrics;
  Histogram preprocess_ns, track_ns, total_ns, particles;
  double detection_error_mm = 0, detection_error_deg = 0;  //!< with init_detect
  bool interrupted = false;  //!< a stop signal (Ctrl-C, SIGTERM) ended the run early: the metrics cover what ran
  nlohmann::json to_json(const EvalConfig& config) const;
};

//! Runs the experiment; RuntimeError when the source has no ground truth or no floor is found. Stops early (and
//! says so in `interrupted`) when a stop signal arrives.
EvalRun run_eval(FrameSource& source, const EvalConfig& config);

}  // namespace mmt::controlled
