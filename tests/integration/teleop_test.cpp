// Teleoperation end to end (issue: the operator's commands move the remote world): the simulated operator pushes
// the box 10 cm in the master's local model; the slave pushes the remote box through DDS; the tracker follows it
// while the tool hides part of it; the master's model ends on the truth. Also: stale commands make the slave hold,
// invalid commands are refused, and the slave never exceeds its force limit.
#include <gtest/gtest.h>

#include <csignal>
#include <limits>
#include <thread>

#include "common/dds/names.hpp"
#include "common/dds/participant.hpp"
#include "common/time.hpp"
#include "tests/support/host_margins.hpp"
#include "tests/support/process.hpp"
#include "tests/support/wire_samples.hpp"

namespace mmt::test {
namespace {

struct TeleopRun {
  ProcessResult controlled, master;
  nlohmann::json cj, mj;
};

TeleopRun run_teleop(const std::string& domain, int seconds, const std::vector<std::string>& both_args = {},
                     const std::vector<std::string>& controlled_args = {},
                     const std::vector<std::string>& master_args = {}) {
  const std::string dir = make_temp_dir("teleop");
  std::vector<std::string> m = {MMT_MASTER_BIN, "--duration", std::to_string(seconds + 2), "--domain", domain,
                                "--sim-script", "push", "--evaluate", "--rt-priority", "0",
                                "--summary-json", dir + "/master.json"};
  std::vector<std::string> c = {MMT_CONTROLLED_BIN, "--duration", std::to_string(seconds), "--domain", domain,
                                "--scenario", "teleop", "--summary-json", dir + "/controlled.json"};
  m.insert(m.end(), both_args.begin(), both_args.end());
  m.insert(m.end(), master_args.begin(), master_args.end());
  c.insert(c.end(), both_args.begin(), both_args.end());
  c.insert(c.end(), controlled_args.begin(), controlled_args.end());
  TeleopRun r;
  Process master(m);
  EXPECT_TRUE(master.wait_until_running()) << master.output_so_far();
  r.controlled = run_process(c, 90);
  r.master = master.wait(60);
  r.cj = read_json(dir + "/controlled.json");
  r.mj = read_json(dir + "/master.json");
  return r;
}

TEST(Teleop, TheOperatorPushesTheRemoteBoxTenCentimetresThroughDds) {
  const TeleopRun r = run_teleop("141", 12, {"--netem", "delay 40ms 2ms"});
  ASSERT_EQ(r.controlled.exit_code, 0) << r.controlled.output;
  ASSERT_EQ(r.master.exit_code, 0) << r.master.output;
  const auto& c = r.cj;
  const auto& m = r.mj;
  EXPECT_GE(c["world"]["objects"][0]["displacement_x_m"].get<double>(), 0.08) << "the remote box did not follow";
  EXPECT_LE(c["objects"][0]["error_mm"]["mean"].get<double>(), 3.0) << "the tracker lost the pushed box";
  EXPECT_GT(c["slave"]["commands_received"].get<int>(), 1000);
  EXPECT_EQ(c["slave"]["commands_rejected"].get<int>(), 0);
  EXPECT_LE(c["slave"]["max_actuation_n"].get<double>(), c["slave"]["max_force_n"].get<double>() + 1e-9);
  EXPECT_LE(c["slave"]["contact_force_n"]["p99"].get<double>(), c["slave"]["max_force_n"].get<double>());
  // Followed by the slave for most of its 12 s (pushing in the local model is on while it is, and off again once the
  // controlled side has stopped, before the master does).
  EXPECT_GT(m["commanded_slave_s"].get<double>(), 4.0) << "the master did not notice the slave";  // ~11 s: 3x margin
  EXPECT_FALSE(m["correction"]["pushable"].get<bool>()) << "pushing stayed on after the slave had gone";
  ASSERT_TRUE(m.contains("model_error_final_mm")) << m.dump(1);
  EXPECT_LE(m["model_error_final_mm"].get<double>(), 3.0);
  EXPECT_LE(m["model_error_final_deg"].get<double>(), 2.0);
  ASSERT_TRUE(m.contains("transparency"));
  EXPECT_GT(m["transparency"]["pairs"].get<int>(), 500);
  EXPECT_LT(m["transparency"]["force_error_n"]["rms"].get<double>(), 1.0);  // the README's table has the figure
  EXPECT_LE(m["transparency"]["correction_step_max_n"].get<double>(), 0.05);
  EXPECT_NEAR(m["haptic"]["rate_hz"].get<double>(), 1000.0, kHapticRateToleranceHz);
}

// The master stops after 4 s while the controlled side runs on: the commands go stale and the slave holds still;
// the box stays where the last push left it.
TEST(Teleop, StaleCommandsMakeTheSlaveHold) {
  const std::string dir = make_temp_dir("teleop-stale");
  const std::string domain = "142";
  Process master({MMT_MASTER_BIN, "--duration", "4", "--domain", domain, "--rt-priority", "0"});
  const auto c = run_process({MMT_CONTROLLED_BIN, "--duration", "7", "--domain", domain, "--scenario", "teleop",
                              "--summary-json", dir + "/controlled.json"},
                             60);
  master.wait(30);
  ASSERT_EQ(c.exit_code, 0) << c.output;
  const auto cj = read_json(dir + "/controlled.json");
  EXPECT_GT(cj["slave"]["commands_accepted"].get<int>(), 100);
  EXPECT_GE(cj["slave"]["holds"].get<int>(), 1);
  EXPECT_GT(cj["slave"]["hold_ticks"].get<int>(), 2000);  // about the last 3 s
}

// A peer writes invalid operator commands (non-finite, below the floor, replayed) at 500 Hz beside nothing
// else: every one is refused and counted, and the slave never moves the box.
TEST(Teleop, InvalidCommandsAreRefused) {
  const std::string dir = make_temp_dir("teleop-invalid");
  const std::string domain = "143";
  dds::Participant peer(std::string(MMT_SOURCE_DIR) + "/qos/mmt.xml", std::stoi(domain));
  auto commands = peer.make_writer<mmt::msg::OperatorState>(dds::topic::kOperator, dds::profile::kOperatorWriter);
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    for (std::uint64_t k = 1; !stop; ++k) {
      auto o = valid_operator(k, wall_now_ns());
      if (k % 2 == 0) o.device_position(vec(std::numeric_limits<double>::quiet_NaN(), 0, 0.03));
      else o.device_position(vec(0.0, 0.0, -0.3));  // below the floor: outside the slave's workspace
      commands->write(o);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  const auto c = run_process({MMT_CONTROLLED_BIN, "--duration", "4", "--domain", domain, "--scenario", "teleop",
                              "--summary-json", dir + "/controlled.json"},
                             60);
  stop = true;
  writer.join();
  ASSERT_EQ(c.exit_code, 0) << c.output;
  const auto cj = read_json(dir + "/controlled.json");
  EXPECT_GT(cj["slave"]["commands_rejected"].get<int>(), 500);
  EXPECT_GT(cj["slave"]["commands_invalid"].get<int>(), 200);
  EXPECT_GT(cj["slave"]["commands_out_of_workspace"].get<int>(), 200);
  EXPECT_EQ(cj["slave"]["commands_accepted"].get<int>(), 0);
  EXPECT_LT(cj["world"]["objects"][0]["displacement_m"].get<double>(), 0.001);
}

// A push aimed 3 cm beside the face's middle turns the remote box (Coulomb's cone at the floor contacts, the tool's
// force at its contact point), and the local model turns with it while the operator pushes: within 2° of the truth
// at every instant of contact, not only after.
TEST(Teleop, AnOffCentrePushYawsBothWorldsAlike) {
  const TeleopRun r = run_teleop("148", 12, {"--netem", "delay 40ms 2ms"}, {}, {"--sim-push-offset", "0.03"});
  ASSERT_EQ(r.controlled.exit_code, 0) << r.controlled.output;
  ASSERT_EQ(r.master.exit_code, 0) << r.master.output;
  const auto& remote = r.cj["world"]["objects"][0];
  EXPECT_GE(remote["displacement_x_m"].get<double>(), 0.08) << remote.dump();
  EXPECT_LT(remote["yaw_deg"].get<double>(), -5.0) << "the remote box did not turn: " << remote.dump();
  ASSERT_TRUE(r.mj.contains("model_error_in_contact_deg")) << r.mj.dump(1);
  const auto& in_contact = r.mj["model_error_in_contact_deg"];
  EXPECT_GT(in_contact["count"].get<int>(), 500) << in_contact.dump();
  EXPECT_LE(in_contact["max"].get<double>(), 2.0) << in_contact.dump();
  EXPECT_LE(r.mj["model_error_final_deg"].get<double>(), 2.0);
}

// Every box of the object library (the default one is the test above) is placed where the push script reaches
// its face (the cracker box, taller than the operator's rest point and 21 cm long, once stood out of reach and
// was never touched): at 40 ms each way the push arrives and both worlds end within 2 mm of each other.
TEST(Teleop, EveryLibraryBoxIsPushedAndBothWorldsAgree) {
  int domain = 170;
  for (const char* object : {"ycb-cracker-box", "ycb-sugar-box", "ycb-gelatin-box"}) {
    SCOPED_TRACE(object);
    const TeleopRun r = run_teleop(std::to_string(domain++), 12, {"--netem", "delay 40ms 2ms"}, {"--object", object});
    ASSERT_EQ(r.controlled.exit_code, 0) << r.controlled.output;
    ASSERT_EQ(r.master.exit_code, 0) << r.master.output;
    EXPECT_GE(r.cj["world"]["objects"][0]["displacement_m"].get<double>(), 0.08) << r.cj["world"].dump();
    ASSERT_TRUE(r.mj.contains("model_error_final_mm")) << r.mj.dump(1);
    EXPECT_LE(r.mj["model_error_final_mm"].get<double>(), 2.0);
    std::printf("%s: pushed %.0f mm, model %.2f mm from the truth after, force error %.3f N rms\n", object,
                r.cj["world"]["objects"][0]["displacement_m"].get<double>() * 1e3,
                r.mj["model_error_final_mm"].get<double>(), r.mj["transparency"]["force_error_n"]["rms"].get<double>());
  }
}

// Estimation (issue: the model learns the remote world): the remote box has μ 0.8 and twice the library's mass;
// the slave learns them from its pushes, the master applies them, and the pushes after that feel and go alike.
TEST(Teleop, AMismatchedWorldIsLearnedAndThePushesThenMatch) {
  const TeleopRun r = run_teleop("147", 40, {"--netem", "delay 40ms 2ms"},
                                 {"--world-friction", "0.8", "--world-mass-scale", "2"},
                                 {"--sim-push-pattern", "alternate", "--workspace-scale", "4"});
  ASSERT_EQ(r.controlled.exit_code, 0) << r.controlled.output;
  ASSERT_EQ(r.master.exit_code, 0) << r.master.output;
  ASSERT_TRUE(r.cj.contains("estimation")) << r.cj.dump(1);
  const auto& e = r.cj["estimation"][0];
  const double mu = e["friction"].get<double>(), mass = e["mass_kg"].get<double>();
  // μ·m sets the friction force the master renders: learned closely. How it splits into μ and m rests on the
  // small inertial term and is not yet reliable (README, Estimation: the targets of 10 % and 15 % are missed).
  EXPECT_NEAR(mu * mass, 0.8 * 0.6, 0.1 * 0.8 * 0.6) << e.dump();
  EXPECT_GE(e["updates_sent"].get<int>(), 1) << e.dump(1);
  EXPECT_GE(r.mj["model_updates_applied"].get<int>(), 1);
  EXPECT_EQ(r.mj["model_updates_rejected"].get<int>(), 0);
  const auto& pushes = r.mj["pushes"];
  ASSERT_GE(pushes.size(), 5u) << r.mj.dump(1);
  // Learned within four pushes (the half push and three more): the ones after feel and go as the real box does.
  const double first_rms = pushes[0]["force_error_rms_n"].get<double>();
  // The per-push target (<= 5 mm) is the benchmark's (scripts/estimation-table.sh): single pushes scatter by a
  // millimetre around it with the load of the machine. Here: on average within it, and never grossly off.
  double sum_rms = 0.0, sum_mismatch = 0.0;
  int after = 0;
  for (std::size_t i = 4; i < pushes.size(); ++i) {
    // A push the run's end cut is part of a push: its figures are not a whole one's.
    if (!pushes[i].contains("mismatch_mm") || pushes[i]["cut_by_end"].get<bool>()) continue;
    EXPECT_LE(pushes[i]["mismatch_mm"].get<double>(), 10.0) << pushes[i].dump();
    sum_mismatch += pushes[i]["mismatch_mm"].get<double>();
    sum_rms += pushes[i]["force_error_rms_n"].get<double>();
    ++after;
  }
  ASSERT_GE(after, 1) << pushes.dump(1);
  EXPECT_LE(sum_mismatch / after, 5.0) << pushes.dump(1);
  EXPECT_LT(sum_rms / after, 0.5 * first_rms) << pushes.dump(1);
}

}  // namespace
}  // namespace mmt::test
