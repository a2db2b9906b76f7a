// Teleoperating any object in a cluttered scene (issue 29), end to end over DDS at 40 ms each way: the simulated
// operator pushes the first box into a second one (both move, in both worlds alike), and, aimed with
// --sim-target, pushes the L bracket of the teleop-clutter scene at its inner corner; a standing can is pushed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "tests/support/process.hpp"

namespace mmt::test {
namespace {

struct PairRun {
  ProcessResult controlled, master;
  nlohmann::json cj, mj;
};

PairRun run_pair(const std::string& domain, int seconds, const std::vector<std::string>& controlled_args,
             const std::vector<std::string>& master_args = {}) {
  const std::string dir = make_temp_dir("any-object");
  std::vector<std::string> m = {MMT_MASTER_BIN, "--duration", std::to_string(seconds + 2), "--domain", domain,
                                "--sim-script", "push", "--evaluate", "--rt-priority", "0", "--netem",
                                "delay 40ms 2ms", "--summary-json", dir + "/master.json"};
  std::vector<std::string> c = {MMT_CONTROLLED_BIN, "--duration", std::to_string(seconds), "--domain", domain,
                                "--netem", "delay 40ms 2ms", "--summary-json", dir + "/controlled.json"};
  m.insert(m.end(), master_args.begin(), master_args.end());
  c.insert(c.end(), controlled_args.begin(), controlled_args.end());
  PairRun r;
  Process master(m);
  EXPECT_TRUE(master.wait_until_running()) << master.output_so_far();
  r.controlled = run_process(c, 120);
  r.master = master.wait(60);
  r.cj = read_json(dir + "/controlled.json");
  r.mj = read_json(dir + "/master.json");
  return r;
}

// 22 s: the push script's pushes (until the object is out of reach) end before the controlled side does; a push
// cut short there would go on in the local model alone.
double remote_displacement(const PairRun& r, int i) { return r.cj["world"]["objects"][i]["displacement_m"].get<double>(); }

// Every object that moved: the local model moved it as far as the remote world did, and ends on the truth.
void expect_both_worlds_agree(const PairRun& r, int i, double tolerance_m, double final_mm, double final_deg) {
  const auto& o = r.mj["model_objects"][i];
  ASSERT_TRUE(o.contains("model_error_final_mm")) << "object " << i << ": " << r.mj["model_objects"].dump();
  EXPECT_NEAR(o["model_displacement_m"].get<double>(), remote_displacement(r, i), tolerance_m) << "object " << i;
  EXPECT_LE(o["model_error_final_mm"].get<double>(), final_mm) << "object " << i;
  EXPECT_LE(o["model_error_final_deg"].get<double>(), final_deg) << "object " << i;
}

TEST(AnyObject, TheFirstBoxIsPushedIntoTheSecondInBothWorlds) {
  const PairRun r = run_pair("171", 22, {"--scenario", "teleop", "--object", "box:0.21x0.09x0.06,box:0.12x0.08x0.05"});
  ASSERT_EQ(r.controlled.exit_code, 0) << r.controlled.output;
  ASSERT_EQ(r.master.exit_code, 0) << r.master.output;
  ASSERT_EQ(r.cj["world"]["objects"].size(), 2u);
  ASSERT_EQ(r.mj["model_objects"].size(), 2u);
  EXPECT_GE(remote_displacement(r, 0), 0.08) << "the first box was not pushed";
  EXPECT_GE(remote_displacement(r, 1), 0.03) << "the second box was not pushed by the first";
  EXPECT_EQ(r.mj["model_objects"][1]["id"].get<int>(), 2);
  for (int i = 0; i < 2; ++i) expect_both_worlds_agree(r, i, 0.003, 2.0, 2.0);
  EXPECT_LE(r.cj["objects"][1]["error_mm"]["mean"].get<double>(), 3.0) << "the tracker lost the second box";
}

// A standing can (the shared mesh; skipped without it), the only object: pushed, it slides, in both worlds alike.
TEST(AnyObject, AStandingCanIsPushedInBothWorlds) {
  const std::string can = std::string(MMT_SHARED_DATA_DIR) + "/meshes/can_330ml.obj";
  if (!std::filesystem::exists(can)) GTEST_SKIP() << can << " is absent";
  const PairRun r = run_pair("172", 22, {"--scenario", "teleop", "--object", "mesh:" + can});
  ASSERT_EQ(r.controlled.exit_code, 0) << r.controlled.output;
  ASSERT_EQ(r.master.exit_code, 0) << r.master.output;
  EXPECT_GE(remote_displacement(r, 0), 0.08) << "the can was not pushed";
  expect_both_worlds_agree(r, 0, 0.003, 2.0, 2.0);
}

// A gelatin-box-sized box (94 x 73 x 29 mm) as a mesh whose origin is 23, 8 and 15 mm from its centre and whose
// axes are turned 6 deg about z in its frame (as the YCB meshes are), written as an OBJ into `dir`.
std::string write_off_centre_box(const std::string& dir) {
  const std::string path = dir + "/off_centre_box.obj";
  std::FILE* f = std::fopen(path.c_str(), "w");
  const double h[3] = {0.047, 0.0365, 0.0145}, c = std::cos(0.1), s = std::sin(0.1);
  for (int i = 0; i < 8; ++i) {
    const double x = (i & 1 ? 1 : -1) * h[0], y = (i & 2 ? 1 : -1) * h[1], z = (i & 4 ? 1 : -1) * h[2];
    std::fprintf(f, "v %.9f %.9f %.9f\n", c * x - s * y + 0.023, s * x + c * y + 0.008, z + 0.015);
  }
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads)
    std::fprintf(f, "f %d %d %d\nf %d %d %d\n", q[0] + 1, q[1] + 1, q[2] + 1, q[0] + 1, q[2] + 1, q[3] + 1);
  std::fclose(f);
  return path;
}

// That mesh teleoperated as a centred one is (issue 40: the gelatin box's mesh tracked 47.8 mm from the truth,
// its model half a turn off): its pose is its own frame's in both worlds, tracked and evaluated up to its
// half-turns about its centre, pushed straight at its centre, and the master's body never turned half a turn.
TEST(AnyObject, AMeshAwayFromItsOriginIsTrackedPushedAndModelledAsACentredOne) {
  const std::string mesh = write_off_centre_box(make_temp_dir("off-centre-mesh"));
  const PairRun r = run_pair("174", 22, {"--scenario", "teleop", "--object", "mesh:" + mesh});
  ASSERT_EQ(r.controlled.exit_code, 0) << r.controlled.output;
  ASSERT_EQ(r.master.exit_code, 0) << r.master.output;
  EXPECT_GE(remote_displacement(r, 0), 0.08) << "the box was not pushed";
  EXPECT_LE(r.cj["objects"][0]["error_mm"]["mean"].get<double>(), 3.0) << "tracking against the truth";
  EXPECT_LE(r.cj["objects"][0]["error_deg"]["mean"].get<double>(), 3.0);
  expect_both_worlds_agree(r, 0, 0.003, 2.0, 2.0);
  // The force error is a benchmark's figure (docs/tracking.md: 0.12-0.15 N for the gelatin mesh; 0.20 N in one
  // suite run), never a pass/fail bound on this shared host; here only that the push was felt as the slave met it.
  EXPECT_LT(r.mj["transparency"]["force_error_n"]["rms"].get<double>(), 1.0);
}

// The L bracket of teleop-clutter, the push script's target (--sim-target bracket): it stands half turned, so the
// push along +x meets its inner corner (through its open side, inside its hull); it moves in both worlds alike.
TEST(AnyObject, TheBracketIsPushedAtItsInnerCornerWhenAimedAt) {
  const PairRun r = run_pair("173", 22, {"--scenario", "teleop-clutter"}, {"--sim-target", "bracket"});
  ASSERT_EQ(r.controlled.exit_code, 0) << r.controlled.output;
  ASSERT_EQ(r.master.exit_code, 0) << r.master.output;
  ASSERT_EQ(r.cj["world"]["objects"].size(), 4u);
  EXPECT_GE(remote_displacement(r, 3), 0.03) << "the bracket was not pushed";
  expect_both_worlds_agree(r, 3, 0.003, 2.0, 2.0);
}

}  // namespace
}  // namespace mmt::test
