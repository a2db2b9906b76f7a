#include "domains/master/node/master_node.hpp"

#include <atomic>
#include <thread>

#include "common/error.hpp"
#include "common/rate_loop.hpp"
#include "common/log.hpp"
#include "common/signals.hpp"
#include "common/thread.hpp"
#include "domains/master/node/master_summary.hpp"
#include "domains/master/node/network_thread.hpp"
#include "domains/master/node/telemetry.hpp"
#include "domains/master/node/view.hpp"

namespace mmt::master {
namespace {

std::unique_ptr<HapticDevice> make_device(const MasterConfig& c) {
  if (c.device == "sim") return std::make_unique<SimOperatorDevice>(c.sim, DeviceSpec{});
  if (c.device == "hid") return std::make_unique<SpaceMouseDevice>(c.hid);
  if (c.device == "falcon") return std::make_unique<FalconDevice>(c.falcon);
  throw ConfigError("unknown device '" + c.device + "'; use sim, hid or falcon");
}

// --sim-target: an index is the object id (ids follow the --object list from 1); a name is looked for in mmt/objects.
void aim_sim_target(const std::string& target, HapticLoop& loop, NetworkInput& input) {
  if (target.empty()) return;
  if (target.find_first_not_of("0123456789") == std::string::npos && target.size() < 4) {
    loop.aim_at(static_cast<std::uint32_t>(std::stoul(target)) + 1);
    return;
  }
  input.aim_at_name(target, [&loop](std::uint32_t id) { loop.aim_at(id); });
}

// The first fault of any thread, in words (empty when none).
std::string first_fault(const HapticLoop& loop, const NetworkThread& network, const std::string& telemetry) {
  if (loop.failed()) return loop.fault_reason();
  if (network.failed()) return network.fault_reason();
  return telemetry;
}

}  // namespace

nlohmann::json run_master(const MasterConfig& c) {
  auto device = make_device(c);
  validate(c.mapping, c.proxy, device->spec());
  dds::Participant participant(c.common.qos_file, c.common.domain,
                               {.netem = c.common.netem,
                                .interface_address = c.common.interface_address,
                                .discovery_server = c.common.discovery_server});

  ModelMailbox mailbox;
  std::unique_ptr<TruthBoard> truth = c.evaluate ? std::make_unique<TruthBoard>() : nullptr;
  NetworkCounters counters;
  NetworkThread network(participant, mailbox, truth.get(), counters);
  PhysicsWorld world(c.physics);
  GodObjectProxy proxy(c.proxy);
  HapticLoop loop(world, proxy, *device, mailbox, c.mapping);
  std::unique_ptr<MasterView> view;
  if (c.view.enabled()) view = std::make_unique<MasterView>(c.view, c.proxy.radius_m);
  Telemetry tel(c, participant, loop, mailbox, truth.get(), counters, network, view.get());
  if (c.push == PushMode::kOff) loop.request_pushable(false);
  aim_sim_target(c.sim_target, loop, network.input());

  std::atomic<bool> stop{false};
  const Nanos start = mono_now_ns();
  std::thread net_thread([&] { network.run(stop); });
  std::thread haptic_thread([&] { loop.run(c.rate_hz, c.rt_priority, stop); });
  // Scripts and tests start the other node on this line (an event, not a guessed sleep).
  log::info("running on domain %d: haptic loop at %.0f Hz", c.common.domain, c.rate_hz);

  // Telemetry on this thread, until the duration, a signal, or a fault of any thread. An exception here must not
  // leave the haptic thread running (or std::thread would terminate): it is caught, and the threads stopped.
  std::string telemetry_fault;
  try {
    set_thread_name("mmt-telemetry");
    MonotonicClock clock;
    RateLoop period(clock, from_seconds(1.0 / c.telemetry_rate_hz));
    period.start();
    const Nanos end = c.common.duration_s > 0 ? start + from_seconds(c.common.duration_s) : 0;
    Nanos next_status = start;
    while (!stop_requested() && !loop.failed() && !network.failed() && (end == 0 || mono_now_ns() < end)) {
      tel.step();
      if (mono_now_ns() >= next_status) {
        next_status += kNanosPerSecond;
        tel.publish_status(start, "");
      }
      period.wait();
    }
  } catch (const std::exception& e) {
    telemetry_fault = std::string("telemetry thread: ") + e.what();
  }
  stop = true;
  haptic_thread.join();
  net_thread.join();
  const std::string fault = first_fault(loop, network, telemetry_fault);
  if (!fault.empty()) tel.publish_status(start, fault);
  const std::optional<view::ViewStats> view_stats = view ? std::optional(view->stop()) : std::nullopt;

  tel.finish();
  nlohmann::json j =
      summary_json(c, loop, world, mailbox, counters, network, tel, participant, to_seconds(mono_now_ns() - start));
  if (view_stats) j["view"] = view::view_json(*view_stats);
  if (!fault.empty()) j["error"] = fault;
  return j;
}

}  // namespace mmt::master
