// Lost tracking is said, not hidden: in the hidden scenario a panel hides the moving box completely from 2 to
// 3 s. The controlled node says the object is lost (quality 0, its last good pose held) instead of coasting, the
// master holds its body still (less than 1 cm of motion meanwhile) and flags it stale, and detection finds the
// box again within 10 frames of it reappearing; a can and an L bracket from their meshes within 1 s.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <thread>

#include "tests/support/process.hpp"

namespace mmt::test {
namespace {

TEST(LostTracking, AHiddenBoxIsSaidLostHeldStillAndFoundAgain) {
  const std::string dir = make_temp_dir("lost");
  const std::string domain = "144";
  Process master({MMT_MASTER_BIN, "--duration", "8", "--domain", domain, "--rt-priority", "0", "--evaluate",
                  "--log", dir, "--summary-json", dir + "/master.json"});
  EXPECT_TRUE(master.wait_until_running()) << master.output_so_far();
  const auto c = run_process({MMT_CONTROLLED_BIN, "--frames", "150", "--duration", "6", "--domain", domain,
                              "--scenario", "hidden", "--summary-json", dir + "/controlled.json"},
                             60);
  const auto m = master.wait(30);
  ASSERT_EQ(c.exit_code, 0) << c.output;
  ASSERT_EQ(m.exit_code, 0) << m.output;
  const auto cj = read_json(dir + "/controlled.json");
  const auto mj = read_json(dir + "/master.json");
  const auto& lost = cj["objects"][0]["lost"];
  ASSERT_GE(lost["events"].get<int>(), 1) << cj.dump(1);
  const auto& w = lost["windows"][0];
  const int hidden_from = 60, shown_again = 90;  // frames: 2 s and 3 s at 30 Hz
  EXPECT_GE(w["lost_at_frame"].get<int>(), hidden_from);
  EXPECT_LE(w["lost_at_frame"].get<int>(), hidden_from + 8);  // said within the bound (5 frames) and a margin
  EXPECT_GE(w["found_at_frame"].get<int>(), shown_again);
  EXPECT_LE(w["found_at_frame"].get<int>(), shown_again + 10);
  EXPECT_GT(mj["poses_lost"].get<int>(), 10);
  EXPECT_GE(mj["stale_events"].get<int>(), 1);

  // The master's model while the box was hidden (model.csv rows whose pose was captured during the loss): it
  // must hold still, not drift with the box's last velocity.
  std::ifstream log(dir + "/model.csv");
  ASSERT_TRUE(log.good());
  std::string line;
  std::getline(log, line);
  double lo = 1e9, hi = -1e9, truth_lo = 1e9, truth_hi = -1e9;
  int rows = 0;
  while (std::getline(log, line)) {
    std::stringstream row(line);
    std::vector<double> v;
    for (std::string cell; std::getline(row, cell, ',');) v.push_back(std::stod(cell));
    // stamp, id, model xyz, truth xyz, error, quality, pose_age: rows while the latest pose said "lost"
    if (v[9] >= 0.05) continue;
    lo = std::min(lo, v[2]);
    hi = std::max(hi, v[2]);
    truth_lo = std::min(truth_lo, v[5]);
    truth_hi = std::max(truth_hi, v[5]);
    ++rows;
  }
  ASSERT_GT(rows, 50) << "the master never saw the object lost";
  EXPECT_GT(truth_hi - truth_lo, 0.05) << "the true box moved while hidden";
  EXPECT_LT(hi - lo, 0.01) << "the master's model drifted while the box was lost";
}

// Mesh objects behind the same panel: the can (its edges not longest first in its own axes) and the L bracket
// are found again within 1 s of reappearing (by frame 120), each re-detected by its own mesh fit, and the can's
// rotation error leaves out its spin, which no camera sees (as the master's evaluation does). The meshes are the
// built-in ones, as a user gets them (mmt-track-eval --export-mesh NAME:FILE, then --object mesh:FILE).
void expect_mesh_found_again(const std::string& name, const std::string& domain) {
  const std::string dir = make_temp_dir("lost-mesh");
  const std::string mesh = dir + "/" + name + ".obj";
  const auto exported = run_process({MMT_TRACK_EVAL_BIN, "--export-mesh", name + ":" + mesh}, 30);
  ASSERT_EQ(exported.exit_code, 0) << exported.output;
  const auto c = run_process({MMT_CONTROLLED_BIN, "--frames", "150", "--duration", "5", "--domain", domain,
                              "--scenario", "hidden", "--object", "mesh:" + mesh, "--summary-json",
                              dir + "/controlled.json"},
                             60);
  ASSERT_EQ(c.exit_code, 0) << c.output;
  const auto cj = read_json(dir + "/controlled.json");
  const auto& lost = cj["objects"][0]["lost"];
  ASSERT_EQ(lost["events"].get<int>(), 1) << cj.dump(1);
  const auto& w = lost["windows"][0];
  EXPECT_GE(w["lost_at_frame"].get<int>(), 60);
  EXPECT_GE(w["found_at_frame"].get<int>(), 90);
  EXPECT_LE(w["found_at_frame"].get<int>(), 120) << name << " not found again within 1 s (0: never)";
  EXPECT_LT(cj["error_mm"]["mean"].get<double>(), 3.0) << cj.dump(1);
  EXPECT_LT(cj["error_deg"]["mean"].get<double>(), 2.0) << cj.dump(1);
}

TEST(LostTracking, AHiddenCanIsFoundAgainWithinASecond) { expect_mesh_found_again("can", "146"); }

TEST(LostTracking, AHiddenBracketIsFoundAgainWithinASecond) { expect_mesh_found_again("bracket", "147"); }

}  // namespace
}  // namespace mmt::test
