#pragma once
// ModelErrorMeter (evaluation only, --evaluate): the local model against mmt/ground_truth, on the telemetry
// thread. Each sample carries the truth to now with its own velocity and judges the model only while the truth
// stream is live; it records the translation error (µm), the rotation error while the proxy touches the object
// (millidegrees, symmetric: a can's spin is not counted), the age of the tracked pose (µs), each object's "final"
// error once the true object has rested 0.5 s, and how far the model moved it. Optional CSV: model.csv.
// Nothing here reaches the model, the proxy or the device. No allocation per sample.
#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "common/csv_log.hpp"
#include "common/geometry.hpp"
#include "common/histogram.hpp"
#include "common/time.hpp"
#include "domains/master/model/model_mailbox.hpp"
#include "domains/master/node/truth_board.hpp"

namespace mmt::master {

class ModelErrorMeter {
 public:
  //! `max_truth_age_s`: a truth sample older than this is not used (a few frames plus the one-way delay), s.
  ModelErrorMeter(const std::string& log_dir, double max_truth_age_s);

  //! One telemetry period at `now` (wall clock, the capture stamps' clock); `touching` is the object id the
  //! proxy touches (-1: none).
  void measure(const ModelMailbox& mailbox, const TruthBoard& truth, int touching, Nanos now);

  //! Per slot: the model's error once the true object had rested 0.5 s (the latest such moment), mm and degrees.
  struct FinalError {
    bool valid = false;
    double mm = 0.0, deg = 0.0;
  };
  const FinalError& final_error(int slot) const { return final_[static_cast<std::size_t>(slot)]; }
  //! How far the local model moved the body over the run, m; 0 before a sample.
  double model_displacement_m(int slot) const;
  const Histogram& error_um() const { return error_um_; }
  const Histogram& contact_error_mdeg() const { return contact_error_mdeg_; }
  const Histogram& pose_age_us() const { return pose_age_us_; }
  //! Samples skipped because the truth was too old or its stream had stopped.
  std::uint64_t stale() const { return stale_; }

 private:
  void track_rest(std::size_t i, const Pose& truth, const Pose& model, Nanos now);  // model: closest to truth

  static constexpr double kMaxTruthGapS = 0.1;  // the truth stream is live: a new sample within this
  static constexpr double kRestS = 0.5;         // the true object at rest this long (within kRestTolM) ...
  static constexpr double kRestTolM = 0.0005;   // ... makes the model's error then the "final" one
  const double max_truth_age_s_;
  CsvLog log_;
  Histogram error_um_, pose_age_us_, contact_error_mdeg_;
  std::uint64_t stale_ = 0;
  std::array<std::uint64_t, ModelMailbox::kMaxObjects> truth_seq_{};  // per slot: latest truth seen, and when
  std::array<Nanos, ModelMailbox::kMaxObjects> truth_seen_ns_{};
  std::array<Pose, ModelMailbox::kMaxObjects> rest_anchor_{};
  std::array<Nanos, ModelMailbox::kMaxObjects> rest_since_{};
  std::array<FinalError, ModelMailbox::kMaxObjects> final_{};
  std::array<std::optional<Pose>, ModelMailbox::kMaxObjects> first_model_{};
  std::array<Pose, ModelMailbox::kMaxObjects> last_model_{};
};

}  // namespace mmt::master
