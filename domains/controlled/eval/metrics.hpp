#pragma once
// Tracking accuracy metrics over a sequence with ground truth (thesis chapter 5 plus the benchmark conventions of
// ../shared/reference/tracking-facts.md): per-axis RMS (Choi protocol), mean translation and geodesic rotation
// error minimised over the box's symmetries, ADD-S AUC up to 10 cm, success rate (5 cm and 5°), static jitter
// (frame-to-frame change while the truth is still, thesis §5.1) and filtering delay (the lag, in frames, that best
// aligns the estimate with the truth while it moves). Poses are the box centre frame in the camera frame.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <vector>

#include "common/geometry.hpp"
#include "domains/controlled/sensing/mesh.hpp"

namespace mmt::controlled {

struct TrackingMetrics {
  Eigen::Vector3d trans_rms_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d rot_rms_deg = Eigen::Vector3d::Zero();  //!< roll, pitch, yaw of the error rotation
  double trans_mean_mm = 0, rot_mean_deg = 0, adds_auc = 0, success_rate = 0;
  double static_jitter_mm = 0, static_jitter_deg = 0;
  double filter_delay_frames = 0;
  int frames = 0, static_pairs = 0, moving_frames = 0;
  nlohmann::json to_json() const;
};

//! Metrics of `estimates` against `truths` (same length, one per frame) for an object of bounding-box edges
//! `box_size_m` (the ADD-S model, centred on `box_centre_m` in the object frame: a mesh's bounding box) and
//! `symmetry` about `symmetry_frame` (in the object frame: a mesh's centre and principal axes). Errors are of the
//! estimate's equivalent closest to the truth, position included.
TrackingMetrics compute_metrics(const std::vector<Pose>& estimates, const std::vector<Pose>& truths,
                                const Eigen::Vector3d& box_size_m, Symmetry symmetry = Symmetry::Box,
                                const Pose& symmetry_frame = Pose{},
                                const Eigen::Vector3d& box_centre_m = Eigen::Vector3d::Zero());

//! Magnitude spectrum (single-sided, DFT) of a signal sampled at `rate_hz`: pairs (frequency Hz, magnitude).
std::vector<std::pair<double, double>> magnitude_spectrum(const std::vector<double>& signal, double rate_hz);

}  // namespace mmt::controlled
