#include "domains/controlled/sim/synthetic_scene.hpp"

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


constexpr Scenario kScenarios[] = {Scenario::Static,   Scenario::Translate, Scenario::Rotate,    Scenario::Combined,
                                   Scenario::Fast,     Scenario::Faster,    Scenario::Occlusion, Scenario::TwoObjects,
                                   Scenario::FiveObjects, Scenario::Teleop,
                                   Scenario::Hidden};

// Ray parameter of the entry into a sphere of radius r centred at c (ray o + t·d, world frame), or +inf.
double ray_sphere(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& c, double r) {
  const Eigen::Vector3d oc = o - c;
  const double a = d.dot(d), b = 2.0 * d.dot(oc), k = oc.dot(oc) - r * r;
  const double disc = b * b - 4.0 * a * k;
  if (disc < 0.0) return std::numeric_limits<double>::infinity();
  const double t = (-b - std::sqrt(disc)) / (2.0 * a);
  return t > 0.0 ? t : std::numeric_limits<double>::infinity();
}

}  // namespace

Scenario parse_scenario(const std::string& name) {
  std::string names;
  for (Scenario s : kScenarios) {
    if (name == scenario_name(s)) return s;
    if (!names.empty()) names += '|';
    names += scenario_name(s);
  }
  throw ConfigError("unknown scenario '" + name + "'; use one of " + names);
}

const char* scenario_name(Scenario s) {
  switch (s) {
    case Scenario::Static: return "static";
    case Scenario::Translate: return "translate";
    case Scenario::Rotate: return "rotate";
    case Scenario::Combined: return "combined";
    case Scenario::Fast: return "fast";
    case Scenario::Faster: return "faster";
    case Scenario::Occlusion: return "occlusion";
    case Scenario::TwoObjects: return "two-objects";
    case Scenario::FiveObjects: return "five-objects";
    case Scenario::Teleop: return "teleop";
    case Scenario::Hidden: return "hidden";
  }
  return "?";
}

SyntheticScene::SyntheticScene(const SyntheticConfig& config) : config_(config) {
  const auto& in = config_.intrinsics;
  MMT_THROW_UNLESS(in.width > 0 && in.height > 0 && in.fx > 0 && in.fy > 0 && in.fps > 0,
                   "synthetic scene: intrinsics must be positive");
  MMT_THROW_UNLESS(config_.camera_height_m > 0.1, "synthetic scene: the camera must be above the floor");
  if (config_.object_mesh) raycaster_ = std::make_shared<MeshRaycaster>(*config_.object_mesh);
  // five-objects' still objects; any other scenario renders those it is given (one of five behind hidden's panel)
  if (config_.scenario == Scenario::FiveObjects || !config_.still_objects.empty()) {
    still_ = config_.still_objects;
    if (still_.empty()) {  // behind the moving box's path, apart from each other
      const auto can = std::make_shared<TriangleMesh>(can_mesh());
      const auto bracket = std::make_shared<TriangleMesh>(bracket_mesh());
      const auto& k = SyntheticConfig::kStillSlots;
      still_ = {{{0.18, 0.12, 0.04}, nullptr, k[0][0], k[0][1], k[0][2], "", Symmetry::Box},
                {{0.10, 0.07, 0.04}, nullptr, k[1][0], k[1][1], k[1][2], "", Symmetry::Box},
                {can->bounds().sizes(), can, k[2][0], k[2][1], k[2][2], "can", Symmetry::Axial},
                {bracket->bounds().sizes(), bracket, k[3][0], k[3][1], k[3][2], "bracket", Symmetry::None}};
    }
    for (const auto& o : still_) still_raycasters_.push_back(o.mesh ? std::make_shared<MeshRaycaster>(*o.mesh) : nullptr);
  }
  MMT_THROW_UNLESS(config_.camera_pitch_deg > 5.0 && config_.camera_pitch_deg < 90.0,
                   "synthetic scene: camera pitch must be in (5, 90) degrees");
  MMT_THROW_UNLESS((config_.box_size_m.array() > 0.0).all(), "synthetic scene: box edges must be positive");
  MMT_THROW_UNLESS(config_.hold_s >= 0.0 && config_.move_s > 0.0 && config_.fast_move_s > 0.0 &&
                       config_.faster_move_s > 0.0,
                   "synthetic scene: hold >= 0 and move > 0");
  MMT_THROW_UNLESS((config_.occluder_size_m.array() > 0.0).all() && (config_.second_box_size_m.array() > 0.0).all(),
                   "synthetic scene: occluder and second box edges must be positive");
  const Eigen::Vector3d& second = config_.second_box_size_m;
  MMT_THROW_UNLESS(second.x() >= second.y() && second.y() >= second.z(),
                   "synthetic scene: the second box's edges must be given longest first (its box frame)");
  MMT_THROW_UNLESS(config_.edge_hole_jump_m >= 0.0, "synthetic scene: edge hole jump must be >= 0");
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

namespace {
// 0 at the start pose, 1 at the far pose: hold, move (smooth), hold, move back; periodic.
double motion_profile(double t, double hold_s, double move_s) {
  const double tau = std::fmod(std::max(t, 0.0), 2.0 * (hold_s + move_s));
  if (tau < hold_s) return 0.0;
  if (tau < hold_s + move_s) return smooth_step((tau - hold_s) / move_s);
  if (tau < 2 * hold_s + move_s) return 1.0;
  return 1.0 - smooth_step((tau - 2 * hold_s - move_s) / move_s);
}

Pose on_floor(double x, double y, double height, double yaw) {
  Pose pose;
  pose.position = Eigen::Vector3d(x, y, 0.5 * height);
  pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return pose;
}
}  // namespace

Pose SyntheticScene::box_in_world(double t) const {
  const auto& c = config_;
  const double move_s = c.scenario == Scenario::Fast     ? c.fast_move_s
                        : c.scenario == Scenario::Faster ? c.faster_move_s
                                                         : c.move_s;
  const double s = motion_profile(t, c.hold_s, move_s);
  double x = c.box_start_m.x(), yaw = c.box_start_yaw_deg * kDeg;
  switch (c.scenario) {
    case Scenario::Translate:
    case Scenario::Hidden:
    case Scenario::TwoObjects:
    case Scenario::FiveObjects: x += s * c.move_distance_m; break;
    case Scenario::Rotate: yaw += s * c.move_angle_deg * kDeg; break;
    case Scenario::Combined:
      x += s * c.combined_distance_m;
      yaw += s * c.combined_angle_deg * kDeg;
      break;
    case Scenario::Fast:
    case Scenario::Faster: x += s * c.fast_distance_m; break;
    case Scenario::Static:
    case Scenario::Occlusion:
    case Scenario::Teleop: break;
  }
  return on_floor(x, c.box_start_m.y(), 2.0 * rest_height(), yaw);
}

double SyntheticScene::rest_height() const {
  return config_.object_mesh ? -config_.object_mesh->bounds().min().z() : 0.5 * config_.box_size_m.z();
}

Pose SyntheticScene::still_object_in_world(std::size_t k) const {
  const auto& o = still_.at(k);
  const double rest = o.mesh ? -o.mesh->bounds().min().z() : 0.5 * o.size_m.z();
  return on_floor(o.x_m, o.y_m, 2.0 * rest, o.yaw_deg * kDeg);
}

std::optional<Pose> SyntheticScene::second_box_in_world() const {
  const auto& c = config_;
  if (c.scenario != Scenario::TwoObjects) return std::nullopt;
  return on_floor(c.second_box_start_m.x(), c.second_box_start_m.y(), c.second_box_size_m.z(),
                  c.second_box_yaw_deg * kDeg);
}

std::optional<Pose> SyntheticScene::occluder_in_world(double t) const {
  const auto& c = config_;
  if (c.scenario != Scenario::Occlusion) return std::nullopt;
  const double s = motion_profile(t, c.hold_s, c.move_s);
  return on_floor(c.box_start_m.x() + (s - 0.5) * c.occluder_sweep_m, c.occluder_y_m, c.occluder_size_m.z(), 0.0);
}

std::optional<Pose> SyntheticScene::panel_in_world(double t) const {
  const auto& c = config_;
  if (c.scenario != Scenario::Hidden || t < c.hidden_from_s || t >= c.hidden_from_s + c.hidden_s) return std::nullopt;
  return on_floor(c.box_start_m.x() + 0.5 * c.move_distance_m, c.occluder_y_m, c.panel_size_m.z(), 0.0);
}

Frame SyntheticScene::render(std::uint64_t index) const {
  const double t = static_cast<double>(index) / config_.intrinsics.fps;
  const Pose box = box_in_world(t);
  std::vector<SceneBox> boxes{{box, config_.box_size_m, raycaster_.get()}};
  if (auto second = second_box_in_world()) boxes.push_back({*second, config_.second_box_size_m});
  for (std::size_t k = 0; k < still_.size(); ++k)
    boxes.push_back({still_object_in_world(k), still_[k].size_m, still_raycasters_[k].get()});
  if (auto bar = occluder_in_world(t)) boxes.push_back({*bar, config_.occluder_size_m});
  if (auto panel = panel_in_world(t)) boxes.push_back({*panel, config_.panel_size_m});
  Frame frame = render_shapes(index, boxes, {});
  frame.truth_in_sensor = sensor_in_world_.inverse() * box;
  return frame;
}

Frame SyntheticScene::render_world(std::uint64_t index, const LiveWorld& world) const {
  std::vector<SceneBox> boxes;
  for (const LiveObject& o : world.objects) boxes.push_back({o.pose, o.size_m, o.mesh.get()});
  std::vector<SceneSphere> spheres;
  if (world.tool) {
    spheres.push_back({*world.tool, world.tool_radius_m});
    const double bottom = world.tool->z() + 0.5 * world.tool_radius_m;  // the rod starts inside the sphere
    if (world.rod_top_m > bottom) {
      Pose rod;
      rod.position = Eigen::Vector3d(world.tool->x(), world.tool->y(), 0.5 * (bottom + world.rod_top_m));
      boxes.push_back({rod, Eigen::Vector3d(world.rod_width_m, world.rod_width_m, world.rod_top_m - bottom)});
    }
  }
  Frame frame = render_shapes(index, boxes, spheres);
  for (std::size_t k = 0; k < world.objects.size(); ++k) {
    const Pose truth = sensor_in_world_.inverse() * world.objects[k].pose;
    if (k == 0)
      frame.truth_in_sensor = truth;
    else
      frame.more_truth_in_sensor.push_back(truth);
  }
  return frame;
}

std::vector<float> SyntheticScene::noiseless_depth(const std::vector<SceneBox>& boxes,
                                                   const std::vector<SceneSphere>& spheres) const {
  const auto& in = config_.intrinsics;
  // The static floor, then each shape over the pixels of its projected bounding rectangle.
  std::vector<float> depth = floor_depth_;
  struct Rect {
    int u0, u1, v0, v1;
  };
  const auto rect_of = [&](const Pose& pose_world, const Eigen::Vector3d& half) {
    const Pose in_sensor = sensor_in_world_.inverse() * pose_world;
    Rect r{in.width, -1, in.height, -1};
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner(c & 1 ? half.x() : -half.x(), c & 2 ? half.y() : -half.y(),
                                   c & 4 ? half.z() : -half.z());
      const Eigen::Vector3d p = in_sensor * corner;
      if (p.z() <= 1e-3) return Rect{0, in.width - 1, 0, in.height - 1};  // behind or at the camera: every pixel
      const double u = in.fx * p.x() / p.z() + in.cx, v = in.fy * p.y() / p.z() + in.cy;
      r.u0 = std::min(r.u0, static_cast<int>(std::floor(u)) - 1);
      r.u1 = std::max(r.u1, static_cast<int>(std::ceil(u)) + 1);
      r.v0 = std::min(r.v0, static_cast<int>(std::floor(v)) - 1);
      r.v1 = std::max(r.v1, static_cast<int>(std::ceil(v)) + 1);
    }
    return r;
  };
  const auto for_pixels = [&](const Rect& r, const auto& depth_at) {
    for (int v = std::max(r.v0, 0); v <= std::min(r.v1, in.height - 1); ++v)
      for (int u = std::max(r.u0, 0); u <= std::min(r.u1, in.width - 1); ++u) {
        const auto i = static_cast<std::size_t>(v * in.width + u);
        depth[i] = std::min(depth[i], static_cast<float>(depth_at(i)));
      }
  };
  for (const SceneBox& b : boxes) {
    const Pose world_to_box = b.pose.inverse();
    const Eigen::Vector3d o_box = world_to_box * sensor_in_world_.position;
    const Eigen::Matrix3d r_bw = world_to_box.orientation.toRotationMatrix();
    if (b.mesh) {  // the projected rectangle of its bounding box, centred where that box is
      const Eigen::AlignedBox3d& bb = b.mesh->bounds();
      Pose centre = b.pose;
      centre.position = b.pose * bb.center();
      for_pixels(rect_of(centre, 0.5 * bb.sizes()),
                 [&](std::size_t i) { return b.mesh->intersect(o_box, r_bw * rays_world_[i]); });
      continue;
    }
    const Eigen::Vector3d half = 0.5 * b.size;
    for_pixels(rect_of(b.pose, half), [&](std::size_t i) { return ray_box(o_box, r_bw * rays_world_[i], half); });
  }
  for (const SceneSphere& sp : spheres) {
    Pose centre;
    centre.position = sp.centre;
    for_pixels(rect_of(centre, Eigen::Vector3d::Constant(sp.radius)), [&](std::size_t i) {
      return ray_sphere(sensor_in_world_.position, rays_world_[i], sp.centre, sp.radius);
    });
  }

  return depth;
}

Frame SyntheticScene::render_shapes(std::uint64_t index, const std::vector<SceneBox>& boxes,
                                    const std::vector<SceneSphere>& spheres) const {
  const auto& in = config_.intrinsics;
  // Pass 1, noiseless depth; pass 2, the sensor's noise, quantisation, dropouts and edge holes.
  const std::vector<float> depth = noiseless_depth(boxes, spheres);
  std::uint64_t rng_state = splitmix(config_.seed ^ splitmix(index));
  const auto dropout_threshold = static_cast<std::uint32_t>(config_.dropout_probability * 65536.0);
  const double quant_k = kDisparityStepPx / (in.fx * kBaselineM);  // Δz = k·z² per disparity step
  const auto jump = static_cast<float>(config_.edge_hole_jump_m);
  // The farther side of a depth step of more than max(jump, 2 % of z) to a 4-neighbour returns nothing.
  const auto edge_hole = [&](int u, int v, float z) {
    if (jump <= 0.0f) return false;
    const float limit = std::max(jump, 0.02f * z);
    const auto deeper_than = [&](int uu, int vv) {
      if (uu < 0 || vv < 0 || uu >= in.width || vv >= in.height) return false;
      return z - depth[static_cast<std::size_t>(vv * in.width + uu)] > limit;
    };
    return deeper_than(u - 1, v) || deeper_than(u + 1, v) || deeper_than(u, v - 1) || deeper_than(u, v + 1);
  };

  Frame frame;
  frame.seq = index;
  frame.cloud = std::make_shared<Cloud>(static_cast<std::uint32_t>(in.width), static_cast<std::uint32_t>(in.height));
  frame.cloud->is_dense = false;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < in.height; ++v) {
    for (int u = 0; u < in.width; ++u) {
      const auto i = static_cast<std::size_t>(v * in.width + u);
      double z = depth[i];
      // One 64-bit draw per pixel: 16 bits for the dropout, 16 for the noise quantile.
      rng_state = splitmix(rng_state);
      const auto dropout_bits = static_cast<std::uint32_t>(rng_state & 0xFFFF);
      const auto noise_bits = static_cast<std::size_t>((rng_state >> 16) & 0xFFFF);
      pcl::PointXYZ& pt = (*frame.cloud)[i];
      if (!std::isfinite(z) || z < config_.min_range_m || z > config_.max_range_m ||
          dropout_bits < dropout_threshold || edge_hole(u, v, depth[i])) {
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
  return frame;
}

}  // namespace mmt::controlled
