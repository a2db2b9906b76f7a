// mmt-track-eval: offline tracking experiments with ground truth (thesis chapter 5). One run writes metrics and
// timing as JSON and the poses as CSV; --sweep KEY=V1,V2,... repeats it over a parameter and writes a CSV plus
// gnuplot PNGs; --figures DIR reproduces the thesis's figures (Fig. 5.1–5.17) in one go.
#include <algorithm>
#include <unistd.h>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "common/cli.hpp"
#include "common/error.hpp"
#include "common/log.hpp"
#include "common/main_support.hpp"
#include "common/signals.hpp"
#include "common/summary.hpp"
#include "domains/controlled/sensing/object_library.hpp"
#include "domains/controlled/sensing/sources/pcd_sequence.hpp"
#include "domains/controlled/sim/synthetic_source.hpp"
#include "domains/controlled/eval/track_eval.hpp"

namespace mc = mmt::controlled;

namespace {

struct Options {
  std::string scenario = "translate";
  std::string sequence;
  std::string init = "detect";  // ground truth is for evaluation: the tracker starts from detection
  std::string poses_out, json_out, sweep, figures;
  std::string export_mesh;  // NAME:FILE
  int frames = 0;
  int seed = 1;
  double leaf_mm = 10.0, covariance_mm = 15.0;
  double peak_speed = 0.0;  // m/s; 0 = the scenario's own
  double window_mm = 50.0;  // preprocessing window around the tracked object; 0 = the whole frame
  mc::TrackerSettings tracker;
  std::string object = "box:0.21x0.09x0.06";
  std::string symmetry;                          // empty: box for a box; for a mesh, the library's or found from its shape
  std::string objects_file;                      // the object library (empty: the shipped one)
  std::shared_ptr<const mc::TriangleMesh> mesh;  // a mesh object
  bool accept_size_mismatch = false;
};

// --object (a box:LxWxH, a mesh:FILE or an object-library name; a mesh loaded, checked and turned into its
// distance field now) and --symmetry.
void set_object(Options& o) {
  const mc::ObjectEntry e = mc::resolve_object(o.object, o.objects_file.empty() ? MMT_OBJECT_LIBRARY_FILE : o.objects_file,
                                               o.symmetry.empty() ? "auto" : o.symmetry);
  o.tracker.box_size_m = e.dimensions_m;
  if (e.geometry) {
    o.mesh = e.geometry;
    o.tracker.mesh = mc::MeshShape::build(*o.mesh);
    o.tracker.symmetry = e.symmetry_auto ? o.tracker.mesh->symmetry : e.symmetry;
    o.tracker.symmetry_frame = e.symmetry_auto ? o.tracker.mesh->symmetry_frame : e.symmetry_frame;
  } else {
    o.tracker.symmetry = mmt::parse_symmetry(o.symmetry.empty() ? "box" : o.symmetry);
  }
}

std::unique_ptr<mc::FrameSource> make_eval_source(const Options& o, const std::string& scenario) {
  if (!o.sequence.empty()) return std::make_unique<mc::PcdSource>(mc::PcdSourceConfig{o.sequence, "--sequence "});
  mc::SyntheticConfig s;
  s.scenario = mc::parse_scenario(scenario);
  s.seed = static_cast<std::uint64_t>(o.seed);
  s.box_size_m = o.tracker.box_size_m;
  s.object_mesh = o.mesh;
  if (o.peak_speed > 0) {
    if (s.scenario != mc::Scenario::Fast && s.scenario != mc::Scenario::Faster)
      throw mmt::ConfigError("--peak-speed (or --sweep speed) needs --scenario fast or faster, not '" + scenario + "'");
    // The cosine profile over distance D and time T peaks at v = π/2 · D/T (and a = π²/2 · D/T²).
    s.fast_move_s = s.faster_move_s = M_PI / 2 * s.fast_distance_m / o.peak_speed;
  }
  return std::make_unique<mc::SyntheticSource>(s);
}

// One full cycle of the synthetic motion (there and back) unless --frames says otherwise.
int default_frames(const Options& o) {
  if (o.frames > 0 || !o.sequence.empty()) return o.frames;
  const mc::SyntheticConfig s;
  return static_cast<int>(2 * (s.hold_s + s.move_s) * s.intrinsics.fps);
}

mc::EvalRun run_one(const Options& o, const mc::TrackerSettings& t, const std::string& scenario) {
  auto source = make_eval_source(o, scenario);
  mc::EvalConfig c;
  c.tracker = t;
  c.frames = default_frames(o);
  c.init_detect = o.init == "detect";
  c.window_margin_m = o.window_mm * 1e-3;
  c.accept_size_mismatch = o.accept_size_mismatch;
  c.source_name = source->description();
  c.object_name = o.object;
  return mc::run_eval(*source, c);
}

void write_poses(const std::string& path, const mc::EvalRun& run) {
  std::ofstream out(path);
  if (!out) throw mmt::RuntimeError("cannot write --poses-out '" + path + "'");
  out << "frame,timestamp_ns,x,y,z,qw,qx,qy,qz\n";
  char line[256];
  for (std::size_t i = 0; i < run.estimates.size(); ++i) {
    const auto& p = run.estimates[i];
    std::snprintf(line, sizeof line, "%zu,%lld,%.6f,%.6f,%.6f,%.8f,%.8f,%.8f,%.8f\n", i,
                  static_cast<long long>(run.stamps_ns[i]), p.position.x(), p.position.y(), p.position.z(),
                  p.orientation.w(), p.orientation.x(), p.orientation.y(), p.orientation.z());
    out << line;
  }
}

// Runs a gnuplot script and reads what gnuplot says: a plot of several values that gnuplot finds empty ("empty x
// range"), or all at zero ("empty y range [0:0]"), is a broken figure, not a warning to scroll past. A sweep of
// one value draws a single point, whose ranges are empty by nature.
void gnuplot(const std::string& script, bool several_values = true) {
  char path[] = "/tmp/mmt-gnuplot-XXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0) throw mmt::RuntimeError("cannot write a gnuplot script to /tmp");
  {
    std::ofstream out(path);
    out << script;
  }
  close(fd);
  FILE* p = popen(("gnuplot " + std::string(path) + " 2>&1").c_str(), "r");
  if (p == nullptr) throw mmt::RuntimeError("cannot run gnuplot (install gnuplot-nox)");
  std::string said;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p) != nullptr) said += buf;
  const int rc = pclose(p);
  std::remove(path);
  if ((several_values && said.find("empty x range") != std::string::npos) ||
      said.find("empty y range [0:0]") != std::string::npos)
    throw mmt::RuntimeError("gnuplot drew an empty plot (a figure without data):\n" + said);
  if (rc != 0 || !said.empty()) mmt::log::warn("gnuplot: %s", said.c_str());
}

bool have_gnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

struct SweepRow {
  std::string value;
  mc::EvalRun run;
};

// A sweep, checked as the command line's own options are (same ranges, same choices) before anything runs.
struct SweepSpec {
  std::string key;
  std::vector<std::string> values;
};

std::string trimmed(double x) {
  std::ostringstream o;
  o << x;
  return o.str();
}

SweepSpec parse_sweep(const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos)
    throw mmt::ConfigError("--sweep '" + spec + "': use KEY=V1,V2,... (KEY: particles|leaf|covariance|filter|speed)");
  SweepSpec s;
  s.key = spec.substr(0, eq);
  s.values = mmt::split_list("--sweep", spec.substr(eq + 1));
  const auto number = [&](const std::string& v, double lo, double hi, bool integer) {
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (end == v.c_str() || *end != '\0' || !(x >= lo && x <= hi) || (integer && x != std::floor(x)))
      throw mmt::ConfigError("--sweep " + s.key + ": '" + v + "' is not " + (integer ? "an integer" : "a number") +
                             " in [" + trimmed(lo) + ", " + trimmed(hi) + "] (as --" + s.key +
                             (s.key == "leaf" || s.key == "covariance" ? "-mm" : "") + ")");
  };
  static const std::vector<std::string> filters = {"basic", "kld", "wa", "kld-wa", "kalman", "pcl-kld"};
  for (const std::string& v : s.values) {
    if (s.key == "particles") number(v, 10, 100000, true);
    else if (s.key == "leaf") number(v, 2.0, 50.0, false);
    else if (s.key == "covariance") number(v, 0.1, 200.0, false);
    else if (s.key == "speed") number(v, 0.05, 5.0, false);
    else if (s.key == "filter") {
      if (std::find(filters.begin(), filters.end(), v) == filters.end())
        throw mmt::ConfigError("--sweep filter: '" + v + "' is none of basic|kld|wa|kld-wa|kalman|pcl-kld");
    } else {
      throw mmt::ConfigError("--sweep: unknown key '" + s.key + "'; use particles|leaf|covariance|filter|speed");
    }
  }
  return s;
}

mc::TrackerSettings with_value(mc::TrackerSettings t, const std::string& key, const std::string& v) {
  if (key == "particles") t.particles = std::stoi(v);
  else if (key == "leaf") t.leaf_m = std::stod(v) * 1e-3;
  else if (key == "covariance") t.covariance_m = std::stod(v) * 1e-3;
  else if (key == "filter") t.filter = v;
  return t;  // speed: a property of the scene (with_scene_value)
}

Options with_scene_value(Options o, const std::string& key, const std::string& v) {
  if (key == "speed") o.peak_speed = std::stod(v);
  return o;
}

// Sweeps one parameter; writes DIR/sweep_KEY[_scenario].csv and error/time PNGs.
std::vector<SweepRow> sweep(const Options& o, const std::string& spec, const std::string& scenario,
                            const std::string& dir) {
  const SweepSpec parsed = parse_sweep(spec);
  const std::string& key = parsed.key;
  const std::vector<std::string>& values = parsed.values;
  std::vector<SweepRow> rows;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const std::string& v = values[i];
    std::fprintf(stderr, "\r[%zu/%zu] %s=%s on %s ...", i + 1, values.size(), key.c_str(), v.c_str(), scenario.c_str());
    mc::EvalRun run = run_one(with_scene_value(o, key, v), with_value(o.tracker, key, v), scenario);
    if (run.interrupted) break;  // a stop signal: keep the rows that completed
    rows.push_back({v, std::move(run)});
  }
  if (rows.empty()) return rows;
  std::fprintf(stderr, "\n");
  std::filesystem::create_directories(dir);
  const std::string stem = dir + "/sweep_" + key + "_" + scenario;
  {
    std::ofstream csv(stem + ".csv");
    csv << key << ",trans_mean_mm,rot_mean_deg,trans_rms_max_mm,rot_rms_max_deg,static_jitter_mm,static_jitter_deg,"
                  "filter_delay_frames,success_rate,track_ms_mean,track_ms_p99,preprocess_ms_mean,particles_mean\n";
    for (const auto& r : rows) {
      const auto& m = r.run.metrics;
      csv << r.value << "," << m.trans_mean_mm << "," << m.rot_mean_deg << "," << m.trans_rms_mm.maxCoeff() << ","
          << m.rot_rms_deg.maxCoeff() << "," << m.static_jitter_mm << "," << m.static_jitter_deg << ","
          << m.filter_delay_frames << "," << m.success_rate << "," << r.run.track_ns.mean() * 1e-6 << ","
          << static_cast<double>(r.run.track_ns.quantile(0.99)) * 1e-6 << "," << r.run.preprocess_ns.mean() * 1e-6
          << "," << r.run.particles.mean() << "\n";
    }
  }
  if (have_gnuplot()) {
    // A filter sweep is categorical: row number as x, the value as its tic (xtic() comes last in `using`).
    const bool categorical = key == "filter";
    const auto col = [&](int c) { return categorical ? "0:" + std::to_string(c) + ":xtic(1)" : "1:" + std::to_string(c); };
    const std::string style = categorical ? "with points pt 7 ps 1.5" : "with linespoints";  // no lines between kinds
    std::ostringstream g;
    g << "set datafile separator ','\nset terminal pngcairo size 900,560\nset grid\nset key top left\n"
      << "set xlabel '" << (key == "speed" ? "peak speed [m/s]" : key) << "'\n"
      << (key == "particles" ? "set logscale x 2\n" : "")
      << (key == "speed" ? "set yrange [0:*]\nset y2range [0:*]\n" : "")  // flat is the result: do not zoom into noise
      << (categorical ? "set offsets 0.5, 0.5, 0, 0\n" : "");
    // Millimetres on the left axis, degrees on the right: one number line for both hid the smaller.
    g << "set output '" << stem << "_error.png'\nset title 'Tracking error vs " << key << " (" << scenario
      << ")'\nset ylabel 'mean translation error [mm]'\nset y2label 'mean rotation error [deg]'\nset ytics nomirror\n"
      << "set y2tics\nplot '" << stem << ".csv' every ::1 using " << col(2) << " " << style << " title "
      << "'translation [mm]', '' every ::1 using " << col(3) << " axes x1y2 " << style << " title 'rotation [deg]'\n";
    g << "unset y2label\nunset y2tics\nset ytics mirror\n";
    g << "set output '" << stem << "_time.png'\nset title 'Processing time vs " << key << " (" << scenario
      << ")'\nset ylabel 'ms per frame'\nplot '" << stem << ".csv' every ::1 using " << col(10) << " " << style
      << " title 'tracking mean', '' every ::1 using " << col(11) << " " << style << " title 'tracking p99', '' "
      << "every ::1 using " << col(12) << " " << style << " title 'preprocessing mean'\n";
    gnuplot(g.str(), rows.size() > 1);
  }
  return rows;
}

// The --json file of a sweep: {sweep, scenario, runs [{value, metrics, timing, config, ...}]}.
void write_sweep_json(const Options& o, const std::vector<SweepRow>& rows) {
  const std::string key = parse_sweep(o.sweep).key;
  nlohmann::json runs = nlohmann::json::array();
  for (const SweepRow& r : rows) {
    mc::EvalConfig c;
    c.tracker = with_value(o.tracker, key, r.value);
    c.init_detect = o.init == "detect";
    c.window_margin_m = o.window_mm * 1e-3;
    c.source_name = o.sequence.empty() ? "synthetic:" + o.scenario : "pcd:" + o.sequence;
    c.object_name = o.object;
    nlohmann::json j = r.run.to_json(c);
    j["value"] = r.value;
    runs.push_back(j);
  }
  mmt::write_json_file(o.json_out, {{"sweep", key}, {"scenario", o.scenario}, {"runs", runs}});
}

// Thesis figures: sweeps over particles, leaf and covariance; per-filter time, delay curves and static FFT.
void figures(Options o, const std::string& dir) {
  // Each sweep writes its figures as it completes; a stop signal ends the series after the figures done so far.
  for (const auto& [spec, scenario] : {std::pair{"particles=250,500,1000,2000,4000", "static"},
                                       {"particles=250,500,1000,2000,4000", "translate"},
                                       {"leaf=5,10,15,20", "static"},
                                       {"leaf=5,10,15,20", "translate"},
                                       {"covariance=5,10,15,20,30", "translate"},
                                       {"speed=0.25,0.5,1.0,1.5,2.0,2.5", "faster"}}) {
    sweep(o, spec, scenario, dir);
    if (mmt::stop_requested()) return;
  }
  const auto moving = sweep(o, "filter=basic,kld,wa,kld-wa,kalman,pcl-kld", "translate", dir);
  if (mmt::stop_requested()) return;
  const auto still = sweep(o, "filter=basic,kld,wa,kld-wa,kalman,pcl-kld", "static", dir);
  if (mmt::stop_requested() || moving.empty() || still.empty()) return;
  if (!moving.front().run.has_truth() || !still.front().run.has_truth())
    throw mmt::ConfigError("--figures: the delay and spectrum figures need ground truth, which the source lacks");
  // Filtering-delay curves: x position per frame for each filter against the truth (translate).
  {
    std::ofstream csv(dir + "/delay_translate.csv");
    csv << "frame,truth_x_mm";
    for (const auto& r : moving) csv << "," << r.value << "_x_mm";
    csv << "\n";
    for (std::size_t i = 0; i < moving.front().run.truths.size(); ++i) {
      csv << i << "," << moving.front().run.truths[i].position.x() * 1e3;
      for (const auto& r : moving) csv << "," << r.run.estimates[i].position.x() * 1e3;
      csv << "\n";
    }
  }
  // FFT of the static error (x, camera frame) per filter.
  {
    std::ofstream csv(dir + "/fft_static_error.csv");
    std::vector<std::vector<std::pair<double, double>>> spectra;
    for (const auto& r : still) {
      std::vector<double> ex;
      for (std::size_t i = 0; i < r.run.estimates.size(); ++i)
        ex.push_back((r.run.estimates[i].position.x() - r.run.truths[i].position.x()) * 1e3);
      spectra.push_back(mc::magnitude_spectrum(ex, 30.0));
    }
    csv << "hz";
    for (const auto& r : still) csv << "," << r.value << "_mm";
    csv << "\n";
    for (std::size_t k = 0; k < spectra.front().size(); ++k) {
      csv << spectra.front()[k].first;
      for (const auto& s : spectra) csv << "," << s[k].second;
      csv << "\n";
    }
  }
  if (have_gnuplot()) {
    std::ostringstream g;
    g << "set datafile separator ','\nset terminal pngcairo size 900,560\nset grid\nset key top left\n";
    g << "set output '" << dir << "/delay_translate.png'\nset title 'Filtering delay (translate): x position'\n"
      << "set xlabel 'frame'\nset ylabel 'x [mm]'\nplot '" << dir << "/delay_translate.csv' using 1:2 with lines lw 3 "
      << "title 'truth'";
    for (std::size_t i = 0; i < moving.size(); ++i)
      g << ", '' using 1:" << i + 3 << " with lines title '" << moving[i].value << "'";
    g << "\nset output '" << dir << "/fft_static_error.png'\nset title 'Spectrum of the static x error'\n"
      << "set xlabel 'Hz'\nset ylabel 'magnitude [mm]'\nset logscale y\nplot '" << dir << "/fft_static_error.csv'";
    // every ::2: past the header and the DC term (the mean error, ~1e-16 after its removal) that stretched the axis.
    for (std::size_t i = 0; i < still.size(); ++i)
      g << (i ? ", ''" : "") << " every ::2 using 1:" << i + 2 << " with lines title '" << still[i].value << "'";
    g << "\n";
    gnuplot(g.str());
  }
}

}  // namespace

// The command line, validated and with every output checked writable before any run; nothing after --help.
std::optional<Options> parse_options(int n, char** v) {
  Options o;
  mmt::CliParser cli("mmt-track-eval",
                     "Offline tracking experiments with ground truth (thesis chapter 5): metrics, sweeps, plots.");
  cli.option("scenario", "NAME", &o.scenario, "built-in synthetic scenario (default translate)");
  cli.option("sequence", "DIR", &o.sequence,
             "a recorded pcd:DIR sequence instead; without ground_truth.motion it reports rate, timing, quality, "
             "frames lost, jitter and drift");
  cli.choice("filter", &o.tracker.filter, {"basic", "kld", "wa", "kld-wa", "kalman", "pcl-kld"},
             "tracker (default kalman)");
  cli.option("particles", "N", &o.tracker.particles, "particles (maximum for the KLD filters)", 10, 100000);
  cli.option("leaf-mm", "MM", &o.leaf_mm, "voxel leaf, mm (as mmt-controlled's; formerly --leaf)", 2.0, 50.0);
  cli.option("covariance-mm", "MM", &o.covariance_mm,
             "sampling sigma of the position per axis, mm (formerly --covariance)", 0.1, 200.0);
  cli.option("peak-speed", "M/S", &o.peak_speed,
             "fast|faster: the move's peak speed (its duration follows; default the scenario's 0.94|1.47)", 0.0, 5.0);
  cli.option("window-mm", "MM", &o.window_mm,
             "preprocess only the tracked object's image window, grown by MM (0 = the whole frame)", 0.0, 1000.0);
  cli.option("refine", "N", &o.tracker.refine_iterations, "Gauss-Newton steps on our filters' estimate", 0, 100);
  cli.option("tracker-threads", "N", &o.tracker.threads, "threads of the tracker (formerly --threads)", 1, 64);
  cli.alias("leaf", "leaf-mm");  // the old spellings, kept for scripts: a note on stderr names the new one
  cli.alias("covariance", "covariance-mm");
  cli.alias("threads", "tracker-threads");
  cli.option("seed", "N", &o.seed, "seed of the scene and the filter", 0, 2147483647);
  cli.option("frames", "N", &o.frames, "frames to run (default: one motion cycle, or the whole sequence)", 0,
             10000000);
  cli.choice("init", &o.init, {"detect", "truth"},
             "initial pose: detection in the first frame (default), or the first frame's truth");
  cli.option("object", "SPEC", &o.object,
             "box:LxWxH in metres, mesh:FILE (.obj or .ply, metres, closed) or an object-library NAME (default "
             "box:0.21x0.09x0.06)");
  cli.option("objects", "FILE", &o.objects_file, "object library (default domains/controlled/sensing/objects.yaml)");
  cli.choice("symmetry", &o.symmetry, {"auto", "none", "box", "axial"},
             "what of the object's pose cannot be seen: auto (the default: box for a box; for a mesh, what its "
             "shape hides: axial, box or none), none, box, or axial");
  cli.flag("accept-size-mismatch", &o.accept_size_mismatch,
           "--init detect: track the closest cluster even when its size is not --object's (default: exit 1)");
  cli.option("poses-out", "FILE", &o.poses_out, "write the estimated poses as CSV");
  cli.option("json", "FILE", &o.json_out, "write metrics, timing and configuration as JSON");
  cli.option("sweep", "KEY=V,...", &o.sweep,
             "repeat over particles|leaf|covariance|filter|speed (m/s, fast|faster) values; CSV + PNG beside the --json file (default "
             "folder track-eval), and every run's metrics in the --json file");
  cli.option("export-mesh", "NAME:FILE", &o.export_mesh,
             "write a built-in mesh (can, bracket) as FILE.obj and exit: an example object for mesh:FILE");
  cli.option("figures", "DIR", &o.figures, "reproduce the thesis's figures (sweeps, delay, FFT) into DIR");
  if (!cli.parse(n, v)) {
    std::fputs(cli.help().c_str(), stdout);
    return std::nullopt;
  }
  cli.only_with("scenario", o.sequence.empty(), "a synthetic run (--sequence DIR replays a recording instead)");
  cli.only_with("peak-speed", o.sequence.empty(), "a synthetic run of --scenario fast or faster");
  if (o.symmetry == "auto") o.symmetry.clear();  // the default, said out loud
  set_object(o);
  // A library given with --objects is read now, even when no entry of it is named (as mmt-controlled does).
  if (!o.objects_file.empty()) (void)mc::ObjectLibrary::load(o.objects_file);
  o.tracker.leaf_m = o.leaf_mm * 1e-3;
  o.tracker.covariance_m = o.covariance_mm * 1e-3;
  o.tracker.seed = static_cast<std::uint64_t>(o.seed);
  mc::parse_scenario(o.scenario);  // validate early
  if (!o.sweep.empty()) parse_sweep(o.sweep);  // before any run: a bad value must not cost the runs before it
  // Outputs are checked before the run, so that minutes of work are never lost to an unwritable path.
  if (o.sweep.empty()) {
    mmt::check_writable_file("--json", o.json_out);
  } else {  // a sweep writes its CSV and figures into the --json file's folder (created when missing), and the JSON
    const std::string parent = std::filesystem::path(o.json_out).parent_path().string();
    mmt::check_writable_dir("--json", o.json_out.empty() ? "track-eval" : parent.empty() ? "." : parent);
    mmt::check_writable_file("--json", o.json_out);
  }
  mmt::check_writable_file("--poses-out", o.poses_out);
  mmt::check_writable_dir("--figures", o.figures);
  return o;
}

int main(int argc, char** argv) {
  return mmt::run_main("track-eval", argc, argv, [](int n, char** v) {
    const std::optional<Options> parsed = parse_options(n, v);
    if (!parsed) return 0;
    const Options& o = *parsed;
    if (!o.export_mesh.empty()) {
      const std::size_t colon = o.export_mesh.find(':');
      if (colon == std::string::npos)
        throw mmt::ConfigError("--export-mesh '" + o.export_mesh + "': use NAME:FILE, e.g. can:/tmp/can.obj");
      const std::string file = o.export_mesh.substr(colon + 1);
      mmt::check_writable_file("--export-mesh", file);
      mc::write_obj(mc::builtin_mesh(o.export_mesh.substr(0, colon)), file);
      mmt::log::info("wrote %s", file.c_str());
      return 0;
    }
    // A stop signal (Ctrl-C, SIGTERM) ends any of the runs below early: what completed is written, exit 130.
    const auto interrupted = [](const std::string& what) {
      mmt::log::warn("interrupted: %s", what.c_str());
      return 130;
    };
    if (!o.figures.empty()) {
      figures(o, o.figures);
      if (mmt::stop_requested()) return interrupted("the figures completed so far are in " + o.figures);
      std::printf("figures written to %s\n", o.figures.c_str());
      return 0;
    }
    if (!o.sweep.empty()) {
      const std::string dir = o.json_out.empty() ? "track-eval" : std::filesystem::path(o.json_out).parent_path().string();
      const std::vector<SweepRow> rows = sweep(o, o.sweep, o.scenario, dir.empty() ? "." : dir);
      if (!o.json_out.empty()) write_sweep_json(o, rows);  // what completed, also after a stop signal
      if (mmt::stop_requested()) return interrupted("the values completed so far are in " + (dir.empty() ? "." : dir));
      std::printf("sweep written to %s\n", (dir.empty() ? "." : dir).c_str());
      return 0;
    }
    const mc::EvalRun run = run_one(o, o.tracker, o.scenario);
    if (run.interrupted && run.estimates.empty()) return interrupted("no frame was tracked");
    mc::EvalConfig c;
    c.tracker = o.tracker;
    c.init_detect = o.init == "detect";
    c.window_margin_m = o.window_mm * 1e-3;
    c.source_name = o.sequence.empty() ? "synthetic:" + o.scenario : "pcd:" + o.sequence;
    c.object_name = o.object;
    const nlohmann::json j = run.to_json(c);
    if (!o.json_out.empty()) mmt::write_json_file(o.json_out, j);
    if (!o.poses_out.empty()) write_poses(o.poses_out, run);
    if (run.interrupted) {
      mmt::log::warn("interrupted after %zu frames: the metrics cover those", run.estimates.size());
      return 130;
    }
    if (!run.has_truth()) {
      const auto& t = run.truthless;
      std::printf("%s on %s, %d frames without ground truth: quality %.2f mean (min %.2f), %llu frames lost, "
                  "jitter %.3f mm / %.3f deg, drift %.2f mm / %.2f deg (noise measures on a still scene), track "
                  "%.2f ms (p99 %.2f)\n",
                  o.tracker.filter.c_str(), c.source_name.c_str(), t.frames, t.quality_mean, t.quality_min,
                  static_cast<unsigned long long>(t.frames_lost), t.jitter_mm, t.jitter_deg, t.drift_mm, t.drift_deg,
                  run.track_ns.mean() * 1e-6, static_cast<double>(run.track_ns.quantile(0.99)) * 1e-6);
      return 0;
    }
    const auto& m = run.metrics;
    std::printf("%s on %s, %d frames: trans rms [%.2f %.2f %.2f] mm, rot rms [%.2f %.2f %.2f] deg, mean %.2f mm / "
                "%.2f deg, success %.0f%%, jitter %.3f mm / %.3f deg, delay %.2f frames, track %.2f ms (p99 %.2f), "
                "%.0f particles\n",
                o.tracker.filter.c_str(), c.source_name.c_str(), m.frames, m.trans_rms_mm.x(), m.trans_rms_mm.y(),
                m.trans_rms_mm.z(), m.rot_rms_deg.x(), m.rot_rms_deg.y(), m.rot_rms_deg.z(), m.trans_mean_mm,
                m.rot_mean_deg, 100 * m.success_rate, m.static_jitter_mm, m.static_jitter_deg, m.filter_delay_frames,
                run.track_ns.mean() * 1e-6, static_cast<double>(run.track_ns.quantile(0.99)) * 1e-6,
                run.particles.mean());
    return 0;
  });
}
