// Behaviour of the two real executables under the in-process network emulator (--netem): discovery under loss
// and delay (also for a late master), the pose stream after a pause (missed deadlines and lost liveliness in the
// summary), and the MMT promise itself: the master's haptic loop and local contact force do not care about the
// one-way delay, only the local model lags by about the delay. Also the docker files, statically.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "tests/integration/late_master.hpp"
#include "tests/support/host_margins.hpp"
#include "tests/support/process.hpp"

namespace mmt::test {
namespace {

struct PairRun {
  ProcessResult controlled, master;
  nlohmann::json cj, mj;
};

// Master first (so it sees the whole stream), controlled one second later; both in `dir`.
PairRun run_pair(const std::string& dir, const std::string& domain, double controlled_s,
                 std::vector<std::string> controlled_args, std::vector<std::string> master_args) {
  std::vector<std::string> m = {MMT_MASTER_BIN, "--duration", std::to_string(controlled_s + 2), "--domain", domain,
                                "--summary-json", dir + "/master.json", "--evaluate"};
  m.insert(m.end(), master_args.begin(), master_args.end());
  std::vector<std::string> c = {MMT_CONTROLLED_BIN, "--duration", std::to_string(controlled_s), "--domain", domain,
                                "--summary-json", dir + "/controlled.json"};
  c.insert(c.end(), controlled_args.begin(), controlled_args.end());
  PairRun r;
  Process master(m);
  EXPECT_TRUE(master.wait_until_running()) << master.output_so_far();
  r.controlled = run_process(c, controlled_s + 30);
  r.master = master.wait(30);
  r.cj = read_json(dir + "/controlled.json");
  r.mj = read_json(dir + "/master.json");
  return r;
}

// Issue 6: the reliable, transient-local discovery samples (scene, objects) arrive completely through 5 % loss
// and 50 ms delay in both directions (repairs need the ACKNACKs back), and poses keep flowing.
TEST(Network, DiscoveryArrivesAtFivePercentLossAndFiftyMsDelay) {
  const std::string dir = make_temp_dir("net-loss");
  const std::vector<std::string> netem = {"--netem", "delay 50ms loss 5% seed 3"};
  const PairRun r = run_pair(dir, "122", 5, netem, netem);
  ASSERT_EQ(r.controlled.exit_code, 0) << r.controlled.output;
  ASSERT_EQ(r.master.exit_code, 0) << r.master.output;
  EXPECT_EQ(r.mj["objects"].get<int>(), 1);
  EXPECT_TRUE(r.mj["scene_received"].get<bool>());
  // The emulator really was in the path and dropping.
  EXPECT_GT(r.mj["netem"]["dropped"].get<double>(), 0);
  EXPECT_NEAR(r.mj["netem"]["dropped"].get<double>() / r.mj["netem"]["received"].get<double>(), 0.05, 0.03);
  const double published = r.cj["poses_published"].get<double>();
  EXPECT_GT(published, 10);
  EXPECT_GE(r.mj["poses_received"].get<double>(), 0.8 * published);
}

TEST(Network, LateMasterDiscoversThroughLossAndDelay) {
  const auto r = run_late_master(make_temp_dir("net-late"), "123", 7, 3, {"--netem", "delay 50ms loss 5% seed 5"});
  ASSERT_EQ(r.master.exit_code, 0) << r.master.output;
  ASSERT_EQ(r.controlled.exit_code, 0) << r.controlled.output;
  EXPECT_EQ(r.mj["objects"].get<int>(), 1);
  EXPECT_TRUE(r.mj["scene_received"].get<bool>());
  EXPECT_GT(r.mj["poses_received"].get<double>(), 3);
}

// Freezing the controlled node (SIGSTOP) for 2 s pauses the pose stream: the master's pose reader counts missed
// deadlines (250 ms) and one liveliness loss (lease 1 s), in status and summary; after SIGCONT fresh poses flow
// again (the model log shows young poses after the pause), without a restart.
TEST(Network, PoseStreamRecoversAfterAPauseWhichShowsAsMissedDeadlinesAndLostLiveliness) {
  const std::string dir = make_temp_dir("net-pause");
  const std::string domain = "124";
  const std::string netem = "delay 20ms";
  Process master({MMT_MASTER_BIN, "--duration", "10", "--domain", domain, "--netem", netem, "--log", dir, "--evaluate",
                  "--summary-json", dir + "/master.json"});
  EXPECT_TRUE(master.wait_until_running()) << master.output_so_far();
  Process controlled({MMT_CONTROLLED_BIN, "--duration", "8", "--domain", domain, "--summary-json",
                      dir + "/controlled.json"});
  EXPECT_TRUE(master.wait_for_output("discovered object", 20)) << master.output_so_far();
  std::this_thread::sleep_for(std::chrono::seconds(1));  // a second of stream before the pause (the scenario's)
  ASSERT_TRUE(controlled.signal(SIGSTOP));
  std::this_thread::sleep_for(std::chrono::seconds(2));
  ASSERT_TRUE(controlled.signal(SIGCONT));
  const auto resumed_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                              std::chrono::system_clock::now().time_since_epoch()).count();
  const auto c = controlled.wait(30);
  const auto m = master.wait(30);
  ASSERT_EQ(c.exit_code, 0) << c.output;
  ASSERT_EQ(m.exit_code, 0) << m.output;
  const auto mj = read_json(dir + "/master.json");
  EXPECT_GE(mj["poses_deadline_missed"].get<int>(), 4) << "a 2 s gap holds eight 250 ms deadlines";
  EXPECT_GE(mj["poses_liveliness_lost"].get<int>(), 1);

  // Recovery: model-log rows from 1 s after the pause on, with poses younger than the pause.
  std::ifstream log(dir + "/model.csv");
  ASSERT_TRUE(log.good()) << "no model.csv in " << dir;
  std::string line;
  std::getline(log, line);  // header
  int fresh_after = 0;
  while (std::getline(log, line)) {
    std::stringstream row(line);
    std::string stamp, cell;
    std::getline(row, stamp, ',');
    std::string last;
    while (std::getline(row, cell, ',')) last = cell;  // pose_age_ms is the last column
    if (std::stoll(stamp) > resumed_ns + 1'000'000'000LL && std::stod(last) < 1000.0) ++fresh_after;
  }
  EXPECT_GT(fresh_after, 20) << "no fresh poses after the pause";
}

// Issue 6 / the point of MMT: for one-way delays of 0, 100, 500 and 1000 ms on the pose path, the master's
// haptic rate and the contact force it renders from its local model stay as without delay; what changes is
// the model's lag (pose age ≈ the delay), and the model error grows with the delay while the box moves.
TEST(Network, HapticLoopIgnoresOneWayDelayWhileTheModelLagsByIt) {
  struct Row {
    int delay_ms;
    nlohmann::json mj;
  };
  std::vector<Row> rows;
  for (const int d : {0, 100, 500, 1000}) {
    const std::string dir = make_temp_dir("net-delay" + std::to_string(d));
    const PairRun r = run_pair(dir, "125", 7, {"--scenario", "translate"},
                               {"--netem", "delay " + std::to_string(d) + "ms"});
    ASSERT_EQ(r.controlled.exit_code, 0) << r.controlled.output;
    ASSERT_EQ(r.master.exit_code, 0) << r.master.output;
    ASSERT_TRUE(r.mj.contains("pose_age_ms")) << "no poses at " << d << " ms: " << r.master.output;
    rows.push_back({d, r.mj});
  }
  const nlohmann::json& base = rows.front().mj;
  for (const Row& row : rows) {
    const auto& h = row.mj["haptic"];
    SCOPED_TRACE("delay " + std::to_string(row.delay_ms) + " ms");
    EXPECT_NEAR(h["rate_hz"].get<double>(), 1000.0, kHapticRateToleranceHz);
    EXPECT_EQ(row.mj["objects"].get<int>(), 1);
    // A steady delay is not a loss of liveliness — as long as it is well below the 1 s lease: near the lease the
    // controlled side's clean exit (its goodbye arrives a delay late) can be seen as an expiry first.
    if (row.delay_ms < 500) {
      EXPECT_EQ(row.mj["poses_liveliness_lost"].get<int>(), 0) << "a steady delay is not a loss of liveliness";
    }
    // The force is rendered from the local model: the scripted 2 N press is reached at every delay and never
    // exceeds the 8 N saturation (the peak itself depends on where the moving box happens to be).
    EXPECT_GT(row.mj["max_force_n"].get<double>(), 1.5);
    EXPECT_LE(row.mj["max_force_n"].get<double>(), 8.0 + 1e-9);
    EXPECT_GT(row.mj["contact_ticks"].get<double>(), 0.5 * base["contact_ticks"].get<double>());
    // Lag: the pose the model follows is about the delay older than without delay.
    const double lag_ms = row.mj["pose_age_ms"]["p50"].get<double>() - base["pose_age_ms"]["p50"].get<double>();
    EXPECT_NEAR(lag_ms, row.delay_ms, 0.1 * row.delay_ms + 30.0);
  }
  // ... and the moving box (83 mm/s at full speed) leaves the lagging model tens of mm behind at 1 s.
  ASSERT_TRUE(base.contains("model_error_mm"));
  ASSERT_TRUE(rows.back().mj.contains("model_error_mm"));
  EXPECT_GT(rows.back().mj["model_error_mm"]["mean"].get<double>(), base["model_error_mm"]["mean"].get<double>() + 20.0);
}

// docker-compose.yml parses and resolves with Debian's docker-compose (no engine needed for `config`).
TEST(Docker, ComposeFileIsValid) {
  if (std::system("command -v docker-compose >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "docker-compose is not installed (apt-get install docker-compose)";
  const std::string out = make_temp_dir("compose") + "/config.yml";
  const std::string cmd = "CONTROLLED_NETEM='delay 50ms 5ms' docker-compose -f " MMT_SOURCE_DIR
                          "/docker/docker-compose.yml config > " + out + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << std::ifstream(out).rdbuf();
  std::stringstream config;
  config << std::ifstream(out).rdbuf();
  const std::string text = config.str();
  for (const char* expected : {"controlled:", "master:", "NET_ADMIN", "delay 50ms 5ms", "compose.xml", "bridge"})
    EXPECT_NE(text.find(expected), std::string::npos) << expected << " missing from\n" << text;
}

// The entrypoint runs exactly `tc qdisc add dev eth0 root netem $NETEM` before the executable, and nothing
// when NETEM is unset (dry-run mode prints instead of running).
TEST(Docker, EntrypointAppliesNetemFromTheEnvironment) {
  const std::string dir = make_temp_dir("entry");
  const auto with = run_process({"/usr/bin/env", "NETEM=delay 50ms 5ms loss 1%", "MMT_DRY_RUN=1",
                                 MMT_SOURCE_DIR "/docker/entrypoint.sh", "mmt-master", "--duration", "30"},
                                10);
  ASSERT_EQ(with.exit_code, 0) << with.output;
  EXPECT_EQ(with.output, "tc qdisc add dev eth0 root netem delay 50ms 5ms loss 1%\nexec mmt-master --duration 30\n");
  const auto without = run_process({"/usr/bin/env", "-u", "NETEM", "MMT_DRY_RUN=1",
                                    MMT_SOURCE_DIR "/docker/entrypoint.sh", "mmt-controlled"},
                                   10);
  ASSERT_EQ(without.exit_code, 0) << without.output;
  EXPECT_EQ(without.output, "exec mmt-controlled\n");
  // A glob in NETEM stays a literal word.
  const auto glob = run_process({"/usr/bin/env", "NETEM=delay *", "MMT_DRY_RUN=1", "NETEM_DEV=eth1",
                                 MMT_SOURCE_DIR "/docker/entrypoint.sh", "true"},
                                10);
  EXPECT_EQ(glob.output, "tc qdisc add dev eth1 root netem delay *\nexec true\n");
  // The in-process emulator's own keywords are not tc's: refused before tc would fail on them.
  const auto outage = run_process({"/usr/bin/env", "NETEM=delay 40ms outage 8s 2s", "MMT_DRY_RUN=1",
                                   MMT_SOURCE_DIR "/docker/entrypoint.sh", "true"},
                                  10);
  EXPECT_EQ(outage.exit_code, 2) << outage.output;
  EXPECT_NE(outage.output.find("'outage'"), std::string::npos) << outage.output;
}

// qos/compose.xml, qos/lan.xml and qos/wan.xml are parsed only (a participant from them would send off this host): UDPv4
// alone (netem must see every packet), compose's unicast peers are the service names, and each file carries
// qos/mmt.xml's participant profile and no endpoint profile (those are qos/endpoints.xml's, loaded beside them).
TEST(Docker, ComposeAndLanProfilesAreUdpOnlyAndComplete) {
  const std::string script = R"(
import re, sys, xml.etree.ElementTree as ET
ns = {'d': 'http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles'}
def profiles(path):
    root = ET.parse(path).getroot()
    return root, {e.get('profile_name') for e in root.iter() if e.get('profile_name')}
src = sys.argv[1]
_, want = profiles(src + '/qos/mmt.xml')
for name in ('compose', 'lan', 'wan'):
    root, have = profiles(src + '/qos/' + name + '.xml')
    assert want <= have, (name, want - have)
    assert not root.findall('.//d:data_writer', ns) + root.findall('.//d:data_reader', ns), name
    types = [t.text for t in root.iterfind('.//d:transport_descriptor/d:type', ns)]
    assert types == ['UDPv4'], (name, types)
    assert root.find('.//d:useBuiltinTransports', ns).text == 'false', name
wan = ET.parse(src + '/qos/wan.xml').getroot()
assert wan.find('.//d:avoid_builtin_multicast', ns).text == 'true'
peers = [a.text for a in ET.parse(src + '/qos/compose.xml').getroot().iterfind('.//d:initialPeersList//d:address', ns)]
assert sorted(peers) == ['controlled', 'master'], peers
)";
  const std::string dir = make_temp_dir("qos");
  std::ofstream(dir + "/check.py") << script;
  const std::string cmd = "python3 " + dir + "/check.py " MMT_SOURCE_DIR " > " + dir + "/out.txt 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << std::ifstream(dir + "/out.txt").rdbuf();
}

// The in-process spec is validated at the boundary: a bad token exits 2 and is named.
TEST(Network, BadNetemSpecExitsTwoNamingTheToken) {
  const auto r = run_process({MMT_MASTER_BIN, "--duration", "1", "--netem", "delay 50ms jitter 5ms"}, 20);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("'jitter'"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace mmt::test
