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
#include "domains/controlled/synthetic_source.hpp"

namespace mmt::controlled {
namespace {

constexpr std::uint32_t kObjectId = 1;

struct Prepared {
  std::uint64_t seq = 0;
  Nanos capture_ns = 0;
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

mmt::msg::ObjectPose make_pose_sample(std::uint64_t seq, Nanos capture_ns, const Pose& pose, const Eigen::Vector3d& v,
                                 const Eigen::Vector3d& w, double quality) {
  mmt::msg::ObjectPose s;
  s.object_id(kObjectId);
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

}  // namespace

std::unique_ptr<FrameSource> make_source(const ControlledConfig& c) {
  if (c.source == "synthetic") return std::make_unique<SyntheticSource>(c.synthetic);
  throw ConfigError("unknown source '" + c.source + "'; use synthetic");
}

std::unique_ptr<Tracker> make_tracker(const ControlledConfig& c) { return std::make_unique<PclKldTracker>(c.tracker); }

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
  CliParser cli("mmt-controlled",
                "Controlled domain of mmt: depth camera -> preprocessing -> 6-DoF tracking -> DDS (environment frame).");
  add_common_options(cli, c.common);
  cli.choice("source", &c.source, {"synthetic"}, "depth source (default synthetic: built-in Kinect v1 scene)");
  cli.choice("scenario", &scenario, {"static", "translate", "rotate"}, "synthetic scenario (default static)");
  cli.option("object", "SPEC", &c.object, "object to track: box:LxWxH in metres (default box:0.21x0.09x0.06)");
  cli.option("frames", "N", &frames, "stop after N frames (0 = no limit)", 0, 100000000);
  cli.option("seed", "N", &seed, "seed of the synthetic scene", 0, 2147483647);
  cli.option("leaf-mm", "MM", &leaf_mm, "voxel leaf for the scene and the model, mm", 2.0, 50.0);
  cli.option("particles", "N", &c.tracker.max_particles, "maximum particles of the KLD filter", 10, 100000);
  cli.option("tracker-threads", "N", &c.tracker.threads, "OpenMP threads of the tracker", 1, 64);
  if (!cli.parse(argc, argv)) {
    std::fputs(cli.help().c_str(), stdout);
    return std::nullopt;
  }
  c.box_size_m = parse_box_object(c.object);
  c.frames = static_cast<std::uint64_t>(frames);
  c.synthetic.scenario = parse_scenario(scenario);
  c.synthetic.seed = static_cast<std::uint64_t>(seed);
  c.synthetic.box_size_m = c.box_size_m;
  c.floor.ransac.seed = static_cast<std::uint64_t>(seed);
  c.tracker.box_size_m = c.box_size_m;
  c.tracker.leaf_m = leaf_mm * 1e-3;
  c.tracker.initial_particles = std::min(c.tracker.initial_particles, c.tracker.max_particles);
  c.common.qos_file = dds::resolve_qos_file(c.common.qos_file, MMT_DEFAULT_QOS_FILE);
  return c;
}

nlohmann::json run_controlled(const ControlledConfig& c) {
  dds::Participant participant(c.common.qos_file, c.common.domain);
  auto scene_writer = participant.make_writer<mmt::msg::SceneInfo>(dds::topic::kScene, dds::profile::kSceneWriter);
  auto object_writer =
      participant.make_writer<mmt::msg::ObjectDescriptor>(dds::topic::kObjects, dds::profile::kObjectsWriter);
  auto pose_writer = participant.make_writer<mmt::msg::ObjectPose>(dds::topic::kPoses, dds::profile::kPosesWriter);
  auto truth_writer = participant.make_writer<mmt::msg::ObjectPose>(dds::topic::kGroundTruth, dds::profile::kPosesWriter);
  auto status_writer = participant.make_writer<mmt::msg::NodeStatus>(dds::topic::kStatus, dds::profile::kStatusWriter);

  std::unique_ptr<FrameSource> source = make_source(c);
  const Intrinsics in = source->intrinsics();
  VoxelGrid grid(c.tracker.leaf_m);
  FloorRemoval floor(c.floor);
  std::unique_ptr<Tracker> tracker_ptr = make_tracker(c);
  Tracker& tracker = *tracker_ptr;

  // First frame: learn the floor (RANSAC), fix the environment frame, announce the scene and the object.
  std::optional<Frame> first_frame = source->next();
  if (!first_frame) throw RuntimeError("the source " + source->description() + " delivered no frame");
  const Frame& first = *first_frame;
  {
    Cloud down;
    grid.filter(*first.cloud, down);
    if (!floor.learn(down)) throw RuntimeError("no floor plane found in the first frame; the floor must be visible");
  }
  const Pose env_from_sensor = environment_from_floor(floor.floor());
  if (!first.truth_in_sensor) throw RuntimeError("the source gives no initial pose for the object");
  tracker.reset(*first.truth_in_sensor);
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

    mmt::msg::ObjectDescriptor d;
    d.object_id(kObjectId);
    d.name(format_box(c.box_size_m));
    d.shape(mmt::msg::SHAPE_BOX);
    d.box_size(dds::to_wire(c.box_size_m));
    d.mass(0.3);
    d.friction(0.5);
    d.restitution(0.1);
    d.initial_pose(dds::to_wire(env_from_sensor * *first.truth_in_sensor));
    d.stamp_ns(wall_now_ns());
    object_writer->write(d);
  }
  log::info("floor normal (sensor) = [%.3f %.3f %.3f], cut at %.1f mm; tracking %s with %s",
            floor.floor().normal.x(), floor.floor().normal.y(), floor.floor().normal.z(),
            floor.cut_height_m() * 1e3, format_box(c.box_size_m).c_str(), tracker.name().c_str());

  LatestSlot<Prepared> slot;
  std::atomic<std::uint64_t> frames_acquired{0}, frames_dropped{0};
  Histogram preprocess_ns;  // written by the acquisition thread only, read after join
  std::exception_ptr acquisition_error;
  const Nanos start = mono_now_ns();
  const Nanos end = c.common.duration_s > 0 ? start + from_seconds(c.common.duration_s) : 0;

  std::thread acquisition([&] {
    set_thread_name("mmt-acquire");
    try {
      std::vector<std::uint8_t> keep;
      auto process = [&](Frame& frame) {
        if (frame.capture_ns == 0) frame.capture_ns = wall_now_ns();
        const Nanos t0 = mono_now_ns();
        Prepared p;
        p.seq = frame.seq;
        p.capture_ns = frame.capture_ns;
        p.truth_in_sensor = frame.truth_in_sensor;
        p.object = std::make_shared<Cloud>();
        floor.mark_above(*frame.cloud, keep);
        grid.filter(*frame.cloud, keep, *p.object);
        preprocess_ns.record(mono_now_ns() - t0);
        frames_acquired.fetch_add(1);
        if (slot.put(std::move(p))) frames_dropped.fetch_add(1);
      };
      MonotonicClock clock;
      RateLoop loop(clock, from_seconds(1.0 / in.fps));
      loop.start();
      process(*first_frame);
      for (std::uint64_t i = 1; !stop_requested(); ++i) {
        if (!source->self_paced()) loop.wait();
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

  Histogram track_ns, error_um, error_udeg, particles;
  std::uint64_t published = 0, tracked = 0, status_seq = 0;
  VelocityEstimator velocity(0.5), truth_velocity(1.0);
  Nanos next_status = mono_now_ns();
  while (true) {
    auto item = slot.take(std::chrono::milliseconds(100));
    if (!item) {
      if (slot.closed()) break;
      continue;
    }
    const Nanos t0 = mono_now_ns();
    const TrackResult r = tracker.update(*item->object);
    track_ns.record(mono_now_ns() - t0);
    ++tracked;
    particles.record(r.particles);
    const Pose pose_env = env_from_sensor * r.pose_in_sensor;
    velocity.update(pose_env, item->capture_ns);
    if (pose_writer->write(make_pose_sample(item->seq, item->capture_ns, pose_env, velocity.linear(),
                                            velocity.angular(), r.quality)))
      ++published;
    if (item->truth_in_sensor) {
      const Pose truth_env = env_from_sensor * *item->truth_in_sensor;
      truth_velocity.update(truth_env, item->capture_ns);
      truth_writer->write(make_pose_sample(item->seq, item->capture_ns, truth_env, truth_velocity.linear(),
                                           truth_velocity.angular(), 1.0));
      error_um.record(static_cast<std::int64_t>(translation_distance(pose_env, truth_env) * 1e6));
      error_udeg.record(static_cast<std::int64_t>(box_rotation_angle(pose_env, truth_env) * 180.0 / M_PI * 1e6));
    }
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
      s.samples_out(published);
      s.samples_rejected(frames_dropped.load());
      status_writer->write(s);
    }
  }
  acquisition.join();
  if (acquisition_error) std::rethrow_exception(acquisition_error);

  const double elapsed = to_seconds(mono_now_ns() - start);
  nlohmann::json j;
  j["node"] = "controlled";
  j["source"] = source->description();
  j["scenario"] = scenario_name(c.synthetic.scenario);
  j["object"] = format_box(c.box_size_m);
  j["tracker"] = tracker.name();
  j["duration_s"] = elapsed;
  j["frames"] = frames_acquired.load();
  j["frames_tracked"] = tracked;
  j["frames_dropped"] = frames_dropped.load();
  j["poses_published"] = published;
  j["tracking_rate_hz"] = static_cast<double>(tracked) / std::max(elapsed, 1e-9);
  j["tracking_ms"] = stats_json(track_ns, 1e-6);
  j["preprocess_ms"] = stats_json(preprocess_ns, 1e-6);
  j["particles"] = stats_json(particles, 1.0);
  if (error_um.count() > 0) {
    j["error_mm"] = stats_json(error_um, 1e-3);
    j["error_deg"] = stats_json(error_udeg, 1e-6);
  }
  j["leaf_mm"] = c.tracker.leaf_m * 1e3;
  j["floor"] = {{"normal_in_sensor", {floor.floor().normal.x(), floor.floor().normal.y(), floor.floor().normal.z()}},
                {"cut_height_mm", floor.cut_height_m() * 1e3}};
  j["dds"] = {{"domain", participant.domain_id()}, {"qos_file", participant.qos_file()},
              {"pose_subscribers", pose_writer->matched()}};
  return j;
}

}  // namespace mmt::controlled
