// Faults of the real executables (issue 7): either one killed with SIGKILL mid-run and started again is
// rediscovered within about a second (the loopback profile has no shared memory a killed process could leave
// stale); an unwritable --log directory is a clear error while the run goes on; a device fault stops the master.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "tests/support/process.hpp"

namespace mmt::test {
namespace {

// The controlled node is killed -9 once the master has its object, and a new one starts at once: the master sees the new stream as a
// restart (frame_seq starts again) and receives all of its poses but those of about the first second.
TEST(Faults, ControlledKilledAndRestartedIsRediscoveredWithinASecond) {
  const auto dir = make_temp_dir("fault-controlled");
  const std::string domain = "198";
  Process master({MMT_MASTER_BIN, "--duration", "11", "--domain", domain, "--rt-priority", "0", "--summary-json",
                  dir + "/master.json"});
  EXPECT_TRUE(master.wait_until_running()) << master.output_so_far();
  {
    Process first({MMT_CONTROLLED_BIN, "--duration", "20", "--domain", domain, "--scenario", "translate"});
    // Killed once the master has its object: a node that was part of the session, not one still starting.
    EXPECT_TRUE(master.wait_for_output("discovered object", 20)) << master.output_so_far();
    ASSERT_TRUE(first.signal(SIGKILL));
    first.wait(10);
  }
  const auto second = run_process({MMT_CONTROLLED_BIN, "--duration", "4", "--domain", domain, "--scenario",
                                   "translate", "--summary-json", dir + "/controlled.json"},
                                  30);
  const auto m = master.wait(30);
  ASSERT_EQ(second.exit_code, 0) << second.output;
  ASSERT_EQ(m.exit_code, 0) << m.output;
  const auto cj = read_json(dir + "/controlled.json");
  const auto mj = read_json(dir + "/master.json");
  ASSERT_TRUE(cj.is_object() && mj.is_object());
  const double published = cj["poses_published"].get<double>();
  EXPECT_GT(published, 60);
  EXPECT_EQ(mj["poses_out_of_order"].get<int>() + mj["poses_duplicate"].get<int>(), 0);
  // Whatever the first node delivered, the second's poses beyond its first ~1.3 s (40 poses at 30 Hz: 1 s plus
  // slack for a loaded 2-core machine) all arrived.
  EXPECT_GE(mj["poses_received"].get<double>(), published - 40) << m.output;
  EXPECT_EQ(mj["objects"].get<int>(), 1) << m.output;
}

// The master is killed -9 mid-run and a new one starts at once: it gets the scene and the object (reliable,
// transient-local) and the pose stream within about a second. (Over SHM, Fast DDS 2.9 kept writing into the killed
// master's segment for 1.3-2.7 s; the loopback profile is UDP only for that reason.)
TEST(Faults, MasterKilledAndRestartedIsRediscoveredWithinASecond) {
  const auto dir = make_temp_dir("fault-master");
  const std::string domain = "199";
  Process controlled({MMT_CONTROLLED_BIN, "--duration", "12", "--domain", domain, "--scenario", "translate",
                      "--summary-json", dir + "/controlled.json"});
  {
    Process first({MMT_MASTER_BIN, "--duration", "30", "--domain", domain, "--rt-priority", "0"});
    EXPECT_TRUE(first.wait_for_output("discovered object", 20)) << first.output_so_far();  // part of the session
    ASSERT_TRUE(first.signal(SIGKILL));
    first.wait(10);
  }
  const auto m = run_process({MMT_MASTER_BIN, "--duration", "7", "--domain", domain, "--rt-priority", "0",
                              "--summary-json", dir + "/master.json"},
                             30);
  const auto c = controlled.wait(30);
  ASSERT_EQ(m.exit_code, 0) << m.output;
  ASSERT_EQ(c.exit_code, 0) << c.output;
  const auto cj = read_json(dir + "/controlled.json");
  const auto mj = read_json(dir + "/master.json");
  ASSERT_TRUE(cj.is_object() && mj.is_object());
  EXPECT_EQ(mj["objects"].get<int>(), 1);
  EXPECT_TRUE(mj["scene_received"].get<bool>());
  const double rate = cj["poses_published"].get<double>() / 12.0;  // poses per second
  // All but those of its first ~1.3 s (1 s plus slack for a loaded 2-core machine).
  EXPECT_GE(mj["poses_received"].get<double>(), rate * (7.0 - 1.3)) << m.output;
}

// A --log folder that cannot be written is refused before the run (exit 2, naming --log): a run that went on
// without its logs left the user with nothing (issue 41). A stream that fails mid-run still never stops it.
TEST(Faults, UnwritableLogDirectoryIsRefusedBeforeTheRun) {
  const auto dir = make_temp_dir("fault-log");
  std::ofstream(dir + "/a-file") << "x";  // a directory under a regular file cannot exist, even for root
  const auto m = run_process({MMT_MASTER_BIN, "--duration", "2", "--domain", "190", "--rt-priority", "0", "--log",
                              dir + "/a-file/logs", "--summary-json", dir + "/master.json"},
                             30);
  EXPECT_EQ(m.exit_code, 2) << m.output;
  EXPECT_NE(m.output.find("--log"), std::string::npos) << m.output;
  EXPECT_NE(m.output.find("choose another path"), std::string::npos) << m.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/master.json")) << "the run started";
}

// A device fault 0.5 s into a 5 s run: the loop stops at once, the device is sent zero force, and the master
// ends early with exit 1, saying why in its log and its summary.
TEST(Faults, DeviceFaultStopsTheMasterWithExitOneAndSaysWhy) {
  const auto dir = make_temp_dir("fault-device");
  const auto m = run_process({MMT_MASTER_BIN, "--duration", "5", "--domain", "191", "--rt-priority", "0",
                              "--sim-fault-after", "500", "--summary-json", dir + "/master.json"},
                             30);
  EXPECT_EQ(m.exit_code, 1) << m.output;
  EXPECT_NE(m.output.find("the haptic device reported a fault"), std::string::npos) << m.output;
  const auto mj = read_json(dir + "/master.json");
  ASSERT_TRUE(mj.is_object());
  EXPECT_EQ(mj["haptic"]["device_faults"].get<int>(), 1);
  EXPECT_LE(mj["haptic"]["ticks"].get<double>(), 500);
  EXPECT_LT(mj["duration_s"].get<double>(), 4.0);
}

}  // namespace
}  // namespace mmt::test
