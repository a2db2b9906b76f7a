// Tracking cost per stage, ours beside PCL's KLD tracker on the same frames, on one and two threads (issue 16).
// Frames of a synthetic scenario are rendered once, preprocessed as mmt-controlled does (10 mm leaf), then each
// tracker runs over all of them from the first frame's truth (detection's one-off cost is mmt-bench-preprocess's).
// Prints a table and, with --json, writes it; never pass/fail: a figure to judge the next change against.
// Usage: mmt-bench-tracker [--scenario NAME] [--frames N] [--particles N] [--json FILE]
#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/cli.hpp"
#include "common/error.hpp"
#include "common/histogram.hpp"
#include "common/main_support.hpp"
#include "domains/controlled/sensing/preprocess.hpp"
#include "domains/controlled/sim/synthetic_scene.hpp"
#include "domains/controlled/tracking/tracker_factory.hpp"

namespace {
using namespace mmt::controlled;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string scenario = "translate";
  int frames = 120;
  int particles = 2000;
  std::string json;
};

struct Row {
  std::string filter;
  int threads = 1;
  mmt::Histogram predict, resample, weigh, refine, track, particles;
  double error_mm = 0;
};

double mean_ms(const mmt::Histogram& h) { return h.mean() * 1e-6; }

Row run(const std::string& filter, int threads, const Options& o, const std::vector<Frame>& frames,
        const std::vector<Cloud>& objects, const Intrinsics& intrinsics) {
  TrackerSettings s;
  s.filter = filter;
  s.particles = o.particles;
  s.threads = threads;
  const auto tracker = make_tracker(s);
  tracker->reset(*frames[0].truth_in_sensor);
  const auto* ours = dynamic_cast<const ParticleFilterTracker*>(tracker.get());
  Row row;
  row.filter = filter;
  row.threads = threads;
  double error = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto t0 = Clock::now();
    const TrackResult r =
        tracker->update(TrackerInput{objects[i], frames[i].cloud.get(), &intrinsics, frames[i].capture_ns});
    row.track.record(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - t0).count());
    row.particles.record(r.particles);
    error += (r.pose_in_sensor.position - frames[i].truth_in_sensor->position).norm();
    if (ours) {
      const FilterStageTimes& t = ours->stage_times();
      row.predict.record(t.predict_ns);
      row.resample.record(t.resample_ns);
      row.weigh.record(t.weigh_ns);
      row.refine.record(t.refine_ns);
    }
  }
  row.error_mm = 1e3 * error / static_cast<double>(frames.size());
  return row;
}

int bench(const Options& o) {
  SyntheticConfig sc;
  sc.scenario = parse_scenario(o.scenario);
  const SyntheticScene scene(sc);
  std::vector<Frame> frames;
  for (int i = 0; i < o.frames; ++i) {
    frames.push_back(scene.render(static_cast<std::uint64_t>(i)));
    frames.back().capture_ns = static_cast<mmt::Nanos>(i) * 1'000'000'000 / static_cast<mmt::Nanos>(sc.intrinsics.fps);
  }
  PreprocessConfig pc;
  pc.leaf_m = 0.010;
  Preprocessor pre(pc);
  if (!pre.learn(*frames[0].cloud)) throw mmt::RuntimeError("no floor in the first frame");
  std::vector<Cloud> objects(frames.size());
  mmt::Histogram preprocess;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    StageTimes t;
    pre.process(*frames[i].cloud, objects[i], t);
    preprocess.record(t.roi_ns + t.floor_ns + t.voxel_ns);
  }
  std::vector<Row> rows;
  for (const char* filter : {"kalman", "pcl-kld"})
    for (int threads : {1, 2}) rows.push_back(run(filter, threads, o, frames, objects, sc.intrinsics));

  std::printf("tracking, synthetic %s, %d frames, %d particles at most, ms per object-frame (mean)\n",
              o.scenario.c_str(), o.frames, o.particles);
  std::printf("preprocess (640x480, 10 mm leaf): mean %.3f ms, p99 %.3f ms\n", mean_ms(preprocess),
              static_cast<double>(preprocess.quantile(0.99)) * 1e-6);
  std::printf("%-8s %7s %8s %9s %8s %8s %8s %8s %10s %9s %12s\n", "filter", "threads", "predict", "resample",
              "weigh", "refine", "track", "p99", "particles", "error mm", "pcl/ours");
  nlohmann::json j = {{"scenario", o.scenario}, {"frames", o.frames}, {"max_particles", o.particles},
                      {"preprocess_ms", {{"mean", mean_ms(preprocess)},
                                         {"p99", static_cast<double>(preprocess.quantile(0.99)) * 1e-6}}},
                      {"runs", nlohmann::json::array()}};
  for (const Row& r : rows) {
    const Row& ours = rows[r.threads == 1 ? 0 : 1];
    const Row& pcl = rows[r.threads == 1 ? 2 : 3];
    const double ratio = mean_ms(pcl.track) / mean_ms(ours.track);
    const bool staged = r.predict.count() > 0;
    const auto stage = [&](const mmt::Histogram& h) { return staged ? mean_ms(h) : 0.0; };
    std::printf("%-8s %7d %8s %9s %8s %8s %8.3f %8.3f %10.0f %9.2f %12s\n", r.filter.c_str(), r.threads,
                staged ? std::to_string(stage(r.predict)).substr(0, 5).c_str() : "-",
                staged ? std::to_string(stage(r.resample)).substr(0, 5).c_str() : "-",
                staged ? std::to_string(stage(r.weigh)).substr(0, 5).c_str() : "-",
                staged ? std::to_string(stage(r.refine)).substr(0, 5).c_str() : "-", mean_ms(r.track),
                static_cast<double>(r.track.quantile(0.99)) * 1e-6, r.particles.mean(), r.error_mm,
                staged ? (std::to_string(static_cast<int>(ratio + 0.5)) + "x").c_str() : "-");
    nlohmann::json run = {{"filter", r.filter},       {"threads", r.threads},
                          {"track_ms", mean_ms(r.track)}, {"track_p99_ms", static_cast<double>(r.track.quantile(0.99)) * 1e-6},
                          {"particles_mean", r.particles.mean()}, {"position_error_mm", r.error_mm}};
    if (staged) {
      run["stages_ms"] = {{"predict", stage(r.predict)}, {"resample", stage(r.resample)},
                          {"weigh", stage(r.weigh)}, {"refine", stage(r.refine)}};
      run["pcl_over_ours"] = ratio;
    }
    j["runs"].push_back(run);
  }
  std::printf("(predict: motion model and the Gauss-Newton proposal; refine: gate, mean, Gauss-Newton, fusion)\n");
  if (!o.json.empty()) {
    std::ofstream f(o.json);
    if (!(f << j.dump(2) << "\n")) throw mmt::RuntimeError("cannot write --json " + o.json);
  }
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  return mmt::run_main("mmt-bench-tracker", argc, argv, [](int n, char** args) {
    Options o;
    mmt::CliParser cli("mmt-bench-tracker", "Tracking time per stage, ours beside pcl-kld, on one and two threads.");
    cli.option("scenario", "NAME", &o.scenario, "synthetic scenario");
    cli.option("frames", "N", &o.frames, "frames", 2, 100000);
    cli.option("particles", "N", &o.particles, "particles (the maximum; ours adapts, pcl-kld is KLD-adaptive)", 10,
               100000);
    cli.option("json", "FILE", &o.json, "write the figures as JSON");
    if (!cli.parse(n, args)) {
      std::printf("%s", cli.help().c_str());
      return 0;
    }
    return bench(o);
  });
}
