// mmt-bench-latency: one-way DDS latency of mmt/poses and mmt/operator between two participants in one process
// (intraprocess delivery and data-sharing off, so samples take the transport), over loopback UDP and over SHM,
// at 30 Hz and 1 kHz, with the QoS profiles of qos/mmt.xml. Latency = reader's steady clock at take() minus the
// writer's just before write(); one process, so one clock. Prints a table and writes JSON. A figure, not a test:
// issue 6's targets (p50 <= 60 us, p99 <= 300 us without emulation) are reported, never enforced.
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <thread>

#include "common/cli.hpp"
#include "common/dds/names.hpp"
#include "common/dds/participant.hpp"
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
  std::string netem;  // optional emulation on the receiving participant (UDP cases only)
};

struct CaseResult {
  Histogram poses_ns, operator_ns;
  std::uint64_t sent = 0;  // per topic
};

// Writes both topics at `rate_hz` from one participant and takes them on another until `seconds` have passed.
CaseResult run_case(const BenchConfig& c, dds::Transport transport, double rate_hz) {
  dds::ParticipantOptions send_options;
  send_options.transport = transport;
  dds::ParticipantOptions recv_options = send_options;
  if (!c.netem.empty() && transport == dds::Transport::kUdpLoopback) recv_options.netem = netem::parse_netem_spec(c.netem);
  dds::Participant sender(c.qos_file, c.domain, send_options);
  dds::Participant receiver(c.qos_file, c.domain, recv_options);
  auto pose_w = sender.make_writer<mmt::msg::ObjectPose>(dds::topic::kPoses, dds::profile::kPosesWriter);
  auto op_w = sender.make_writer<mmt::msg::OperatorState>(dds::topic::kOperator, dds::profile::kOperatorWriter);
  auto pose_r = receiver.make_reader<mmt::msg::ObjectPose>(dds::topic::kPoses, dds::profile::kPosesReader);
  auto op_r = receiver.make_reader<mmt::msg::OperatorState>(dds::topic::kOperator, dds::profile::kOperatorReader);
  const Nanos give_up = mono_now_ns() + from_seconds(10);
  while ((pose_w->matched() == 0 || op_w->matched() == 0 || pose_r->matched() == 0 || op_r->matched() == 0) &&
         mono_now_ns() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // let discovery traffic settle

  CaseResult r;
  std::atomic<bool> stop{false};
  std::thread reader([&] {
    dds::ReadySet ready;
    ready.attach(*pose_r);
    ready.attach(*op_r);
    mmt::msg::ObjectPose p;
    mmt::msg::OperatorState o;
    while (!stop.load()) {
      ready.wait(0.05);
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
                                  recv_options.netem ? recv_options.netem->delay_ns * 2 : 0));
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
                "One-way DDS latency of poses and operator state over loopback UDP and SHM, at 30 Hz and 1 kHz.");
  cli.option("seconds", "S", &c.seconds_per_case, "measuring time per transport and rate", 0.5, 600.0);
  cli.option("domain", "N", &c.domain, "DDS domain id", 0, 232);
  cli.option("qos", "FILE", &c.qos_file, "endpoint profiles (default: the repo's qos/mmt.xml)");
  cli.option("json", "FILE", &c.json_file, "write the results as JSON to FILE");
  cli.option("netem", "SPEC", &c.netem, "also emulate this link on the UDP receiver, e.g. \"delay 50ms 5ms\"");
  if (!cli.parse(argc, argv)) {
    std::fputs(cli.help().c_str(), stdout);
    return 0;
  }
  if (!c.netem.empty()) netem::parse_netem_spec(c.netem);  // fail before measuring anything
  c.qos_file = dds::resolve_qos_file(c.qos_file, MMT_DEFAULT_QOS_FILE);

  nlohmann::json cases = nlohmann::json::array();
  std::printf("%-5s %7s %-9s %9s %9s %9s %9s %11s\n", "via", "rate", "topic", "p50 us", "p99 us", "max us",
              "mean us", "received");
  for (const auto& [name, transport] : {std::pair{"udp", dds::Transport::kUdpLoopback},
                                        std::pair{"shm", dds::Transport::kShm}}) {
    for (const double rate : {30.0, 1000.0}) {
      const CaseResult r = run_case(c, transport, rate);
      for (const auto& [topic, h] : {std::pair{"poses", &r.poses_ns}, std::pair{"operator", &r.operator_ns}}) {
        std::printf("%-5s %5.0fHz %-9s %9.1f %9.1f %9.1f %9.1f %5llu/%-5llu\n", name, rate, topic,
                    static_cast<double>(h->quantile(0.5)) * 1e-3, static_cast<double>(h->quantile(0.99)) * 1e-3,
                    static_cast<double>(h->max()) * 1e-3, h->mean() * 1e-3,
                    static_cast<unsigned long long>(h->count()), static_cast<unsigned long long>(r.sent));
        nlohmann::json j = topic_json(topic, *h, r.sent);
        j["transport"] = name;
        j["rate_hz"] = rate;
        if (transport == dds::Transport::kUdpLoopback && !c.netem.empty()) j["netem"] = c.netem;
        cases.push_back(j);
      }
    }
  }
  if (!c.json_file.empty())
    write_json_file(c.json_file, {{"bench", "latency"},
                                  {"seconds_per_case", c.seconds_per_case},
                                  {"targets_us", {{"p50", 60}, {"p99", 300}}},
                                  {"cases", cases}});
  return 0;
}

}  // namespace
}  // namespace mmt::bench

int main(int argc, char** argv) { return mmt::run_main("bench-latency", argc, argv, mmt::bench::run); }
