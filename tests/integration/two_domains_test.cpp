// The two domains as separate processes over DDS on the translate scenario: discovery, pose streaming, the local
// model following the tracked box, the 1 kHz haptic loop, and the simulated operator touching the box.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "tests/integration/late_master.hpp"
#include "tests/support/host_margins.hpp"
#include "tests/support/process.hpp"

namespace mmt::test {
namespace {

// Both summaries of a run: the master first (for the whole run), then the controlled node on `scenario` for
// `seconds`; exit codes checked by the caller.
struct PairRun {
  ProcessResult controlled, master;
  nlohmann::json cj, mj;
};

PairRun run_pair(const std::string& domain, const std::string& scenario, int seconds,
                 const std::vector<std::string>& controlled_args = {}) {
  const std::string dir = make_temp_dir("e2e-" + scenario);
  Process master({MMT_MASTER_BIN, "--duration", std::to_string(seconds + 2), "--domain", domain, "--summary-json",
                  dir + "/master.json", "--evaluate"});
  EXPECT_TRUE(master.wait_until_running()) << master.output_so_far();
  PairRun r;
  std::vector<std::string> c = {MMT_CONTROLLED_BIN, "--duration", std::to_string(seconds), "--scenario", scenario,
                                "--domain", domain, "--summary-json", dir + "/controlled.json"};
  c.insert(c.end(), controlled_args.begin(), controlled_args.end());
  r.controlled = run_process(c, 60);
  r.master = master.wait(60);
  r.cj = read_json(dir + "/controlled.json");
  r.mj = read_json(dir + "/master.json");
  return r;
}

TEST(TwoDomains, TranslateScenarioEndToEnd) {
  const PairRun r = run_pair("61", "translate", 10);
  ASSERT_EQ(r.controlled.exit_code, 0) << r.controlled.output;
  ASSERT_EQ(r.master.exit_code, 0) << r.master.output;
  const auto& cj = r.cj;
  const auto& mj = r.mj;
  ASSERT_TRUE(cj.is_object()) << r.controlled.output;
  ASSERT_TRUE(mj.is_object()) << r.master.output;

  const double published = cj["poses_published"].get<double>();
  EXPECT_GT(published, 200);  // ~30 Hz for 10 s
  EXPECT_EQ(mj["objects"].get<int>(), 1);
  EXPECT_GE(mj["poses_received"].get<double>(), 0.9 * published);
  ASSERT_TRUE(mj.contains("model_error_mm"));
  EXPECT_LT(mj["model_error_mm"]["max"].get<double>(), 20.0);
  EXPECT_NEAR(mj["haptic"]["rate_hz"].get<double>(), 1000.0, kHapticRateToleranceHz);
  EXPECT_GT(mj["contact_ticks"].get<double>(), 0);
  EXPECT_GT(mj["max_force_n"].get<double>(), 0.5);
  EXPECT_TRUE(mj["scene_received"].get<bool>());
  ASSERT_TRUE(cj.contains("error_mm"));
  EXPECT_LT(cj["error_mm"]["mean"].get<double>(), 10.0);
}

// two-objects: both boxes are tracked (each tracker blind to the other box's points), both reach the master's
// model, and every pose of both is received.
TEST(TwoDomains, TwoObjectsScenarioTracksAndModelsBothBoxes) {
  const PairRun r = run_pair("63", "two-objects", 5);
  ASSERT_EQ(r.controlled.exit_code, 0) << r.controlled.output;
  ASSERT_EQ(r.master.exit_code, 0) << r.master.output;
  const auto& cj = r.cj;
  const auto& mj = r.mj;
  ASSERT_TRUE(cj.is_object() && mj.is_object());
  ASSERT_EQ(cj["objects"].size(), 2u);
  double published = 0;
  for (const auto& o : cj["objects"]) {
    EXPECT_GT(o["poses_published"].get<double>(), 100) << o["name"];
    ASSERT_TRUE(o.contains("error_mm")) << o["name"];
    EXPECT_LT(o["error_mm"]["mean"].get<double>(), 5.0) << o["name"];
    published += o["poses_published"].get<double>();
  }
  EXPECT_EQ(cj["poses_published"].get<double>(), published);
  EXPECT_EQ(mj["objects"].get<int>(), 2);
  EXPECT_GE(mj["poses_received"].get<double>(), 0.9 * published);
}

// `--object mesh:FILE`: a can, rendered from its mesh, detected, tracked with its axis as a line, announced as its
// convex hull and modelled as one at the master; a mesh that is not closed (three faces) is refused at start (exit 2).
TEST(TwoDomains, AMeshObjectIsTrackedAndModelledAsItsHull) {
  const std::string can = std::string(MMT_SHARED_DATA_DIR) + "/meshes/can_330ml.obj";
  if (!std::ifstream(can)) GTEST_SKIP() << "real data absent: " << can;
  const PairRun r = run_pair("66", "translate", 5, {"--object", "mesh:" + can, "--symmetry", "axial"});
  ASSERT_EQ(r.controlled.exit_code, 0) << r.controlled.output;
  ASSERT_EQ(r.master.exit_code, 0) << r.master.output;
  EXPECT_NE(r.master.output.find("'can_330ml' (convex hull"), std::string::npos) << r.master.output;
  EXPECT_EQ(r.mj["objects"].get<int>(), 1);
  ASSERT_TRUE(r.mj.contains("model_error_mm"));
  EXPECT_LT(r.mj["model_error_mm"]["mean"].get<double>(), 5.0);
  EXPECT_LT(r.cj["error_mm"]["mean"].get<double>(), 3.0);
  const std::string dir = make_temp_dir("open-mesh");
  std::ofstream(dir + "/open.obj") << "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 3 2\nf 1 2 4\nf 1 4 3\n";
  const auto bad = run_process({MMT_CONTROLLED_BIN, "--duration", "1", "--domain", "66", "--object",
                                "mesh:" + dir + "/open.obj"}, 30);
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("open.obj is refused"), std::string::npos) << bad.output;
}

// five-objects: three boxes (the first moving as in translate), a can and an L bracket built from meshes in the
// scene; each is detected, tracked blind to the others' points and published, with its own error and cost.
TEST(TwoDomains, FiveObjectsAreEachDetectedTrackedAndTimed) {
  const PairRun r = run_pair("67", "five-objects", 4);
  ASSERT_EQ(r.controlled.exit_code, 0) << r.controlled.output;
  ASSERT_EQ(r.master.exit_code, 0) << r.master.output;
  ASSERT_EQ(r.cj["objects"].size(), 5u) << r.cj.dump(1);
  for (const auto& o : r.cj["objects"]) {
    EXPECT_GT(o["poses_published"].get<double>(), 60) << o["name"];
    ASSERT_TRUE(o.contains("error_mm") && o.contains("tracking_ms")) << o.dump();
    EXPECT_LT(o["error_mm"]["mean"].get<double>(), 3.0) << o["name"];
  }
  EXPECT_EQ(r.mj["objects"].get<int>(), 5);
  EXPECT_NE(r.master.output.find("'can' (convex hull"), std::string::npos) << r.master.output;
  EXPECT_NE(r.master.output.find("'bracket' (2 convex parts"), std::string::npos) << r.master.output;
}

// `--object A,B`: the second object is found by detection among the points beside the first, then tracked.
TEST(TwoDomains, ListedObjectsAreDetectedAndTracked) {
  const std::string dir = make_temp_dir("objects-list");
  const auto c = run_process({MMT_CONTROLLED_BIN, "--duration", "3", "--scenario", "two-objects", "--domain", "64",
                              "--object", "box:0.21x0.09x0.06,box:0.12x0.08x0.05", "--summary-json",
                              dir + "/controlled.json"},
                             60);
  ASSERT_EQ(c.exit_code, 0) << c.output;
  EXPECT_NE(c.output.find("detected box:0.12x0.08x0.05"), std::string::npos) << c.output;
  const auto cj = read_json(dir + "/controlled.json");
  ASSERT_TRUE(cj.is_object());
  ASSERT_EQ(cj["objects"].size(), 2u);
  for (const auto& o : cj["objects"]) EXPECT_GT(o["poses_published"].get<double>(), 30) << o["name"];
  const auto bad = run_process({MMT_CONTROLLED_BIN, "--duration", "2", "--scenario", "two-objects", "--domain", "64",
                                "--object", "box:0.21x0.09x0.06,box:0.3x0.3x0.3"},
                               60);
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find("no box like 'box:0.3x0.3x0.3'"), std::string::npos) << bad.output;
}

TEST(TwoDomains, LateMasterStillDiscoversTheSceneAndTheObject) {
  const auto r = run_late_master(make_temp_dir("late"), "62", 6, 2, {});
  ASSERT_EQ(r.master.exit_code, 0) << r.master.output;
  ASSERT_EQ(r.controlled.exit_code, 0) << r.controlled.output;
  EXPECT_EQ(r.mj["objects"].get<int>(), 1);
  EXPECT_TRUE(r.mj["scene_received"].get<bool>());
  EXPECT_GT(r.mj["poses_received"].get<double>(), 20);
}

}  // namespace
}  // namespace mmt::test
