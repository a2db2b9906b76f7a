// Tracking cost per stage, ours beside PCL's KLD tracker on the same frames, on one and two threads (issue 16).
// Frames of a synthetic scenario are rendered once, preprocessed as mmt-controlled does (10 mm leaf), then each
// tracker runs over all of them from the first frame's truth (detection's one-off cost is mmt-bench-preprocess's).
// Prints a table and, with --json, writes it; never pass/fail: a figure to judge the next change against.
// --mesh-vs-box LIST (issue 17): each mesh (can, bracket — built in code — or mesh:FILE) against the box primitive
// of its bounding box in the same pose, both rendered and tracked alike; rounds alternate the two, and the
// median ratio is printed (the machine is shared: a ratio within one run, not an absolute time).
// Our tracker preprocesses its own image window each frame (issue 30), timed apart, and the whole frame's cost
// (window + tracking) is printed. --error-budget: where the mean error comes from (bias against scatter, with the
// sensor's noise, quantisation and holes taken away in turn, and the floor cut lowered).
// Usage: mmt-bench-tracker [--scenario NAME] [--frames N] [--particles N] [--mesh-vs-box LIST] [--error-budget]
//                          [--json FILE]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/cli.hpp"
#include "common/error.hpp"
#include "common/histogram.hpp"
#include "common/main_support.hpp"
#include "domains/controlled/sensing/object_library.hpp"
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
  std::string mesh_vs_box;
  int rounds = 3;
  bool error_budget = false;
};

// A scenario's frames rendered and preprocessed as mmt-controlled does.
struct Sequence {
  Intrinsics intrinsics;
  std::vector<Frame> frames;
  std::vector<Cloud> objects;  //!< each frame preprocessed whole
  mmt::Histogram preprocess;
  std::optional<Preprocessor> pre;  //!< with its floor learned: our tracker preprocesses its own window per frame
};

Sequence render(const Options& o, const SyntheticConfig& base) {
  SyntheticConfig sc = base;
  sc.scenario = parse_scenario(o.scenario);
  const SyntheticScene scene(sc);
  Sequence q;
  q.intrinsics = sc.intrinsics;
  for (int i = 0; i < o.frames; ++i) {
    q.frames.push_back(scene.render(static_cast<std::uint64_t>(i)));
    q.frames.back().capture_ns = static_cast<mmt::Nanos>(i) * 1'000'000'000 / static_cast<mmt::Nanos>(sc.intrinsics.fps);
  }
  PreprocessConfig pc;
  pc.leaf_m = 0.010;
  Preprocessor& pre = q.pre.emplace(pc);
  if (!pre.learn(*q.frames[0].cloud)) throw mmt::RuntimeError("no floor in the first frame");
  q.objects.resize(q.frames.size());
  for (std::size_t i = 0; i < q.frames.size(); ++i) {
    StageTimes t;
    pre.process(*q.frames[i].cloud, q.objects[i], t);
    q.preprocess.record(t.roi_ns + t.floor_ns + t.voxel_ns);
  }
  return q;
}

struct Row {
  std::string filter;
  int threads = 1;
  mmt::Histogram predict, resample, weigh, refine, track, particles;
  mmt::Histogram window_preprocess, frame;  // ours: its window's preprocessing, and that plus tracking
  double error_mm = 0;
};

// The window mmt-track-eval preprocesses (TrackSet::window): the box at its latest estimate, 5 cm around it,
// swept by its velocity over a frame.
constexpr double kWindowMarginM = 0.05;

double mean_ms(const mmt::Histogram& h) { return h.mean() * 1e-6; }

// pcl-kld gets every frame preprocessed whole (the thesis's pipeline); ours, with `pre`, preprocesses the window
// of its own latest estimate before each update, as mmt-track-eval does.
Row run(const std::string& filter, int threads, const Options& o, const std::vector<Frame>& frames,
        const std::vector<Cloud>& objects, const Intrinsics& intrinsics, TrackerSettings s = {},
        Preprocessor* pre = nullptr) {
  s.filter = filter;
  s.particles = o.particles;
  s.threads = threads;
  if (pre) s.floor = pre->floor().floor();  // as TrackSet gives its trackers: the box fit's floor band
  const auto tracker = make_tracker(s);
  tracker->reset(*frames[0].truth_in_sensor);
  const auto* ours = dynamic_cast<const ParticleFilterTracker*>(tracker.get());
  Row row;
  row.filter = filter;
  row.threads = threads;
  double error = 0;
  const Eigen::Vector3d h = 0.5 * s.box_size_m;
  const Eigen::AlignedBox3d bounds = s.mesh ? s.mesh->mesh->bounds() : Eigen::AlignedBox3d(-h, h);
  mmt::Pose last = *frames[0].truth_in_sensor;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Cloud windowed;
  windowed.reserve(objects[0].size() * 2);
  const auto ns = [](Clock::duration d) { return std::chrono::duration_cast<std::chrono::nanoseconds>(d).count(); };
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto t0 = Clock::now();
    const Cloud* points = &objects[i];
    if (pre) {
      StageTimes st;
      pre->process(*frames[i].cloud, object_window(intrinsics, last, bounds, velocity, 1.0 / intrinsics.fps, kWindowMarginM),
                   windowed, st);
      points = &windowed;
    }
    const auto t1 = Clock::now();
    const TrackResult r = tracker->update(TrackerInput{*points, frames[i].cloud.get(), &intrinsics, frames[i].capture_ns});
    const auto t2 = Clock::now();
    last = r.pose_in_sensor;
    velocity = r.velocity;
    row.track.record(ns(t2 - t1));
    if (pre) {
      row.window_preprocess.record(ns(t1 - t0));
      row.frame.record(ns(t2 - t0));
    }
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

// --mesh-vs-box: one row per mesh, the median over rounds of mesh time / box time on one thread.
int mesh_vs_box(const Options& o) {
  std::printf("mesh against the box primitive of its bounding box, same pose, synthetic %s, %d frames, one thread, "
              "from the truth; ms per frame (median of %d alternating rounds)\n",
              o.scenario.c_str(), o.frames, o.rounds);
  std::printf("%-28s %9s %9s %7s %13s %13s\n", "mesh", "mesh ms", "box ms", "ratio", "mesh err mm", "box err mm");
  nlohmann::json j = {{"scenario", o.scenario}, {"frames", o.frames}, {"rounds", o.rounds},
                      {"meshes", nlohmann::json::array()}};
  for (const std::string& spec : mmt::split_list("--mesh-vs-box", o.mesh_vs_box)) {
    const auto mesh = spec == "can"       ? std::make_shared<const TriangleMesh>(can_mesh())
                      : spec == "bracket" ? std::make_shared<const TriangleMesh>(bracket_mesh())
                                          : resolve_object(spec, MMT_OBJECT_LIBRARY_FILE).geometry;
    if (!mesh) throw mmt::ConfigError("--mesh-vs-box '" + spec + "': not a mesh (can, bracket or mesh:FILE)");
    SyntheticConfig with_mesh, with_box;
    with_mesh.box_size_m = with_box.box_size_m = mesh->bounds().sizes();  // the box in the mesh's own frame
    with_mesh.object_mesh = mesh;
    const Sequence qm = render(o, with_mesh), qb = render(o, with_box);
    TrackerSettings sm, sb;
    sm.box_size_m = sb.box_size_m = with_box.box_size_m;
    sm.particles = sb.particles = o.particles;
    sm.mesh = MeshShape::build(*mesh);
    sm.symmetry = sm.mesh->symmetry;
    std::vector<double> ratios;
    Row m, b;
    for (int r = 0; r < o.rounds; ++r) {
      m = run("kalman", 1, o, qm.frames, qm.objects, qm.intrinsics, sm);
      b = run("kalman", 1, o, qb.frames, qb.objects, qb.intrinsics, sb);
      ratios.push_back(mean_ms(m.track) / mean_ms(b.track));
    }
    std::sort(ratios.begin(), ratios.end());
    const double ratio = ratios[ratios.size() / 2];
    std::printf("%-28s %9.3f %9.3f %6.2fx %13.2f %13.2f\n", spec.substr(0, 28).c_str(), mean_ms(m.track),
                mean_ms(b.track), ratio, m.error_mm, b.error_mm);
    j["meshes"].push_back({{"mesh", spec}, {"mesh_ms", mean_ms(m.track)}, {"box_ms", mean_ms(b.track)},
                           {"mesh_over_box", ratio}, {"mesh_error_mm", m.error_mm}, {"box_error_mm", b.error_mm},
                           {"mesh_stages_ms", {{"predict", mean_ms(m.predict)}, {"weigh", mean_ms(m.weigh)},
                                               {"refine", mean_ms(m.refine)}}},
                           {"box_stages_ms", {{"predict", mean_ms(b.predict)}, {"weigh", mean_ms(b.weigh)},
                                              {"refine", mean_ms(b.refine)}}}});
  }
  if (!o.json.empty()) {
    std::ofstream f(o.json);
    if (!(f << j.dump(2) << "\n")) throw mmt::RuntimeError("cannot write --json " + o.json);
  }
  return 0;
}

// --error-budget: where the mean error comes from. The scenario is rendered again with one error source taken away
// at a time (the sensor's noise, then its depth quantisation, then edge holes and dropouts), and the floor cut is
// lowered; each row tracks from the truth and splits the error, in the box's own frame, into its bias (the mean
// offset over the frames) and the scatter about it (RMS); a bias that stays once the noise is gone is the model's.
int error_budget(const Options& o) {
  struct Case {
    const char* name;
    double noise_scale;
    bool quantize;
    bool holes;
    double cut_margin_m;
  };
  const Case cases[] = {{"as rendered", 1.0, true, true, 0.004},
                        {"no depth noise", 0.0, true, true, 0.004},
                        {"no noise, no quantisation", 0.0, false, true, 0.004},
                        {"no noise, quantisation, holes, dropouts", 0.0, false, false, 0.004},
                        {"as rendered, floor cut 4 mm lower", 1.0, true, true, 0.0}};
  std::printf("error budget, synthetic %s, %d frames, kalman, one thread, from the truth; box frame: x along 21 cm, "
              "z up\n", o.scenario.c_str(), o.frames);
  std::printf("%-42s %9s %9s %26s %22s %9s\n", "case", "mean mm", "mean deg", "bias x/y/z mm", "scatter x/y/z mm",
              "bias deg");
  for (const Case& c : cases) {
    SyntheticConfig sc;
    sc.noise_scale = c.noise_scale;
    sc.quantize_disparity = c.quantize;
    if (!c.holes) sc.edge_hole_jump_m = 0.0, sc.dropout_probability = 0.0;
    sc.scenario = parse_scenario(o.scenario);
    const SyntheticScene scene(sc);
    PreprocessConfig pc;
    pc.leaf_m = 0.010;
    pc.floor.cut_margin_m = c.cut_margin_m;
    Preprocessor pre(pc);
    TrackerSettings s;
    s.particles = o.particles;
    s.threads = 1;
    std::unique_ptr<Tracker> tracker;  // made once the floor is known, as TrackSet does
    Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero(), rot_sum = Eigen::Vector3d::Zero();
    double mean_mm = 0, mean_deg = 0;
    Cloud object;
    for (int i = 0; i < o.frames; ++i) {
      const Frame f = scene.render(static_cast<std::uint64_t>(i));
      if (i == 0) {
        if (!pre.learn(*f.cloud)) throw mmt::RuntimeError("no floor in the first frame");
        s.floor = pre.floor().floor();
        tracker = make_tracker(s);
        tracker->reset(*f.truth_in_sensor);
      }
      StageTimes t;
      pre.process(*f.cloud, object, t);
      const auto stamp = static_cast<mmt::Nanos>(i) * 1'000'000'000 / static_cast<mmt::Nanos>(sc.intrinsics.fps);
      const TrackResult r = tracker->update(TrackerInput{object, f.cloud.get(), &sc.intrinsics, stamp});
      const mmt::Pose& truth = *f.truth_in_sensor;
      const Eigen::Vector3d e = truth.orientation.conjugate() * (r.pose_in_sensor.position - truth.position);
      // The rotation error about the box's own axes; a box's half-turns are no error.
      Eigen::Vector3d best = Eigen::Vector3d::Constant(10.0);
      for (int k = 0; k < 4; ++k) {
        const Eigen::Quaterniond flip = k == 0 ? Eigen::Quaterniond::Identity()
                                               : Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::Unit(k - 1)));
        const Eigen::Vector3d d = mmt::so3_log(truth.orientation.conjugate() * r.pose_in_sensor.orientation * flip);
        if (d.norm() < best.norm()) best = d;
      }
      sum += e;
      sum2 += e.cwiseProduct(e);
      rot_sum += best;
      mean_mm += e.norm();
      mean_deg += best.norm() * 180.0 / M_PI;
    }
    const double n = o.frames;
    const Eigen::Vector3d bias = sum / n, scatter = (sum2 / n - bias.cwiseProduct(bias)).cwiseMax(0.0).cwiseSqrt();
    const Eigen::Vector3d rot_bias = rot_sum / n * 180.0 / M_PI;
    std::printf("%-42s %9.2f %9.2f %8.2f/%8.2f/%8.2f %6.2f/%6.2f/%6.2f %5.2f/%5.2f/%5.2f\n", c.name,
                mean_mm / n * 1e3, mean_deg / n, 1e3 * bias.x(), 1e3 * bias.y(), 1e3 * bias.z(), 1e3 * scatter.x(),
                1e3 * scatter.y(), 1e3 * scatter.z(), rot_bias.x(), rot_bias.y(), rot_bias.z());
  }
  return 0;
}

int bench(const Options& o) {
  if (!o.mesh_vs_box.empty()) return mesh_vs_box(o);
  if (o.error_budget) return error_budget(o);
  SyntheticConfig sc;
  const Sequence q = render(o, sc);
  const std::vector<Frame>& frames = q.frames;
  const std::vector<Cloud>& objects = q.objects;
  const mmt::Histogram& preprocess = q.preprocess;
  sc.intrinsics = q.intrinsics;
  std::vector<Row> rows;
  Preprocessor pre = *q.pre;
  for (const char* filter : {"kalman", "pcl-kld"})
    for (int threads : {1, 2})
      rows.push_back(run(filter, threads, o, frames, objects, sc.intrinsics, {},
                         std::string(filter) == "kalman" ? &pre : nullptr));

  std::printf("tracking, synthetic %s, %d frames, %d particles at most, ms per object-frame (mean)\n",
              o.scenario.c_str(), o.frames, o.particles);
  std::printf("preprocess (640x480, 10 mm leaf): whole frame mean %.3f ms, p99 %.3f ms; the tracked box's window "
              "(%.0f mm around it) mean %.3f ms, p99 %.3f ms\n",
              mean_ms(preprocess), static_cast<double>(preprocess.quantile(0.99)) * 1e-6, kWindowMarginM * 1e3,
              mean_ms(rows[0].window_preprocess), static_cast<double>(rows[0].window_preprocess.quantile(0.99)) * 1e-6);
  std::printf("one thread, a whole frame (window preprocessing + tracking): mean %.3f ms, p99 %.3f ms\n",
              mean_ms(rows[0].frame), static_cast<double>(rows[0].frame.quantile(0.99)) * 1e-6);
  std::printf("%-8s %7s %8s %9s %8s %8s %8s %8s %10s %9s %12s\n", "filter", "threads", "predict", "resample",
              "weigh", "refine", "track", "p99", "particles", "error mm", "pcl/ours");
  nlohmann::json j = {{"scenario", o.scenario}, {"frames", o.frames}, {"max_particles", o.particles},
                      {"preprocess_ms", {{"mean", mean_ms(preprocess)},
                                         {"p99", static_cast<double>(preprocess.quantile(0.99)) * 1e-6}}},
                      {"window_preprocess_ms", {{"mean", mean_ms(rows[0].window_preprocess)},
                                                {"p99", static_cast<double>(rows[0].window_preprocess.quantile(0.99)) * 1e-6},
                                                {"margin_mm", kWindowMarginM * 1e3}}},
                      {"frame_ms", {{"mean", mean_ms(rows[0].frame)},
                                    {"p99", static_cast<double>(rows[0].frame.quantile(0.99)) * 1e-6}}},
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
    cli.option("mesh-vs-box", "LIST", &o.mesh_vs_box,
               "instead: each mesh (can, bracket, or mesh:FILE) against its bounding box as a primitive, same pose");
    cli.option("rounds", "N", &o.rounds, "--mesh-vs-box: alternating rounds (the ratio is their median)", 1, 100);
    cli.option("json", "FILE", &o.json, "write the figures as JSON");
    cli.flag("error-budget", &o.error_budget,
             "instead: the error's bias and scatter with the sensor's noise, quantisation and holes taken away in turn");
    if (!cli.parse(n, args)) {
      std::printf("%s", cli.help().c_str());
      return 0;
    }
    return bench(o);
  });
}
