#pragma once
// Offline tracking experiments (mmt-track-eval, thesis chapter 5 with absolute ground truth): run a tracker over
// every frame of a source as fast as it goes — the same preprocessing as mmt-controlled (floor learned on the
// first frame, range-aware height cut, voxel grid: the shared Preprocessor) and the same set of tracks
// (tracking/track_set.hpp: the one detection at start, a lost object held and re-detected) — and score it with
// metrics.hpp.
// A source without ground truth (a real recording) is evaluated for what it can tell: rate and timing, the
// tracker's quality, frames lost (LossMonitor), and jitter and drift (meaningful when the scene is still).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/histogram.hpp"
#include "domains/controlled/eval/metrics.hpp"
#include "domains/controlled/sensing/preprocess.hpp"
#include "domains/controlled/sensing/source.hpp"
#include "domains/controlled/tracking/tracker_factory.hpp"
#include "domains/controlled/tracking/loss_monitor.hpp"

namespace mmt::controlled {

struct EvalConfig {
  TrackerSettings tracker;
  FloorRemovalConfig floor;
  bool init_detect = false;   //!< start from detection (§3.4) instead of the first frame's truth
  bool accept_size_mismatch = false;  //!< track the closest cluster even when its size is not the object's
  int frames = 0;             //!< frames to run (0 = until the source ends)
  //! Preprocess only the tracked object's image window (TrackSet::window), grown by this, m; 0: the whole frame.
  //! The whole frame anyway on the first frame and while the object is lost.
  double window_margin_m = 0.05;
  std::string source_name;    //!< for the report
  std::string object_name = "box";  //!< --object as given, for the report
};

//! Without truth: what the estimates alone say. jitter: RMS distance of the positions from their mean and RMS
//! angle from the mean orientation; drift: first to last estimate. Both measure noise only on a still scene.
struct TruthlessMetrics {
  int frames = 0;
  double jitter_mm = 0.0, jitter_deg = 0.0, drift_mm = 0.0, drift_deg = 0.0;
  double quality_mean = 0.0, quality_min = 1.0;
  std::uint64_t frames_lost = 0, loss_events = 0;
  nlohmann::json to_json() const;
};

struct EvalRun {
  std::vector<Pose> estimates;   //!< box in the camera frame, per frame
  std::vector<Pose> truths;      //!< empty when the source has no truth
  std::vector<double> qualities;
  bool has_truth() const { return !truths.empty(); }
  TruthlessMetrics truthless;
  std::vector<Nanos> stamps_ns;
  TrackingMetrics metrics;
  Histogram preprocess_ns, track_ns, total_ns, particles;
  double detection_error_mm = 0, detection_error_deg = 0;  //!< with init_detect
  bool interrupted = false;  //!< a stop signal (Ctrl-C, SIGTERM) ended the run early: the metrics cover what ran
  nlohmann::json to_json(const EvalConfig& config) const;
};

//! Runs the experiment; RuntimeError when no floor is found, when the truth comes and goes, or when --init truth
//! meets a source without truth. Stops early (and says so in `interrupted`) when a stop signal arrives.
EvalRun run_eval(FrameSource& source, const EvalConfig& config);

}  // namespace mmt::controlled
