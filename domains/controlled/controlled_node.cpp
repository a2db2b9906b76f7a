#include "domains/controlled/controlled_node.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <sstream>
#include <thread>

#include "common/dds/convert.hpp"
#include "common/dds/names.hpp"
#include "common/dds/participant.hpp"
#include "common/error.hpp"
#include "common/latest.hpp"
#include "common/log.hpp"
#include "common/rate_loop.hpp"
#include "common/signals.hpp"
#include "common/summary.hpp"
#include "common/thread.hpp"
#include "domains/controlled/sources/freenect_source.hpp"
#include "domains/controlled/sources/openni_source.hpp"
#include "domains/controlled/sources/pcd_sequence.hpp"
#include "domains/controlled/synthetic_source.hpp"
#include "domains/controlled/view.hpp"

namespace mmt::controlled {
namespace {

constexpr std::uint32_t kObjectId = 1;
constexpr double kOtherObjectMarginM = 0.02;  // around another tracked box, points are that box's

struct Prepared {
  std::uint64_t seq = 0;
  Nanos capture_ns = 0;
  Cloud::Ptr frame;   // the organized frame, for trackers' visibility tests
  Cloud::Ptr object;
  std::optional<Pose> truth_in_sensor;
};

// Finite-difference velocity of a pose between capture stamps, exponentially smoothed with weight `alpha` on the
// newest difference (1 = no smoothing).
class VelocityEstimator {
 public:
  explicit VelocityEstimator(double alpha) : alpha_(alpha) {}
  void update(const Pose& pose, Nanos stamp) {
    if (has_last_ && stamp > last_stamp_) {
      const double dt = to_seconds(stamp - last_stamp_);
      const Eigen::Vector3d v = (pose.position - last_.position) / dt;
      const Eigen::AngleAxisd aa(pose.orientation * last_.orientation.conjugate());
      Eigen::Vector3d w = aa.axis() * aa.angle() / dt;
      if (aa.angle() > M_PI) w = aa.axis() * (aa.angle() - 2 * M_PI) / dt;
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

// One tracked object: its tracker, the estimators of its velocities, its statistics, and its share of the frame.
struct Track {
  std::uint32_t id = 0;
  ObjectEntry entry;  // name, edges (longest first) and material
  std::unique_ptr<Tracker> tracker;
  std::optional<Pose> static_truth_in_sensor;  // an object whose truth the source knows only once (it never moves)
  Pose start_in_sensor;
  VelocityEstimator velocity{0.5}, truth_velocity{1.0};
  Histogram error_um, error_udeg;
  std::uint64_t published = 0;
  Cloud input;  // the frame's object points less those inside the other tracked boxes (capacity reused)
};

}  // namespace

std::unique_ptr<FrameSource> make_source(const ControlledConfig& c) {
  const auto after = [&](const char* prefix) { return c.source.substr(std::string(prefix).size()); };
  if (c.source == "synthetic") return std::make_unique<SyntheticSource>(c.synthetic);
  if (c.source.rfind("pcd:", 0) == 0 && c.source.size() > 4)
    return std::make_unique<PcdSource>(PcdSourceConfig{after("pcd:")});
  if (c.source == "openni") return std::make_unique<OpenNiSource>(OpenNiConfig{});
  if (c.source.rfind("openni:", 0) == 0) return std::make_unique<OpenNiSource>(OpenNiConfig{after("openni:")});
  if (c.source == "freenect") return std::make_unique<FreenectSource>(FreenectConfig{});
  throw ConfigError("unknown source '" + c.source + "'; use synthetic, pcd:DIR, openni[:URI] or freenect");
}

Eigen::Vector3d parse_box_object(const std::string& spec) {
  const std::string fix = "; use box:LxWxH in metres, e.g. box:0.21x0.09x0.06";
  if (spec.rfind("box:", 0) != 0) throw ConfigError("--object '" + spec + "': unknown object" + fix);
  std::array<double, 3> v{};
  std::size_t pos = 4;
  for (int i = 0; i < 3; ++i) {
    const std::size_t end = i < 2 ? spec.find('x', pos) : spec.size();
    if (end == std::string::npos) throw ConfigError("--object '" + spec + "': expected three edges" + fix);
    const std::string part = spec.substr(pos, end - pos);
    char* stop = nullptr;
    v[static_cast<std::size_t>(i)] = std::strtod(part.c_str(), &stop);
    if (part.empty() || *stop != '\0' || !(v[static_cast<std::size_t>(i)] > 0.005) ||
        !(v[static_cast<std::size_t>(i)] < 2.0))
      throw ConfigError("--object '" + spec + "': edge '" + part + "' must be a length in (0.005, 2) m" + fix);
    pos = end + 1;
  }
  std::sort(v.begin(), v.end(), std::greater<>());
  return {v[0], v[1], v[2]};
}

std::optional<ControlledConfig> parse_controlled_args(int argc, const char* const* argv) {
  ControlledConfig c;
  std::string scenario = "static";
  int seed = 1;
  int frames = 0;
  double leaf_mm = c.tracker.leaf_m * 1e3;
  std::string init = "auto", roi, env_origin;
  CliParser cli("mmt-controlled",
                "Controlled domain of mmt: depth camera -> preprocessing -> 6-DoF tracking -> DDS (environment frame).");
  add_common_options(cli, c.common);
  cli.option("source", "SRC", &c.source,
             "depth source: synthetic (default, built-in Kinect v1 scene), pcd:DIR, openni[:URI|FILE.oni], freenect");
  cli.choice("scenario", &scenario, {"static", "translate", "rotate", "combined", "fast", "occlusion", "two-objects"},
             "synthetic scenario (default static)");
  cli.option("object", "SPEC", &c.object,
             "object(s) to track: an object-library NAME or box:LxWxH in metres, several separated by commas "
             "(the first as --init says, the others detected; default box:0.21x0.09x0.06)");
  cli.option("objects", "FILE", &c.objects_file, "object library (default domains/controlled/objects.yaml)");
  cli.flag("fast", &c.fast, "pcd source: replay as fast as the pipeline goes (no 30 Hz pacing, no dropped frames)");
  cli.option("record", "DIR", &c.record_dir, "write every acquired frame (and the truth) to DIR, replayable as pcd:DIR");
  cli.choice("init", &init, {"auto", "truth", "detect"},
             "initial pose: truth, detect, or auto (truth when the source knows it, else detect)");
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
  std::vector<ObjectEntry> entries;
  for (std::size_t from = 0; from <= c.object.size();) {
    const std::size_t comma = std::min(c.object.find(',', from), c.object.size());
    const std::string spec = c.object.substr(from, comma - from);
    if (spec.empty()) throw ConfigError("--object '" + c.object + "': an empty name; separate objects by single commas");
    ObjectEntry e;
    if (spec.rfind("box:", 0) == 0) {
      e.name = spec;
      e.dimensions_m = parse_box_object(spec);
    } else {
      e = ObjectLibrary::load(c.objects_file.empty() ? MMT_OBJECT_LIBRARY_FILE : c.objects_file).at(spec);
    }
    entries.push_back(e);
    from = comma + 1;
  }
  c.object_entry = entries.front();
  c.more_objects.assign(entries.begin() + 1, entries.end());
  c.box_size_m = c.object_entry.dimensions_m;
  c.init = init == "truth" ? InitMode::Truth : init == "detect" ? InitMode::Detect : InitMode::Auto;
  if (!roi.empty()) c.roi = parse_roi(roi);
  if (!env_origin.empty()) {
    Eigen::Vector3d o;
    char tail = 0;
    if (std::sscanf(env_origin.c_str(), "%lf,%lf,%lf%c", &o.x(), &o.y(), &o.z(), &tail) != 3 || !o.allFinite())
      throw ConfigError("--env-origin '" + env_origin + "': use X,Y,Z in metres (sensor frame), e.g. 0,0.2,1.0");
    c.env_origin_in_sensor = o;
  }
  if (c.fast && c.source.rfind("pcd:", 0) != 0) throw ConfigError("--fast: only for --source pcd:DIR");
  c.frames = static_cast<std::uint64_t>(frames);
  view::validate(c.view, c.common.duration_s > 0 || c.frames > 0);
  c.synthetic.scenario = parse_scenario(scenario);
  c.synthetic.seed = static_cast<std::uint64_t>(seed);
  c.synthetic.box_size_m = c.box_size_m;
  c.floor.ransac.seed = static_cast<std::uint64_t>(seed);
  c.tracker.box_size_m = c.box_size_m;
  c.tracker.leaf_m = leaf_mm * 1e-3;
  c.tracker.covariance_m = covariance_mm * 1e-3;
  c.tracker.seed = static_cast<std::uint64_t>(seed);
  c.common.qos_file = dds::resolve_qos_file(c.common.qos_file, MMT_DEFAULT_QOS_FILE);
  return c;
}

nlohmann::json run_controlled(const ControlledConfig& c) {
  // The source first: a missing device or recording is a configuration error, reported before DDS starts.
  std::unique_ptr<FrameSource> source = make_source(c);
  dds::Participant participant(c.common.qos_file, c.common.domain, {.netem = c.common.netem});
  auto scene_writer = participant.make_writer<mmt::msg::SceneInfo>(dds::topic::kScene, dds::profile::kSceneWriter);
  auto object_writer =
      participant.make_writer<mmt::msg::ObjectDescriptor>(dds::topic::kObjects, dds::profile::kObjectsWriter);
  auto pose_writer = participant.make_writer<mmt::msg::ObjectPose>(dds::topic::kPoses, dds::profile::kPosesWriter);
  auto truth_writer = participant.make_writer<mmt::msg::ObjectPose>(dds::topic::kGroundTruth, dds::profile::kPosesWriter);
  auto status_writer = participant.make_writer<mmt::msg::NodeStatus>(dds::topic::kStatus, dds::profile::kStatusWriter);

  const Intrinsics in = source->intrinsics();
  Preprocessor pre(PreprocessConfig{c.tracker.leaf_m, c.roi, c.floor});
  const FloorRemoval& floor = pre.floor();
  std::unique_ptr<Recorder> recorder;
  if (!c.record_dir.empty()) recorder = std::make_unique<Recorder>(c.record_dir, in);
  std::unique_ptr<ControlledView> view;
  if (c.view.enabled()) view = std::make_unique<ControlledView>(c.view, in, c.box_size_m, c.tracker.leaf_m);

  // First frame: learn the floor (RANSAC), fix the environment frame, announce the scene and the object.
  std::optional<Frame> first_frame = source->next();
  if (!first_frame) throw RuntimeError("the source " + source->description() + " delivered no frame");
  const Frame& first = *first_frame;
  if (!pre.learn(*first.cloud)) throw RuntimeError("no floor plane found in the first frame; the floor must be visible");
  const Pose env_from_sensor = environment_from_floor(floor.floor(), c.env_origin_in_sensor);
  // Initial pose (§3.4): the source's truth, or detection against the library entry's size.
  if (c.init == InitMode::Truth && !first.truth_in_sensor)
    throw ConfigError("--init truth: the source " + source->description() + " gives no truth; use --init detect");
  nlohmann::json detection_json;
  Pose initial = first.truth_in_sensor.value_or(Pose{});
  if (c.init == InitMode::Detect || !first.truth_in_sensor) {
    DetectionConfig dc = c.detection;
    dc.expected_size = c.box_size_m;
    const std::optional<Detection> det = detect_box(*first.cloud, floor.floor(), floor.cut_height_m(), dc);
    if (!det) throw RuntimeError("detection found no object above the floor in the first frame");
    log::info("detected %s", det->describe().c_str());
    if (!det->size_matches)
      log::warn("detected size differs from '%s' by %.1f mm (tolerance %.1f mm)", c.object_entry.name.c_str(),
                det->size_error_m * 1e3, dc.size_tolerance_m * 1e3);
    initial = det->box.pose;
    detection_json = {{"size_m", {det->box.size.x(), det->box.size.y(), det->box.size.z()}},
                      {"size_error_mm", det->size_error_m * 1e3},
                      {"size_matches", det->size_matches},
                      {"clusters", det->candidates}};
    if (first.truth_in_sensor) {
      detection_json["position_error_mm"] = translation_distance(initial, *first.truth_in_sensor) * 1e3;
      detection_json["rotation_error_deg"] = box_rotation_angle(initial, *first.truth_in_sensor) * 180.0 / M_PI;
    }
  }
  std::vector<Track> tracks;
  tracks.reserve(2 + c.more_objects.size());  // no reallocation: the loop below holds references into it
  const auto add_track = [&](const ObjectEntry& entry, const Pose& start) -> Track& {
    Track& t = tracks.emplace_back();
    t.id = kObjectId + static_cast<std::uint32_t>(tracks.size() - 1);
    t.entry = entry;
    TrackerSettings settings = c.tracker;
    settings.box_size_m = entry.dimensions_m;
    settings.seed = c.tracker.seed + tracks.size() - 1;
    t.tracker = make_tracker(settings);
    t.start_in_sensor = start;
    return t;
  };
  // A further object: detected in the first frame among the points not inside a box placed before it.
  const auto detect_more = [&](const std::string& name, const Eigen::Vector3d& size) {
    std::vector<BoxRegion> placed;
    for (const Track& t : tracks) placed.push_back({t.start_in_sensor.inverse(), t.entry.dimensions_m});
    Cloud rest;
    points_outside_others(*first.cloud, placed, placed.size(), kOtherObjectMarginM, rest);
    DetectionConfig dc = c.detection;
    dc.expected_size = size;
    const std::optional<Detection> det = detect_box(rest, floor.floor(), floor.cut_height_m(), dc);
    if (!det || !det->size_matches)
      throw RuntimeError("detection found no box like '" + name + "' beside the objects before it in the first frame");
    log::info("detected %s: %s", name.c_str(), det->describe().c_str());
    return det->box.pose;
  };
  add_track(c.object_entry, initial);
  for (const ObjectEntry& e : c.more_objects) add_track(e, detect_more(e.name, e.dimensions_m));
  // two-objects: the second synthetic box is tracked too, from its truth (or detected, with --init detect).
  const auto* synthetic = dynamic_cast<const SyntheticSource*>(source.get());
  const auto second = synthetic ? synthetic->scene().second_box_in_world() : std::nullopt;
  if (second && c.more_objects.empty()) {
    ObjectEntry box = c.object_entry;  // the first object's material
    box.dimensions_m = c.synthetic.second_box_size_m;  // longest first, as the scene demands
    box.name = format_box(box.dimensions_m);
    const Pose truth = synthetic->scene().sensor_in_world().inverse() * *second;
    const Pose start = c.init == InitMode::Detect ? detect_more(box.name, box.dimensions_m) : truth;
    add_track(box, start).static_truth_in_sensor = truth;
  }
  // Where each tracked box is (the latest estimates), so that each tracker sees only the points of its own.
  std::vector<BoxRegion> regions;
  for (Track& t : tracks) {
    t.tracker->reset(t.start_in_sensor);
    regions.push_back({t.start_in_sensor.inverse(), t.entry.dimensions_m});
  }
  const std::string run_id = std::to_string(wall_now_ns());
  {
    mmt::msg::SceneInfo info;
    info.run_id(run_id);
    info.source(source->description());
    info.stamp_ns(wall_now_ns());
    info.floor_in_sensor(dds::to_wire(floor.floor()));
    info.sensor_in_environment(dds::to_wire(env_from_sensor));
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
    scene_writer->write(info);

    for (const Track& t : tracks) {
      mmt::msg::ObjectDescriptor d;
      d.object_id(t.id);
      d.name(t.entry.name);
      d.shape(mmt::msg::SHAPE_BOX);
      d.box_size(dds::to_wire(t.entry.dimensions_m));
      d.mass(t.entry.mass_kg);
      d.friction(t.entry.friction);
      d.restitution(t.entry.restitution);
      d.initial_pose(dds::to_wire(env_from_sensor * t.start_in_sensor));
      d.stamp_ns(wall_now_ns());
      object_writer->write(d);
    }
  }
  std::string names;
  for (const Track& t : tracks) names += (names.empty() ? "" : ", ") + t.entry.name;
  log::info("floor normal (sensor) = [%.3f %.3f %.3f], cut at %.1f mm; tracking %s with %s",
            floor.floor().normal.x(), floor.floor().normal.y(), floor.floor().normal.z(),
            floor.cut_height_m() * 1e3, names.c_str(), tracks.front().tracker->name().c_str());

  LatestSlot<Prepared> slot;
  std::atomic<std::uint64_t> frames_acquired{0}, frames_dropped{0};
  Histogram preprocess_ns, roi_ns, floor_ns, voxel_ns;  // written by the acquisition thread only, read after join
  std::atomic<std::uint64_t> frames_taken{0};           // --fast: the acquisition waits for the tracker
  std::exception_ptr acquisition_error;
  const Nanos start = mono_now_ns();
  const Nanos end = c.common.duration_s > 0 ? start + from_seconds(c.common.duration_s) : 0;

  std::thread acquisition([&] {
    set_thread_name("mmt-acquire");
    try {
      auto process = [&](Frame& frame) {
        if (frame.capture_ns == 0) frame.capture_ns = wall_now_ns();
        if (recorder) recorder->write(frame);
        const Nanos t0 = mono_now_ns();
        Prepared p;
        p.seq = frame.seq;
        p.capture_ns = frame.capture_ns;
        p.truth_in_sensor = frame.truth_in_sensor;
        p.frame = frame.cloud;
        p.object = std::make_shared<Cloud>();
        StageTimes stages;
        pre.process(*frame.cloud, *p.object, stages);
        preprocess_ns.record(mono_now_ns() - t0);
        roi_ns.record(stages.roi_ns);
        floor_ns.record(stages.floor_ns);
        voxel_ns.record(stages.voxel_ns);
        frames_acquired.fetch_add(1);
        if (slot.put(std::move(p))) frames_dropped.fetch_add(1);
      };
      MonotonicClock clock;
      RateLoop loop(clock, from_seconds(1.0 / in.fps));
      loop.start();
      process(*first_frame);
      for (std::uint64_t i = 1; !stop_requested(); ++i) {
        if (c.fast) {
          while (frames_taken.load() < frames_acquired.load() && !stop_requested())
            std::this_thread::sleep_for(std::chrono::microseconds(200));
        } else if (!source->self_paced()) {
          loop.wait();
        }
        if (c.frames > 0 && i >= c.frames) break;
        if (end > 0 && mono_now_ns() >= end) break;
        std::optional<Frame> frame = source->next();
        if (!frame) break;  // a recording ended
        process(*frame);
      }
    } catch (...) {
      acquisition_error = std::current_exception();
    }
    slot.close();
  });

  Histogram track_ns, particles;
  std::uint64_t tracked = 0, status_seq = 0;
  Nanos next_status = mono_now_ns();
  while (true) {
    auto item = slot.take(std::chrono::milliseconds(100));
    if (!item) {
      if (slot.closed()) break;
      continue;
    }
    frames_taken.fetch_add(1);
    const Nanos t0 = mono_now_ns();
    TrackResult r;  // the first object's: the view, the status and the particle statistics follow it
    std::optional<double> error_mm;
    for (std::size_t k = 0; k < tracks.size(); ++k) {
      Track& t = tracks[k];
      const Cloud* points = item->object.get();
      if (tracks.size() > 1) {
        points_outside_others(*item->object, regions, k, kOtherObjectMarginM, t.input);
        points = &t.input;
      }
      const TrackResult tr = t.tracker->update(TrackerInput{*points, item->frame.get(), &in, item->capture_ns});
      regions[k].object_from_sensor = tr.pose_in_sensor.inverse();
      const Pose pose_env = env_from_sensor * tr.pose_in_sensor;
      t.velocity.update(pose_env, item->capture_ns);
      if (pose_writer->write(make_pose_sample(t.id, item->seq, item->capture_ns, pose_env, t.velocity.linear(),
                                              t.velocity.angular(), tr.quality)))
        ++t.published;
      const std::optional<Pose> truth = &t == &tracks.front() ? item->truth_in_sensor : t.static_truth_in_sensor;
      if (truth) {
        const Pose truth_env = env_from_sensor * *truth;
        t.truth_velocity.update(truth_env, item->capture_ns);
        truth_writer->write(make_pose_sample(t.id, item->seq, item->capture_ns, truth_env, t.truth_velocity.linear(),
                                             t.truth_velocity.angular(), 1.0));
        const double err_mm = translation_distance(pose_env, truth_env) * 1e3;
        t.error_um.record(static_cast<std::int64_t>(err_mm * 1e3));
        t.error_udeg.record(static_cast<std::int64_t>(box_rotation_angle(pose_env, truth_env) * 180.0 / M_PI * 1e6));
        if (&t == &tracks.front()) error_mm = err_mm;
      }
      if (&t == &tracks.front()) r = tr;
    }
    const Nanos track_time = mono_now_ns() - t0;
    track_ns.record(track_time);
    ++tracked;
    particles.record(r.particles);
    if (view)
      view->offer({item->frame, item->object, r.pose_in_sensor, item->truth_in_sensor, item->capture_ns,
                   static_cast<double>(tracked) / to_seconds(mono_now_ns() - start), to_millis(track_time), r.particles, error_mm});
    if (mono_now_ns() >= next_status) {
      next_status += from_seconds(c.status_period_s);
      mmt::msg::NodeStatus s;
      s.node("controlled");
      s.seq(status_seq++);
      s.stamp_ns(wall_now_ns());
      s.uptime_s(to_seconds(mono_now_ns() - start));
      s.health(r.quality > 0.3 ? mmt::msg::HEALTH_OK : mmt::msg::HEALTH_DEGRADED);
      s.loop_rate_hz(static_cast<double>(tracked) / std::max(1e-9, to_seconds(mono_now_ns() - start)));
      s.processing_ms_mean(track_ns.mean() * 1e-6);
      s.processing_ms_p99(static_cast<double>(track_ns.quantile(0.99)) * 1e-6);
      s.samples_in(frames_acquired.load());
      std::uint64_t published = 0;
      for (const Track& t : tracks) published += t.published;
      s.samples_out(published);
      s.samples_rejected(frames_dropped.load());
      s.deadline_misses(pose_writer->health().deadline_missed);
      status_writer->write(s);
    }
  }
  acquisition.join();
  if (acquisition_error) std::rethrow_exception(acquisition_error);
  if (recorder) recorder->flush();

  const double elapsed = to_seconds(mono_now_ns() - start);
  // After the run's clock stops: the final render and the PNG are not tracking time.
  const std::optional<view::ViewStats> view_stats = view ? std::optional(view->stop()) : std::nullopt;
  nlohmann::json j;
  j["node"] = "controlled";
  j["source"] = source->description();
  j["scenario"] = scenario_name(c.synthetic.scenario);
  j["object"] = c.object_entry.name;
  j["tracker"] = tracks.front().tracker->name();
  j["duration_s"] = elapsed;
  j["frames"] = frames_acquired.load();
  j["frames_tracked"] = tracked;
  j["frames_dropped"] = frames_dropped.load();
  std::uint64_t published = 0;
  nlohmann::json objects = nlohmann::json::array();
  for (const Track& t : tracks) {
    published += t.published;
    nlohmann::json o = {{"id", t.id}, {"name", t.entry.name}, {"poses_published", t.published}};
    if (t.error_um.count() > 0) {
      o["error_mm"] = stats_json(t.error_um, 1e-3);
      o["error_deg"] = stats_json(t.error_udeg, 1e-6);
    }
    objects.push_back(o);
  }
  j["poses_published"] = published;  // of every tracked object
  j["objects"] = objects;
  j["tracking_rate_hz"] = static_cast<double>(tracked) / std::max(elapsed, 1e-9);
  j["tracking_ms"] = stats_json(track_ns, 1e-6);
  j["preprocess_ms"] = stats_json(preprocess_ns, 1e-6);
  j["preprocess_stages_ms"] = {{"roi", stats_json(roi_ns, 1e-6)},
                               {"floor", stats_json(floor_ns, 1e-6)},
                               {"voxel", stats_json(voxel_ns, 1e-6)}};
  if (!detection_json.is_null()) j["detection"] = detection_json;
  if (recorder) j["recorded"] = {{"dir", c.record_dir}, {"frames", recorder->frames_written()}};
  j["particles"] = stats_json(particles, 1.0);
  if (tracks.front().error_um.count() > 0) {  // the first object's, as in every scenario
    j["error_mm"] = objects.front()["error_mm"];
    j["error_deg"] = objects.front()["error_deg"];
  }
  j["leaf_mm"] = c.tracker.leaf_m * 1e3;
  j["floor"] = {{"normal_in_sensor", {floor.floor().normal.x(), floor.floor().normal.y(), floor.floor().normal.z()}},
                {"cut_height_mm", floor.cut_height_m() * 1e3}};
  j["dds"] = {{"domain", participant.domain_id()}, {"qos_file", participant.qos_file()},
              {"reannouncements", participant.reannouncements()},
              {"pose_subscribers", pose_writer->matched()}};
  j["poses_deadline_missed"] = pose_writer->health().deadline_missed;
  if (c.common.netem) j["netem"] = netem::netem_json(*c.common.netem, *participant.netem_stats());
  if (view_stats) j["view"] = view::view_json(*view_stats);
  return j;
}

}  // namespace mmt::controlled
