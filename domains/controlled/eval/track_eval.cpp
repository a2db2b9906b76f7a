#include "domains/controlled/eval/track_eval.hpp"

#include <cmath>

#include "common/error.hpp"
#include "common/geometry.hpp"
#include "common/signals.hpp"
#include "common/summary.hpp"
#include "domains/controlled/tracking/track_set.hpp"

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

// The first frame: the floor, and the object's track from its first pose — detected as mmt-controlled detects
// it (the track set's one detection), or the truth with --init truth. With truth, how far detection was.
TrackSet start_track(const Frame& first, const std::string& source, Preprocessor& pre, const EvalConfig& config,
                     const Intrinsics& in, EvalRun& run) {
  if (!pre.learn(*first.cloud)) throw RuntimeError("no floor plane in the first frame of " + source);
  TrackSetConfig tc;
  tc.tracker = config.tracker;
  tc.detection.accept_size_mismatch = config.accept_size_mismatch;
  TrackSet tracks(tc, pre.floor().floor(), pre.floor().cut_height_m());
  ObjectEntry object;  // --object: its edges, and its mesh with the distance field already built (the tracker's)
  object.name = config.object_name;
  object.dimensions_m = config.tracker.box_size_m;
  if (config.tracker.mesh) object.geometry = config.tracker.mesh->mesh;
  object.symmetry = config.tracker.symmetry;
  object.symmetry_frame = config.tracker.symmetry_frame;
  if (!config.init_detect) {
    tracks.add(object, *first.truth_in_sensor, "truth");
    return tracks;
  }
  Pose initial;
  try {
    initial = tracks.detect_start(object, *first.cloud, in).pose;
  } catch (const RuntimeError& e) {
    throw RuntimeError("--init detect, " + source + ": " + e.what());
  }
  if (first.truth_in_sensor) {
    const Pose& truth = *first.truth_in_sensor;
    const Pose found = closest_symmetric(initial, truth, config.tracker.symmetry, config.tracker.symmetry_frame);
    run.detection_error_mm = translation_distance(found, truth) * 1e3;
    run.detection_error_deg = rotation_angle(found, truth) * 180.0 / M_PI;
  }
  return tracks;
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
  const Intrinsics in = source.intrinsics();
  Cloud object;
  StageTimes stages;
  std::optional<TrackSet> tracks;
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
    if (i == 0) tracks.emplace(start_track(*frame, source.description(), pre, config, in, run));
    const Nanos t0 = mono_now_ns();
    const PixelWindow window =
        config.window_margin_m > 0.0 && i > 0 ? tracks->window(in, 1.0 / in.fps, config.window_margin_m) : PixelWindow{};
    pre.process(*frame->cloud, window, object, stages);
    const Nanos t1 = mono_now_ns();
    // As in mmt-controlled: a lost object holds its last pose and is re-detected.
    const TrackStep step = tracks->step(0, object, frame->cloud.get(), in, stamp, frame->seq);
    const Nanos t2 = mono_now_ns();
    run.qualities.push_back(step.result.quality);
    run.preprocess_ns.record(t1 - t0);
    run.track_ns.record(t2 - t1);
    run.total_ns.record(t2 - t0);
    run.particles.record(step.result.particles);
    run.estimates.push_back(step.result.pose_in_sensor);
    if (with_truth) run.truths.push_back(*frame->truth_in_sensor);
    run.stamps_ns.push_back(stamp);
  }
  if (run.estimates.empty()) throw RuntimeError(source.description() + " delivered no frames");
  if (with_truth)
    run.metrics = compute_metrics(run.estimates, run.truths, config.tracker.box_size_m, config.tracker.symmetry,
                                  config.tracker.symmetry_frame,
                                  config.tracker.mesh ? Eigen::Vector3d(config.tracker.mesh->mesh->bounds().center())
                                                      : Eigen::Vector3d::Zero());
  run.truthless = truthless_metrics(run.estimates, run.qualities, tracks->tracks().front().loss);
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
                 {"window_mm", c.window_margin_m * 1e3},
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
