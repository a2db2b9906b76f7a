// mmt-master's command line: every option, its units and range, and what follows from them (derived values are
// set here once, so no other code copies them), validated once; a bad value throws ConfigError (exit 2).
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "common/dds/participant.hpp"
#include "common/dds/qos_check.hpp"
#include "common/error.hpp"
#include "common/summary.hpp"
#include "domains/master/node/master_node.hpp"

namespace mmt::master {
namespace {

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

// A --sim-target name the controlled side can publish: a name of the default object library, a built-in mesh of
// teleop-clutter (can, bracket) or a box:LxWxH spec. Anything else was waited for in vain while the push script
// pushed the first object; a mesh:FILE object is aimed at by its index, which needs no name.
void check_target_name(const std::string& name) {
  if (name.empty() || name.rfind("box:", 0) == 0) return;
  std::vector<std::string> known = {"can", "bracket"};
  try {
    for (const YAML::Node& entry : YAML::LoadFile(MMT_OBJECT_LIBRARY_FILE)["objects"])
      known.push_back(entry["name"].as<std::string>());
  } catch (const YAML::Exception&) {
    // the library is the controlled side's to check; the built-in names still stand
  }
  if (std::find(known.begin(), known.end(), name) != known.end()) return;
  std::string list;
  for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
  throw ConfigError("--sim-target " + name + ": no object of that name; give one of " + list +
                    ", a box:LxWxH spec, or the object's place in the controlled side's --object list (0 = the first, "
                    "also for a mesh:FILE object)");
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
  if (!a.target.empty() && a.target.find_first_not_of("0123456789") == std::string::npos) {
    if (a.target.size() > 3 || std::stoul(a.target) >= static_cast<unsigned long>(ModelMailbox::kMaxObjects))
      throw ConfigError("--sim-target " + a.target + ": an index must be below " +
                        std::to_string(ModelMailbox::kMaxObjects) + " (its place in the --object list), or give a name");
    return;
  }
  check_target_name(a.target);
}

// Options that would have no effect with the chosen device or script are refused (the user would believe they
// took effect); the Falcon's firmware is checked at start, not only once a Falcon is found.
void refuse_inapplicable(const CliParser& cli, const MasterConfig& c, const std::string& script) {
  cli.only_with("falcon-firmware", c.device == "falcon", "--device falcon");
  cli.only_with("hid-mode", c.device == "hid", "--device hid (the SpaceMouse)");
  for (const char* o : {"sim-script", "sim-fault-after"}) cli.only_with(o, c.device == "sim", "--device sim");
  for (const char* o : {"sim-push-pattern", "sim-push-distance", "sim-push-offset", "sim-target"})
    cli.only_with(o, c.device == "sim" && script == "push", "--sim-script push");
  // An observer writes no mmt/operator: it owns nothing, so a strength would rank nothing.
  cli.only_with("operator-strength", !c.observe, "a commanding station (an --observe station sends no commands)");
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

// The one home of the haptic tick: the model's step and every device's tick follow --rate.
void set_tick(MasterConfig& c) {
  const double tick_s = 1.0 / c.rate_hz;
  c.physics.step_s = tick_s;
  c.sim.tick_s = tick_s;
  c.hid.tick_s = tick_s;
  c.falcon.tick_s = tick_s;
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
  cli.option("correction-lookback-factor", "F", &c.physics.dynamic_correction_per_lookback,
             "on a body the operator pushes, the blend's time constant is at least F times the pose's lookback "
             "(age + command delay): a faster correction closes a loop over the delay (0 = off)", 0.0, 10.0);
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
  bool no_faces = false;
  cli.flag("no-slave-faces", &no_faces,
           "do not let the faces the slave meets correct the local model (by default they decide the error along "
           "the touched face's normal: the touch places it far better than the tracker)");
  cli.option("rt-priority", "P", &c.rt_priority, "SCHED_FIFO priority of the haptic thread (0 = off)", 0, 99);
  view::add_view_options(cli, c.view);
  if (!cli.parse(argc, argv)) {
    std::fputs(cli.help().c_str(), stdout);
    return std::nullopt;
  }
  set_tick(c);
  // Off until a slave exists (unless --push): without one nothing remote follows the operator's push, so a
  // pushed local box would only drift from the tracked one until the corrections pull it back.
  if (push && no_push) throw ConfigError("--push and --no-push exclude each other");
  if (evaluate && no_evaluate) throw ConfigError("--evaluate and --no-evaluate exclude each other");
  c.evaluate = !no_evaluate;
  c.slave_faces = !no_faces;
  c.push = push ? PushMode::kOn : no_push ? PushMode::kOff : PushMode::kWithSlave;
  if (c.observe && push) throw ConfigError("--observe moves nothing: it takes no --push");
  if (c.observe) c.push = PushMode::kOff;  // an observer's hand moves nothing remote, so nothing local either
  c.physics.pushable = push;
  apply_sim_args(sim, c);
  c.physics.contact_correction_speed_m_s = c.correction_force_rate_n_per_s / c.proxy.stiffness_n_per_m;
  c.hid.rate_control = hid_mode == "rate";
  if (c.proxy.static_friction < c.proxy.dynamic_friction)
    throw ConfigError("--static-friction must be >= --dynamic-friction (stick/slip hysteresis)");
  refuse_inapplicable(cli, c, sim.script);
  view::validate(c.view, c.common.duration_s > 0);
  c.common.qos_file = dds::resolve_qos_file(c.common.qos_file, MMT_DEFAULT_QOS_FILE);
  dds::check_qos_elements(c.common.qos_file);  // what Fast DDS ignores or refuses without naming it
  check_writable_file("--summary-json", c.common.summary_json);
  check_writable_dir("--log", c.common.log_dir);  // else the run went on and wrote no logs
  check_interface_address(c.common);
  return c;
}


}  // namespace mmt::master
