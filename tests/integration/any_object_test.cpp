// Teleoperating any object in a cluttered scene (issue 29), end to end over DDS at 40 ms each way: the simulated
// operator pushes the first box into a second one (both move, in both worlds alike), and, aimed with
// --sim-target, pushes the can and the L bracket of the teleop-clutter scene.
#include <gtest/gtest.h>

#include <thread>

#include "tests/support/process.hpp"

namespace mmt::test {
namespace {

struct Run {
  ProcessResult controlled, master;
  nlohmann::json cj, mj;
};

Run run_pair(const std::string& domain, int seconds, const std::vector<std::string>& controlled_args,
             const std::vector<std::string>& master_args = {}) {
  const std::string dir = make_temp_dir("any-object");
  std::vector<std::string> m = {MMT_MASTER_BIN, "--duration", std::to_string(seconds + 2), "--domain", domain,
                                "--sim-script", "push", "--evaluate", "--rt-priority", "0", "--netem",
                                "delay 40ms 2ms", "--summary-json", dir + "/master.json"};
  std::vector<std::string> c = {MMT_CONTROLLED_BIN, "--duration", std::to_string(seconds), "--domain", domain,
                                "--netem", "delay 40ms 2ms", "--summary-json", dir + "/controlled.json"};
  m.insert(m.end(), master_args.begin(), master_args.end());
  c.insert(c.end(), controlled_args.begin(), controlled_args.end());
  Run r;
  Process master(m);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  r.controlled = run_process(c, 120);
  r.master = master.wait(60);
  r.cj = read_json(dir + "/controlled.json");
  r.mj = read_json(dir + "/master.json");
  return r;
}

double remote_displacement(const Run& r, int i) { return r.cj["world"]["objects"][i]["displacement_m"].get<double>(); }

// Every object that moved: the local model moved it as far as the remote world did, and ends on the truth.
void expect_both_worlds_agree(const Run& r, int i, double tolerance_m, double final_mm, double final_deg) {
  const auto& o = r.mj["model_objects"][i];
  ASSERT_TRUE(o.contains("model_error_final_mm")) << "object " << i << ": " << r.mj["model_objects"].dump();
  EXPECT_NEAR(o["model_displacement_m"].get<double>(), remote_displacement(r, i), tolerance_m) << "object " << i;
  EXPECT_LE(o["model_error_final_mm"].get<double>(), final_mm) << "object " << i;
  EXPECT_LE(o["model_error_final_deg"].get<double>(), final_deg) << "object " << i;
}

TEST(AnyObject, TheFirstBoxIsPushedIntoTheSecondInBothWorlds) {
  const Run r = run_pair("151", 16, {"--scenario", "teleop", "--object", "box:0.21x0.09x0.06,box:0.12x0.08x0.05"});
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

// The can and the bracket of teleop-clutter, each the push script's target: it moves, the others near it stay.
TEST(AnyObject, TheCanAndTheBracketArePushedWhenAimedAt) {
  for (const char* target : {"can", "bracket"}) {
    const int index = std::string(target) == "can" ? 2 : 3;
    const Run r = run_pair(std::string(target) == "can" ? "152" : "153", 14, {"--scenario", "teleop-clutter"},
                           {"--sim-target", target});
    ASSERT_EQ(r.controlled.exit_code, 0) << r.controlled.output;
    ASSERT_EQ(r.master.exit_code, 0) << r.master.output;
    ASSERT_EQ(r.cj["world"]["objects"].size(), 4u);
    EXPECT_GE(remote_displacement(r, index), 0.03) << target << " was not pushed";
    EXPECT_LT(remote_displacement(r, 0), 0.002) << target << ": the first box moved";
    expect_both_worlds_agree(r, index, 0.003, 2.0, 2.0);
  }
}

}  // namespace
}  // namespace mmt::test
