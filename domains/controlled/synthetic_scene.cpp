#include "domains/controlled/synthetic_scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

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

// erf⁻¹ by Newton iterations on erf (only used to build the noise table).
double inverse_erf(double y) {
  double x = 0.0;
  for (int i = 0; i < 60; ++i) {
    const double err = std::erf(x) - y;
    x -= err / (2.0 / std::sqrt(M_PI) * std::exp(-x * x));
    if (std::abs(err) < 1e-15) break;
  }
  return x;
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

  const auto pixels = static_cast<std::size_t>(in.width * in.height);
  rays_.reserve(pixels);
  rays_world_.reserve(pixels);
  floor_depth_.reserve(pixels);
  for (int v = 0; v < in.height; ++v)
    for (int u = 0; u < in.width; ++u) {
      rays_.emplace_back((u - in.cx) / in.fx, (v - in.cy) / in.fy, 1.0);
      rays_world_.push_back(r * rays_.back());
      const double dz = rays_world_.back().z();
      floor_depth_.push_back(dz < -1e-9 ? static_cast<float>(-sensor_in_world_.position.z() / dz)
                                        : std::numeric_limits<float>::infinity());
    }
  // Inverse-CDF table: 2^16 equiprobable standard-normal values, indexed by 16 random bits per draw.
  normal_table_.resize(1u << 16);
  for (std::size_t k = 0; k < normal_table_.size(); ++k) {
    const double q = (static_cast<double>(k) + 0.5) / static_cast<double>(normal_table_.size());
    normal_table_[k] = static_cast<float>(std::sqrt(2.0) * inverse_erf(2.0 * q - 1.0));
  }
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
  const Eigen::Vector3d o_box = world_to_box * sensor_in_world_.position;
  const Eigen::Matrix3d r_bw = world_to_box.orientation.toRotationMatrix();
  const Eigen::Vector3d half = 0.5 * config_.box_size_m;

  // Only pixels inside the box's projected bounding rectangle can see it; the rest see the precomputed floor.
  const Pose box_in_sensor = sensor_in_world_.inverse() * box;
  int u0 = in.width, u1 = -1, v0 = in.height, v1 = -1;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d corner(c & 1 ? half.x() : -half.x(), c & 2 ? half.y() : -half.y(),
                                 c & 4 ? half.z() : -half.z());
    const Eigen::Vector3d p = box_in_sensor * corner;
    if (p.z() <= 1e-3) {  // behind or at the camera: test every pixel
      u0 = v0 = 0;
      u1 = in.width - 1;
      v1 = in.height - 1;
      break;
    }
    const double u = in.fx * p.x() / p.z() + in.cx, v = in.fy * p.y() / p.z() + in.cy;
    u0 = std::min(u0, static_cast<int>(std::floor(u)) - 1);
    u1 = std::max(u1, static_cast<int>(std::ceil(u)) + 1);
    v0 = std::min(v0, static_cast<int>(std::floor(v)) - 1);
    v1 = std::max(v1, static_cast<int>(std::ceil(v)) + 1);
  }
  u0 = std::max(u0, 0);
  v0 = std::max(v0, 0);
  u1 = std::min(u1, in.width - 1);
  v1 = std::min(v1, in.height - 1);

  std::uint64_t rng_state = splitmix(config_.seed ^ splitmix(index));
  const auto dropout_threshold = static_cast<std::uint32_t>(config_.dropout_probability * 65536.0);
  const double quant_k = kDisparityStepPx / (in.fx * kBaselineM);  // Δz = k·z² per disparity step

  Frame frame;
  frame.seq = index;
  frame.cloud = std::make_shared<Cloud>(static_cast<std::uint32_t>(in.width), static_cast<std::uint32_t>(in.height));
  frame.cloud->is_dense = false;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < in.height; ++v) {
    const bool row_in_box = v >= v0 && v <= v1;
    for (int u = 0; u < in.width; ++u) {
      const auto i = static_cast<std::size_t>(v * in.width + u);
      double z = floor_depth_[i];
      if (row_in_box && u >= u0 && u <= u1) z = std::min(z, ray_box(o_box, r_bw * rays_world_[i], half));
      // One 64-bit draw per pixel: 16 bits for the dropout, 16 for the noise quantile.
      rng_state = splitmix(rng_state);
      const auto dropout_bits = static_cast<std::uint32_t>(rng_state & 0xFFFF);
      const auto noise_bits = static_cast<std::size_t>((rng_state >> 16) & 0xFFFF);
      pcl::PointXYZ& pt = (*frame.cloud)[i];
      if (!std::isfinite(z) || z < config_.min_range_m || z > config_.max_range_m ||
          dropout_bits < dropout_threshold) {
        pt.x = pt.y = pt.z = nan;
        continue;
      }
      z += config_.noise_scale * (1.5e-3 + 2.85e-3 * z * z) * normal_table_[noise_bits];
      if (config_.quantize_disparity) {
        const double disparity_steps = std::round(1.0 / (quant_k * z));
        z = 1.0 / (quant_k * disparity_steps);
      }
      const Eigen::Vector3d& ray = rays_[i];
      pt.x = static_cast<float>(ray.x() * z);
      pt.y = static_cast<float>(ray.y() * z);
      pt.z = static_cast<float>(z);
    }
  }
  frame.truth_in_sensor = box_in_sensor;
  return frame;
}

}  // namespace mmt::controlled
