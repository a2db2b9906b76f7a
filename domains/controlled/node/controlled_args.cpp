// mmt-controlled's command line: the options, their checks (what would have no effect is refused) and the
// config derived from them (objects resolved, scenario set up, tracker and floor seeded, QoS file checked).
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "common/dds/qos_check.hpp"
#include "common/error.hpp"
#include "common/summary.hpp"
#include "domains/controlled/node/controlled_node.hpp"

namespace mmt::controlled {
namespace {

constexpr std::size_t kMaxTeleopObjects = 5;  // the five-object scene the haptic loop is sized and measured for

// The teleoperation options: the slave and the remote world's own physics.
void add_teleop_options(CliParser& cli, ControlledConfig& c, std::string& slave, bool& no_estimation) {
  cli.choice("slave", &slave, {"sim", "none"},
             "the slave (controller model C') executing mmt/operator: sim (a tool in the remote world; the default "
             "with --scenario teleop) or none (the default otherwise)");
  cli.option("world-friction", "MU", &c.world_friction,
             "box-floor Coulomb coefficient of the remote world (default: the object library's)", 0.0, 5.0);
  cli.option("world-mass-scale", "S", &c.world_mass_scale, "remote box mass = the library's mass times S", 0.05, 20.0);
  cli.option("slave-max-force", "N", &c.slave_config.impedance.max_force_n, "the slave's actuation force limit",
             0.1, 100.0);
  cli.option("slave-stiffness", "N/M", &c.slave_config.impedance.stiffness_n_per_m,
             "the slave's impedance stiffness (default 500, the master's rendering stiffness)", 1.0, 10000.0);
  cli.option("slave-command-filter", "HZ", &c.slave_config.impedance.command_filter_hz,
             "cut-off of the low-pass the slave's reference follows the commands through (0 = off)", 0.0, 500.0);
  cli.option("slave-apparent-mass", "KG", &c.slave_config.impedance.apparent_mass_kg,
             "the mass the slave's tool behaves as with its wrist force sensor fed back (at most the tool's mass; "
             "0 = no force feedback)", 0.0, c.slave_config.impedance.tool_mass_kg);
  cli.option("slave-command-timeout", "S", &c.slave_config.command_timeout_s,
             "hold still when no operator command arrived for S seconds", 0.001, 60.0);
  cli.option("slave-handover-speed", "M/S", &c.slave_config.handover_speed_m_s,
             "after command passes to another operator station, the tool moves at most this fast until it reached "
             "the new station's command", 0.001, 1.0);
  cli.option("slave-rt-priority", "P", &c.slave_config.rt_priority,
             "SCHED_FIFO priority of the slave's 1 kHz control thread where the host permits it (0 = off)", 0, 99);
  cli.flag("no-estimation", &no_estimation,
           "do not learn the pushed box's friction and mass at the slave (estimation is on with the slave)");
  cli.option("estimation-deadband", "FRACTION", &c.deadband.fraction,
             "send a learned parameter only when it changed by more than FRACTION of the value sent (default 0.1)",
             0.001, 1.0);
}

// The tracker's options: the voxel leaf, the preprocessing window, the filter and its particles, refinement and
// threads.
void add_tracker_options(CliParser& cli, ControlledConfig& c, double& leaf_mm, double& covariance_mm,
                         double& window_mm) {
  cli.option("leaf-mm", "MM", &leaf_mm, "voxel leaf for the scene and the model, mm", 2.0, 50.0);
  cli.option("window-mm", "MM", &window_mm,
             "preprocess only the tracked objects' image window, grown by MM (0 = the whole frame; the whole frame "
             "anyway while an object is lost)", 0.0, 1000.0);
  cli.choice("filter", &c.tracker.filter, {"basic", "kld", "wa", "kld-wa", "kalman", "pcl-kld"},
             "tracker (default kalman; pcl-kld is PCL's KLD tracker, the thesis's baseline)");
  cli.option("particles", "N", &c.tracker.particles, "particles (the maximum for the KLD filters)", 10, 100000);
  cli.option("covariance-mm", "MM", &covariance_mm, "sampling sigma of the position per axis, mm", 0.1, 200.0);
  cli.option("refine", "N", &c.tracker.refine_iterations, "Gauss-Newton steps on our filters' estimate (0 = off)",
             0, 100);
  cli.option("tracker-threads", "N", &c.tracker.threads, "threads of the tracker", 1, 64);
}

constexpr std::string_view kOnSide = "@side";  // --object SPEC@side: the remote world lays the mesh on its side

// --object: each spec a box:LxWxH, a mesh:FILE or an object-library name (meshes loaded and checked now), with
// @side after a mesh to lay it on its side.
std::vector<ObjectEntry> object_entries(const ControlledConfig& c, const std::string& symmetry) {
  std::vector<ObjectEntry> entries;
  const std::filesystem::path library = c.objects_file.empty() ? MMT_OBJECT_LIBRARY_FILE : c.objects_file;
  for (std::string spec : split_object_list(c.object)) {
    const bool on_side = spec.size() > kOnSide.size() && spec.ends_with(kOnSide);
    if (on_side) spec.resize(spec.size() - kOnSide.size());
    // Any other @word was read as part of the file name ("use an .obj" for mesh:can.obj@top): name it instead.
    if (const auto at = spec.rfind('@'); at != std::string::npos && at + 1 < spec.size() &&
        spec.find_first_not_of("abcdefghijklmnopqrstuvwxyz", at + 1) == std::string::npos)
      throw ConfigError("--object '" + spec + "': unknown placement '" + spec.substr(at) + "'; the one placement is " +
                        std::string(kOnSide) + " (a mesh laid on its side, --scenario teleop); else leave it out");
    ObjectEntry e = resolve_object(spec, library, symmetry);
    if (on_side && !e.geometry)
      throw ConfigError("--object '" + spec + "@side': @side lays a mesh object on its side; a box rests on its "
                        "shortest edge (give box:LxWxH the edges you want, or leave @side out)");
    e.on_side = on_side;
    entries.push_back(std::move(e));
  }
  return entries;
}

// teleop-clutter's objects: the library's default box (the pushed one), a smaller box ahead of it, the can and the
// L bracket (the built-in meshes), all of the first's material.
std::vector<ObjectEntry> clutter_entries(const ControlledConfig& c, const std::string& symmetry) {
  std::vector<ObjectEntry> entries = object_entries(c, symmetry);  // the default --object: the library box
  const ObjectEntry first = entries.front();
  const auto like_first = [&](const std::string& name, const Eigen::Vector3d& size,
                              std::shared_ptr<const TriangleMesh> mesh, Symmetry sym) {
    ObjectEntry e = first;
    e.name = name;
    e.dimensions_m = size;
    e.geometry = std::move(mesh);
    e.symmetry = sym;
    e.mesh.clear();
    return e;
  };
  const auto can = std::make_shared<const TriangleMesh>(can_mesh());
  const auto bracket = std::make_shared<const TriangleMesh>(bracket_mesh());
  entries.push_back(like_first("box:0.12x0.08x0.05", {0.12, 0.08, 0.05}, nullptr, Symmetry::Box));
  entries.push_back(like_first("can", can->bounds().sizes(), can, Symmetry::Axial));
  entries.push_back(like_first("bracket", bracket->bounds().sizes(), bracket, Symmetry::None));
  return entries;
}

// Options that would have no effect with the rest of the command line are refused: the user would believe
// they took effect. (After the objects are resolved and c.slave is set.)
void refuse_inapplicable(const CliParser& cli, const ControlledConfig& c, bool no_estimation) {
  const bool synthetic = c.source == "synthetic";
  const bool world = synthetic && c.synthetic.scenario == Scenario::Teleop;
  cli.only_with("scenario", synthetic, "--source synthetic (a scenario is a synthetic scene; " + c.source + " is not)");
  for (const char* o : {"world-friction", "world-mass-scale"})
    cli.only_with(o, world, "--scenario teleop (the simulated remote world)");
  for (const char* o : {"slave-max-force", "slave-stiffness", "slave-command-filter", "slave-apparent-mass",
                        "slave-command-timeout", "slave-handover-speed", "slave-rt-priority", "no-estimation"})
    cli.only_with(o, c.slave, "the simulated slave (--scenario teleop, or --slave sim)");
  cli.only_with("estimation-deadband", c.slave && !no_estimation,
                "the slave's estimation (--scenario teleop, without --no-estimation)");
  bool mesh = c.object_entry.geometry != nullptr;
  for (const ObjectEntry& e : c.more_objects) mesh = mesh || e.geometry != nullptr;
  cli.only_with("symmetry", mesh, "a mesh object (mesh:FILE or a library mesh; a box is tracked as a box)");
  bool on_side = c.object_entry.on_side;
  for (const ObjectEntry& e : c.more_objects) on_side = on_side || e.on_side;
  if (on_side && !world)
    throw ConfigError("--object ...@side applies only with --scenario teleop (its remote world lays the object on "
                      "its side); leave @side out");
  cli.only_with("fast", c.source.rfind("pcd:", 0) == 0, "--source pcd:DIR (a recording)");
}

// five-objects with --object A,B,C,D,E: the four after the first are the scene's still objects, in its slots.
void set_still_objects(ControlledConfig& c) {
  if (c.synthetic.scenario != Scenario::FiveObjects || c.more_objects.empty()) return;
  if (c.more_objects.size() != 4)
    throw ConfigError("--scenario five-objects: give --object five objects (A,B,C,D,E), or none for the default");
  const auto& slots = SyntheticConfig::kStillSlots;
  for (std::size_t k = 0; k < 4; ++k) {
    const ObjectEntry& e = c.more_objects[k];
    c.synthetic.still_objects.push_back({e.dimensions_m, e.geometry, slots[k][0], slots[k][1], slots[k][2], e.name,
                                         e.symmetry});
  }
}

}  // namespace

namespace {

// The tracker and the floor fit follow the parsed object, units and seed.
void set_tracker(ControlledConfig& c, int seed, double leaf_mm, double covariance_mm) {
  c.floor.ransac.seed = static_cast<std::uint64_t>(seed);
  c.tracker.box_size_m = c.box_size_m;
  c.tracker.leaf_m = leaf_mm * 1e-3;
  c.tracker.covariance_m = covariance_mm * 1e-3;
  c.tracker.seed = static_cast<std::uint64_t>(seed);
}

// What the run will read and write is checked before it starts: the QoS file, the summary, the interface, the library.
void check_outputs(ControlledConfig& c) {
  c.common.qos_file = dds::resolve_qos_file(c.common.qos_file, MMT_DEFAULT_QOS_FILE);
  dds::check_qos_elements(c.common.qos_file);  // what Fast DDS ignores or refuses without naming it
  check_writable_file("--summary-json", c.common.summary_json);
  check_writable_dir("--log", c.common.log_dir);  // else the run went on and wrote no logs
  check_interface_address(c.common);
  // A library given with --objects is read now, even when no entry of it is named: a bad file is an error.
  if (!c.objects_file.empty()) (void)ObjectLibrary::load(c.objects_file);
}

}  // namespace

std::optional<ControlledConfig> parse_controlled_args(int argc, const char* const* argv) {
  ControlledConfig c;
  std::string scenario = "static";
  int seed = 1;
  int frames = 0;
  double leaf_mm = c.tracker.leaf_m * 1e3;
  std::string init = "detect", roi, env_origin;
  CliParser cli("mmt-controlled",
                "Controlled domain of mmt: depth camera -> preprocessing -> 6-DoF tracking -> DDS (environment frame).");
  add_common_options(cli, c.common);
  cli.option("source", "SRC", &c.source,
             "depth source: synthetic (default, built-in Kinect v1 scene), pcd:DIR, openni[:URI|FILE.oni], freenect");
  cli.choice("scenario", &scenario,
             {"static", "translate", "rotate", "combined", "fast", "faster", "occlusion", "two-objects", "five-objects", "teleop",
              "teleop-clutter", "hidden"},
             "synthetic scenario (default static); teleop: the --object list (up to five: boxes or meshes) rests in a "
             "simulated remote world, the first a few cm before the second, until the slave pushes them; "
             "teleop-clutter: teleop with two boxes, a can and an L bracket; hidden: translate with a panel hiding the "
             "box completely from 2 to 3 s");
  std::string slave = "auto";
  bool no_estimation = false;
  add_teleop_options(cli, c, slave, no_estimation);
  cli.option("object", "SPEC", &c.object,
             "object(s) to track: an object-library NAME, box:LxWxH in metres or mesh:FILE (.obj or .ply, metres, "
             "closed), several separated by commas (the first as --init says, the others detected; default "
             "box:0.21x0.09x0.06); --scenario teleop: a mesh followed by @side lies on its side (a can rolls)");
  std::string symmetry = "auto";
  cli.choice("symmetry", &symmetry, {"auto", "none", "box", "axial"},
             "what of a mesh object's pose cannot be seen: auto (what its shape hides, found at start), none, box, or "
             "axial (a spin about its z, end for end)");
  cli.option("objects", "FILE", &c.objects_file, "object library (default domains/controlled/sensing/objects.yaml)");
  cli.flag("fast", &c.fast, "pcd source: replay as fast as the pipeline goes (no 30 Hz pacing, no dropped frames)");
  cli.option("record", "DIR", &c.record_dir, "write every acquired frame (and the truth) to DIR, replayable as pcd:DIR");
  cli.choice("init", &init, {"detect", "truth"},
             "initial pose: detect (default: detection in the first frame) or truth (evaluation only: the "
             "source's ground truth, when it knows it)");
  cli.flag("accept-size-mismatch", &c.detection.accept_size_mismatch,
           "track the closest cluster even when its size is not the object's (default: exit 1 naming the candidates)");
  cli.option("roi", "BOX", &roi, "crop XMIN,XMAX,YMIN,YMAX,ZMIN,ZMAX (m, sensor frame) before preprocessing");
  cli.option("env-origin", "X,Y,Z", &env_origin,
             "environment origin (m, sensor frame, projected onto the floor; default: where the optical axis meets it)");
  cli.option("frames", "N", &frames, "stop after N frames (0 = no limit)", 0, 100000000);
  cli.option("seed", "N", &seed, "seed of the synthetic scene", 0, 2147483647);
  double covariance_mm = c.tracker.covariance_m * 1e3, window_mm = c.window_margin_m * 1e3;
  add_tracker_options(cli, c, leaf_mm, covariance_mm, window_mm);
  view::add_view_options(cli, c.view);
  if (!cli.parse(argc, argv)) {
    std::fputs(cli.help().c_str(), stdout);
    return std::nullopt;
  }
  const bool clutter = scenario == "teleop-clutter";
  if (clutter && cli.given("object"))
    throw ConfigError("--scenario teleop-clutter sets its own objects; use --scenario teleop --object A,B,... instead");
  if (clutter) scenario = "teleop";
  const std::vector<ObjectEntry> entries = clutter ? clutter_entries(c, symmetry) : object_entries(c, symmetry);
  c.object_entry = entries.front();
  c.more_objects.assign(entries.begin() + 1, entries.end());
  c.box_size_m = c.object_entry.dimensions_m;
  c.init = init == "truth" ? InitMode::Truth : InitMode::Detect;
  if (!roi.empty()) c.roi = parse_roi(roi);
  if (!env_origin.empty()) {
    const std::vector<double> o = parse_number_list("--env-origin", env_origin, 3, ',',
                                                    "; use X,Y,Z in metres (sensor frame), e.g. 0,0.2,1.0");
    c.env_origin_in_sensor = Eigen::Vector3d(o[0], o[1], o[2]);
  }
  c.frames = static_cast<std::uint64_t>(frames);
  c.window_margin_m = window_mm * 1e-3;
  view::validate(c.view, c.common.duration_s > 0 || c.frames > 0);
  c.synthetic.scenario = parse_scenario(scenario);
  c.slave_config.log_dir = c.common.log_dir;
  c.slave_config.estimation = !no_estimation;
  c.slave_config.confident_at = c.deadband.min_confidence;
  const bool teleop = c.synthetic.scenario == Scenario::Teleop;
  c.slave = slave == "sim" || (slave == "auto" && teleop && c.source == "synthetic");
  if (c.slave && !(teleop && c.source == "synthetic"))
    throw ConfigError("--slave sim: the simulated slave acts on the remote world of --scenario teleop "
                      "(synthetic source); use --slave none otherwise");
  refuse_inapplicable(cli, c, no_estimation);
  if (teleop && c.more_objects.size() + 1 > kMaxTeleopObjects)
    throw ConfigError("--scenario teleop: at most " + std::to_string(kMaxTeleopObjects) + " objects in --object (" +
                      std::to_string(c.more_objects.size() + 1) + " given)");
  if (teleop) {  // the box rests square to the x axis in front of the master's workspace, to be pushed along +x
    c.synthetic.box_start_m = Eigen::Vector3d(0.0, 0.0, 0.0);
    c.synthetic.box_start_yaw_deg = 0.0;
  }
  c.synthetic.seed = static_cast<std::uint64_t>(seed);
  c.synthetic.box_size_m = c.box_size_m;
  c.synthetic.object_mesh = c.object_entry.geometry;
  set_still_objects(c);
  set_tracker(c, seed, leaf_mm, covariance_mm);
  check_outputs(c);
  return c;
}

}  // namespace mmt::controlled
