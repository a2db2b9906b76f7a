#include "domains/controlled/eval/track_eval.hpp"

#include "domains/controlled/tracking/mesh_detection.hpp"

#include "common/error.hpp"
#include "common/geometry.hpp"
#include <cmath>
#include "common/signals.hpp"
#include "domains/controlled/sensing/detection.hpp"
#include "common/summary.hpp"

namespace mmt::controlled {

namespace {
TruthlessMetrics truthless_metrics(const std::vector<Pose>& estimates, const std::vector<double>& qualities,
                                   const LossMonitor& loss) {
  TruthlessMetrics m;
  m.frames = static_cast<int>(estimates.size());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Pose& p : estimates) mean += p.position;
  mean /= static_cast<double>(estimates.size());
  // The mean orientation of a still box: the first estimate's, nudged by the mean of the others' offsets to it.
  Eigen::Vector3d mean_offset = Eigen::Vector3d::Zero();
  for (const Pose& p : estimates) mean_offset += so3_log(p.orientation * estimates.front().orientation.conjugate());
  const Eigen::Quaterniond mean_q =
      (so3_exp(mean_offset / static_cast<double>(estimates.size())) * estimates.front().orientation).normalized();
  double sum_mm = 0.0, sum_deg = 0.0;
  for (const Pose& p : estimates) {
    sum_mm += (p.position - mean).squaredNorm() * 1e6;
    const double deg = Eigen::AngleAxisd(p.orientation * mean_q.conjugate()).angle() * 180.0 / M_PI;
    sum_deg += deg * deg;
  }
  m.jitter_mm = std::sqrt(sum_mm / m.frames);
  m.jitter_deg = std::sqrt(sum_deg / m.frames);
  m.drift_mm = translation_distance(estimates.front(), estimates.back()) * 1e3;
  m.drift_deg = rotation_angle(estimates.front(), estimates.back()) * 180.0 / M_PI;
  double q_sum = 0.0;
  for (const double q : qualities) {
    q_sum += q;
    m.quality_min = std::min(m.quality_min, q);
  }
  m.quality_mean = qualities.empty() ? 0.0 : q_sum / static_cast<double>(qualities.size());
  m.frames_lost = loss.lost_frames();
  m.loss_events = loss.windows().size();
  return m;
}
}  // namespace

nlohmann::json TruthlessMetrics::to_json() const {
  return {{"frames", frames},           {"jitter_mm", jitter_mm},     {"jitter_deg", jitter_deg},
          {"drift_mm", drift_mm},       {"drift_deg", drift_deg},     {"quality_mean", quality_mean},
          {"quality_min", quality_min}, {"frames_lost", frames_lost}, {"loss_events", loss_events}};
}

EvalRun run_eval(FrameSource& source, const EvalConfig& config) {
  EvalRun run;
  PreprocessConfig pc;
  pc.leaf_m = config.tracker.leaf_m;
  pc.floor = config.floor;
  Preprocessor pre(pc);
  auto tracker = make_tracker(config.tracker);
  const Intrinsics in = source.intrinsics();
  Cloud object;
  StageTimes stages;
  LossMonitor loss;
  bool with_truth = false;
  for (int i = 0; config.frames == 0 || i < config.frames; ++i) {
    if (stop_requested()) {
      run.interrupted = true;
      break;
    }
    std::optional<Frame> frame = source.next();
    if (!frame) break;
    if (i == 0) with_truth = frame->truth_in_sensor.has_value();
    if (frame->truth_in_sensor.has_value() != with_truth)
      throw RuntimeError("frame " + std::to_string(frame->seq) + " of " + source.description() +
                         (with_truth ? " has no ground truth, unlike the first" : " has ground truth, unlike the first"));
    if (!with_truth && !config.init_detect)
      throw ConfigError(source.description() + " has no ground truth: --init truth cannot start; use --init detect");
    // Recordings carry capture stamps; synthetic frames are stamped at their nominal time, so runs repeat exactly.
    const Nanos stamp = frame->capture_ns != 0 ? frame->capture_ns
                                               : static_cast<Nanos>(static_cast<double>(frame->seq) / in.fps * 1e9);
    if (i == 0) {
      if (!pre.learn(*frame->cloud)) throw RuntimeError("no floor plane in the first frame of " + source.description());
      Pose initial = with_truth ? *frame->truth_in_sensor : Pose{};
      if (config.init_detect) {
        DetectionConfig dc;
        Eigen::Vector3d sorted = config.tracker.box_size_m;  // the detection's edges are sorted, longest first
        std::sort(sorted.data(), sorted.data() + 3, std::greater<>());
        dc.expected_size = sorted;
        const auto det = detect_box(*frame->cloud, pre.floor().floor(), pre.floor().cut_height_m(), dc);
        if (!det) throw RuntimeError("--init detect: no object found in the first frame of " + source.description());
        if (!det->size_matches && !config.accept_size_mismatch)
          throw RuntimeError(source.description() + ": " + det->mismatch("the --object box", config.tracker.box_size_m));
        initial = det->box.pose;
        if (config.tracker.mesh)  // the cluster's box says where; the mesh's own fit says how it is turned
          initial = place_mesh(config.tracker.mesh, det->box, pre.floor().floor(), *det->points, frame->cloud.get(), &in)
                        .pose;
        if (with_truth) {
          const Pose& truth = *frame->truth_in_sensor;
          run.detection_error_mm = translation_distance(initial, truth) * 1e3;
          run.detection_error_deg =
              rotation_angle(closest_symmetric(initial, truth, config.tracker.symmetry), truth) * 180.0 / M_PI;
        }
      }
      tracker->reset(initial);
    }
    const Nanos t0 = mono_now_ns();
    pre.process(*frame->cloud, object, stages);
    const Nanos t1 = mono_now_ns();
    const TrackResult r = tracker->update(TrackerInput{object, frame->cloud.get(), &in, stamp});
    const Nanos t2 = mono_now_ns();
    run.qualities.push_back(loss.update(r.quality, object.size(), frame->seq));
    run.preprocess_ns.record(t1 - t0);
    run.track_ns.record(t2 - t1);
    run.total_ns.record(t2 - t0);
    run.particles.record(r.particles);
    run.estimates.push_back(r.pose_in_sensor);
    if (with_truth) run.truths.push_back(*frame->truth_in_sensor);
    run.stamps_ns.push_back(stamp);
  }
  if (run.estimates.empty()) throw RuntimeError(source.description() + " delivered no frames");
  if (with_truth)
    run.metrics = compute_metrics(run.estimates, run.truths, config.tracker.box_size_m, config.tracker.symmetry);
  run.truthless = truthless_metrics(run.estimates, run.qualities, loss);
  return run;
}

nlohmann::json EvalRun::to_json(const EvalConfig& c) const {
  auto timing = [](const Histogram& h) {
    return nlohmann::json{{"mean", h.mean() * 1e-6},
                          {"p50", static_cast<double>(h.quantile(0.5)) * 1e-6},
                          {"p99", static_cast<double>(h.quantile(0.99)) * 1e-6}};
  };
  nlohmann::json j;
  j["ground_truth"] = has_truth();
  if (has_truth()) j["metrics"] = metrics.to_json();
  // Without truth, what the estimates alone say (with truth too: jitter and drift then add to the metrics).
  j["without_truth"] = truthless.to_json();
  if (!stamps_ns.empty() && stamps_ns.back() > stamps_ns.front())
    j["rate_hz"] = static_cast<double>(stamps_ns.size() - 1) / (static_cast<double>(stamps_ns.back() - stamps_ns.front()) * 1e-9);
  j["processing_rate_hz"] = total_ns.mean() > 0.0 ? 1e9 / total_ns.mean() : 0.0;
  j["timing_ms"] = {{"preprocess", timing(preprocess_ns)}, {"track", timing(track_ns)}, {"total", timing(total_ns)}};
  j["particles"] = stats_json(particles, 1.0);
  if (c.init_detect && has_truth())
    j["detection"] = {{"position_error_mm", detection_error_mm}, {"rotation_error_deg", detection_error_deg}};
  j["config"] = {{"source", c.source_name},
                 {"filter", c.tracker.filter},
                 {"particles", c.tracker.particles},
                 {"leaf_mm", c.tracker.leaf_m * 1e3},
                 {"covariance_mm", c.tracker.covariance_m * 1e3},
                 {"refine", c.tracker.refine_iterations},
                 {"seed", c.tracker.seed},
                 {"threads", c.tracker.threads},
                 {"box_size_m", {c.tracker.box_size_m.x(), c.tracker.box_size_m.y(), c.tracker.box_size_m.z()}},
                 {"object", c.object_name},
                 {"symmetry", symmetry_name(c.tracker.symmetry)},
                 {"init", c.init_detect ? "detect" : "truth"},
                 {"frames", estimates.size()}};
  return j;
}

}  // namespace mmt::controlled
