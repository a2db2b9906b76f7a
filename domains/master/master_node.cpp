#include "domains/master/master_node.hpp"

#include <Eigen/Geometry>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <thread>

#include "common/csv_log.hpp"
#include "common/dds/convert.hpp"
#include "common/dds/names.hpp"
#include "common/dds/participant.hpp"
#include "common/error.hpp"
#include "common/log.hpp"
#include "common/rate_loop.hpp"
#include "common/signals.hpp"
#include "common/summary.hpp"
#include "common/thread.hpp"
#include "domains/master/view.hpp"
#include "domains/master/pose_gate.hpp"

namespace mmt::master {
namespace {

bool finite(const mmt::msg::Vec3& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

// A pose from the network is used only when every number is finite and the quaternion is unit (±1 %).
bool valid(const mmt::msg::ObjectPose& s) {
  const auto& q = s.pose().orientation();
  const double n2 = q.w() * q.w() + q.x() * q.x() + q.y() * q.y() + q.z() * q.z();
  return finite(s.pose().position()) && finite(s.linear_velocity()) && finite(s.angular_velocity()) &&
         std::isfinite(n2) && std::abs(n2 - 1.0) < 0.02;
}

struct NetworkCounters {
  std::atomic<std::uint64_t> poses_received{0};
  std::atomic<std::uint64_t> poses_rejected{0};
  std::atomic<std::uint64_t> poses_unknown_object{0};
  std::atomic<std::uint64_t> poses_duplicate{0};     // frame_seq repeated (PoseGate)
  std::atomic<std::uint64_t> poses_out_of_order{0};  // capture stamp not newer than the last accepted
  std::atomic<std::uint64_t> poses_bad_stamp{0};     // capture stamp absurd: <= 0, in the future, too old
  std::atomic<std::uint64_t> pose_stream_restarts{0};  // frame_seq went back with a newer stamp: a new publisher
  std::atomic<std::uint64_t> truth_received{0};
  std::atomic<std::uint64_t> objects_rejected{0};
  std::atomic<bool> scene_received{false};
};

// All DDS input on one thread we own: discovery builds bodies, poses and truth go to the mailbox.
class NetworkThread {
 public:
  NetworkThread(dds::Participant& participant, const MasterConfig& config, ModelMailbox& mailbox,
                NetworkCounters& counters)
      : config_(config), mailbox_(mailbox), counters_(counters),
        scene_(participant.make_reader<mmt::msg::SceneInfo>(dds::topic::kScene, dds::profile::kSceneReader)),
        objects_(participant.make_reader<mmt::msg::ObjectDescriptor>(dds::topic::kObjects,
                                                                     dds::profile::kObjectsReader)),
        poses_(participant.make_reader<mmt::msg::ObjectPose>(dds::topic::kPoses, dds::profile::kPosesReader)),
        truth_(participant.make_reader<mmt::msg::ObjectPose>(dds::topic::kGroundTruth, dds::profile::kPosesReader)) {
    ready_.attach(*scene_);
    ready_.attach(*objects_);
    ready_.attach(*poses_);
    ready_.attach(*truth_);
  }

  //! Deadline misses and liveliness losses of the pose stream (QoS in the poses profiles).
  dds::EndpointHealth pose_health() const { return poses_->health(); }

  void run(const std::atomic<bool>& stop) {
    set_thread_name("mmt-network");
    while (!stop.load()) {
      ready_.wait(0.02);
      drain();
    }
  }

 private:
  void drain() {
    mmt::msg::SceneInfo scene;
    while (scene_->take(scene)) {
      if (!counters_.scene_received.exchange(true))
        log::info("scene from %s (run %s)", scene.source().c_str(), scene.run_id().c_str());
    }
    mmt::msg::ObjectDescriptor d;
    while (objects_->take(d)) on_object(d);
    mmt::msg::ObjectPose p;
    while (poses_->take(p)) on_pose(p, false);
    while (truth_->take(p)) on_pose(p, true);
  }

  void on_object(const mmt::msg::ObjectDescriptor& d) {
    if (mailbox_.slot_of(d.object_id())) return;  // a repeat (e.g. after a reconnect): already modelled
    const Eigen::Vector3d size = dds::from_wire(d.box_size());
    const bool ok = d.shape() == mmt::msg::SHAPE_BOX && finite(d.box_size()) && (size.array() > 0.0).all() &&
                    (size.array() < 10.0).all() && std::isfinite(d.mass()) && d.mass() > 0.0 &&
                    finite(d.initial_pose().position());
    if (!ok) {
      ++counters_.objects_rejected;
      log::warn("object %u '%s' rejected: only finite, positive boxes are modelled", d.object_id(), d.name().c_str());
      return;
    }
    auto body = PhysicsWorld::prepare_box(d.object_id(), size, d.mass(), d.friction(), d.restitution(),
                                          dds::from_wire(d.initial_pose()));
    if (!mailbox_.add_object(d.object_id(), std::move(body), {size.x(), size.y(), size.z()})) {
      ++counters_.objects_rejected;
      log::warn("object %u rejected: the model holds at most %d objects", d.object_id(), ModelMailbox::kMaxObjects);
      return;
    }
    log::info("discovered object %u '%s' (%.3f x %.3f x %.3f m, %.2f kg)", d.object_id(), d.name().c_str(),
              size.x(), size.y(), size.z(), d.mass());
  }

  void on_pose(const mmt::msg::ObjectPose& s, bool truth) {
    if (!truth) ++counters_.poses_received;
    else ++counters_.truth_received;
    if (!valid(s)) {
      ++counters_.poses_rejected;
      return;
    }
    const auto slot = mailbox_.slot_of(s.object_id());
    if (!slot) {
      ++counters_.poses_unknown_object;
      return;
    }
    PoseGate& gate = truth ? truth_gate_ : pose_gate_;
    switch (gate.check(s.object_id(), s.frame_seq(), s.capture_stamp_ns(), wall_now_ns())) {
      case PoseGate::Verdict::kAccept: break;
      case PoseGate::Verdict::kRestart: ++counters_.pose_stream_restarts; break;
      case PoseGate::Verdict::kDuplicate: ++counters_.poses_duplicate; return;
      case PoseGate::Verdict::kOutOfOrder: ++counters_.poses_out_of_order; return;
      case PoseGate::Verdict::kBadStamp: ++counters_.poses_bad_stamp; return;
    }
    const auto sample = PoseSample::from(dds::from_wire(s.pose()), dds::from_wire(s.linear_velocity()),
                                         dds::from_wire(s.angular_velocity()), s.capture_stamp_ns(), s.frame_seq());
    (truth ? mailbox_.truth(*slot) : mailbox_.target(*slot)).store(sample);
  }

  const MasterConfig& config_;
  ModelMailbox& mailbox_;
  NetworkCounters& counters_;
  std::unique_ptr<dds::Reader<mmt::msg::SceneInfo>> scene_;
  std::unique_ptr<dds::Reader<mmt::msg::ObjectDescriptor>> objects_;
  std::unique_ptr<dds::Reader<mmt::msg::ObjectPose>> poses_;
  std::unique_ptr<dds::Reader<mmt::msg::ObjectPose>> truth_;
  dds::ReadySet ready_;
  PoseGate pose_gate_, truth_gate_;  // network thread only
};

// Model error is measured against ground truth no older than this (a few frames at 30 Hz) plus the emulated
// one-way delay (--netem), and only while the truth keeps arriving (a new sample within kMaxTruthGapS), so the
// truth is never carried forward far past a stall or the end of its stream.
constexpr double kMaxTruthAgeS = 0.2;
constexpr double kMaxTruthGapS = 0.1;

std::unique_ptr<HapticDevice> make_device(const MasterConfig& c) {
  if (c.device == "sim") return std::make_unique<SimOperatorDevice>(c.sim, DeviceSpec{});
  if (c.device == "hid") return std::make_unique<SpaceMouseDevice>(c.hid);
  if (c.device == "falcon") return std::make_unique<FalconDevice>(c.falcon);
  throw ConfigError("unknown device '" + c.device + "'; use sim, hid or falcon");
}

// "X,Y,Z" → three finite numbers.
Eigen::Vector3d parse_triple(std::string_view option, std::string_view text) {
  Eigen::Vector3d v;
  std::string rest(text);
  for (int i = 0; i < 3; ++i) {
    const std::size_t comma = rest.find(',');
    if ((i < 2) != (comma != std::string::npos))
      throw ConfigError("--" + std::string(option) + ": '" + std::string(text) + "' is not X,Y,Z");
    const std::string item = rest.substr(0, comma);
    char* end = nullptr;
    v[i] = std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size() || !std::isfinite(v[i]))
      throw ConfigError("--" + std::string(option) + ": '" + item + "' is not a number");
    rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
  }
  return v;
}

}  // namespace

std::optional<MasterConfig> parse_master_args(int argc, const char* const* argv) {
  MasterConfig c;
  int seed = 1;
  CliParser cli("mmt-master",
                "Master domain of mmt: DDS -> Bullet local model -> god-object haptic proxy at 1 kHz -> device.");
  add_common_options(cli, c.common);
  cli.choice("device", &c.device, {"sim", "hid", "falcon"},
             "haptic device: sim (seeded scripted operator, default), hid (3Dconnexion SpaceMouse, no force), "
             "falcon (Novint Falcon over USB)");
  cli.option("falcon-firmware", "FILE", &c.falcon.firmware_file, "Novint Falcon firmware image (--device falcon)");
  std::string hid_mode = "position";
  cli.choice("hid-mode", &hid_mode, {"position", "rate"}, "SpaceMouse control: position (default) or rate");
  cli.option("rate", "HZ", &c.rate_hz, "haptic loop rate", 100.0, 10000.0);
  cli.option("stiffness", "N/M", &c.proxy.stiffness_n_per_m, "proxy spring k of F = k(x_proxy - x_device)", 1.0,
             10000.0);
  cli.option("max-force", "N", &c.proxy.max_force_n, "force saturation", 0.1, 100.0);
  cli.option("proxy-radius", "M", &c.proxy.radius_m, "sphere proxy radius", 0.0005, 0.05);
  cli.option("damping", "NS/M", &c.proxy.damping_n_s_per_m, "proxy damping along the contact normal", 0.0, 100.0);
  cli.option("static-friction", "MU", &c.proxy.static_friction, "static friction of the proxy (>= dynamic)", 0.0, 5.0);
  cli.option("dynamic-friction", "MU", &c.proxy.dynamic_friction, "dynamic friction of the proxy", 0.0, 5.0);
  cli.option("workspace-scale", "S", &c.mapping.scale, "environment metres per device metre", 0.1, 100.0);
  cli.custom("workspace-offset", "X,Y,Z", [&c](std::string_view v) { c.mapping.offset_m = parse_triple("workspace-offset", v); },
             "environment position of the device origin, m (default 0,0,0.075)");
  cli.custom("workspace-rotation", "RX,RY,RZ",
             [&c](std::string_view v) {
               const Eigen::Vector3d deg = parse_triple("workspace-rotation", v) * (M_PI / 180.0);
               c.mapping.rotation = Eigen::AngleAxisd(deg.z(), Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(deg.y(), Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(deg.x(), Eigen::Vector3d::UnitX());
             },
             "device axes in the environment: roll, pitch, yaw in degrees (default 0,0,0)");
  cli.option("correction-time-constant", "S", &c.physics.correction_time_constant_s,
             "time constant of the blend toward a tracked pose", 0.001, 10.0);
  cli.option("correction-force-rate", "N/S", &c.correction_force_rate_n_per_s,
             "in contact, corrections change the force at most this fast", 0.1, 10000.0);
  cli.option("max-extrapolation", "S", &c.physics.max_extrapolation_s,
             "dead-reckon a tracked pose with its velocity at most this long", 0.0, 10.0);
  cli.option("stale-after", "S", &c.physics.stale_after_s, "a body without poses for this long is stale", 0.01, 60.0);
  bool push = false;
  cli.flag("push", &push, "let the operator push bodies in the local model (off: the remote side has no manipulator)");
  cli.option("rt-priority", "P", &c.rt_priority, "SCHED_FIFO priority of the haptic thread (0 = off)", 0, 99);
  cli.option("seed", "N", &seed, "seed of the simulated operator", 0, 2147483647);
  int fault_after = 0;
  cli.option("sim-fault-after", "TICKS", &fault_after,
             "fault drill: the sim device fails from this tick on (0 = never)", 0, 2147483647);
  view::add_view_options(cli, c.view);
  if (!cli.parse(argc, argv)) {
    std::fputs(cli.help().c_str(), stdout);
    return std::nullopt;
  }
  c.sim.seed = static_cast<std::uint64_t>(seed);
  c.sim.fault_at_tick = static_cast<std::uint64_t>(fault_after);
  c.physics.step_s = 1.0 / c.rate_hz;
  // Off by default: nothing on the controlled side mirrors the operator's push yet, so a pushed local box would
  // only drift from the tracked one until the corrections pull it back.
  c.physics.pushable = push;
  c.physics.contact_correction_speed_m_s = c.correction_force_rate_n_per_s / c.proxy.stiffness_n_per_m;
  c.sim.tick_s = 1.0 / c.rate_hz;
  c.hid.tick_s = 1.0 / c.rate_hz;
  c.hid.rate_control = hid_mode == "rate";
  c.falcon.tick_s = 1.0 / c.rate_hz;
  if (c.proxy.static_friction < c.proxy.dynamic_friction)
    throw ConfigError("--static-friction must be >= --dynamic-friction (stick/slip hysteresis)");
  view::validate(c.view, c.common.duration_s > 0);
  c.common.qos_file = dds::resolve_qos_file(c.common.qos_file, MMT_DEFAULT_QOS_FILE);
  return c;
}

nlohmann::json run_master(const MasterConfig& c) {
  auto device = make_device(c);
  validate(c.mapping, c.proxy, device->spec());
  dds::Participant participant(c.common.qos_file, c.common.domain, {.netem = c.common.netem});
  auto operator_writer =
      participant.make_writer<mmt::msg::OperatorState>(dds::topic::kOperator, dds::profile::kOperatorWriter);
  auto status_writer = participant.make_writer<mmt::msg::NodeStatus>(dds::topic::kStatus, dds::profile::kStatusWriter);

  ModelMailbox mailbox;
  NetworkCounters counters;
  NetworkThread network(participant, c, mailbox, counters);
  PhysicsWorld world(c.physics);
  GodObjectProxy proxy(c.proxy);
  HapticLoop loop(world, proxy, *device, mailbox, c.mapping);

  std::unique_ptr<MasterView> view;
  if (c.view.enabled()) view = std::make_unique<MasterView>(c.view, c.proxy.radius_m);

  std::atomic<bool> stop{false};
  const Nanos start = mono_now_ns();
  std::thread net_thread([&] { network.run(stop); });
  std::thread haptic_thread([&] { loop.run(c.rate_hz, c.rt_priority, stop); });

  // Telemetry on this thread: operator state out, model error vs ground truth, status, and the stop condition.
  Histogram model_error_um, pose_age_us;
  std::uint64_t model_error_stale = 0;
  std::array<std::uint64_t, ModelMailbox::kMaxObjects> truth_seq{};  // per slot: latest truth seen, and when
  std::array<Nanos, ModelMailbox::kMaxObjects> truth_seen_ns{};
  const double max_truth_age_s =
      kMaxTruthAgeS + (c.common.netem ? to_seconds(c.common.netem->delay_ns + 3 * c.common.netem->jitter_ns) : 0.0);
  std::uint64_t operator_published = 0, status_seq = 0;
  {
    set_thread_name("mmt-telemetry");
    MonotonicClock clock;
    RateLoop tel(clock, from_seconds(1.0 / c.telemetry_rate_hz));
    tel.start();
    const Nanos end = c.common.duration_s > 0 ? start + from_seconds(c.common.duration_s) : 0;
    Nanos next_status = start;
    std::optional<TelemetrySample> latest;
    std::optional<TelemetrySample> view_haptic;  // the newest tick, kept for the view across quiet periods
    CsvLog haptic_log(c.common.log_dir, "haptic",
                      "tick,stamp_ns,gap_us,device_x,device_y,device_z,proxy_x,proxy_y,proxy_z,force_x,force_y,"
                      "force_z,contact_id");
    CsvLog model_log(c.common.log_dir, "model",
                     "stamp_ns,object_id,model_x,model_y,model_z,truth_x,truth_y,truth_z,error_mm,pose_age_ms");
    // mmt/status: every second, and once more at the end when the device failed (so FAULT is seen).
    const auto publish_status = [&] {
      mmt::msg::NodeStatus s;
      s.node("master");
      s.seq(status_seq++);
      s.stamp_ns(wall_now_ns());
      s.uptime_s(to_seconds(mono_now_ns() - start));
      const int stale = loop.stale_objects();
      s.health(loop.device_failed() ? mmt::msg::HEALTH_FAULT
               : stale > 0                     ? mmt::msg::HEALTH_DEGRADED
                                               : mmt::msg::HEALTH_OK);
      s.samples_in(counters.poses_received.load());
      s.samples_out(operator_published);
      s.samples_rejected(counters.poses_rejected.load() + counters.poses_duplicate.load() +
                         counters.poses_out_of_order.load() + counters.poses_bad_stamp.load());
      const dds::EndpointHealth ph = network.pose_health();
      s.deadline_misses(ph.deadline_missed);
      std::string note;
      if (ph.liveliness_lost > 0) note = "pose stream lost liveliness " + std::to_string(ph.liveliness_lost) + " times";
      if (stale > 0) note += (note.empty() ? "" : "; ") + std::to_string(stale) + " objects stale (no poses)";
      if (!note.empty()) s.message(note);
      status_writer->write(s);
    };
    while (!stop_requested() && !loop.device_failed() && (end == 0 || mono_now_ns() < end)) {
      while (auto t = loop.telemetry().pop()) {
        if (haptic_log.enabled())
          haptic_log.row("%llu,%lld,%.1f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.4f,%.4f,%.4f,%d",
                         static_cast<unsigned long long>(t->tick), static_cast<long long>(t->stamp_ns),
                         to_micros(t->gap_ns), t->device[0], t->device[1], t->device[2], t->proxy[0], t->proxy[1],
                         t->proxy[2], t->force[0], t->force[1], t->force[2], t->contact_id);
        latest = t;
      }
      if (view) {
        if (latest) view_haptic = latest;
        view->offer(mailbox, view_haptic);
      }
      if (latest) {
        mmt::msg::OperatorState s;
        s.seq(latest->tick);
        s.stamp_ns(latest->stamp_ns);
        s.device_position(dds::to_wire(Eigen::Vector3d(latest->device.data())));
        s.proxy_position(dds::to_wire(Eigen::Vector3d(latest->proxy.data())));
        s.force(dds::to_wire(Eigen::Vector3d(latest->force.data())));
        s.contact_object_id(latest->contact_id);
        s.buttons(latest->buttons);
        if (operator_writer->write(s)) ++operator_published;
        latest.reset();
      }
      const Nanos now = wall_now_ns();
      for (int slot = 0; slot < mailbox.object_count(); ++slot) {
        const auto truth = mailbox.truth(slot).load();
        const auto model = mailbox.model(slot).load();
        const auto target = mailbox.target(slot).load();
        const double age_ms = target ? to_millis(now - target->capture_ns) : -1.0;
        if (target) pose_age_us.record((now - target->capture_ns) / 1000);
        if (!truth || !model) continue;
        // The truth was captured a while ago: carry it to now with its own velocity, and only judge the model
        // while the truth stream is live (once it stops nobody knows where the real object is).
        const auto i = static_cast<std::size_t>(slot);
        if (truth->seq != truth_seq[i]) {
          truth_seq[i] = truth->seq;
          truth_seen_ns[i] = now;
        }
        const double truth_age_s = to_seconds(now - truth->capture_ns);
        if (to_seconds(now - truth_seen_ns[i]) > kMaxTruthGapS || truth_age_s > max_truth_age_s) {
          ++model_error_stale;
          continue;
        }
        Pose truth_now = truth->pose();
        truth_now.position += truth->velocity() * truth_age_s;
        const double err = translation_distance(truth_now, model->pose());
        model_error_um.record(static_cast<std::int64_t>(err * 1e6));
        model_log.row("%lld,%u,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.3f,%.2f", static_cast<long long>(now),
                      mailbox.object_id(slot), model->position[0], model->position[1], model->position[2],
                      truth_now.position.x(), truth_now.position.y(), truth_now.position.z(), err * 1e3, age_ms);
      }
      if (mono_now_ns() >= next_status) {
        next_status += kNanosPerSecond;
        publish_status();
      }
      tel.wait();
    }
    if (loop.device_failed()) publish_status();
  }
  stop = true;
  haptic_thread.join();
  net_thread.join();
  const std::optional<view::ViewStats> view_stats = view ? std::optional(view->stop()) : std::nullopt;

  const HapticStats& hs = loop.stats();
  const RateLoopStats& ls = loop.loop_stats();
  nlohmann::json j;
  j["node"] = "master";
  j["device"] = c.device;
  j["duration_s"] = to_seconds(mono_now_ns() - start);
  j["scene_received"] = counters.scene_received.load();
  j["objects"] = mailbox.object_count();
  j["objects_rejected"] = counters.objects_rejected.load();
  j["poses_received"] = counters.poses_received.load();
  j["poses_rejected"] = counters.poses_rejected.load();
  j["poses_unknown_object"] = counters.poses_unknown_object.load();
  j["poses_duplicate"] = counters.poses_duplicate.load();
  j["poses_out_of_order"] = counters.poses_out_of_order.load();
  j["poses_bad_stamp"] = counters.poses_bad_stamp.load();
  j["pose_stream_restarts"] = counters.pose_stream_restarts.load();
  j["ground_truth_received"] = counters.truth_received.load();
  j["corrections_applied"] = hs.corrections_applied;
  nlohmann::json period = stats_json(ls.wake_late_ns, 1e-3);
  j["haptic"] = {{"ticks", hs.ticks},
                 {"rate_hz", ls.rate_hz()},
                 {"target_rate_hz", c.rate_hz},
                 {"period_us", stats_json(hs.period_ns, 1e-3)},
                 {"gaps_over_ms",  // ticks that came this long after the previous one (loop stalls)
                  {{"2", hs.period_ns.count_above(2'000'000)},
                   {"5", hs.period_ns.count_above(5'000'000)},
                   {"20", hs.period_ns.count_above(20'000'000)}}},
                 {"period_error_us", period},
                 {"compute_us", stats_json(ls.compute_ns, 1e-3)},
                 {"overruns", ls.overruns},
                 {"skipped", ls.skipped},
                 {"realtime", loop.realtime_status().empty()},
                 {"realtime_note", loop.realtime_status().empty() ? "SCHED_FIFO" : loop.realtime_status()},
                 {"memory_locked", loop.memory_locked()},
                 {"dropped_substeps", world.dropped_substeps()},
                 {"device_faults", hs.device_faults},
                 {"telemetry_dropped", hs.telemetry_dropped}};
  if (model_error_um.count() > 0) j["model_error_mm"] = stats_json(model_error_um, 1e-3);
  j["model_error_skipped_stale_truth"] = model_error_stale;
  if (pose_age_us.count() > 0) j["pose_age_ms"] = stats_json(pose_age_us, 1e-3);
  j["max_force_n"] = hs.max_force_n;
  j["max_force_step_n"] = hs.max_force_step_n;
  j["contact_ticks"] = hs.contact_ticks;
  j["slip_ticks"] = hs.slip_ticks;
  nlohmann::json stale_ids = nlohmann::json::array();
  for (int slot = 0; slot < mailbox.object_count(); ++slot) {
    if (loop.slot_stale(slot)) stale_ids.push_back(mailbox.object_id(slot));
  }
  j["stale"] = !stale_ids.empty();
  j["stale_objects"] = stale_ids;
  j["stale_events"] = hs.stale_events;
  j["correction"] = {{"time_constant_s", c.physics.correction_time_constant_s},
                     {"contact_force_rate_n_per_s", c.correction_force_rate_n_per_s},
                     {"max_extrapolation_s", c.physics.max_extrapolation_s},
                     {"stale_after_s", c.physics.stale_after_s},
                     {"pushable", c.physics.pushable}};
  j["operator_published"] = operator_published;
  const dds::EndpointHealth ph = network.pose_health();
  j["poses_deadline_missed"] = ph.deadline_missed;
  j["poses_liveliness_lost"] = ph.liveliness_lost;
  if (c.common.netem) j["netem"] = netem::netem_json(*c.common.netem, *participant.netem_stats());
  j["dds"] = {{"domain", participant.domain_id()},
              {"qos_file", participant.qos_file()},
              {"reannouncements", participant.reannouncements()}};
  if (view_stats) j["view"] = view::view_json(*view_stats);
  if (hs.device_faults > 0) {
    j["error"] = "the haptic device reported a fault; the force was zeroed and the loop stopped";
  }
  return j;
}

}  // namespace mmt::master
