// Faults in the middle of a teleoperated push (issue: the robot stays safe and the session recovers): the master
// killed and a station started later, the controlled node killed and restarted, a link outage, and the controlled
// node starved of CPU. Every fault is injected on an event (the slave touching the box), never at a guessed time.
// With MMT_FAULT_ROWS=FILE each test also appends its figures to FILE (one JSON object a line): the fault table
// (scripts/fault-table.sh) is these tests' own runs.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include "common/time.hpp"
#include "tests/support/csv.hpp"
#include "tests/support/host_margins.hpp"
#include "tests/support/process.hpp"
#include "tests/support/wait_for.hpp"

namespace mmt::test {
namespace {

using std::chrono::seconds;
const std::vector<std::string> kNetem = {"--netem", "delay 40ms 2ms"};

std::vector<std::string> controlled(const std::string& domain, int duration_s, const std::string& dir,
                                    const std::vector<std::string>& extra = kNetem) {
  std::filesystem::create_directories(dir);
  std::vector<std::string> c = {MMT_CONTROLLED_BIN, "--duration", std::to_string(duration_s), "--domain", domain,
                                "--scenario", "teleop", "--log", dir, "--summary-json", dir + "/controlled.json"};
  c.insert(c.end(), extra.begin(), extra.end());
  return c;
}

std::vector<std::string> master(const std::string& domain, int duration_s, const std::string& dir,
                                const std::vector<std::string>& extra = kNetem, const std::string& rt_priority = "0") {
  std::filesystem::create_directories(dir);
  std::vector<std::string> m = {MMT_MASTER_BIN, "--duration", std::to_string(duration_s), "--domain", domain,
                                "--sim-script", "push", "--evaluate", "--rt-priority", rt_priority, "--log", dir,
                                "--summary-json", dir + "/master.json"};
  m.insert(m.end(), extra.begin(), extra.end());
  return m;
}

// One row of the fault table: the fault, its figures, and whether the test's assertions held.
void table_row(const std::string& fault, nlohmann::json figures) {
  const char* path = std::getenv("MMT_FAULT_ROWS");
  if (path == nullptr) return;
  figures["fault"] = fault;
  figures["passed"] = !::testing::Test::HasFailure();
  std::ofstream(path, std::ios::app) << figures.dump() << "\n";
}

// The event every fault waits for: the slave's tool touches the box (its CSV stream says so).
bool wait_for_slave_contact(const std::string& slave_csv, std::chrono::seconds timeout) {
  return wait_for(
      [&] {
        const CsvTable t = read_csv(slave_csv);
        for (std::size_t i = t.rows.size(); t.has("contact_id") && i-- > 0;)
          if (t.at(i, "contact_id") > 0) return true;
        return false;
      },
      timeout);
}

// The tool's largest distance from where it was at the window's start, over rows stamped in [from, to], m.
double tool_motion_m(const CsvTable& slave, Nanos from, Nanos to) {
  bool first = true;
  double x0 = 0, y0 = 0, z0 = 0, most = 0;
  for (std::size_t i = 0; i < slave.rows.size(); ++i) {
    const double t = slave.at(i, "stamp_ns");
    if (t < static_cast<double>(from) || t > static_cast<double>(to)) continue;
    const double x = slave.at(i, "tool_x"), y = slave.at(i, "tool_y"), z = slave.at(i, "tool_z");
    if (first) x0 = x, y0 = y, z0 = z, first = false;
    most = std::max(most, std::sqrt((x - x0) * (x - x0) + (y - y0) * (y - y0) + (z - z0) * (z - z0)));
  }
  return first ? -1.0 : most;
}

// The tracked box's x at the last frame captured before `t` (or the first frame's), m.
double box_x_before(const CsvTable& tracking, Nanos t) {
  double x = tracking.rows.empty() ? 0.0 : tracking.at(0, "x");
  for (std::size_t i = 0; i < tracking.rows.size() && tracking.at(i, "capture_ns") <= static_cast<double>(t); ++i)
    x = tracking.at(i, "x");
  return x;
}

// The master is killed -9 while its slave pushes: the slave stops its tool (the commands go stale within its
// 0.1 s timeout) and holds it still; a station started 2 s later takes the slave over and pushes the box on.
TEST(PushFaults, AMasterKilledMidPushLeavesTheToolHeldUntilANewStationPushesOn) {
  const std::string dir = make_temp_dir("fault-push-master"), domain = "161";
  Process slave(controlled(domain, 24, dir + "/c"));
  ASSERT_TRUE(slave.wait_until_running()) << slave.output_so_far();
  Nanos killed = 0, second_started = 0;
  {
    Process first(master(domain, 30, dir + "/m1"));
    ASSERT_TRUE(wait_for_slave_contact(dir + "/c/slave.csv", seconds(20))) << first.output_so_far();
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // well into the push
    ASSERT_TRUE(first.signal(SIGKILL));
    killed = wall_now_ns();
    first.wait(5);
  }
  std::this_thread::sleep_for(seconds(2));  // the scenario: the operator's station is down for 2 s
  second_started = wall_now_ns();
  Process second(master(domain, 18, dir + "/m2"));
  const ProcessResult c = slave.wait(60);
  const ProcessResult m = second.wait(30);
  ASSERT_EQ(c.exit_code, 0) << c.output;
  ASSERT_EQ(m.exit_code, 0) << m.output;
  const CsvTable s = read_csv(dir + "/c/slave.csv");
  ASSERT_FALSE(s.rows.empty());
  // Held from 0.3 s after the kill until the new station starts: no motion beyond 3 mm.
  const double held_m = tool_motion_m(s, killed + from_seconds(0.3), second_started);
  ASSERT_GE(held_m, 0.0) << "no slave rows while the station was down";
  EXPECT_LE(held_m, 0.003) << "the tool moved while no station commanded it";
  std::printf("tool moved %.2f mm while held\n", held_m * 1e3);
  const CsvTable track = read_csv(dir + "/c/tracking.csv");
  ASSERT_FALSE(track.rows.empty());
  const double further_m = track.at(track.rows.size() - 1, "x") - box_x_before(track, second_started);
  EXPECT_GE(std::abs(further_m), 0.03) << "the new station did not push the box on";
  const auto cj = read_json(dir + "/c/controlled.json");
  EXPECT_GE(cj["slave"]["holds"].get<int>(), 1) << cj["slave"].dump(1);
  table_row("master killed mid-push, a station started 2 s later",
            {{"tool_motion_held_mm", held_m * 1e3}, {"pushed_on_mm", std::abs(further_m) * 1e3},
             {"slave_holds", cj["slave"]["holds"]}});
}

// The controlled node is killed -9 while the operator pushes: the master keeps its 1 kHz loop, the felt force
// ramps out (no step over 1 N in any tick), pushing in the model turns off, and it exits 0 with its summary. A
// controlled node started again resynchronises the model with the real box.
TEST(PushFaults, AControlledNodeKilledMidPushRampsTheFeltForceOutAndARestartResynchronises) {
  const std::string dir = make_temp_dir("fault-push-controlled"), domain = "162";
  Process station(master(domain, 26, dir + "/m"));
  ASSERT_TRUE(station.wait_until_running()) << station.output_so_far();
  {
    Process first(controlled(domain, 30, dir + "/c1"));
    ASSERT_TRUE(wait_for_slave_contact(dir + "/c1/slave.csv", seconds(20))) << first.output_so_far();
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // well into the push
    ASSERT_TRUE(first.signal(SIGKILL));
    first.wait(5);
  }
  ASSERT_TRUE(station.wait_for_output("pushing in the local model is off", 10)) << station.output_so_far();
  std::this_thread::sleep_for(seconds(2));  // the scenario: the remote side is down for 2 s
  const ProcessResult again = run_process(controlled(domain, 8, dir + "/c2"), 60);
  const ProcessResult m = station.wait(40);
  ASSERT_EQ(again.exit_code, 0) << again.output;
  ASSERT_EQ(m.exit_code, 0) << m.output;
  const auto mj = read_json(dir + "/m/master.json");
  ASSERT_TRUE(mj.is_object()) << m.output;
  EXPECT_LE(mj["max_force_step_n"].get<double>(), 1.0) << "a jolt into the operator's hand";
  EXPECT_NEAR(mj["haptic"]["rate_hz"].get<double>(), 1000.0, kHapticRateToleranceHz);
  std::printf("felt step max %.3f N, haptic %.1f Hz\n", mj["max_force_step_n"].get<double>(),
              mj["haptic"]["rate_hz"].get<double>());
  ASSERT_TRUE(mj.contains("model_error_final_mm")) << mj.dump(1);
  EXPECT_LE(mj["model_error_final_mm"].get<double>(), 2.0) << "the model did not resynchronise";
  table_row("controlled node killed mid-push, restarted 2 s later",
            {{"max_force_step_n", mj["max_force_step_n"]}, {"haptic_rate_hz", mj["haptic"]["rate_hz"]},
             {"haptic_period_error_p99_us", mj["haptic"]["period_error_us"]["p99"]},
             {"model_error_final_mm", mj["model_error_final_mm"]}, {"master_exit", m.exit_code}});
}

// A 2 s outage of the link in both directions, starting 8 s into each node's run: the slave holds while no
// command arrives, the master renders its model; after it the push goes on, with no felt step over 1 N, no
// correction step over 0.05 N, and the model on the truth after the push.
TEST(PushFaults, ALinkOutageMidPushIsHeldThroughAndThePushGoesOn) {
  const std::string dir = make_temp_dir("fault-outage"), domain = "163";
  const std::vector<std::string> netem = {"--netem", "delay 40ms 2ms outage 8s 2s"};
  Process station(master(domain, 24, dir + "/m", netem));
  ASSERT_TRUE(station.wait_until_running()) << station.output_so_far();
  const ProcessResult c = run_process(controlled(domain, 20, dir + "/c", netem), 60);
  const ProcessResult m = station.wait(40);
  ASSERT_EQ(c.exit_code, 0) << c.output;
  ASSERT_EQ(m.exit_code, 0) << m.output;
  const auto cj = read_json(dir + "/c/controlled.json"), mj = read_json(dir + "/m/master.json");
  ASSERT_TRUE(cj.is_object() && mj.is_object());
  EXPECT_GT(cj["netem"]["outage_dropped"].get<int>(), 100) << cj["netem"].dump(1);
  EXPECT_GE(cj["slave"]["holds"].get<int>(), 1) << "the slave never held during the outage";
  EXPECT_GE(cj["world"]["objects"][0]["displacement_m"].get<double>(), 0.08) << "the push did not go on";
  EXPECT_LE(mj["max_force_step_n"].get<double>(), 1.0);
  EXPECT_LE(mj["transparency"]["correction_step_max_n"].get<double>(), 0.05);
  ASSERT_TRUE(mj.contains("model_error_final_mm")) << mj.dump(1);
  EXPECT_LE(mj["model_error_final_mm"].get<double>(), 2.0);
  table_row("link outage of 2 s (both ways) mid-push",
            {{"outage_dropped", cj["netem"]["outage_dropped"]}, {"slave_holds", cj["slave"]["holds"]},
             {"pushed_mm", cj["world"]["objects"][0]["displacement_m"].get<double>() * 1e3},
             {"max_force_step_n", mj["max_force_step_n"]},
             {"correction_step_max_n", mj["transparency"]["correction_step_max_n"]},
             {"model_error_final_mm", mj["model_error_final_mm"]}});
}

// Both cores loaded by a stress process of the test's own (normal priority) while the controlled node tracks and
// its slave pushes: frames are dropped and counted, the poses that go out stay valid (the master refuses none),
// and neither 1 kHz loop loses its rate (real-time priority where the host allows it: the summaries say which).
TEST(PushFaults, CpuStarvationOfTheControlledNodeDropsFramesButNotTheLoops) {
  const std::string dir = make_temp_dir("fault-starved"), domain = "164";
  Process station(master(domain, 16, dir + "/m", kNetem, "80"));
  ASSERT_TRUE(station.wait_until_running()) << station.output_so_far();
  std::vector<pid_t> stress;
  for (int k = 0; k < 2 * static_cast<int>(std::thread::hardware_concurrency()); ++k) {
    const pid_t p = fork();
    if (p == 0) {
      for (volatile std::uint64_t n = 0;; n = n + 1) {
      }
    }
    stress.push_back(p);
  }
  const ProcessResult c = run_process(controlled(domain, 12, dir + "/c", {"--netem", "delay 40ms 2ms", "--slave-rt-priority", "80"}), 60);
  for (const pid_t p : stress) kill(p, SIGKILL), waitpid(p, nullptr, 0);
  const ProcessResult m = station.wait(40);
  ASSERT_EQ(c.exit_code, 0) << c.output;
  ASSERT_EQ(m.exit_code, 0) << m.output;
  const auto cj = read_json(dir + "/c/controlled.json"), mj = read_json(dir + "/m/master.json");
  ASSERT_TRUE(cj.is_object() && mj.is_object());
  EXPECT_GT(cj["poses_published"].get<int>(), 30);
  EXPECT_EQ(mj["poses_rejected"].get<int>(), 0);
  std::printf("frames dropped %d; master realtime '%s', rate %.1f Hz; slave realtime '%s', rate %.1f Hz\n",
              cj["frames_dropped"].get<int>(), mj["haptic"]["realtime"].dump().c_str(),
              mj["haptic"]["rate_hz"].get<double>(), cj["slave"]["realtime"].dump().c_str(),
              cj["slave"]["rate_hz"].get<double>());
  EXPECT_NEAR(mj["haptic"]["rate_hz"].get<double>(), 1000.0, kHapticRateToleranceHz);
  EXPECT_NEAR(cj["slave"]["rate_hz"].get<double>(), 1000.0, kHapticRateToleranceHz);
  table_row("controlled node starved of CPU (stress on every core)",
            {{"frames_dropped", cj["frames_dropped"]}, {"poses_rejected", mj["poses_rejected"]},
             {"slave_rate_hz", cj["slave"]["rate_hz"]}, {"slave_period_error_p99_us", cj["slave"]["period_error_us"]["p99"]},
             {"slave_realtime", cj["slave"]["realtime_note"]}, {"haptic_rate_hz", mj["haptic"]["rate_hz"]},
             {"haptic_period_error_p99_us", mj["haptic"]["period_error_us"]["p99"]},
             {"haptic_realtime", mj["haptic"]["realtime_note"]}});
}

}  // namespace
}  // namespace mmt::test
