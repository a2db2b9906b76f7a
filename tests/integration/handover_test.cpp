// Operator stations (issue: only the right operator moves the robot): mmt/operator is exclusively owned, so the
// slave follows the strongest live station. A primary killed mid-push hands over to the standby without a jolt
// while an observer writes nothing and its model follows; a stronger station joining takes over and one of equal
// strength does not; a foreign writer with a seq near 2^64 changes nothing.
#include <gtest/gtest.h>

#include <csignal>
#include <limits>
#include <thread>

#include "common/dds/names.hpp"
#include "common/dds/participant.hpp"
#include "common/time.hpp"
#include "tests/support/process.hpp"
#include "tests/support/wire_samples.hpp"

namespace mmt::test {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

std::vector<std::string> master(const std::string& domain, int duration_s, const std::string& json,
                                std::vector<std::string> extra) {
  std::vector<std::string> m = {MMT_MASTER_BIN, "--duration", std::to_string(duration_s), "--domain", domain,
                                "--rt-priority", "0", "--summary-json", json};
  m.insert(m.end(), extra.begin(), extra.end());
  return m;
}

std::vector<std::string> controlled(const std::string& domain, int duration_s, const std::string& json) {
  return {MMT_CONTROLLED_BIN, "--duration", std::to_string(duration_s), "--domain", domain, "--scenario", "teleop",
          "--summary-json", json};
}

// What the slave's reader re-creation rests on: a killed station's operator writer is reported not alive, with its
// GUID, within the profile's 0.3 s lease (its participant's lease, 3 s, would pass ownership only much later),
// while another station's writer stays live (with AUTOMATIC liveliness Fast DDS 2.9 reported nothing here).
TEST(Handover, AKilledStationsWriterIsSeenLosingLivelinessWithItsGuid) {
  const std::string dir = make_temp_dir("handover-liveliness"), domain = "154";
  dds::Participant slave_side(std::string(MMT_SOURCE_DIR) + "/qos/mmt.xml", std::stoi(domain));
  auto reader = slave_side.make_reader<mmt::msg::OperatorState>(dds::topic::kOperator, dds::profile::kOperatorReader);
  Process standby(master(domain, 30, dir + "/b.json", {"--operator-strength", "5"}));
  Process station(master(domain, 30, dir + "/m.json", {}));
  EXPECT_TRUE(station.wait_until_running()) << station.output_so_far();
  mmt::msg::OperatorState s;
  dds::EndpointId writer{};  // the owner's: the reader hands over only the stronger station's samples
  for (int i = 0; i < 400; ++i) {
    reader->take(s, &writer);
    std::this_thread::sleep_for(milliseconds(5));
  }
  ASSERT_NE(writer, dds::EndpointId{}) << "no command from the station";
  ASSERT_TRUE(station.signal(SIGKILL));
  const auto killed = std::chrono::steady_clock::now();
  while (reader->liveliness_losses() == 0 && std::chrono::steady_clock::now() - killed < seconds(5))
    std::this_thread::sleep_for(milliseconds(5));
  const double seen_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  station.wait(5);
  standby.signal(SIGTERM);
  standby.wait(5);
  ASSERT_EQ(reader->liveliness_losses(), 1u) << "after " << seen_s << " s";
  EXPECT_EQ(dds::to_string(reader->last_lost_writer()), dds::to_string(writer));
  EXPECT_LT(seen_s, 1.5) << "the 0.3 s lease, not the participant's 3 s";
  std::printf("liveliness lapse seen %.3f s after the kill\n", seen_s);
}

TEST(Handover, TheStandbyTakesOverFromAKilledPrimaryAndTheObserverWritesNothing) {
  const std::string dir = make_temp_dir("handover"), domain = "151";
  Process primary(master(domain, 18, dir + "/a.json", {"--sim-script", "push", "--operator-strength", "10"}));
  EXPECT_TRUE(primary.wait_until_running()) << primary.output_so_far();
  Process slave(controlled(domain, 15, dir + "/c.json"));
  // The standby and the observer join a running session: the slave follows the primary.
  EXPECT_TRUE(primary.wait_for_output("the slave follows this station's commands", 20)) << primary.output_so_far();
  Process standby(master(domain, 16, dir + "/b.json", {"--sim-script", "push", "--operator-strength", "5"}));
  Process observer(master(domain, 16, dir + "/o.json", {"--observe"}));
  EXPECT_TRUE(standby.wait_until_running() && observer.wait_until_running()) << observer.output_so_far();
  EXPECT_TRUE(primary.wait_for_output("pushing in the local model is on", 20)) << primary.output_so_far();
  std::this_thread::sleep_for(seconds(3));  // the scenario: the primary's first push is under way
  ASSERT_TRUE(primary.signal(SIGKILL));
  const auto c = slave.wait(60);
  const auto b = standby.wait(30);
  const auto o = observer.wait(30);
  primary.wait(5);
  ASSERT_EQ(c.exit_code, 0) << c.output;
  ASSERT_EQ(b.exit_code, 0) << b.output;
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const auto cj = read_json(dir + "/c.json"), bj = read_json(dir + "/b.json"), oj = read_json(dir + "/o.json");
  const auto& s = cj["slave"];
  ASSERT_EQ(s["handovers"].get<int>(), 1) << s.dump(1);
  EXPECT_EQ(s["following"].get<std::string>(), bj["operator_writer"].get<std::string>());
  // Bounded by the operator profile's 0.3 s liveliness lease plus the slave's 0.1 s hold, not by load: a lapse
  // that DDS did not notice would never hand over at all.
  EXPECT_LE(s["handover_gap_s"].get<double>(), 1.0) << s.dump(1);
  EXPECT_LE(s["handover_tool_jump_mm"].get<double>(), 5.0) << s.dump(1);
  EXPECT_GE(cj["world"]["objects"][0]["displacement_m"].get<double>(), 0.05) << "the standby did not push on";
  EXPECT_TRUE(bj["in_command_at_end"].get<bool>());
  EXPECT_GT(bj["operator_published"].get<int>(), 1000);
  EXPECT_EQ(oj["operator_published"].get<int>(), 0);
  EXPECT_FALSE(oj["in_command_at_end"].get<bool>());
  // The observer's model followed the remote box all along.
  ASSERT_TRUE(oj.contains("model_error_final_mm")) << oj.dump(1);
  EXPECT_LE(oj["model_error_final_mm"].get<double>(), 3.0);
  EXPECT_GE(oj["model_objects"][0]["model_displacement_m"].get<double>(), 0.05);
}

TEST(Handover, AStrongerStationTakesOverAndOneOfEqualStrengthDoesNot) {
  const std::string dir = make_temp_dir("handover-join"), domain = "152";
  Process first(master(domain, 14, dir + "/a.json", {"--sim-script", "push", "--operator-strength", "5"}));
  EXPECT_TRUE(first.wait_until_running()) << first.output_so_far();
  Process slave(controlled(domain, 12, dir + "/c.json"));
  EXPECT_TRUE(first.wait_for_output("the slave follows this station's commands", 20)) << first.output_so_far();
  Process equal(master(domain, 12, dir + "/e.json", {"--sim-script", "push", "--operator-strength", "5"}));
  EXPECT_TRUE(equal.wait_until_running()) << equal.output_so_far();
  std::this_thread::sleep_for(seconds(2));  // the scenario: the equal station stays a while without taking over
  // It outlasts the slave (12 s from its start, before this one's): the slave ends following it.
  Process stronger(master(domain, 12, dir + "/s.json", {"--sim-script", "push", "--operator-strength", "10"}));
  const auto c = slave.wait(60);
  for (Process* p : {&first, &equal, &stronger}) EXPECT_EQ(p->wait(30).exit_code, 0);
  ASSERT_EQ(c.exit_code, 0) << c.output;
  const auto cj = read_json(dir + "/c.json"), sj = read_json(dir + "/s.json"), ej = read_json(dir + "/e.json");
  const auto& s = cj["slave"];
  EXPECT_EQ(s["handovers"].get<int>(), 1) << s.dump(1);  // first -> stronger; never to the equal one
  EXPECT_EQ(s["following"].get<std::string>(), sj["operator_writer"].get<std::string>());
  EXPECT_TRUE(sj["in_command_at_end"].get<bool>());
  EXPECT_EQ(ej["commanded_slave_s"].get<double>(), 0.0) << ej.dump(1);  // the equal station never commanded
  EXPECT_GT(sj["commanded_slave_s"].get<double>(), 2.0) << sj.dump(1);
}

// A foreign writer beside the real station (weaker, as any participant without --operator-strength is): one
// command with a seq near 2^64, then wild ones. With one seq across writers this froze the slave; now nothing of
// it reaches the slave's commands, and the operator pushes the box as without it. It starts writing once the slave
// follows the station: before the station's writer is matched (its discovery answers 40 ms late through the
// emulator) exclusive ownership would rightly hand the slave the only writer it knows, and the hand-over that
// follows is the start-up race Handover.AStrongerStation… covers, not what this test is about.
TEST(Handover, AForeignWriterWithAHugeSeqChangesNothing) {
  const std::string dir = make_temp_dir("handover-foreign"), domain = "153";
  dds::Participant peer(std::string(MMT_SOURCE_DIR) + "/qos/mmt.xml", std::stoi(domain));
  auto foreign = peer.make_writer<mmt::msg::OperatorState>(dds::topic::kOperator, dds::profile::kOperatorWriter);
  Process station(master(domain, 14, dir + "/m.json", {"--sim-script", "push", "--netem", "delay 40ms 2ms"}));
  EXPECT_TRUE(station.wait_until_running()) << station.output_so_far();
  Process slave(controlled(domain, 12, dir + "/c.json"));
  ASSERT_TRUE(station.wait_for_output("the slave follows this station's commands", 20)) << station.output_so_far();
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    for (std::uint64_t k = 0; !stop; ++k) {
      auto o = valid_operator(std::numeric_limits<std::uint64_t>::max() - 1000 + k % 1000, wall_now_ns());
      o.device_position(vec(0.2 * std::sin(0.01 * static_cast<double>(k)), 0.3, 0.02));  // in the workspace
      foreign->write(o);
      std::this_thread::sleep_for(milliseconds(2));
    }
  });
  const auto c = slave.wait(60);
  stop = true;
  writer.join();
  const auto m = station.wait(30);
  ASSERT_EQ(c.exit_code, 0) << c.output;
  ASSERT_EQ(m.exit_code, 0) << m.output;
  const auto cj = read_json(dir + "/c.json");
  const auto& s = cj["slave"];
  EXPECT_EQ(s["handovers"].get<int>(), 0) << s.dump(1);
  EXPECT_EQ(s["commands_out_of_order"].get<int>(), 0) << s.dump(1);
  EXPECT_GT(s["commands_accepted"].get<int>(), 1000) << s.dump(1);
  EXPECT_GE(cj["world"]["objects"][0]["displacement_x_m"].get<double>(), 0.08) << "the box was not pushed";
}

}  // namespace
}  // namespace mmt::test
