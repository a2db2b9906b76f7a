// mmt-track-eval as a user runs it: the JSON carries every metric and timing the thesis's experiments need, the
// poses CSV has its documented header, a sweep writes its CSV, and bad input exits 2.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "tests/support/csv.hpp"
#include "tests/support/process.hpp"

namespace mmt::test {
namespace {

TEST(TrackEval, WritesMetricsTimingConfigAndPoses) {
  const std::string dir = make_temp_dir("eval");
  const auto r = run_process({MMT_TRACK_EVAL_BIN, "--scenario", "translate", "--frames", "40", "--particles", "300",
                              "--json", dir + "/run.json", "--poses-out", dir + "/poses.csv"},
                             120);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = read_json(dir + "/run.json");
  for (const char* k : {"trans_rms_mm", "rot_rms_deg", "trans_mean_mm", "rot_mean_deg", "adds_auc", "success_rate",
                        "static_jitter_mm", "static_jitter_deg", "filter_delay_frames"})
    EXPECT_TRUE(j["metrics"].contains(k)) << k;
  EXPECT_EQ(j["metrics"]["trans_rms_mm"].size(), 3u);
  for (const char* t : {"preprocess", "track", "total"})
    for (const char* s : {"mean", "p50", "p99"}) EXPECT_TRUE(j["timing_ms"][t].contains(s)) << t << "." << s;
  EXPECT_EQ(j["config"]["filter"], "kalman");
  EXPECT_EQ(j["config"]["particles"], 300);
  EXPECT_LT(j["metrics"]["trans_mean_mm"].get<double>(), 10.0);
  std::ifstream poses(dir + "/poses.csv");
  std::string header;
  std::getline(poses, header);
  EXPECT_EQ(header, "frame,timestamp_ns,x,y,z,qw,qx,qy,qz");
  int rows = 0;
  for (std::string line; std::getline(poses, line);) ++rows;
  EXPECT_EQ(rows, 40);
}

// `--object NAME` with `--objects FILE`: a library entry whose model is a mesh is rendered, detected and tracked
// as that mesh (the bracket's full pose: no symmetry), as `--object mesh:FILE` is.
TEST(TrackEval, ALibraryEntryWithAMeshIsTrackedAsThatMesh) {
  const std::string bracket = std::string(MMT_SHARED_DATA_DIR) + "/meshes/l_bracket.obj";
  if (!std::ifstream(bracket)) GTEST_SKIP() << "real data absent: " << bracket;
  const std::string dir = make_temp_dir("eval-library-mesh");
  std::ofstream(dir + "/objects.yaml") << "objects:\n  - name: bracket\n    dimensions: [0.14, 0.09, 0.05]\n"
                                       << "    mass: 0.2\n    friction: 0.4\n    restitution: 0.1\n"
                                       << "    model: {mesh: " << bracket << "}\n";
  const auto r = run_process({MMT_TRACK_EVAL_BIN, "--scenario", "translate", "--frames", "40", "--object", "bracket",
                              "--objects", dir + "/objects.yaml", "--json", dir + "/run.json"},
                             180);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = read_json(dir + "/run.json");
  EXPECT_EQ(j["config"]["symmetry"], "none") << j["config"].dump();
  EXPECT_LT(j["metrics"]["trans_mean_mm"].get<double>(), 3.0);
  EXPECT_LT(j["metrics"]["rot_mean_deg"].get<double>(), 2.0);
  const auto wrong = run_process({MMT_TRACK_EVAL_BIN, "--frames", "5", "--object", "no-such-object", "--objects",
                                  dir + "/objects.yaml"},
                                 60);
  EXPECT_EQ(wrong.exit_code, 2);
  EXPECT_NE(wrong.output.find("(known: bracket"), std::string::npos) << wrong.output;
}

TEST(TrackEval, SweepWritesOneCsvRowPerValue) {
  const std::string dir = make_temp_dir("sweep");
  const auto r = run_process({MMT_TRACK_EVAL_BIN, "--scenario", "static", "--frames", "15", "--sweep",
                              "filter=basic,kalman", "--json", dir + "/s.json"},
                             120);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream csv(dir + "/sweep_filter_static.csv");
  ASSERT_TRUE(csv.good());
  int lines = 0;
  for (std::string line; std::getline(csv, line);) ++lines;
  EXPECT_EQ(lines, 3);  // header + two filters
  // The JSON has every run's metrics; the figures are drawn with data (an empty plot is an error now) — the
  // per-filter figure once had every y at 0 ("empty y range").
  const auto j = read_json(dir + "/s.json");
  ASSERT_TRUE(j.is_object()) << r.output;
  EXPECT_EQ(j["sweep"], "filter");
  ASSERT_EQ(j["runs"].size(), 2u);
  EXPECT_EQ(j["runs"][1]["value"], "kalman");
  EXPECT_GT(j["runs"][1]["metrics"]["trans_mean_mm"].get<double>(), 0.0);
  EXPECT_EQ(r.output.find("empty"), std::string::npos) << r.output;
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
    EXPECT_GT(std::filesystem::file_size(dir + "/sweep_filter_static_error.png"), 1000u);
    EXPECT_GT(std::filesystem::file_size(dir + "/sweep_filter_static_time.png"), 1000u);
  }
}

// A sweep value out of range is refused before any run, with the command line's own range.
TEST(TrackEval, ASweepIsValidatedBeforeTheFirstRun) {
  const auto start = std::chrono::steady_clock::now();
  const auto r = run_process({MMT_TRACK_EVAL_BIN, "--sweep", "particles=1000,2000,5"}, 20);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("'5' is not an integer in [10, 100000]"), std::string::npos) << r.output;
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5)) << "it ran the values before";
}

// The speed of the scene is the fast scenarios' to set: elsewhere it is refused, naming the scenarios that take it.
TEST(TrackEval, PeakSpeedNeedsAFastScenario) {
  const auto r = run_process({MMT_TRACK_EVAL_BIN, "--scenario", "translate", "--peak-speed", "1.0"}, 20);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("needs --scenario fast or faster"), std::string::npos) << r.output;
  const auto s = run_process({MMT_TRACK_EVAL_BIN, "--scenario", "faster", "--sweep", "speed=1,9"}, 20);
  EXPECT_EQ(s.exit_code, 2) << s.output;
  EXPECT_NE(s.output.find("'9' is not a number in [0.05, 5]"), std::string::npos) << s.output;
}

// Detection that finds no cluster of the object's size fails (exit 1) naming the candidates, unless asked.
TEST(TrackEval, DetectionOfTheWrongSizeFailsNamingTheCandidates) {
  const std::string dir = make_temp_dir("mismatch");
  const auto rec = run_process({MMT_CONTROLLED_BIN, "--scenario", "static", "--frames", "3", "--record",
                                dir + "/rec", "--domain", "134"}, 60);
  ASSERT_EQ(rec.exit_code, 0) << rec.output;
  const auto bad = run_process({MMT_CONTROLLED_BIN, "--source", "pcd:" + dir + "/rec", "--object",
                                "box:0.30x0.12x0.06", "--domain", "134"}, 60);
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_NE(bad.output.find("the closest: 0.21"), std::string::npos) << bad.output;
  const auto accepted = run_process({MMT_CONTROLLED_BIN, "--source", "pcd:" + dir + "/rec", "--object",
                                     "box:0.30x0.12x0.06", "--accept-size-mismatch", "--domain", "134"}, 60);
  EXPECT_EQ(accepted.exit_code, 0) << accepted.output;
}

// --log DIR: one acquisition row per frame and one tracking row per frame and object.
TEST(ControlledLog, WritesPerFrameTimingPoseQualityAndParticles) {
  const std::string dir = make_temp_dir("controlled-log");
  const auto r = run_process({MMT_CONTROLLED_BIN, "--scenario", "two-objects", "--frames", "12", "--log", dir,
                              "--domain", "135"}, 60);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto lines = [](const std::string& path) {
    std::ifstream in(path);
    std::vector<std::string> out;
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
  };
  const auto acq = lines(dir + "/acquisition.csv"), trk = lines(dir + "/tracking.csv");
  ASSERT_EQ(acq.size(), 13u);  // header + 12 frames
  ASSERT_EQ(trk.size(), 25u);  // header + 12 frames x 2 objects
  EXPECT_EQ(trk[0], "frame,capture_ns,object_id,x,y,z,qw,qx,qy,qz,vx,vy,vz,quality,particles,points,track_ms,lost");
  EXPECT_EQ(trk[2].substr(0, 2), "0,");
}

// A recording without ground truth (as every real one is) is evaluated for what it can tell.
TEST(TrackEval, ASequenceWithoutTruthReportsRateQualityJitterAndDrift) {
  const std::string dir = make_temp_dir("truthless");
  const auto rec = run_process({MMT_CONTROLLED_BIN, "--scenario", "static", "--frames", "20", "--record",
                                dir + "/rec", "--domain", "133"},
                               60);
  ASSERT_EQ(rec.exit_code, 0) << rec.output;
  std::filesystem::remove(dir + "/rec/ground_truth.motion");
  const auto r = run_process({MMT_TRACK_EVAL_BIN, "--sequence", dir + "/rec", "--json", dir + "/run.json"}, 60);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = read_json(dir + "/run.json");
  EXPECT_FALSE(j["ground_truth"].get<bool>());
  EXPECT_FALSE(j.contains("metrics"));
  const auto& t = j["without_truth"];
  EXPECT_EQ(t["frames"].get<int>(), 20);
  EXPECT_LT(t["jitter_mm"].get<double>(), 3.0);  // a still box
  EXPECT_GT(t["quality_mean"].get<double>(), 0.3);
  EXPECT_EQ(t["frames_lost"].get<int>(), 0);
  // The rate is the recorded capture stamps' (frames.csv), whatever this host's load made of them: (n − 1) over
  // the first to last stamp (under load a 30 Hz recording was stamped at 21.8 Hz, so 30 ± 3 Hz was the host's).
  const CsvTable stamps = read_csv(dir + "/rec/frames.csv");
  ASSERT_EQ(stamps.rows.size(), 20u);
  const double span_s = (stamps.at(19, "capture_ns") - stamps.at(0, "capture_ns")) * 1e-9;
  EXPECT_NEAR(j["rate_hz"].get<double>(), 19.0 / span_s, 1e-3 * 19.0 / span_s);
  EXPECT_GT(j["rate_hz"].get<double>(), 5.0);  // stamps, not frame numbers
  const auto truth_start = run_process({MMT_TRACK_EVAL_BIN, "--sequence", dir + "/rec", "--init", "truth"}, 60);
  EXPECT_EQ(truth_start.exit_code, 2) << truth_start.output;
  EXPECT_NE(truth_start.output.find("use --init detect"), std::string::npos) << truth_start.output;
}

// A long run stops promptly on SIGTERM (as on Ctrl-C): it writes the metrics of the frames it tracked and exits
// non-zero (130), instead of running on until kill -9.
TEST(TrackEval, AStopSignalEndsTheRunWritesWhatWasDoneAndExitsNonZero) {
  const std::string dir = make_temp_dir("track-eval-stop");
  Process p({MMT_TRACK_EVAL_BIN, "--scenario", "translate", "--frames", "100000", "--json", dir + "/run.json"});
  std::this_thread::sleep_for(std::chrono::seconds(3));  // the scenario: a stop in the middle of a long run
  ASSERT_TRUE(p.signal(SIGTERM));
  const ProcessResult r = p.wait(10);
  EXPECT_FALSE(r.timed_out) << "did not stop within 10 s of SIGTERM";
  EXPECT_EQ(r.exit_code, 130) << r.output;
  const auto j = read_json(dir + "/run.json");
  ASSERT_TRUE(j.is_object()) << r.output;
  EXPECT_GT(j["metrics"]["frames"].get<int>(), 10);
  EXPECT_LT(j["metrics"]["frames"].get<int>(), 100000);
}

TEST(TrackEval, BadInputExitsTwo) {
  EXPECT_EQ(run_process({MMT_TRACK_EVAL_BIN, "--filter", "magic"}, 20).exit_code, 2);
  EXPECT_EQ(run_process({MMT_TRACK_EVAL_BIN, "--scenario", "wobble"}, 20).exit_code, 2);
  EXPECT_EQ(run_process({MMT_TRACK_EVAL_BIN, "--sweep", "particles=ten"}, 20).exit_code, 2);
  EXPECT_EQ(run_process({MMT_TRACK_EVAL_BIN, "--sequence", "/nonexistent/dir"}, 20).exit_code, 2);
  // Outputs are checked before minutes of work: an unwritable --json, --poses-out or --figures is exit 2 at once.
  for (const std::vector<std::string>& bad : {std::vector<std::string>{"--json", "/nonexistent/r.json"},
                                              {"--poses-out", "/proc/p.csv"},
                                              {"--figures", "/proc/figures"}}) {
    const auto r = run_process({MMT_TRACK_EVAL_BIN, "--frames", "100000", bad[0], bad[1]}, 20);
    EXPECT_EQ(r.exit_code, 2) << bad[0] << ": " << r.output;
    EXPECT_NE(r.output.find(bad[0]), std::string::npos) << r.output;
  }
}

// A malformed object library given with --objects is an error even when none of its entries is named.
TEST(ControlledArgs, AMalformedObjectLibraryIsRefusedEvenUnused) {
  const std::string dir = make_temp_dir("objects");
  std::ofstream(dir + "/bad.yaml") << "objects: [";
  const auto r = run_process({MMT_CONTROLLED_BIN, "--duration", "30", "--objects", dir + "/bad.yaml"}, 20);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("bad.yaml"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace mmt::test
