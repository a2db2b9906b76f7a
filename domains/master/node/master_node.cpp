#include "domains/master/node/master_node.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <thread>
#include <vector>

#include "common/csv_log.hpp"
#include "common/dds/convert.hpp"
#include "common/dds/names.hpp"
#include "common/dds/participant.hpp"
#include "common/dds/qos_check.hpp"
#include "common/error.hpp"
#include "common/log.hpp"
#include "common/rate_loop.hpp"
#include "common/signals.hpp"
#include "common/summary.hpp"
#include "common/thread.hpp"
#include "domains/master/node/command_channel.hpp"
#include "domains/master/node/view.hpp"
#include "domains/master/node/network_input.hpp"
#include "domains/master/node/transparency.hpp"

namespace mmt::master {
namespace {

// All DDS input on one thread we own, each sample handed to NetworkInput (validation, gates, the mailbox).
class NetworkThread {
 public:
  NetworkThread(dds::Participant& participant, ModelMailbox& mailbox, TruthBoard* truth, NetworkCounters& counters)
      : input_(mailbox, truth, counters),
        scene_(participant.make_reader<mmt::msg::SceneInfo>(dds::topic::kScene, dds::profile::kSceneReader)),
        objects_(participant.make_reader<mmt::msg::ObjectDescriptor>(dds::topic::kObjects,
                                                                     dds::profile::kObjectsReader)),
        poses_(participant.make_reader<mmt::msg::ObjectPose>(dds::topic::kPoses, dds::profile::kPosesReader)),
        slave_(participant.make_reader<mmt::msg::SlaveState>(dds::topic::kSlave, dds::profile::kSlaveReader)) {
    if (truth)
      truth_ = participant.make_reader<mmt::msg::ObjectPose>(dds::topic::kGroundTruth, dds::profile::kPosesReader);
    ready_.attach(*scene_);
    ready_.attach(*objects_);
    ready_.attach(*poses_);
    ready_.attach(*slave_);
    if (truth_) ready_.attach(*truth_);
  }

  //! A slave executes the operator's commands: its mmt/slave writer is matched (any thread).
  bool slave_present() const { return slave_->matched() > 0; }
  NetworkInput& input() { return input_; }

  //! Deadline misses and liveliness losses of the pose stream (QoS in the poses profiles).
  dds::EndpointHealth pose_health() const { return poses_->health(); }
  //! The thread stopped on an exception (any thread); why, after failed().
  bool failed() const { return failed_.load(std::memory_order_acquire); }
  const std::string& fault_reason() const { return fault_reason_; }

  void run(const std::atomic<bool>& stop) {
    set_thread_name("mmt-network");
    try {
      while (!stop.load()) {
        ready_.wait(0.02);
        drain();
      }
    } catch (const std::exception& e) {
      fault_reason_ = std::string("network thread: ") + e.what();
      failed_.store(true, std::memory_order_release);
    }
  }

 private:
  void drain() {
    mmt::msg::SceneInfo scene;
    while (scene_->take(scene)) input_.on_scene(scene);
    mmt::msg::ObjectDescriptor d;
    while (objects_->take(d)) input_.on_object(d);
    mmt::msg::ObjectPose p;
    while (poses_->take(p)) input_.on_pose(p, false);
    while (truth_ && truth_->take(p)) input_.on_pose(p, true);
    mmt::msg::SlaveState st;
    while (slave_->take(st)) input_.on_slave(st);
  }

  NetworkInput input_;
  std::unique_ptr<dds::Reader<mmt::msg::SceneInfo>> scene_;
  std::unique_ptr<dds::Reader<mmt::msg::ObjectDescriptor>> objects_;
  std::unique_ptr<dds::Reader<mmt::msg::ObjectPose>> poses_;
  std::unique_ptr<dds::Reader<mmt::msg::ObjectPose>> truth_;  // --evaluate only
  std::unique_ptr<dds::Reader<mmt::msg::SlaveState>> slave_;
  dds::ReadySet ready_;
  std::atomic<bool> failed_{false};
  std::string fault_reason_;  // written before failed_ (release)
};

std::unique_ptr<HapticDevice> make_device(const MasterConfig& c) {
  if (c.device == "sim") return std::make_unique<SimOperatorDevice>(c.sim, DeviceSpec{});
  if (c.device == "hid") return std::make_unique<SpaceMouseDevice>(c.hid);
  if (c.device == "falcon") return std::make_unique<FalconDevice>(c.falcon);
  throw ConfigError("unknown device '" + c.device + "'; use sim, hid or falcon");
}

// "X,Y,Z" → three finite numbers.
Eigen::Vector3d parse_triple(std::string_view option, std::string_view text) {
  const std::vector<double> v = parse_number_list("--" + std::string(option), text, 3);
  return {v[0], v[1], v[2]};
}

// The simulated operator's options, in the units the user gives them (environment metres).
struct SimArgs {
  std::string script = "press", pattern = "forward", target;
  double push_distance = 0.10, push_offset = 0.0;
  int seed = 1, fault_after = 0;
};

void add_sim_options(CliParser& cli, SimArgs& a) {
  cli.choice("sim-script", &a.script, {"press", "push"},
             "simulated operator: press (touch the box's top and slide on it) or push (push the box along +x)");
  cli.option("sim-push-distance", "M", &a.push_distance, "push script: how far to push the box, m (environment)",
             0.005, 1.0);
  cli.option("sim-push-offset", "M", &a.push_offset,
             "push script: aim this far to the left of the face's middle (environment m, e.g. 0.03): the box yaws",
             -0.2, 0.2);
  cli.choice("sim-push-pattern", &a.pattern, {"forward", "alternate"},
             "push script: forward (every push along +x, until the box is out of reach) or alternate (along +x "
             "and -x in turn, the first half as far: the box shuttles about its start; the default box needs "
             "--workspace-scale 4 for both faces to be in reach)");
  cli.option("sim-target", "NAME|INDEX", &a.target,
             "push script: the object to push, by its name in mmt/objects (e.g. can) or its place in the "
             "controlled side's --object list (0 = the first, the default)");
  cli.option("seed", "N", &a.seed, "seed of the simulated operator", 0, 2147483647);
  cli.option("sim-fault-after", "TICKS", &a.fault_after,
             "fault drill: the sim device fails from this tick on (0 = never)", 0, 2147483647);
}

// The simulated hand works in device metres: environment figures are divided by the workspace scale.
void apply_sim_args(const SimArgs& a, MasterConfig& c) {
  c.sim.seed = static_cast<std::uint64_t>(a.seed);
  c.sim.fault_at_tick = static_cast<std::uint64_t>(a.fault_after);
  c.sim.script = a.script == "push" ? SimScript::Push : SimScript::Press;
  c.sim.push_pattern = a.pattern == "alternate" ? PushPattern::Alternate : PushPattern::Forward;
  c.sim.push_distance_m = a.push_distance / c.mapping.scale;
  c.sim.push_offset_m = a.push_offset / c.mapping.scale;
  c.sim.push_speed_m_s = 0.05 / c.mapping.scale;
  c.sim.push_gap_m = 0.02 / c.mapping.scale;
  c.sim.push_height_m = 0.03 / c.mapping.scale;
  c.sim_target = a.target;
  if (!a.target.empty() && a.target.find_first_not_of("0123456789") == std::string::npos &&
      (a.target.size() > 3 || std::stoul(a.target) >= static_cast<unsigned long>(ModelMailbox::kMaxObjects)))
    throw ConfigError("--sim-target " + a.target + ": an index must be below " +
                      std::to_string(ModelMailbox::kMaxObjects) + " (its place in the --object list), or give a name");
}

// Options that would have no effect with the chosen device or script are refused (the user would believe they
// took effect); the Falcon's firmware is checked at start, not only once a Falcon is found.
void refuse_inapplicable(const CliParser& cli, const MasterConfig& c, const std::string& script) {
  cli.only_with("falcon-firmware", c.device == "falcon", "--device falcon");
  cli.only_with("hid-mode", c.device == "hid", "--device hid (the SpaceMouse)");
  for (const char* o : {"sim-script", "sim-fault-after"}) cli.only_with(o, c.device == "sim", "--device sim");
  for (const char* o : {"sim-push-pattern", "sim-push-distance", "sim-push-offset", "sim-target"})
    cli.only_with(o, c.device == "sim" && script == "push", "--sim-script push");
  if (c.device != "falcon" || c.falcon.firmware_file.empty()) return;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(c.falcon.firmware_file, ec))
    throw ConfigError("--falcon-firmware '" + c.falcon.firmware_file + "': " +
                      (std::filesystem::exists(c.falcon.firmware_file, ec) ? "not a regular file"
                                                                           : "does not exist") +
                      "; give Novint's firmware image (not shipped with mmt)");
  if (std::filesystem::file_size(c.falcon.firmware_file, ec) == 0)
    throw ConfigError("--falcon-firmware '" + c.falcon.firmware_file + "' is empty");
}

}  // namespace

std::optional<MasterConfig> parse_master_args(int argc, const char* const* argv) {
  MasterConfig c;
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
  bool push = false, no_push = false;
  cli.flag("push", &push, "let the operator push bodies in the local model from the start (default: once a slave "
                          "executes the operator's commands, i.e. an mmt/slave writer is matched)");
  cli.flag("no-push", &no_push, "never let the operator push bodies in the local model, even with a slave");
  SimArgs sim;
  add_sim_options(cli, sim);
  bool evaluate = false, no_evaluate = false;
  cli.flag("evaluate", &evaluate,
           "measure the model error against mmt/ground_truth (the default; evaluation only: the truth goes to the "
           "telemetry thread, never to the model, the proxy or the device)");
  cli.flag("no-evaluate", &no_evaluate, "do not subscribe to mmt/ground_truth at all");
  cli.option("operator-strength", "N", &c.operator_strength,
             "ownership strength of this station's commands: the slave follows the strongest live station (a standby "
             "runs weaker; an equal or weaker station joining takes nothing over)", 0, 1000);
  cli.flag("observe", &c.observe,
           "observe only: the local model, the view and the evaluation, no mmt/operator writer (moves nothing remote)");
  cli.option("rt-priority", "P", &c.rt_priority, "SCHED_FIFO priority of the haptic thread (0 = off)", 0, 99);
  view::add_view_options(cli, c.view);
  if (!cli.parse(argc, argv)) {
    std::fputs(cli.help().c_str(), stdout);
    return std::nullopt;
  }
  c.physics.step_s = 1.0 / c.rate_hz;
  // Off until a slave exists (unless --push): without one nothing remote follows the operator's push, so a
  // pushed local box would only drift from the tracked one until the corrections pull it back.
  if (push && no_push) throw ConfigError("--push and --no-push exclude each other");
  if (evaluate && no_evaluate) throw ConfigError("--evaluate and --no-evaluate exclude each other");
  c.evaluate = !no_evaluate;
  c.push = push ? PushMode::kOn : no_push ? PushMode::kOff : PushMode::kWithSlave;
  if (c.observe && push) throw ConfigError("--observe moves nothing: it takes no --push");
  if (c.observe) c.push = PushMode::kOff;  // an observer's hand moves nothing remote, so nothing local either
  c.physics.pushable = push;
  apply_sim_args(sim, c);
  c.physics.contact_correction_speed_m_s = c.correction_force_rate_n_per_s / c.proxy.stiffness_n_per_m;
  c.sim.tick_s = 1.0 / c.rate_hz;
  c.hid.tick_s = 1.0 / c.rate_hz;
  c.hid.rate_control = hid_mode == "rate";
  c.falcon.tick_s = 1.0 / c.rate_hz;
  if (c.proxy.static_friction < c.proxy.dynamic_friction)
    throw ConfigError("--static-friction must be >= --dynamic-friction (stick/slip hysteresis)");
  refuse_inapplicable(cli, c, sim.script);
  view::validate(c.view, c.common.duration_s > 0);
  c.common.qos_file = dds::resolve_qos_file(c.common.qos_file, MMT_DEFAULT_QOS_FILE);
  dds::check_qos_elements(c.common.qos_file);  // what Fast DDS ignores or refuses without naming it
  check_writable_file("--summary-json", c.common.summary_json);
  check_interface_address(c.common);
  return c;
}

namespace {

// The telemetry thread's work, one step() per period: the operator's commands out (CommandChannel), the
// transparency and push meters, model error against the truth (--evaluate), mmt/status every second, the CSV
// logs and the view.
class Telemetry {
 public:
  Telemetry(const MasterConfig& c, dds::Participant& participant, HapticLoop& loop, ModelMailbox& mailbox,
            const TruthBoard* truth, const NetworkCounters& counters, NetworkThread& network, MasterView* view)
      : c_(c), loop_(loop), mailbox_(mailbox), truth_(truth), counters_(counters), network_(network), view_(view),
        commands_(c, participant, loop),
        status_writer_(participant.make_writer<mmt::msg::NodeStatus>(dds::topic::kStatus,
                                                                      dds::profile::kStatusWriter)),
        haptic_log_(c.common.log_dir, "haptic",
                    "tick,stamp_ns,gap_us,device_x,device_y,device_z,proxy_x,proxy_y,proxy_z,force_x,force_y,"
                    "force_z,contact_id"),
        model_log_(c.common.log_dir, "model",
                   "stamp_ns,object_id,model_x,model_y,model_z,truth_x,truth_y,truth_z,error_mm,quality,pose_age_ms"),
        transparency_(c.common.log_dir),
        max_truth_age_s_(kMaxTruthAgeS +
                         (c.common.netem ? to_seconds(c.common.netem->delay_ns + 3 * c.common.netem->jitter_ns) : 0.0)) {}

  void step() {
    drain_haptic();
    if (view_) {
      if (latest_) view_haptic_ = latest_;
      view_->offer(mailbox_, truth_, view_haptic_);
    }
    send_operator();
    while (auto s = network_.input().slave_states().pop())
      if (commands_.on_slave_state(*s)) transparency_.received(*s);  // pairs only our commands
    commands_.update(network_.slave_present());
    if (truth_) measure_model_error();
  }

  //! mmt/status: every second, and once more at the end after a fault (so FAULT is seen). `fault` names it.
  void publish_status(Nanos start, const std::string& fault) {
    mmt::msg::NodeStatus s;
    s.node("master");
    s.seq(status_seq_++);
    s.stamp_ns(wall_now_ns());
    s.uptime_s(to_seconds(mono_now_ns() - start));
    const int stale = loop_.stale_objects();
    s.health(!fault.empty() ? mmt::msg::HEALTH_FAULT : stale > 0 ? mmt::msg::HEALTH_DEGRADED : mmt::msg::HEALTH_OK);
    s.loop_rate_hz(measured_rate_hz());
    s.samples_in(counters_.poses_received.load());
    s.samples_out(commands_.published());
    s.samples_rejected(counters_.poses_rejected.load() + counters_.poses_duplicate.load() +
                       counters_.poses_out_of_order.load() + counters_.poses_bad_stamp.load() +
                       counters_.objects_rejected.load());
    const dds::EndpointHealth ph = network_.pose_health();
    s.deadline_misses(ph.deadline_missed);
    std::string note = fault;
    const auto add = [&note](const std::string& part) { note += (note.empty() ? "" : "; ") + part; };
    if (ph.liveliness_lost > 0) add("pose stream lost liveliness " + std::to_string(ph.liveliness_lost) + " times");
    if (stale > 0) add(std::to_string(stale) + " objects stale or lost");
    if (counters_.objects_rejected > 0) add(std::to_string(counters_.objects_rejected.load()) + " objects_rejected");
    if (counters_.poses_rejected > 0) add(std::to_string(counters_.poses_rejected.load()) + " poses_rejected");
    if (!note.empty()) s.message(note.substr(0, 127));
    status_writer_->write(s);
  }

  const CommandChannel& commands() const { return commands_; }
  const TransparencyMeter& transparency() const { return transparency_; }
  //! At the end of the run: the last push's real distance is measured against the truth now.
  void finish() { pushes_.finish(truth_); }
  nlohmann::json pushes_json() const { return pushes_.summary(transparency_); }
  //! Per slot: the model's error once the true box had rested 0.5 s (the latest such moment), mm and degrees.
  struct FinalError {
    bool valid = false;
    double mm = 0.0, deg = 0.0;
  };
  const FinalError& final_error(int slot) const { return final_[static_cast<std::size_t>(slot)]; }
  //! How far the local model moved the body over the run (push distance in the model), m; 0 before a sample.
  double model_displacement_m(int slot) const {
    const auto k = static_cast<std::size_t>(slot);
    return first_model_[k] ? (last_model_[k].position - first_model_[k]->position).norm() : 0.0;
  }
  const Histogram& model_error_um() const { return model_error_um_; }
  //! The model's rotation against the truth while the proxy touches the object, millidegrees (evaluation only).
  const Histogram& contact_error_mdeg() const { return contact_error_mdeg_; }
  const Histogram& pose_age_us() const { return pose_age_us_; }
  std::uint64_t model_error_stale() const { return model_error_stale_; }

 private:
  // Model error is measured against ground truth no older than this (a few frames at 30 Hz) plus the emulated
  // one-way delay (--netem), and only while the truth keeps arriving (a new sample within kMaxTruthGapS), so
  // the truth is never carried forward far past a stall or the end of its stream.
  static constexpr double kMaxTruthAgeS = 0.2;
  static constexpr double kMaxTruthGapS = 0.1;

  void drain_haptic() {
    while (auto t = loop_.telemetry().pop()) {
      if (haptic_log_.enabled())
        haptic_log_.row("%llu,%lld,%.1f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.4f,%.4f,%.4f,%d",
                        static_cast<unsigned long long>(t->tick), static_cast<long long>(t->stamp_ns),
                        to_micros(t->gap_ns), t->device[0], t->device[1], t->device[2], t->proxy[0], t->proxy[1],
                        t->proxy[2], t->force[0], t->force[1], t->force[2], t->contact_id);
      latest_ = t;
      newest_tick_ = {t->tick, t->stamp_ns};
    }
  }

  // The haptic loop's rate since the previous status, from the ticks' own stamps (0 before two samples).
  double measured_rate_hz() {
    const auto [tick, ns] = newest_tick_;
    const auto [tick0, ns0] = rate_from_;
    rate_from_ = newest_tick_;
    return ns0 > 0 && ns > ns0 ? static_cast<double>(tick - tick0) / to_seconds(ns - ns0) : 0.0;
  }

  void send_operator() {
    if (!latest_) return;
    commands_.send(*latest_);
    touching_ = latest_->contact_id;
    const int push = pushes_.on_sample(latest_->stamp_ns, latest_->contact_id, mailbox_, truth_);
    transparency_.sent(latest_->tick, Eigen::Vector3d(latest_->force.data()), latest_->contact_id, push);
    latest_.reset();
  }

  void measure_model_error() {
    const Nanos now = wall_now_ns();
    for (int slot = 0; slot < mailbox_.object_count(); ++slot) {
      if (const auto m = mailbox_.model(slot).load()) {
        const auto k = static_cast<std::size_t>(slot);
        if (!first_model_[k]) first_model_[k] = m->pose();
        last_model_[k] = m->pose();
      }
      const auto truth = truth_->slot(slot).load();
      const auto model = mailbox_.model(slot).load();
      const auto target = mailbox_.target(slot).load();
      const double age_ms = target ? to_millis(now - target->capture_ns) : -1.0;
      if (target) pose_age_us_.record((now - target->capture_ns) / 1000);
      if (!truth || !model) continue;
      // The truth was captured a while ago: carry it to now with its own velocity, and only judge the model
      // while the truth stream is live (once it stops nobody knows where the real object is).
      const auto i = static_cast<std::size_t>(slot);
      if (truth->seq != truth_seq_[i]) {
        truth_seq_[i] = truth->seq;
        truth_seen_ns_[i] = now;
      }
      const double truth_age_s = to_seconds(now - truth->capture_ns);
      if (to_seconds(now - truth_seen_ns_[i]) > kMaxTruthGapS || truth_age_s > max_truth_age_s_) {
        ++model_error_stale_;
        continue;
      }
      Pose truth_now = truth->pose();
      truth_now.position += truth->velocity() * truth_age_s;
      const double err = translation_distance(truth_now, model->pose());
      track_rest(i, truth_now, model->pose(), now);
      if (touching_ > 0 && static_cast<std::uint32_t>(touching_) == mailbox_.object_id(slot))  // while the proxy touches it
        contact_error_mdeg_.record(static_cast<std::int64_t>(
            symmetric_rotation_angle(truth_now, model->pose(), mailbox_.symmetry(slot)) * 180.0 / M_PI * 1e3));
      model_error_um_.record(static_cast<std::int64_t>(err * 1e6));
      model_log_.row("%lld,%u,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.3f,%.3f,%.2f", static_cast<long long>(now),
                     mailbox_.object_id(slot), model->position[0], model->position[1], model->position[2],
                     truth_now.position.x(), truth_now.position.y(), truth_now.position.z(), err * 1e3,
                     target ? target->quality : 0.0f, age_ms);
    }
  }

  // The true box at rest for kRestS (within kRestTolM): the model's error then is the "final" one.
  static constexpr double kRestS = 0.5;
  static constexpr double kRestTolM = 0.0005;
  void track_rest(std::size_t i, const Pose& truth, const Pose& model, Nanos now) {
    if (rest_since_[i] == 0 || (truth.position - rest_anchor_[i].position).norm() > kRestTolM ||
        rotation_angle(rest_anchor_[i], truth) > 0.2 * M_PI / 180.0) {
      rest_anchor_[i] = truth;
      rest_since_[i] = now;
      return;
    }
    if (to_seconds(now - rest_since_[i]) < kRestS) return;
    const Symmetry symmetry = mailbox_.symmetry(static_cast<int>(i));
    final_[i] = {true, translation_distance(truth, model) * 1e3,
                 symmetric_rotation_angle(truth, model, symmetry) * 180.0 / M_PI};
  }

  const MasterConfig& c_;
  HapticLoop& loop_;
  ModelMailbox& mailbox_;
  const TruthBoard* truth_;
  const NetworkCounters& counters_;
  NetworkThread& network_;
  MasterView* view_;
  CommandChannel commands_;
  std::unique_ptr<dds::Writer<mmt::msg::NodeStatus>> status_writer_;
  CsvLog haptic_log_, model_log_;
  TransparencyMeter transparency_;
  PushMeter pushes_;
  const double max_truth_age_s_;
  std::optional<TelemetrySample> latest_;
  std::optional<TelemetrySample> view_haptic_;  // the newest tick, kept for the view across quiet periods
  Histogram model_error_um_, pose_age_us_, contact_error_mdeg_;
  int touching_ = -1;  // the contact of the latest operator sample
  std::pair<std::uint64_t, Nanos> newest_tick_{0, 0}, rate_from_{0, 0};  // (tick, stamp) for the measured rate
  std::uint64_t model_error_stale_ = 0, status_seq_ = 0;
  std::array<std::uint64_t, ModelMailbox::kMaxObjects> truth_seq_{};  // per slot: latest truth seen, and when
  std::array<Nanos, ModelMailbox::kMaxObjects> truth_seen_ns_{};
  std::array<Pose, ModelMailbox::kMaxObjects> rest_anchor_{};
  std::array<Nanos, ModelMailbox::kMaxObjects> rest_since_{};
  std::array<FinalError, ModelMailbox::kMaxObjects> final_{};
  std::array<std::optional<Pose>, ModelMailbox::kMaxObjects> first_model_{};
  std::array<Pose, ModelMailbox::kMaxObjects> last_model_{};
};

// The first fault of any thread, in words (empty when none).
std::string first_fault(const HapticLoop& loop, const NetworkThread& network, const std::string& telemetry) {
  if (loop.failed()) return loop.fault_reason();
  if (network.failed()) return network.fault_reason();
  return telemetry;
}

// Evaluation only: the local model against the truth once the remote box rested (`model_objects`, in object id
// order — the controlled side's --object order —, and the worst), with the force error while touching each.
void add_final_model_error(nlohmann::json& j, const ModelMailbox& mailbox, const Telemetry& tel) {
  nlohmann::json per = nlohmann::json::array();
  double worst_mm = -1.0, worst_deg = -1.0;
  std::vector<int> slots(static_cast<std::size_t>(mailbox.object_count()));
  for (std::size_t k = 0; k < slots.size(); ++k) slots[k] = static_cast<int>(k);
  std::sort(slots.begin(), slots.end(), [&](int a, int b) { return mailbox.object_id(a) < mailbox.object_id(b); });
  for (const int slot : slots) {
    const Telemetry::FinalError& f = tel.final_error(slot);
    const std::uint32_t id = mailbox.object_id(slot);
    nlohmann::json o = {{"id", id}, {"model_displacement_m", tel.model_displacement_m(slot)}};
    if (tel.transparency().object_pairs(id) > 0) {
      o["force_error_rms_n"] = tel.transparency().object_rms_n(id);
      o["force_pairs"] = tel.transparency().object_pairs(id);
    }
    if (f.valid) {
      o["model_error_final_mm"] = f.mm;
      o["model_error_final_deg"] = f.deg;
    }
    per.push_back(o);
    if (!f.valid) continue;
    worst_mm = std::max(worst_mm, f.mm);
    worst_deg = std::max(worst_deg, f.deg);
  }
  j["model_objects"] = per;
  if (worst_mm >= 0.0) {
    j["model_error_final_mm"] = worst_mm;
    j["model_error_final_deg"] = worst_deg;
  }
}

// The haptic loop's figures (summary `haptic`).
nlohmann::json haptic_json(const MasterConfig& c, const HapticLoop& loop, const PhysicsWorld& world) {
  const HapticStats& hs = loop.stats();
  const RateLoopStats& ls = loop.loop_stats();
  nlohmann::json j;
  j = {{"ticks", hs.ticks},
                 {"rate_hz", ls.rate_hz()},
                 {"target_rate_hz", c.rate_hz},
                 {"period_us", stats_json(hs.period_ns, 1e-3)},
                 {"gaps_over_ms",  // ticks that came this long after the previous one (loop stalls)
                  {{"2", hs.period_ns.count_above(2'000'000)},
                   {"5", hs.period_ns.count_above(5'000'000)},
                   {"20", hs.period_ns.count_above(20'000'000)}}},
                 {"period_error_us", stats_json(ls.wake_late_ns, 1e-3)},
                 {"compute_us", stats_json(ls.compute_ns, 1e-3)},
                 {"overruns", ls.overruns},
                 {"skipped", ls.skipped},
                 {"realtime", loop.realtime_status().empty()},
                 {"realtime_note", loop.realtime_status().empty() ? "SCHED_FIFO" : loop.realtime_status()},
                 {"memory_locked", loop.memory_locked()},
                 {"dropped_substeps", world.dropped_substeps()},
                 {"device_faults", hs.device_faults},
                 {"bodies_refused", hs.bodies_refused},
                 {"seqlock_gave_up", hs.seqlock_gave_up},
                 {"telemetry_dropped", hs.telemetry_dropped}};
  return j;
}

nlohmann::json summary_json(const MasterConfig& c, const HapticLoop& loop, const PhysicsWorld& world,
                            const ModelMailbox& mailbox, const NetworkCounters& counters,
                            const NetworkThread& network, const Telemetry& tel, const dds::Participant& participant,
                            double duration_s) {
  const HapticStats& hs = loop.stats();
  nlohmann::json j;
  j["node"] = "master";
  j["device"] = c.device;
  j["duration_s"] = duration_s;
  j["scene_received"] = counters.scene_received.load();
  j["scenes_rejected"] = counters.scenes_rejected.load();
  j["objects"] = mailbox.object_count();
  j["objects_received"] = counters.objects_received.load();
  j["objects_rejected"] = counters.objects_rejected.load();
  j["init"] = counters.truth_start && counters.detected_start ? "mixed"
              : counters.truth_start                          ? "truth"
              : counters.detected_start                       ? "detection"
                                                              : "none";
  j["poses_received"] = counters.poses_received.load();
  j["poses_rejected"] = counters.poses_rejected.load();
  j["poses_unknown_object"] = counters.poses_unknown_object.load();
  j["poses_duplicate"] = counters.poses_duplicate.load();
  j["poses_out_of_order"] = counters.poses_out_of_order.load();
  j["poses_bad_stamp"] = counters.poses_bad_stamp.load();
  j["poses_lost"] = counters.poses_lost.load();
  j["pose_stream_restarts"] = counters.pose_stream_restarts.load();
  j["evaluate"] = c.evaluate;
  j["ground_truth_received"] = counters.truth_received.load();
  j["ground_truth_rejected"] = counters.truth_rejected.load();
  j["corrections_applied"] = hs.corrections_applied;
  j["corrections_refused"] = hs.corrections_refused;
  j["low_quality_held"] = hs.low_quality_held;
  j["model_updates_received"] = counters.model_updates_received.load();
  j["model_updates_rejected"] = counters.model_updates_rejected.load();
  j["model_updates_applied"] = hs.model_updates_applied;
  j["haptic"] = haptic_json(c, loop, world);
  if (tel.model_error_um().count() > 0) j["model_error_mm"] = stats_json(tel.model_error_um(), 1e-3);
  if (tel.contact_error_mdeg().count() > 0) j["model_error_in_contact_deg"] = stats_json(tel.contact_error_mdeg(), 1e-3);
  j["model_error_skipped_stale_truth"] = tel.model_error_stale();
  if (tel.pose_age_us().count() > 0) j["pose_age_ms"] = stats_json(tel.pose_age_us(), 1e-3);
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
                     {"pushable", loop.pushable()}};
  j["operator_published"] = tel.commands().published();
  j["observe"] = c.observe;
  j["operator_writer"] = dds::to_string(tel.commands().writer_id());
  j["operator_strength"] = c.observe ? nlohmann::json() : nlohmann::json(c.operator_strength);
  j["in_command_at_end"] = tel.commands().in_command();
  j["command_changes"] = tel.commands().command_changes();
  j["commanded_slave_s"] = tel.commands().commanded_s();
  j["command_delay_s"] = tel.commands().command_delay_s();
  j["slave_received"] = counters.slave_received.load();
  j["slave_rejected"] = counters.slave_rejected.load();
  if (counters.slave_received > 0) {
    nlohmann::json t = tel.transparency().summary();
    t["force_step_max_n"] = hs.max_force_step_n;
    t["correction_step_max_n"] = hs.max_correction_step_n;
    t["correction_energy_j"] = world.correction_energy_j();  // what corrections did on the operator (passive: ~0)
    j["transparency"] = t;
    j["pushes"] = tel.pushes_json();
  }
  if (c.evaluate) add_final_model_error(j, mailbox, tel);
  const dds::EndpointHealth ph = network.pose_health();
  j["poses_deadline_missed"] = ph.deadline_missed;
  j["poses_liveliness_lost"] = ph.liveliness_lost;
  if (c.common.netem) j["netem"] = netem::netem_json(*c.common.netem, *participant.netem_stats());
  j["dds"] = {{"domain", participant.domain_id()},
              {"qos_file", participant.qos_file()},
              {"reannouncements", participant.reannouncements()}};
  return j;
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
