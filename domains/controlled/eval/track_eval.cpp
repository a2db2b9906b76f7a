#include "domains/controlled/eval/track_eval.hpp"

#include "common/error.hpp"
#include "common/signals.hpp"
#include "domains/controlled/sensing/detection.hpp"
#include "common/summary.hpp"

namespace mmt::controlled {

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
  for (int i = 0; config.frames == 0 || i < config.frames; ++i) {
    if (stop_requested()) {
      run.interrupted = true;
      break;
    }
    std::optional<Frame> frame = source.next();
    if (!frame) break;
    if (!frame->truth_in_sensor)
      throw RuntimeError("frame " + std::to_string(frame->seq) + " of " + source.description() +
                         " has no ground truth; mmt-track-eval needs it");
    // Recordings carry capture stamps; synthetic frames are stamped at their nominal time, so runs repeat exactly.
    const Nanos stamp = frame->capture_ns != 0 ? frame->capture_ns
                                               : static_cast<Nanos>(static_cast<double>(frame->seq) / in.fps * 1e9);
    if (i == 0) {
      if (!pre.learn(*frame->cloud)) throw RuntimeError("no floor plane in the first frame of " + source.description());
      Pose initial = *frame->truth_in_sensor;
      if (config.init_detect) {
        DetectionConfig dc;
        dc.expected_size = config.tracker.box_size_m;
        const auto det = detect_box(*frame->cloud, pre.floor().floor(), pre.floor().cut_height_m(), dc);
        if (!det) throw RuntimeError("--init detect: no object found in the first frame of " + source.description());
        initial = det->box.pose;
        run.detection_error_mm = translation_distance(initial, *frame->truth_in_sensor) * 1e3;
        run.detection_error_deg = box_rotation_angle(initial, *frame->truth_in_sensor) * 180.0 / M_PI;
      }
      tracker->reset(initial);
    }
    const Nanos t0 = mono_now_ns();
    pre.process(*frame->cloud, object, stages);
    const Nanos t1 = mono_now_ns();
    const TrackResult r = tracker->update(TrackerInput{object, frame->cloud.get(), &in, stamp});
    const Nanos t2 = mono_now_ns();
    run.preprocess_ns.record(t1 - t0);
    run.track_ns.record(t2 - t1);
    run.total_ns.record(t2 - t0);
    run.particles.record(r.particles);
    run.estimates.push_back(r.pose_in_sensor);
    run.truths.push_back(*frame->truth_in_sensor);
    run.stamps_ns.push_back(stamp);
  }
  if (run.estimates.empty()) throw RuntimeError(source.description() + " delivered no frames");
  run.metrics = compute_metrics(run.estimates, run.truths, config.tracker.box_size_m);
  return run;
}

nlohmann::json EvalRun::to_json(const EvalConfig& c) const {
  auto timing = [](const Histogram& h) {
    return nlohmann::json{{"mean", h.mean() * 1e-6},
                          {"p50", static_cast<double>(h.quantile(0.5)) * 1e-6},
                          {"p99", static_cast<double>(h.quantile(0.99)) * 1e-6}};
  };
  nlohmann::json j;
  j["metrics"] = metrics.to_json();
  j["timing_ms"] = {{"preprocess", timing(preprocess_ns)}, {"track", timing(track_ns)}, {"total", timing(total_ns)}};
  j["particles"] = stats_json(particles, 1.0);
  if (c.init_detect) j["detection"] = {{"position_error_mm", detection_error_mm}, {"rotation_error_deg", detection_error_deg}};
  j["config"] = {{"source", c.source_name},
                 {"filter", c.tracker.filter},
                 {"particles", c.tracker.particles},
                 {"leaf_mm", c.tracker.leaf_m * 1e3},
                 {"covariance_mm", c.tracker.covariance_m * 1e3},
                 {"refine", c.tracker.refine_iterations},
                 {"seed", c.tracker.seed},
                 {"threads", c.tracker.threads},
                 {"box_size_m", {c.tracker.box_size_m.x(), c.tracker.box_size_m.y(), c.tracker.box_size_m.z()}},
                 {"init", c.init_detect ? "detect" : "truth"},
                 {"frames", estimates.size()}};
  return j;
}

}  // namespace mmt::controlled
