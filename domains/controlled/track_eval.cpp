#include "domains/controlled/track_eval.hpp"

#include "common/error.hpp"
#include "common/summary.hpp"

namespace mmt::controlled {

EvalRun run_eval(FrameSource& source, const EvalConfig& config) {
  EvalRun run;
  VoxelGrid grid(config.tracker.leaf_m);
  FloorRemoval floor(config.floor);
  auto tracker = make_tracker(config.tracker);
  const Intrinsics in = source.intrinsics();
  Cloud object;
  std::vector<std::uint8_t> keep;
  for (int i = 0; config.frames == 0 || i < config.frames; ++i) {
    std::optional<Frame> frame = source.next();
    if (!frame) break;
    if (!frame->truth_in_sensor)
      throw RuntimeError("frame " + std::to_string(frame->seq) + " of " + source.description() +
                         " has no ground truth; mmt-track-eval needs it");
    // Recordings carry capture stamps; synthetic frames are stamped at their nominal time, so runs repeat exactly.
    const Nanos stamp = frame->capture_ns != 0 ? frame->capture_ns
                                               : static_cast<Nanos>(static_cast<double>(frame->seq) / in.fps * 1e9);
    if (i == 0) {
      Cloud down;
      grid.filter(*frame->cloud, down);
      if (!floor.learn(down)) throw RuntimeError("no floor plane in the first frame of " + source.description());
      tracker->reset(*frame->truth_in_sensor);
    }
    const Nanos t0 = mono_now_ns();
    floor.mark_above(*frame->cloud, keep);
    grid.filter(*frame->cloud, keep, object);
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
  j["config"] = {{"source", c.source_name},
                 {"filter", c.tracker.filter},
                 {"particles", c.tracker.particles},
                 {"leaf_mm", c.tracker.leaf_m * 1e3},
                 {"covariance_mm", c.tracker.covariance_m * 1e3},
                 {"refine", c.tracker.refine_iterations},
                 {"seed", c.tracker.seed},
                 {"threads", c.tracker.threads},
                 {"box_size_m", {c.tracker.box_size_m.x(), c.tracker.box_size_m.y(), c.tracker.box_size_m.z()}},
                 {"frames", estimates.size()}};
  return j;
}

}  // namespace mmt::controlled
