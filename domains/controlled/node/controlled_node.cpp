#include "domains/controlled/node/controlled_node.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <sstream>
#include <thread>

#include "common/dds/convert.hpp"
#include "common/dds/names.hpp"
#include "common/dds/participant.hpp"
#include "common/dds/qos_check.hpp"
#include "common/csv_log.hpp"
#include "common/error.hpp"
#include "common/latest.hpp"
#include "common/log.hpp"
#include "common/rate_loop.hpp"
#include "common/signals.hpp"
#include "common/summary.hpp"
#include "common/thread.hpp"
#include "domains/controlled/sensing/convex_parts.hpp"
#include "domains/controlled/sensing/sources/freenect_source.hpp"
#include "domains/controlled/sensing/sources/openni_source.hpp"
#include "domains/controlled/sensing/sources/pcd_sequence.hpp"
#include "domains/controlled/sim/synthetic_source.hpp"
#include "domains/controlled/estimation/deadband.hpp"
#include "domains/controlled/slave/contact_fusion.hpp"
#include "domains/controlled/tracking/track_set.hpp"
#include "domains/controlled/node/view.hpp"

namespace mmt::controlled {
namespace {

constexpr std::uint32_t kObjectId = 1;
constexpr std::size_t kMaxHullPoints = 1024;  // the IDL's bounds on ObjectDescriptor.hull_points and .part_sizes
constexpr std::size_t kMaxParts = 16;
constexpr double kOtherObjectMarginM = 0.02;  // around another tracked box, points are that box's

struct Prepared {
  std::uint64_t seq = 0;
  Nanos capture_ns = 0;
  Cloud::Ptr frame;   // the organized frame, for trackers' visibility tests
  Cloud::Ptr object;
  std::optional<Pose> truth_in_sensor;
  std::optional<Slave::Reading> tool;  // the slave's tool at capture (its kinematics and its force sensor)
};

// Finite-difference velocity of the truth between capture stamps (the truth has no motion state of its own;
// tracked objects publish their tracker's), exponentially smoothed with weight `alpha` on the newest difference.
class VelocityEstimator {
 public:
  explicit VelocityEstimator(double alpha) : alpha_(alpha) {}
  void update(const Pose& pose, Nanos stamp) {
    if (has_last_ && stamp > last_stamp_) {
      const double dt = to_seconds(stamp - last_stamp_);
      const Eigen::Vector3d v = (pose.position - last_.position) / dt;
      const Eigen::Vector3d w = so3_log(pose.orientation * last_.orientation.conjugate()) / dt;
      linear_ = alpha_ * v + (1 - alpha_) * linear_;
      angular_ = alpha_ * w + (1 - alpha_) * angular_;
    }
    last_ = pose;
    last_stamp_ = stamp;
    has_last_ = true;
  }
  const Eigen::Vector3d& linear() const { return linear_; }
  const Eigen::Vector3d& angular() const { return angular_; }

 private:
  double alpha_;
  Pose last_;
  Nanos last_stamp_ = 0;
  bool has_last_ = false;
  Eigen::Vector3d linear_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_ = Eigen::Vector3d::Zero();
};

mmt::msg::ObjectPose make_pose_sample(std::uint32_t object_id, std::uint64_t seq, Nanos capture_ns, const Pose& pose,
                                      const Eigen::Vector3d& v, const Eigen::Vector3d& w, double quality) {
  mmt::msg::ObjectPose s;
  s.object_id(object_id);
  s.frame_seq(seq);
  s.capture_stamp_ns(capture_ns);
  s.pose(dds::to_wire(pose));
  s.linear_velocity(dds::to_wire(v));
  s.angular_velocity(dds::to_wire(w));
  s.quality(static_cast<float>(quality));
  s.publish_stamp_ns(wall_now_ns());
  return s;
}

std::string format_box(const Eigen::Vector3d& s) {
  std::ostringstream o;
  o << "box:" << s.x() << "x" << s.y() << "x" << s.z();
  return o.str();
}

// What the node keeps of one tracked object beside its track (tracking/track_set.hpp, same index): its model
// for the master, the estimators of its velocities, its statistics, its contact fusion and its learned parameters.
struct NodeTrack {
  ConvexParts model;  // a mesh as the master models it: its hull, or convex parts (empty for a box)
  std::optional<Pose> static_truth_in_sensor;  // an object whose truth the source knows only once (it never moves)
  VelocityEstimator truth_velocity{1.0};
  Histogram error_um, error_udeg;
  Histogram track_ns;  // this object's tracker update, per frame
  // The last few published positions (environment frame) and stamps: the box's speed over a window, for the
  // slave's estimator — a finite difference over 0.2 s, which neither a filter's lag nor one noisy frame moves.
  std::array<Eigen::Vector3d, 7> recent_m{};
  std::array<Nanos, 7> recent_ns{};
  std::size_t recent_count = 0;
  std::uint64_t published = 0;
  ContactFusion contact;  // the slave's touches correct the published pose along the contact normal
  // Learned parameters (a box of the remote world, with estimation): what was sent, and how often.
  std::optional<PerceptualDeadband> deadband;
  std::uint32_t model_revision = 0;
  std::uint64_t offered_samples = 0;  // the estimate's sample count at the last offer
};

}  // namespace

std::unique_ptr<FrameSource> make_source(const ControlledConfig& c, SyntheticSource::LiveWorld live) {
  const auto after = [&](const char* prefix) { return c.source.substr(std::string(prefix).size()); };
  if (c.source == "synthetic") return std::make_unique<SyntheticSource>(c.synthetic, std::move(live));
  if (c.source.rfind("pcd:", 0) == 0 && c.source.size() > 4)
    return std::make_unique<PcdSource>(PcdSourceConfig{after("pcd:")});
  if (c.source == "openni") return std::make_unique<OpenNiSource>(OpenNiConfig{});
  if (c.source.rfind("openni:", 0) == 0) return std::make_unique<OpenNiSource>(OpenNiConfig{after("openni:")});
  if (c.source == "freenect") return std::make_unique<FreenectSource>(FreenectConfig{});
  throw ConfigError("unknown source '" + c.source + "'; use synthetic, pcd:DIR, openni[:URI] or freenect");
}

namespace {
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
  cli.option("slave-command-timeout", "S", &c.slave_config.command_timeout_s,
             "hold still when no operator command arrived for S seconds", 0.001, 60.0);
  cli.option("slave-handover-speed", "M/S", &c.slave_config.handover_speed_m_s,
             "after command passes to another operator station, the tool moves at most this fast until it reached "
             "the new station's command", 0.001, 1.0);
  cli.flag("no-estimation", &no_estimation,
           "do not learn the pushed box's friction and mass at the slave (estimation is on with the slave)");
  cli.option("estimation-deadband", "FRACTION", &c.deadband.fraction,
             "send a learned parameter only when it changed by more than FRACTION of the value sent (default 0.1)",
             0.001, 1.0);
}
}  // namespace

namespace {

// --object: each spec a box:LxWxH, a mesh:FILE or an object-library name (meshes loaded and checked now).
std::vector<ObjectEntry> object_entries(const ControlledConfig& c, const std::string& symmetry) {
  std::vector<ObjectEntry> entries;
  const std::filesystem::path library = c.objects_file.empty() ? MMT_OBJECT_LIBRARY_FILE : c.objects_file;
  for (const std::string& spec : split_object_list(c.object)) entries.push_back(resolve_object(spec, library, symmetry));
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
  for (const char* o : {"slave-max-force", "slave-stiffness", "slave-command-filter", "slave-command-timeout",
                        "slave-handover-speed", "no-estimation"})
    cli.only_with(o, c.slave, "the simulated slave (--scenario teleop, or --slave sim)");
  cli.only_with("estimation-deadband", c.slave && !no_estimation,
                "the slave's estimation (--scenario teleop, without --no-estimation)");
  bool mesh = c.object_entry.geometry != nullptr;
  for (const ObjectEntry& e : c.more_objects) mesh = mesh || e.geometry != nullptr;
  cli.only_with("symmetry", mesh, "a mesh object (mesh:FILE or a library mesh; a box is tracked as a box)");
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
              "hidden"},
             "synthetic scenario (default static); teleop: the box rests in a simulated remote world until the "
             "slave pushes it; hidden: translate with a panel hiding the box completely from 2 to 3 s");
  std::string slave = "auto";
  bool no_estimation = false;
  add_teleop_options(cli, c, slave, no_estimation);
  cli.option("object", "SPEC", &c.object,
             "object(s) to track: an object-library NAME, box:LxWxH in metres or mesh:FILE (.obj or .ply, metres, "
             "closed), several separated by commas (the first as --init says, the others detected; default "
             "box:0.21x0.09x0.06)");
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
  cli.option("leaf-mm", "MM", &leaf_mm, "voxel leaf for the scene and the model, mm", 2.0, 50.0);
  double covariance_mm = c.tracker.covariance_m * 1e3;
  cli.choice("filter", &c.tracker.filter, {"basic", "kld", "wa", "kld-wa", "kalman", "pcl-kld"},
             "tracker (default kalman; pcl-kld is PCL's KLD tracker, the thesis's baseline)");
  cli.option("particles", "N", &c.tracker.particles, "particles (the maximum for the KLD filters)", 10, 100000);
  cli.option("covariance-mm", "MM", &covariance_mm, "sampling sigma of the position per axis, mm", 0.1, 200.0);
  cli.option("refine", "N", &c.tracker.refine_iterations, "Gauss-Newton steps on our filters' estimate (0 = off)",
             0, 100);
  cli.option("tracker-threads", "N", &c.tracker.threads, "threads of the tracker", 1, 64);
  view::add_view_options(cli, c.view);
  if (!cli.parse(argc, argv)) {
    std::fputs(cli.help().c_str(), stdout);
    return std::nullopt;
  }
  const std::vector<ObjectEntry> entries = object_entries(c, symmetry);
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
  view::validate(c.view, c.common.duration_s > 0 || c.frames > 0);
  c.synthetic.scenario = parse_scenario(scenario);
  c.slave_config.log_dir = c.common.log_dir;
  c.slave_config.estimation = !no_estimation;
  const bool teleop = c.synthetic.scenario == Scenario::Teleop;
  c.slave = slave == "sim" || (slave == "auto" && teleop && c.source == "synthetic");
  if (c.slave && !(teleop && c.source == "synthetic"))
    throw ConfigError("--slave sim: the simulated slave acts on the remote world of --scenario teleop "
                      "(synthetic source); use --slave none otherwise");
  refuse_inapplicable(cli, c, no_estimation);
  if (teleop && c.object_entry.geometry)  // rendered as a box, it would be tracked against the wrong shape
    throw ConfigError("--scenario teleop: the remote world simulates boxes, not '" + c.object_entry.name +
                      "' (a mesh); use box:LxWxH or a library box");
  if (teleop) {  // the box rests square to the x axis in front of the master's workspace, to be pushed along +x
    c.synthetic.box_start_m = Eigen::Vector3d(0.0, 0.0, 0.0);
    c.synthetic.box_start_yaw_deg = 0.0;
  }
  c.synthetic.seed = static_cast<std::uint64_t>(seed);
  c.synthetic.box_size_m = c.box_size_m;
  c.synthetic.object_mesh = c.object_entry.geometry;
  set_still_objects(c);

  c.floor.ransac.seed = static_cast<std::uint64_t>(seed);
  c.tracker.box_size_m = c.box_size_m;
  c.tracker.leaf_m = leaf_mm * 1e-3;
  c.tracker.covariance_m = covariance_mm * 1e-3;
  c.tracker.seed = static_cast<std::uint64_t>(seed);
  c.common.qos_file = dds::resolve_qos_file(c.common.qos_file, MMT_DEFAULT_QOS_FILE);
  dds::check_qos_elements(c.common.qos_file);  // what Fast DDS ignores or refuses without naming it
  check_writable_file("--summary-json", c.common.summary_json);
  check_interface_address(c.common);
  // A library given with --objects is read now, even when no entry of it is named: a bad file is an error.
  if (!c.objects_file.empty()) (void)ObjectLibrary::load(c.objects_file);
  return c;
}

namespace {

struct Writers {
  explicit Writers(dds::Participant& p)
      : scene(p.make_writer<mmt::msg::SceneInfo>(dds::topic::kScene, dds::profile::kSceneWriter)),
        objects(p.make_writer<mmt::msg::ObjectDescriptor>(dds::topic::kObjects, dds::profile::kObjectsWriter)),
        poses(p.make_writer<mmt::msg::ObjectPose>(dds::topic::kPoses, dds::profile::kPosesWriter)),
        truth(p.make_writer<mmt::msg::ObjectPose>(dds::topic::kGroundTruth, dds::profile::kPosesWriter)),
        status(p.make_writer<mmt::msg::NodeStatus>(dds::topic::kStatus, dds::profile::kStatusWriter)) {}
  std::unique_ptr<dds::Writer<mmt::msg::SceneInfo>> scene;
  std::unique_ptr<dds::Writer<mmt::msg::ObjectDescriptor>> objects;
  std::unique_ptr<dds::Writer<mmt::msg::ObjectPose>> poses;
  std::unique_ptr<dds::Writer<mmt::msg::ObjectPose>> truth;
  std::unique_ptr<dds::Writer<mmt::msg::NodeStatus>> status;
};

// What the run tracks: the environment frame (from the first frame's floor), the set of tracks of the run
// (start-up, loss and re-detection: tracking/track_set.hpp) and what the node keeps beside each track.
struct TrackedScene {
  std::optional<Frame> first;
  Pose sensor_in_env;
  std::optional<TrackSet> set;     // made once the floor is known
  std::vector<NodeTrack> tracks;   // one per track of `set`, same index
  nlohmann::json detection;        // the first object's detection, when it was detected
};

nlohmann::json detection_json(const ObjectDetection& found, Symmetry symmetry, const std::optional<Pose>& truth) {
  const Detection& det = found.detection;
  nlohmann::json j = {{"size_m", {det.box.size.x(), det.box.size.y(), det.box.size.z()}},
                      {"size_error_mm", det.size_error_m * 1e3},
                      {"size_matches", det.size_matches},
                      {"clusters", det.candidates}};
  if (truth) {  // evaluation only: how far detection (a mesh: its fit) was from the truth
    j["position_error_mm"] = translation_distance(found.pose, *truth) * 1e3;
    j["rotation_error_deg"] = symmetric_rotation_angle(found.pose, *truth, symmetry) * 180.0 / M_PI;
  }
  return j;
}

// Stage 1: the floor (RANSAC) fixes the environment frame; each object's first pose comes from detection, or
// from the source's truth only with --init truth (evaluation runs).
TrackedScene initial_poses(const ControlledConfig& c, FrameSource& source, Preprocessor& pre) {
  TrackedScene st;
  st.first = source.next();
  if (!st.first) throw RuntimeError("the source " + source.description() + " delivered no frame");
  const Frame& first = *st.first;
  if (!pre.learn(*first.cloud)) throw RuntimeError("no floor plane found in the first frame; the floor must be visible");
  const FloorRemoval& floor = pre.floor();
  st.sensor_in_env = sensor_in_environment(floor.floor(), c.env_origin_in_sensor);
  if (c.init == InitMode::Truth && !first.truth_in_sensor)
    throw ConfigError("--init truth: the source " + source.description() + " gives no truth; use --init detect");
  const std::vector<FurtherObject> further = source.further_objects();
  TrackSet& set = st.set.emplace(TrackSetConfig{c.tracker, c.detection, kOtherObjectMarginM, kObjectId},
                                 floor.floor(), floor.cut_height_m());
  const Intrinsics& in = source.intrinsics();
  // The node's side of the track just added: a mesh as the master models it, and a still object's known truth.
  const auto added = [&](const std::optional<Pose>& static_truth) {
    NodeTrack& n = st.tracks.emplace_back();
    const Track& t = set.tracks().back();
    if (t.entry.geometry) n.model = convex_parts(*t.entry.geometry, kMaxHullPoints, kMaxParts);
    n.static_truth_in_sensor = static_truth;
  };
  if (c.init == InitMode::Truth) {
    set.add(c.object_entry, *first.truth_in_sensor, "truth");
  } else {
    const ObjectDetection found = set.detect_start(c.object_entry, *first.cloud, in);
    st.detection = detection_json(found, set.tracks().back().symmetry(), first.truth_in_sensor);
  }
  added(std::nullopt);
  for (std::size_t k = 0; k < c.more_objects.size(); ++k) {
    set.detect_start(c.more_objects[k], *first.cloud, in);
    // five-objects renders the listed objects as its still ones, in order: their truth is known.
    const bool known = c.synthetic.scenario == Scenario::FiveObjects && k < further.size();
    added(known ? further[k].truth_in_sensor : std::nullopt);
  }
  // Objects the source knows of beside the first (two-objects' second box), unless --object listed them.
  for (const FurtherObject& f : c.more_objects.empty() ? further : std::vector<FurtherObject>{}) {
    ObjectEntry box = c.object_entry;  // the first object's material
    box.dimensions_m = f.size_m;
    box.name = f.name.empty() ? format_box(box.dimensions_m) : f.name;
    box.geometry = f.mesh;
    box.symmetry = f.symmetry;
    box.mesh.clear();
    if (c.init == InitMode::Truth && f.truth_in_sensor)
      set.add(box, *f.truth_in_sensor, "truth");
    else
      set.detect_start(box, *first.cloud, in);
    added(f.truth_in_sensor);
  }
  return st;
}

// One mmt/objects instance: the library's parameters at revision 0, the latest sent estimate after.
mmt::msg::ObjectDescriptor descriptor(const Track& t, const NodeTrack& n, const Pose& sensor_in_env) {
  mmt::msg::ObjectDescriptor d;
  d.object_id(t.id);
  d.name(t.entry.name);
  d.shape(n.model.parts.empty()       ? mmt::msg::SHAPE_BOX
          : n.model.parts.size() == 1 ? mmt::msg::SHAPE_CONVEX_HULL
                                      : mmt::msg::SHAPE_COMPOUND);
  d.box_size(dds::to_wire(t.entry.dimensions_m));
  for (const auto& part : n.model.parts) {
    for (const auto& p : part) d.hull_points().push_back(dds::to_wire(p));
    if (n.model.parts.size() > 1) d.part_sizes().push_back(static_cast<std::uint16_t>(part.size()));
  }
  d.mass(n.deadband ? n.deadband->sent_mass_kg() : t.entry.mass_kg);
  d.friction(n.deadband ? n.deadband->sent_friction() : t.entry.friction);
  d.restitution(t.entry.restitution);
  d.initial_pose(dds::to_wire(sensor_in_env * t.start_in_sensor));
  d.stamp_ns(wall_now_ns());
  d.initial_pose_source(t.init);
  d.model_revision(n.model_revision);
  const Symmetry sym = t.symmetry();
  d.symmetry(sym == Symmetry::None    ? mmt::msg::SYMMETRY_NONE
             : sym == Symmetry::Axial ? mmt::msg::SYMMETRY_AXIAL
                                      : mmt::msg::SYMMETRY_BOX);
  return d;
}

// Learned parameters: each new estimate passes the perceptual deadband; one that would be felt re-publishes the
// object's descriptor with the next model revision (KEEP_LAST 1, transient-local: late joiners get the latest).
void publish_model_updates(TrackedScene& st, const Slave& slave, Writers& out) {
  for (std::size_t k = 0; k < st.tracks.size(); ++k) {
    NodeTrack& n = st.tracks[k];
    const Track& t = st.set->tracks()[k];
    if (!n.deadband) continue;
    const std::optional<SlaveEstimate> e = slave.estimate(static_cast<int>(k));
    if (!e || e->parameters.samples == n.offered_samples) continue;
    n.offered_samples = e->parameters.samples;
    if (!n.deadband->offer(e->parameters)) continue;
    ++n.model_revision;
    out.objects->write(descriptor(t, n, st.sensor_in_env));
    log::info("object %u: learned friction %.3f (confidence %.2f), mass %.3f kg (%.2f); model revision %u sent",
              t.id, e->parameters.friction, e->parameters.friction_confidence, e->parameters.mass_kg,
              e->parameters.mass_confidence, n.model_revision);
  }
}

// Stage 2: mmt/scene and one mmt/objects instance per tracked object (reliable, transient-local).
void announce(const FrameSource& source, const Preprocessor& pre, const TrackedScene& st, Writers& out) {
  const Intrinsics& in = source.intrinsics();
  mmt::msg::SceneInfo info;
  info.run_id(std::to_string(wall_now_ns()));
  info.source(source.description());
  info.stamp_ns(wall_now_ns());
  info.floor_in_sensor(dds::to_wire(pre.floor().floor()));
  info.sensor_in_environment(dds::to_wire(st.sensor_in_env));
  mmt::msg::CameraIntrinsics ci;
  ci.width(static_cast<std::uint32_t>(in.width));
  ci.height(static_cast<std::uint32_t>(in.height));
  ci.fx(in.fx);
  ci.fy(in.fy);
  ci.cx(in.cx);
  ci.cy(in.cy);
  ci.fps(in.fps);
  info.intrinsics(ci);
  info.pose_rate_hz(in.fps);
  out.scene->write(info);
  for (std::size_t k = 0; k < st.tracks.size(); ++k)
    out.objects->write(descriptor(st.set->tracks()[k], st.tracks[k], st.sensor_in_env));
}

// Stage 3: acquisition and preprocessing at the source rate on their own thread; the tracker takes the latest.
class Acquisition {
 public:
  Acquisition(const ControlledConfig& c, FrameSource& source, Preprocessor& pre, Recorder* recorder,
              const Slave* slave)
      : c_(c), source_(source), pre_(pre), recorder_(recorder), slave_(slave),
        log_(c.common.log_dir, "acquisition", "frame,capture_ns,preprocess_ms,roi_ms,floor_ms,voxel_ms,object_points,"
                                              "replaced_unread") {}

  //! Runs on its own thread until the source ends, a limit, a signal or abort(); never throws (the error is
  //! kept for error()).
  void run(Frame first, Nanos end) {
    set_thread_name("mmt-acquire");
    try {
      MonotonicClock clock;
      RateLoop loop(clock, from_seconds(1.0 / source_.intrinsics().fps));
      loop.start();
      process(first);
      for (std::uint64_t i = 1; !stopping(); ++i) {
        if (c_.fast) {
          while (taken.load() < acquired.load() && !stopping()) std::this_thread::sleep_for(std::chrono::microseconds(200));
        } else if (!source_.self_paced()) {
          loop.wait();
        }
        if (c_.frames > 0 && i >= c_.frames) break;
        if (end > 0 && mono_now_ns() >= end) break;
        std::optional<Frame> frame = source_.next();
        if (!frame) break;  // a recording ended
        process(*frame);
      }
    } catch (const ConfigError& e) {  // e.g. a recording's frame is malformed: the user can fix that
      error_ = std::string("acquisition: ") + e.what();
      config_error_ = true;
    } catch (const std::exception& e) {
      error_ = std::string("acquisition: ") + e.what();
    } catch (...) {
      error_ = "acquisition: unknown exception";
    }
    slot.close();
  }
  void abort() { abort_ = true; }
  //! After the thread joined: why it stopped on an error (empty when it did not).
  const std::string& error() const { return error_; }
  bool config_error() const { return config_error_; }

  LatestSlot<Prepared> slot;
  std::atomic<std::uint64_t> acquired{0}, dropped{0};
  std::atomic<std::uint64_t> taken{0};      // --fast: the acquisition waits for the tracker
  Histogram preprocess_ns, roi_ns, floor_ns, voxel_ns;  // this thread only; read after join

 private:
  bool stopping() const { return stop_requested() || abort_.load(); }
  void process(Frame& frame) {
    if (frame.capture_ns == 0) frame.capture_ns = wall_now_ns();
    if (recorder_) recorder_->write(frame);
    const Nanos t0 = mono_now_ns();
    Prepared p;
    p.seq = frame.seq;
    p.capture_ns = frame.capture_ns;
    p.truth_in_sensor = frame.truth_in_sensor;
    if (slave_) p.tool = slave_->reading();
    p.frame = frame.cloud;
    p.object = std::make_shared<Cloud>();
    StageTimes stages;
    pre_.process(*frame.cloud, *p.object, stages);
    preprocess_ns.record(mono_now_ns() - t0);
    roi_ns.record(stages.roi_ns);
    floor_ns.record(stages.floor_ns);
    voxel_ns.record(stages.voxel_ns);
    acquired.fetch_add(1);
    const std::size_t points = p.object->size();
    const bool replaced = slot.put(std::move(p));  // the tracker had not taken the previous frame: it is dropped
    if (replaced) dropped.fetch_add(1);
    if (log_.enabled())  // --log DIR: one row per acquired frame
      log_.row("%llu,%lld,%.3f,%.3f,%.3f,%.3f,%zu,%d", static_cast<unsigned long long>(frame.seq),
               static_cast<long long>(frame.capture_ns), to_millis(mono_now_ns() - t0), to_millis(stages.roi_ns),
               to_millis(stages.floor_ns), to_millis(stages.voxel_ns), points, replaced ? 1 : 0);
  }

  const ControlledConfig& c_;
  FrameSource& source_;
  Preprocessor& pre_;
  Recorder* recorder_;
  const Slave* slave_;
  CsvLog log_;
  std::atomic<bool> abort_{false};
  std::string error_;
  bool config_error_ = false;
};

// Stage 4: one tracking step over every object of a frame; publishes poses and (when known) the truth.
class TrackingStep {
 public:
  TrackingStep(TrackedScene& st, const Intrinsics& in, Writers& out, double tool_radius_m, Slave* slave,
               const std::string& log_dir)
      : st_(st), in_(in), out_(out), tool_radius_m_(tool_radius_m), slave_(slave),
        log_(log_dir, "tracking",
             "frame,capture_ns,object_id,x,y,z,qw,qx,qy,qz,vx,vy,vz,quality,particles,points,track_ms,lost") {}

  //! Returns the first object's result (the view, the status and the particle statistics follow it).
  TrackResult run(const Prepared& item, std::optional<double>& error_mm) {
    TrackResult first;
    const Cloud* all = item.object.get();
    if (item.tool) {  // the slave's tool is no object: its points go before any tracker sees them
      ToolRegion tool;
      const Pose env_in_sensor = st_.sensor_in_env.inverse();
      tool.centre = env_in_sensor * item.tool->position;
      tool.up = env_in_sensor.orientation * Eigen::Vector3d::UnitZ();
      tool.radius_m = tool_radius_m_;
      points_outside_tool(*item.object, tool, kToolMarginM, without_tool_);
      all = &without_tool_;
    }
    for (std::size_t k = 0; k < st_.tracks.size(); ++k) {
      const TrackResult tr = track_one(k, item, *all, k == 0 ? &error_mm : nullptr);
      if (k == 0) first = tr;
    }
    return first;
  }

 private:
  // One object of a frame: its track's step (re-detection while lost, else the tracker, and loss monitoring);
  // then contact fusion, publishing, evaluation.
  TrackResult track_one(std::size_t k, const Prepared& item, const Cloud& all, std::optional<double>* error_mm) {
    const Track& t = st_.set->tracks()[k];
    NodeTrack& n = st_.tracks[k];
    const Nanos t0 = mono_now_ns();
    // Touched by the slave's tool (its own force sensor, the contact fusion's threshold): it may move any moment.
    const bool touched = item.tool && item.tool->contact_id == static_cast<int>(t.id) &&
                         item.tool->contact_force.norm() > ContactFusionConfig{}.min_force_n;
    const TrackStep step = st_.set->step(k, all, item.frame.get(), in_, item.capture_ns, item.seq, touched);
    if (step.updated) n.track_ns.record(step.update_ns);
    const TrackResult& tr = step.result;
    Pose pose_env = st_.sensor_in_env * tr.pose_in_sensor;
    if (item.tool)
      pose_env.position += n.contact.update(item.tool->position, item.tool->contact_force, item.tool->contact_id,
                                            t.id, pose_env, t.entry.dimensions_m, tool_radius_m_, item.capture_ns);
    // The tracker's own motion state, turned into the environment frame; none while lost.
    const bool lost = step.lost;
    const Eigen::Quaterniond& r = st_.sensor_in_env.orientation;
    const Eigen::Vector3d v = lost ? Eigen::Vector3d::Zero() : Eigen::Vector3d(r * tr.velocity);
    const Eigen::Vector3d w = lost ? Eigen::Vector3d::Zero() : Eigen::Vector3d(r * tr.spin);
    if (out_.poses->write(make_pose_sample(t.id, item.seq, item.capture_ns, pose_env, v, w, tr.quality)))
      ++n.published;
    if (log_.enabled())  // --log DIR: one row per object and frame (environment frame)
      log_.row("%llu,%lld,%u,%.6f,%.6f,%.6f,%.8f,%.8f,%.8f,%.8f,%.5f,%.5f,%.5f,%.4f,%d,%zu,%.3f,%d",
               static_cast<unsigned long long>(item.seq), static_cast<long long>(item.capture_ns), t.id,
               pose_env.position.x(), pose_env.position.y(), pose_env.position.z(), pose_env.orientation.w(),
               pose_env.orientation.x(), pose_env.orientation.y(), pose_env.orientation.z(), v.x(), v.y(), v.z(),
               tr.quality, tr.particles, step.points->size(), to_millis(mono_now_ns() - t0), lost ? 1 : 0);
    // The slave's estimator learns only while the tracker sees the box slide (its horizontal speed over the
    // last 0.2 s of tracked positions).
    if (slave_ && !lost && horizontal_speed(n, pose_env.position, item.capture_ns) > kMovingSpeedMPerS)
      slave_->observe_motion(static_cast<int>(k), item.capture_ns);
    const std::optional<Pose> truth = k == 0 ? item.truth_in_sensor : n.static_truth_in_sensor;
    if (truth) evaluate(t, n, item, pose_env, *truth, lost ? nullptr : error_mm, !lost);
    return tr;
  }

  // Evaluation only: the truth goes out on its own topic and into the error statistics, never into a tracker.
  // While the object is lost its held pose is no estimate: the truth still goes out, no error is recorded. The
  // rotation error leaves out what the object's symmetry hides (a can's spin), as the master's evaluation does.
  void evaluate(const Track& t, NodeTrack& n, const Prepared& item, const Pose& pose_env, const Pose& truth_in_sensor,
                std::optional<double>* error_mm, bool record) {
    const Pose truth_env = st_.sensor_in_env * truth_in_sensor;
    n.truth_velocity.update(truth_env, item.capture_ns);
    out_.truth->write(make_pose_sample(t.id, item.seq, item.capture_ns, truth_env, n.truth_velocity.linear(),
                                       n.truth_velocity.angular(), 1.0));
    if (!record) return;
    const double err_mm = translation_distance(pose_env, truth_env) * 1e3;
    n.error_um.record(static_cast<std::int64_t>(err_mm * 1e3));
    const double err_deg = symmetric_rotation_angle(pose_env, truth_env, t.symmetry()) * 180.0 / M_PI;
    n.error_udeg.record(static_cast<std::int64_t>(err_deg * 1e6));
    if (error_mm) *error_mm = err_mm;
  }

  // The horizontal speed between the oldest kept position and this one, m/s (0 until the window has filled).
  static double horizontal_speed(NodeTrack& t, const Eigen::Vector3d& p, Nanos stamp) {
    const std::size_t n = t.recent_m.size();
    const std::size_t slot = t.recent_count % n;
    const std::size_t oldest = t.recent_count >= n ? slot : 0;
    const Eigen::Vector3d from = t.recent_m[oldest];
    const Nanos from_ns = t.recent_ns[oldest];
    const bool full = t.recent_count >= n;
    t.recent_m[slot] = p;
    t.recent_ns[slot] = stamp;
    ++t.recent_count;
    if (!full || stamp <= from_ns) return 0.0;
    const Eigen::Vector3d d = p - from;
    return std::hypot(d.x(), d.y()) / to_seconds(stamp - from_ns);
  }

  static constexpr double kToolMarginM = 0.01;  // the tool's points: within this of its sphere or rod
  static constexpr double kMovingSpeedMPerS = 0.01;  // a tracked box slower than this is not sliding

  TrackedScene& st_;
  const Intrinsics& in_;
  Writers& out_;
  double tool_radius_m_;
  Slave* slave_;
  CsvLog log_;
  Cloud without_tool_;
};

std::uint64_t poses_published(const TrackedScene& st) {
  std::uint64_t n = 0;
  for (const NodeTrack& t : st.tracks) n += t.published;
  return n;
}

// Stage 5: mmt/status, every status period and once more after a fault (`fault` names it).
void publish_status(Writers& out, std::uint64_t seq, Nanos start, std::uint64_t tracked, const Histogram& track_ns,
                    const Acquisition& acq, const TrackedScene& st, double quality, const std::string& fault) {
  mmt::msg::NodeStatus s;
  s.node("controlled");
  s.seq(seq);
  s.stamp_ns(wall_now_ns());
  s.uptime_s(to_seconds(mono_now_ns() - start));
  std::string lost;
  for (const Track& t : st.set->tracks())
    if (t.loss.lost()) lost += (lost.empty() ? "lost (re-detecting): object " : ", ") + std::to_string(t.id);
  s.health(!fault.empty()                   ? mmt::msg::HEALTH_FAULT
           : quality > 0.3 && lost.empty() ? mmt::msg::HEALTH_OK
                                           : mmt::msg::HEALTH_DEGRADED);
  s.loop_rate_hz(static_cast<double>(tracked) / std::max(1e-9, to_seconds(mono_now_ns() - start)));
  s.processing_ms_mean(track_ns.mean() * 1e-6);
  s.processing_ms_p99(static_cast<double>(track_ns.quantile(0.99)) * 1e-6);
  s.samples_in(acq.acquired.load());
  s.samples_out(poses_published(st));
  s.samples_rejected(acq.dropped.load());
  s.deadline_misses(out.poses->health().deadline_missed);
  const std::string message = !fault.empty() ? fault : lost;
  if (!message.empty()) s.message(message.substr(0, 127));
  out.status->write(s);
}

// Stage 6: the summary (README "Summary JSON").
nlohmann::json summary_json(const ControlledConfig& c, const FrameSource& source, const Preprocessor& pre,
                            const TrackedScene& st, const Acquisition& acq, const Histogram& track_ns,
                            const Histogram& particles, std::uint64_t tracked, double elapsed, const Writers& out,
                            const dds::Participant& participant, const Recorder* recorder) {
  nlohmann::json j;
  j["node"] = "controlled";
  j["source"] = source.description();
  j["scenario"] = scenario_name(c.synthetic.scenario);
  j["object"] = c.object_entry.name;
  j["tracker"] = st.set->tracks().front().tracker->name();
  j["duration_s"] = elapsed;
  j["frames"] = acq.acquired.load();
  j["frames_tracked"] = tracked;
  j["frames_dropped"] = acq.dropped.load();
  nlohmann::json objects = nlohmann::json::array();
  bool any_truth = false, any_detection = false;
  for (std::size_t k = 0; k < st.tracks.size(); ++k) {
    const Track& t = st.set->tracks()[k];
    const NodeTrack& n = st.tracks[k];
    nlohmann::json o = {{"id", t.id}, {"name", t.entry.name}, {"poses_published", n.published}, {"init", t.init}};
    nlohmann::json windows = nlohmann::json::array();
    for (const auto& w : t.loss.windows()) windows.push_back({{"lost_at_frame", w.from_frame}, {"found_at_frame", w.to_frame}});
    o["lost"] = {{"events", t.loss.windows().size()}, {"frames", t.loss.lost_frames()}, {"windows", windows}};
    if (c.slave)
      o["contact_fusion"] = {{"frames", n.contact.contact_frames()},
                             {"offset_mm", {n.contact.offset().x() * 1e3, n.contact.offset().y() * 1e3,
                                            n.contact.offset().z() * 1e3}}};
    (std::string(t.init) == "truth" ? any_truth : any_detection) = true;
    if (n.track_ns.count() > 0) o["tracking_ms"] = stats_json(n.track_ns, 1e-6);
    if (n.error_um.count() > 0) {
      o["error_mm"] = stats_json(n.error_um, 1e-3);
      o["error_deg"] = stats_json(n.error_udeg, 1e-6);  // what the object's symmetry hides left out
    }
    objects.push_back(o);
  }
  j["init"] = any_truth && any_detection ? "mixed" : any_truth ? "truth" : "detection";
  j["poses_published"] = poses_published(st);  // of every tracked object
  j["objects"] = objects;
  j["tracking_rate_hz"] = static_cast<double>(tracked) / std::max(elapsed, 1e-9);
  j["tracking_ms"] = stats_json(track_ns, 1e-6);
  j["preprocess_ms"] = stats_json(acq.preprocess_ns, 1e-6);
  j["preprocess_stages_ms"] = {{"roi", stats_json(acq.roi_ns, 1e-6)},
                               {"floor", stats_json(acq.floor_ns, 1e-6)},
                               {"voxel", stats_json(acq.voxel_ns, 1e-6)}};
  if (!st.detection.is_null()) j["detection"] = st.detection;
  if (recorder) j["recorded"] = {{"dir", c.record_dir}, {"frames", recorder->frames_written()}};
  j["particles"] = stats_json(particles, 1.0);
  if (st.tracks.front().error_um.count() > 0) {  // the first object's, as in every scenario
    j["error_mm"] = objects.front()["error_mm"];
    j["error_deg"] = objects.front()["error_deg"];
  }
  j["leaf_mm"] = c.tracker.leaf_m * 1e3;
  const FloorRemoval& floor = pre.floor();
  j["floor"] = {{"normal_in_sensor", {floor.floor().normal.x(), floor.floor().normal.y(), floor.floor().normal.z()}},
                {"cut_height_mm", floor.cut_height_m() * 1e3}};
  j["dds"] = {{"domain", participant.domain_id()}, {"qos_file", participant.qos_file()},
              {"reannouncements", participant.reannouncements()},
              {"pose_subscribers", out.poses->matched()}};
  j["poses_deadline_missed"] = out.poses->health().deadline_missed;
  if (c.common.netem) j["netem"] = netem::netem_json(*c.common.netem, *participant.netem_stats());
  return j;
}

// The recording's last frames reach the disk; what went wrong, or nothing.
std::string flush_recording(Recorder& recorder) {
  try {
    recorder.flush();
    return "";
  } catch (const std::exception& e) {
    return std::string("recording: ") + e.what();
  }
}

// Estimation: the remote world's boxes are the first tracks, in order; each gets its deadband, starting from what
// the master models now (the library's values).
void arm_deadbands(TrackedScene& st, const RemoteWorld& world, const DeadbandConfig& config) {
  for (int k = 0; k < world.box_count() && k < static_cast<int>(st.tracks.size()); ++k) {
    const ObjectEntry& e = st.set->tracks()[static_cast<std::size_t>(k)].entry;
    st.tracks[static_cast<std::size_t>(k)].deadband.emplace(config, e.friction, e.mass_kg);
  }
}

// The summary's `estimation`: per box of the remote world, what was learned and what was sent.
nlohmann::json estimation_json(const TrackedScene& st, const Slave& slave) {
  nlohmann::json list = nlohmann::json::array();
  for (std::size_t k = 0; k < st.tracks.size(); ++k) {
    const Track& t = st.set->tracks()[k];
    const NodeTrack& n = st.tracks[k];
    if (!n.deadband) continue;
    const SlaveEstimate e = slave.estimate(static_cast<int>(k)).value_or(SlaveEstimate{});
    const bool any = e.parameters.samples > 0;
    list.push_back({{"id", t.id},
                    {"friction", any ? e.parameters.friction : t.entry.friction},
                    {"mass_kg", any ? e.parameters.mass_kg : t.entry.mass_kg},
                    {"friction_confidence", e.parameters.friction_confidence},
                    {"mass_confidence", e.parameters.mass_confidence},
                    {"friction_sigma", e.parameters.friction_sigma},
                    {"mass_sigma_kg", e.parameters.mass_sigma_kg},
                    {"prior_friction", t.entry.friction},
                    {"prior_mass_kg", t.entry.mass_kg},
                    {"samples", e.parameters.samples},
                    {"sliding_s", e.sliding_s},
                    {"updates_sent", n.deadband->sent()},
                    {"updates_suppressed", n.deadband->suppressed()},
                    {"model_revision", n.model_revision},
                    {"converged_after_s", e.converged_after_s >= 0.0 ? nlohmann::json(e.converged_after_s)
                                                                      : nlohmann::json(nullptr)}});
  }
  return list;
}

// The remote world of --scenario teleop: the scene's box as a dynamic body with the world's own parameters.
std::unique_ptr<RemoteWorld> make_remote_world(const ControlledConfig& c) {
  if (c.synthetic.scenario != Scenario::Teleop || c.source != "synthetic") return nullptr;
  RemoteBox box;
  box.id = kObjectId;
  box.size_m = c.box_size_m;
  box.mass_kg = c.object_entry.mass_kg * c.world_mass_scale;
  box.friction = c.world_friction >= 0.0 ? c.world_friction : c.object_entry.friction;
  box.pose = SyntheticScene(c.synthetic).box_in_world(0.0);
  RemoteWorldConfig wc;
  wc.tool_radius_m = c.tool_radius_m;
  wc.tool_mass_kg = c.slave_config.impedance.tool_mass_kg;
  wc.step_s = 1.0 / c.slave_config.rate_hz;
  return std::make_unique<RemoteWorld>(wc, std::vector<RemoteBox>{box});
}

// The slave's configuration with the estimator's priors: the library's values of the world's box.
SlaveConfig slave_config(const ControlledConfig& c) {
  SlaveConfig sc = c.slave_config;
  sc.priors.clear();
  FrictionMassConfig prior;
  prior.prior_friction = c.object_entry.friction;
  prior.prior_mass_kg = c.object_entry.mass_kg;
  sc.priors.push_back(prior);
  return sc;
}

// What the synthetic Kinect sees of the remote world now: its boxes, and the tool when a slave holds one.
SyntheticSource::LiveWorld live_view(const RemoteWorld* world, bool with_tool) {
  if (!world) return {};
  return [world, with_tool] {
    const WorldSnapshot s = world->snapshot();
    SyntheticScene::LiveWorld live;
    for (int i = 0; i < s.boxes; ++i) {
      const auto& e = s.box_size[static_cast<std::size_t>(i)];
      live.boxes.emplace_back(s.box(i), Eigen::Vector3d(e[0], e[1], e[2]));
    }
    if (with_tool) live.tool = s.tool_position();
    live.tool_radius_m = s.tool_radius_m;
    return live;
  };
}

// Evaluation: how far each box of the remote world moved over the run (its truth, start to end).
nlohmann::json world_json(const RemoteWorld& world, const std::vector<Pose>& start) {
  nlohmann::json objects = nlohmann::json::array();
  for (int i = 0; i < world.box_count(); ++i) {
    const Pose end = world.box_pose(i);
    const Pose& s0 = start[static_cast<std::size_t>(i)];
    objects.push_back({{"id", kObjectId + static_cast<std::uint32_t>(i)},
                       {"displacement_m", (end.position - s0.position).norm()},
                       {"displacement_x_m", end.position.x() - s0.position.x()},
                       {"rotation_deg", Eigen::AngleAxisd(end.orientation * s0.orientation.conjugate()).angle() * 180.0 / M_PI}});
  }
  return {{"objects", objects}};
}

}  // namespace

nlohmann::json run_controlled(const ControlledConfig& c) {
  // The source first: a missing device or recording is a configuration error, reported before DDS starts.
  std::unique_ptr<RemoteWorld> world = make_remote_world(c);
  std::unique_ptr<FrameSource> source = make_source(c, live_view(world.get(), c.slave));
  dds::Participant participant(c.common.qos_file, c.common.domain,
                               {.netem = c.common.netem,
                                .interface_address = c.common.interface_address,
                                .discovery_server = c.common.discovery_server});
  Writers out(participant);
  std::unique_ptr<Slave> slave = c.slave ? std::make_unique<Slave>(slave_config(c), *world, participant) : nullptr;
  std::vector<Pose> world_start;
  for (int i = 0; world && i < world->box_count(); ++i) world_start.push_back(world->box_pose(i));
  const Intrinsics in = source->intrinsics();
  Preprocessor pre(PreprocessConfig{c.tracker.leaf_m, c.roi, c.floor});
  std::unique_ptr<Recorder> recorder;
  if (!c.record_dir.empty()) recorder = std::make_unique<Recorder>(c.record_dir, in);
  std::unique_ptr<ControlledView> view;
  if (c.view.enabled()) view = std::make_unique<ControlledView>(c.view, in, c.box_size_m, c.tracker.leaf_m);

  TrackedScene st = initial_poses(c, *source, pre);
  announce(*source, pre, st, out);
  std::string names;
  for (const Track& t : st.set->tracks()) names += (names.empty() ? "" : ", ") + t.entry.name;
  const FloorRemoval& floor = pre.floor();
  log::info("floor normal (sensor) = [%.3f %.3f %.3f], cut at %.1f mm; tracking %s with %s (first pose from %s)",
            floor.floor().normal.x(), floor.floor().normal.y(), floor.floor().normal.z(),
            floor.cut_height_m() * 1e3, names.c_str(), st.set->tracks().front().tracker->name().c_str(),
            st.set->tracks().front().init);

  const Nanos start = mono_now_ns();
  const Nanos end = c.common.duration_s > 0 ? start + from_seconds(c.common.duration_s) : 0;
  Acquisition acq(c, *source, pre, recorder.get(), slave.get());
  std::atomic<bool> stop_slave{false};
  std::thread slave_thread;
  if (slave) slave_thread = std::thread([&] { slave->run(stop_slave); });
  std::thread acquisition([&] { acq.run(std::move(*st.first), end); });

  // Tracking on this thread. An exception here must not leave the acquisition thread running (std::thread
  // would terminate the process): it is caught, the acquisition stopped, and the run ends with the reason.
  TrackingStep step(st, in, out, c.tool_radius_m, slave.get(), c.common.log_dir);
  if (slave && c.slave_config.estimation) arm_deadbands(st, *world, c.deadband);
  Histogram track_ns, particles;
  std::uint64_t tracked = 0, status_seq = 0;
  double quality = 1.0;
  std::string fault;
  try {
    Nanos next_status = mono_now_ns();
    while (true) {
      auto item = acq.slot.take(std::chrono::milliseconds(100));
      if (!item) {
        if (acq.slot.closed()) break;
        continue;
      }
      acq.taken.fetch_add(1);
      const Nanos t0 = mono_now_ns();
      std::optional<double> error_mm;
      const TrackResult r = step.run(*item, error_mm);
      if (slave) publish_model_updates(st, *slave, out);
      const Nanos track_time = mono_now_ns() - t0;
      track_ns.record(track_time);
      ++tracked;
      particles.record(r.particles);
      quality = r.quality;
      if (view)
        view->offer({item->frame, item->object, r.pose_in_sensor, item->truth_in_sensor, item->capture_ns,
                     static_cast<double>(tracked) / to_seconds(mono_now_ns() - start), to_millis(track_time),
                     r.particles, error_mm});
      if (mono_now_ns() >= next_status) {
        next_status += from_seconds(c.status_period_s);
        publish_status(out, status_seq++, start, tracked, track_ns, acq, st, quality, "");
      }
    }
  } catch (const std::exception& e) {
    fault = std::string("tracking: ") + e.what();
  }
  acq.abort();
  acquisition.join();
  stop_slave = true;
  if (slave_thread.joinable()) slave_thread.join();
  const bool config_fault = fault.empty() && acq.config_error();
  if (fault.empty()) fault = acq.error();
  if (fault.empty() && slave) fault = slave->error();
  if (recorder && fault.empty()) fault = flush_recording(*recorder);
  if (!fault.empty()) publish_status(out, status_seq++, start, tracked, track_ns, acq, st, quality, fault);

  const double elapsed = to_seconds(mono_now_ns() - start);
  // After the run's clock stops: the final render and the PNG are not tracking time.
  const std::optional<view::ViewStats> view_stats = view ? std::optional(view->stop()) : std::nullopt;
  nlohmann::json j = summary_json(c, *source, pre, st, acq, track_ns, particles, tracked, elapsed, out, participant,
                                  recorder.get());
  if (view_stats) j["view"] = view::view_json(*view_stats);
  if (slave) j["slave"] = slave->summary();
  if (slave && c.slave_config.estimation) j["estimation"] = estimation_json(st, *slave);
  if (world) j["world"] = world_json(*world, world_start);
  if (!fault.empty()) {
    j["error"] = fault;
    j["error_kind"] = config_fault ? "config" : "runtime";  // main exits 2 or 1
  }
  return j;
}

}  // namespace mmt::controlled
