// mmt-bench-latency: one-way DDS latency of mmt/poses (controlled -> master) and mmt/operator (master ->
// controlled) between two participants in one process (intraprocess delivery and data-sharing off, so samples take
// the transport), over loopback UDP, over SHM and, with --secure DIR, over UDP with DDS Security (each participant
// with its own identity from scripts/make-security.sh), at 30 Hz and 1 kHz, with the endpoint profiles of
// qos/mmt.xml. Latency = reader's steady clock at take() minus the writer's just before write(); one process, so
// one clock. Prints a table and writes JSON. A figure, not a test: issue 6's targets (p50 <= 60 us, p99 <= 300 us
// without emulation) are reported, never enforced; security's cost is the ratio to the plain UDP case of this run.
#include <fcntl.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <thread>

#include "common/cli.hpp"
#include "common/dds/names.hpp"
#include "common/dds/participant.hpp"
#include "common/error.hpp"
#include "common/histogram.hpp"
#include "common/main_support.hpp"
#include "common/rate_loop.hpp"
#include "common/summary.hpp"
#include "common/time.hpp"

namespace mmt::bench {
namespace {

struct BenchConfig {
  double seconds_per_case = 3.0;
  int domain = 130;
  std::string qos_file;
  std::string json_file;
  std::string netem;         // optional emulation on both participants (UDP cases only)
  std::string security_dir;  // optional: also the secured UDP case, with the files of scripts/make-security.sh
  // optional: "NS_A:ADDR_A,NS_B:ADDR_B" — the UDP case between two network namespaces (two hosts in one machine):
  // each participant is created inside its namespace on its address; one process, so still one clock.
  std::string hosts;
  // How samples are taken: "wait" (a WaitSet on the readers' status conditions, as the nodes do), "poll" (take()
  // every 50 µs, never sleeping on a condition) or "listener" (on_data_available, on Fast DDS's receive thread).
  std::string reader_wake = "wait";
};

// Creates `make()`'s participant with this thread inside network namespace `ns` (its sockets and threads stay
// there), then returns the thread to where it was.
template <typename F>
auto in_namespace(const std::string& ns, F make) {
  const int home = open("/proc/thread-self/ns/net", O_RDONLY);
  const int there = open(("/var/run/netns/" + ns).c_str(), O_RDONLY);
  if (home < 0 || there < 0 || setns(there, CLONE_NEWNET) != 0) {
    if (home >= 0) close(home);
    if (there >= 0) close(there);
    throw ConfigError("--hosts: cannot enter network namespace '" + ns + "' (ip netns add it; needs CAP_SYS_ADMIN)");
  }
  close(there);
  auto made = make();
  setns(home, CLONE_NEWNET);
  close(home);
  return made;
}

struct Case {
  const char* name;
  dds::Transport transport;
  bool secure;
  bool hosts = false;  //!< between the --hosts namespaces
};

// The properties of qos/secure.xml for one identity (controlled or master) of a make-security.sh directory.
std::vector<std::pair<std::string, std::string>> security_properties(const std::string& dir,
                                                                      const std::string& identity) {
  const std::string base = "file://" + std::filesystem::absolute(dir).string() + "/";
  return {{"dds.sec.auth.plugin", "builtin.PKI-DH"},
          {"dds.sec.auth.builtin.PKI-DH.identity_ca", base + "ca.pem"},
          {"dds.sec.auth.builtin.PKI-DH.identity_certificate", base + identity + ".pem"},
          {"dds.sec.auth.builtin.PKI-DH.private_key", base + identity + ".key"},
          {"dds.sec.access.plugin", "builtin.Access-Permissions"},
          {"dds.sec.access.builtin.Access-Permissions.permissions_ca", base + "ca.pem"},
          {"dds.sec.access.builtin.Access-Permissions.governance", base + "governance.p7s"},
          {"dds.sec.access.builtin.Access-Permissions.permissions", base + "permissions.p7s"},
          {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"}};
}

void check_security_dir(const std::string& dir) {
  for (const char* f : {"ca.pem", "controlled.pem", "controlled.key", "master.pem", "master.key", "governance.p7s",
                        "permissions.p7s"})
    if (!std::filesystem::is_regular_file(std::filesystem::path(dir) / f))
      throw ConfigError("--secure " + dir + ": no " + f + "; generate the files with scripts/make-security.sh " +
                        dir);
}

struct CaseResult {
  Histogram poses_ns, operator_ns;
  std::uint64_t sent = 0;  // per topic
};

// Writes poses on the controlled participant and operator state on the master one at `rate_hz`, and takes each on
// the other side, until `seconds` have passed.
CaseResult run_case(const BenchConfig& c, const Case& k, double rate_hz) {
  dds::ParticipantOptions controlled_options;
  controlled_options.transport = k.transport;
  if (!c.netem.empty() && k.transport == dds::Transport::kUdpLoopback)
    controlled_options.netem = netem::parse_netem_spec(c.netem);
  dds::ParticipantOptions master_options = controlled_options;
  if (k.secure) {
    controlled_options.properties = security_properties(c.security_dir, "controlled");
    master_options.properties = security_properties(c.security_dir, "master");
  }
  std::unique_ptr<dds::Participant> controlled_p, master_p;
  if (k.hosts) {
    const std::vector<std::string> sides = split_list("--hosts", c.hosts);
    const auto side = [&](const std::string& s) { return std::pair{s.substr(0, s.find(':')), s.substr(s.find(':') + 1)}; };
    const auto [ns_a, addr_a] = side(sides[0]);
    const auto [ns_b, addr_b] = side(sides[1]);
    controlled_options.interface_address = addr_a;
    master_options.interface_address = addr_b;
    controlled_p = in_namespace(ns_a, [&] { return std::make_unique<dds::Participant>(c.qos_file, c.domain, controlled_options); });
    master_p = in_namespace(ns_b, [&] { return std::make_unique<dds::Participant>(c.qos_file, c.domain, master_options); });
  } else {
    controlled_p = std::make_unique<dds::Participant>(c.qos_file, c.domain, controlled_options);
    master_p = std::make_unique<dds::Participant>(c.qos_file, c.domain, master_options);
  }
  dds::Participant& controlled = *controlled_p;
  dds::Participant& master = *master_p;
  auto pose_w = controlled.make_writer<mmt::msg::ObjectPose>(dds::topic::kPoses, dds::profile::kPosesWriter);
  auto op_r = controlled.make_reader<mmt::msg::OperatorState>(dds::topic::kOperator, dds::profile::kOperatorReader);
  auto pose_r = master.make_reader<mmt::msg::ObjectPose>(dds::topic::kPoses, dds::profile::kPosesReader);
  auto op_w = master.make_writer<mmt::msg::OperatorState>(dds::topic::kOperator, dds::profile::kOperatorWriter);
  const Nanos give_up = mono_now_ns() + from_seconds(10);
  const auto all_matched = [&] {
    return pose_w->matched() > 0 && op_w->matched() > 0 && pose_r->matched() > 0 && op_r->matched() > 0;
  };
  while (!all_matched() && mono_now_ns() < give_up) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (!all_matched())  // e.g. a failed security handshake: no figures rather than empty ones
    throw RuntimeError(std::string("the ") + k.name + " participants did not match within 10 s");
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // let discovery traffic settle

  CaseResult r;
  std::atomic<bool> stop{false};
  std::mutex taken;  // listener mode: the two readers' callbacks may run on different receive threads
  if (c.reader_wake == "listener") {
    pose_r->on_data_available([&] {
      mmt::msg::ObjectPose p;
      std::lock_guard lock(taken);
      while (pose_r->take(p)) r.poses_ns.record(mono_now_ns() - p.publish_stamp_ns());
    });
    op_r->on_data_available([&] {
      mmt::msg::OperatorState o;
      std::lock_guard lock(taken);
      while (op_r->take(o)) r.operator_ns.record(mono_now_ns() - o.stamp_ns());
    });
  }
  std::thread reader([&] {
    dds::ReadySet ready;
    ready.attach(*pose_r);
    ready.attach(*op_r);
    mmt::msg::ObjectPose p;
    mmt::msg::OperatorState o;
    const bool poll = c.reader_wake == "poll";
    if (c.reader_wake == "listener") {  // the takes happen in the listeners; this thread only waits for the end
      while (!stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(10));
      return;
    }
    while (!stop.load()) {
      if (poll) std::this_thread::sleep_for(std::chrono::microseconds(50));
      else ready.wait(0.05);
      while (pose_r->take(p)) r.poses_ns.record(mono_now_ns() - p.publish_stamp_ns());
      while (op_r->take(o)) r.operator_ns.record(mono_now_ns() - o.stamp_ns());
    }
  });
  MonotonicClock clock;
  RateLoop loop(clock, from_seconds(1.0 / rate_hz));
  mmt::msg::ObjectPose pose;
  pose.object_id(1);
  pose.pose().orientation().w(1.0);
  mmt::msg::OperatorState op;
  const Nanos end = mono_now_ns() + from_seconds(c.seconds_per_case);
  loop.start();
  while (mono_now_ns() < end) {
    ++r.sent;
    pose.frame_seq(r.sent);
    pose.publish_stamp_ns(mono_now_ns());
    pose_w->write(pose);
    op.seq(r.sent);
    op.stamp_ns(mono_now_ns());
    op_w->write(op);
    loop.wait();
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100) + std::chrono::nanoseconds(
                                  master_options.netem ? master_options.netem->delay_ns * 2 : 0));
  stop = true;
  reader.join();
  return r;
}

nlohmann::json topic_json(const char* topic, const Histogram& h, std::uint64_t sent) {
  return {{"topic", topic}, {"sent", sent}, {"received", h.count()}, {"latency_us", stats_json(h, 1e-3)}};
}

int run(int argc, char** argv) {
  BenchConfig c;
  CliParser cli("mmt-bench-latency",
                "One-way DDS latency of poses and operator state over loopback UDP and SHM (and secured UDP with "
                "--secure), at 30 Hz and 1 kHz.");
  cli.option("seconds", "S", &c.seconds_per_case, "measuring time per transport and rate", 0.5, 600.0);
  cli.option("domain", "N", &c.domain, "DDS domain id", 0, 232);
  cli.option("qos", "FILE", &c.qos_file, "endpoint profiles (default: the repo's qos/mmt.xml)");
  cli.option("json", "FILE", &c.json_file, "write the results as JSON to FILE");
  cli.option("netem", "SPEC", &c.netem, "also emulate this link on both UDP participants, e.g. \"delay 50ms 5ms\"");
  cli.option("secure", "DIR", &c.security_dir,
             "also measure UDP with DDS Security, identities from DIR (scripts/make-security.sh DIR)");
  cli.choice("reader-wake", &c.reader_wake, {"wait", "poll", "listener"},
             "how samples are taken: wait (a WaitSet, as the nodes do), poll (take() every 50 us) or listener "
             "(on_data_available on Fast DDS's receive thread)");
  cli.option("hosts", "NS_A:ADDR_A,NS_B:ADDR_B", &c.hosts,
             "also measure UDP between two network namespaces (ip netns), each participant on its address; use "
             "with --qos qos/lan.xml (tests/hosts/latency.sh sets them up)");
  if (!cli.parse(argc, argv)) {
    std::fputs(cli.help().c_str(), stdout);
    return 0;
  }
  if (!c.netem.empty()) netem::parse_netem_spec(c.netem);  // fail before measuring anything
  if (!c.security_dir.empty()) check_security_dir(c.security_dir);
  std::vector<Case> cases_to_run{{"udp", dds::Transport::kUdpLoopback, false}, {"shm", dds::Transport::kShm, false}};
  if (!c.security_dir.empty()) cases_to_run.push_back({"udp+sec", dds::Transport::kUdpLoopback, true});
  if (!c.hosts.empty()) {
    if (split_list("--hosts", c.hosts).size() != 2 || c.hosts.find(':') == std::string::npos)
      throw ConfigError("--hosts '" + c.hosts + "': use NS_A:ADDR_A,NS_B:ADDR_B");
    cases_to_run.push_back({"hosts", dds::Transport::kProfile, false, true});
  }
  c.qos_file = dds::resolve_qos_file(c.qos_file, MMT_DEFAULT_QOS_FILE);

  nlohmann::json cases = nlohmann::json::array();
  std::printf("%-8s %7s %-9s %9s %9s %9s %9s %11s\n", "via", "rate", "topic", "p50 us", "p99 us", "max us",
              "mean us", "received");
  for (const Case& k : cases_to_run) {
    for (const double rate : {30.0, 1000.0}) {
      const CaseResult r = run_case(c, k, rate);
      for (const auto& [topic, h] : {std::pair{"poses", &r.poses_ns}, std::pair{"operator", &r.operator_ns}}) {
        std::printf("%-8s %5.0fHz %-9s %9.1f %9.1f %9.1f %9.1f %5llu/%-5llu\n", k.name, rate, topic,
                    static_cast<double>(h->quantile(0.5)) * 1e-3, static_cast<double>(h->quantile(0.99)) * 1e-3,
                    static_cast<double>(h->max()) * 1e-3, h->mean() * 1e-3,
                    static_cast<unsigned long long>(h->count()), static_cast<unsigned long long>(r.sent));
        nlohmann::json j = topic_json(topic, *h, r.sent);
        j["transport"] = k.name;
        j["secure"] = k.secure;
        j["rate_hz"] = rate;
        if (k.transport == dds::Transport::kUdpLoopback && !c.netem.empty()) j["netem"] = c.netem;
        cases.push_back(j);
      }
    }
  }
  // Security's cost: secured over plain UDP of this same run, as ratios (the machine's load cancels out).
  nlohmann::json cost = nlohmann::json::array();
  for (const auto& sec : cases) {
    if (!sec["secure"].get<bool>()) continue;
    for (const auto& plain : cases) {
      if (plain["transport"] != "udp" || plain["rate_hz"] != sec["rate_hz"] || plain["topic"] != sec["topic"]) continue;
      const auto ratio = [&](const char* q) {
        return sec["latency_us"][q].get<double>() / std::max(plain["latency_us"][q].get<double>(), 1e-3);
      };
      std::printf("security cost %5.0fHz %-9s p50 x%.2f  p99 x%.2f\n", sec["rate_hz"].get<double>(),
                  sec["topic"].get<std::string>().c_str(), ratio("p50"), ratio("p99"));
      cost.push_back({{"rate_hz", sec["rate_hz"]}, {"topic", sec["topic"]}, {"p50_ratio", ratio("p50")},
                      {"p99_ratio", ratio("p99")}});
    }
  }
  if (!c.json_file.empty())
    write_json_file(c.json_file, {{"bench", "latency"},
                                  {"seconds_per_case", c.seconds_per_case},
                                  {"reader_wake", c.reader_wake},
                                  {"targets_us", {{"p50", 60}, {"p99", 300}}},
                                  {"cases", cases},
                                  {"security_cost", cost}});
  return 0;
}

}  // namespace
}  // namespace mmt::bench

int main(int argc, char** argv) { return mmt::run_main("bench-latency", argc, argv, mmt::bench::run); }
