#include "domains/controlled/synthetic_scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/error.hpp"

namespace mmt::controlled {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kBaselineM = 0.075;        // Kinect v1 projector-camera baseline
constexpr double kDisparityStepPx = 0.125;  // Kinect v1 sub-pixel disparity resolution

std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Ray parameter of the entry into an axis-aligned box of half extents h (ray in the box frame), or +inf.
double ray_box(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& h) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (std::abs(o[a]) > h[a]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double ta = (-h[a] - o[a]) / d[a], tb = (h[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return std::numeric_limits<double>::infinity();
  }
  return t0 > 0.0 ? t0 : std::numeric_limits<double>::infinity();
}

// 0 -> 1 with zero velocity at both ends.
double smooth_step(double u) { return 0.5 * (1.0 - std::cos(M_PI * std::clamp(u, 0.0, 1.0))); }

}  // namespace

Scenario parse_scenario(const std::string& name) {
  if (name == "static") return Scenario::Static;
  if (name == "translate") return Scenario::Translate;
  if (name == "rotate") return Scenario::Rotate;
  throw ConfigError("unknown scenario '" + name + "'; use one of static|translate|rotate");
}

const char* scenario_name(Scenario s) {
  switch (s) {
    case Scenario::Static: return "static";
    case Scenario::Translate: return "translate";
    case Scenario::Rotate: return "rotate";
  }
  return "?";
}

SyntheticScene::SyntheticScene(const SyntheticConfig& config) : config_(config) {
  const auto& in = config_.intrinsics;
  MMT_THROW_UNLESS(in.width > 0 && in.height > 0 && in.fx > 0 && in.fy > 0 && in.fps > 0,
                   "synthetic scene: intrinsics must be positive");
  MMT_THROW_UNLESS(config_.camera_height_m > 0.1, "synthetic scene: the camera must be above the floor");
  MMT_THROW_UNLESS(config_.camera_pitch_deg > 5.0 && config_.camera_pitch_deg < 90.0,
                   "synthetic scene: camera pitch must be in (5, 90) degrees");
  MMT_THROW_UNLESS((config_.box_size_m.array() > 0.0).all(), "synthetic scene: box edges must be positive");
  MMT_THROW_UNLESS(config_.hold_s >= 0.0 && config_.move_s > 0.0, "synthetic scene: hold >= 0 and move > 0");
  MMT_THROW_UNLESS(config_.dropout_probability >= 0.0 && config_.dropout_probability < 1.0,
                   "synthetic scene: dropout probability in [0, 1)");

  const double p = config_.camera_pitch_deg * kDeg;
  const Eigen::Vector3d z_cam(0.0, std::cos(p), -std::sin(p));  // optical axis
  const Eigen::Vector3d x_cam(1.0, 0.0, 0.0);
  const Eigen::Vector3d y_cam = z_cam.cross(x_cam);            // image down
  Eigen::Matrix3d r;
  r.col(0) = x_cam;
  r.col(1) = y_cam;
  r.col(2) = z_cam;
  sensor_in_world_.orientation = Eigen::Quaterniond(r).normalized();
  sensor_in_world_.position = Eigen::Vector3d(0.0, -config_.camera_height_m / std::tan(p), config_.camera_height_m);

  rays_.reserve(static_cast<std::size_t>(in.width * in.height));
  for (int v = 0; v < in.height; ++v)
    for (int u = 0; u < in.width; ++u) rays_.emplace_back((u - in.cx) / in.fx, (v - in.cy) / in.fy, 1.0);
}

Pose SyntheticScene::box_in_world(double t) const {
  const auto& c = config_;
  const double period = 2.0 * (c.hold_s + c.move_s);
  const double tau = std::fmod(std::max(t, 0.0), period);
  double s = 0.0;  // 0 at the start pose, 1 at the far pose
  if (tau < c.hold_s) s = 0.0;
  else if (tau < c.hold_s + c.move_s) s = smooth_step((tau - c.hold_s) / c.move_s);
  else if (tau < 2 * c.hold_s + c.move_s) s = 1.0;
  else s = 1.0 - smooth_step((tau - 2 * c.hold_s - c.move_s) / c.move_s);
  if (c.scenario == Scenario::Static) s = 0.0;

  double yaw = c.box_start_yaw_deg * kDeg;
  Eigen::Vector3d pos(c.box_start_m.x(), c.box_start_m.y(), 0.5 * c.box_size_m.z());
  if (c.scenario == Scenario::Translate) pos.x() += s * c.move_distance_m;
  if (c.scenario == Scenario::Rotate) yaw += s * c.move_angle_deg * kDeg;
  Pose pose;
  pose.position = pos;
  pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return pose;
}

Frame SyntheticScene::render(std::uint64_t index) const {
  const auto& in = config_.intrinsics;
  const double t = static_cast<double>(index) / in.fps;
  const Pose box = box_in_world(t);
  const Pose world_to_box = box.inverse();
  const Eigen::Matrix3d r_ws = sensor_in_world_.orientation.toRotationMatrix();
  const Eigen::Vector3d c = sensor_in_world_.position;
  const Eigen::Vector3d o_box = world_to_box * c;
  const Eigen::Matrix3d r_bw = world_to_box.orientation.toRotationMatrix();
  const Eigen::Vector3d half = 0.5 * config_.box_size_m;

  std::mt19937_64 rng(splitmix(config_.seed ^ splitmix(index)));
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double quant_k = kDisparityStepPx / (in.fx * kBaselineM);  // Δz = k·z² per disparity step

  Frame frame;
  frame.seq = index;
  frame.cloud = std::make_shared<Cloud>(static_cast<std::uint32_t>(in.width), static_cast<std::uint32_t>(in.height));
  frame.cloud->is_dense = false;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < rays_.size(); ++i) {
    const Eigen::Vector3d& ray = rays_[i];
    const Eigen::Vector3d d_world = r_ws * ray;
    double z = std::numeric_limits<double>::infinity();
    if (d_world.z() < -1e-9) z = -c.z() / d_world.z();
    z = std::min(z, ray_box(o_box, r_bw * d_world, half));
    pcl::PointXYZ& pt = (*frame.cloud)[i];
    const bool dropped = uniform(rng) < config_.dropout_probability;
    if (!std::isfinite(z) || z < config_.min_range_m || z > config_.max_range_m || dropped) {
      pt.x = pt.y = pt.z = nan;
      continue;
    }
    z += config_.noise_scale * (1.5e-3 + 2.85e-3 * z * z) * gauss(rng);
    if (config_.quantize_disparity) {
      const double disparity_steps = std::round(1.0 / (quant_k * z));
      z = 1.0 / (quant_k * disparity_steps);
    }
    pt.x = static_cast<float>(ray.x() * z);
    pt.y = static_cast<float>(ray.y() * z);
    pt.z = static_cast<float>(z);
  }
  frame.truth_in_sensor = sensor_in_world_.inverse() * box;
  return frame;
}

}  // namespace mmt::controlled
