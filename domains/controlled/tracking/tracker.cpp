#include "domains/controlled/tracking/tracker.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace mmt::controlled {

double box_surface_fit(const Cloud& points, const Eigen::Vector3d& size_m, const Pose& pose_in_sensor,
                       double tolerance_m) {
  if (points.empty()) return 0.0;
  const Pose to_box = pose_in_sensor.inverse();
  const Eigen::Vector3d h = 0.5 * size_m;
  std::size_t near = 0;
  for (const auto& p : points.points) {
    near += std::abs(signed_box_distance(to_box * Eigen::Vector3d(p.x, p.y, p.z), h)) < tolerance_m;
  }
  return static_cast<double>(near) / static_cast<double>(points.size());
}

void points_outside_others(const Cloud& all, std::span<const BoxRegion> regions, std::size_t self, double margin_m,
                           Cloud& out) {
  out.clear();
  // Each other box as floats once (a few points of every frame's thousands fall near it): a bounding-sphere test
  // turns most points away before the box test. Up to kMax boxes on the stack, so nothing is allocated; any
  // beyond are tested as they are.
  struct Other {
    float r[9], t[3], h[3], c[3], radius2;
  };
  constexpr std::size_t kMax = 64;
  std::array<Other, kMax> others;
  std::size_t n = 0, rest = regions.size();  // regions from `rest` on: the plain test
  for (std::size_t k = 0; k < regions.size(); ++k) {
    if (k == self) continue;
    if (n == kMax) {
      rest = k;
      break;
    }
    Other& o = others[n++];
    const Eigen::Matrix3d r = regions[k].sensor_in_object.orientation.toRotationMatrix();
    for (int i = 0; i < 9; ++i) o.r[i] = static_cast<float>(r(i / 3, i % 3));
    const Eigen::Vector3d h = regions[k].size_m * 0.5 + Eigen::Vector3d::Constant(margin_m);
    const Eigen::Vector3d c = regions[k].sensor_in_object.inverse().position;
    for (int i = 0; i < 3; ++i) {
      o.t[i] = static_cast<float>(regions[k].sensor_in_object.position[i]);
      o.h[i] = static_cast<float>(h[i]);
      o.c[i] = static_cast<float>(c[i]);
    }
    o.radius2 = static_cast<float>(h.squaredNorm()) * 1.0001f;
  }
  for (const auto& p : all) {
    bool inside_other = false;
    for (std::size_t k = 0; k < n && !inside_other; ++k) {
      const Other& o = others[k];
      const float dx = p.x - o.c[0], dy = p.y - o.c[1], dz = p.z - o.c[2];
      if (dx * dx + dy * dy + dz * dz > o.radius2) continue;  // outside its box's bounding sphere
      const float lx = o.r[0] * p.x + o.r[1] * p.y + o.r[2] * p.z + o.t[0];
      const float ly = o.r[3] * p.x + o.r[4] * p.y + o.r[5] * p.z + o.t[1];
      const float lz = o.r[6] * p.x + o.r[7] * p.y + o.r[8] * p.z + o.t[2];
      inside_other = std::abs(lx) <= o.h[0] && std::abs(ly) <= o.h[1] && std::abs(lz) <= o.h[2];
    }
    for (std::size_t k = rest; k < regions.size() && !inside_other; ++k) {
      if (k == self) continue;
      const Eigen::Vector3d local = regions[k].sensor_in_object * Eigen::Vector3d(p.x, p.y, p.z);
      inside_other = (local.array().abs() <= regions[k].size_m.array() * 0.5 + margin_m).all();
    }
    if (!inside_other) out.push_back(p);
  }
}

void points_outside_tool(const Cloud& all, const ToolRegion& tool, double margin_m, Cloud& out) {
  out.clear();
  const double sphere = tool.radius_m + margin_m, rod = tool.rod_half_width_m + margin_m;
  for (const auto& p : all) {
    const Eigen::Vector3d d = Eigen::Vector3d(p.x, p.y, p.z) - tool.centre;
    const double along = d.dot(tool.up);
    const bool on_sphere = d.norm() <= sphere;
    const bool on_rod = along > 0.0 && (d - along * tool.up).norm() <= rod;
    if (!on_sphere && !on_rod) out.push_back(p);
  }
}

PixelWindow object_window(const Intrinsics& in, const Pose& pose, const Eigen::AlignedBox3d& bounds,
                          const Eigen::Vector3d& velocity, double dt_s, double margin_m) {
  const Eigen::Vector3d lo = bounds.min().array() - margin_m, hi = bounds.max().array() + margin_m;
  double u0 = 1e30, v0 = 1e30, u1 = -1e30, v1 = -1e30;
  for (int c = 0; c < 16; ++c) {  // 8 corners, then the same moved by velocity·dt
    const Eigen::Vector3d corner((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
    const Eigen::Vector3d p = pose * corner + ((c & 8) ? Eigen::Vector3d(velocity * dt_s) : Eigen::Vector3d::Zero());
    if (p.z() < 0.1) return PixelWindow{};
    const double u = in.fx * p.x() / p.z() + in.cx, v = in.fy * p.y() / p.z() + in.cy;
    u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
  }
  // Pixel (u, v) covers [u − ½, u + ½): whole pixels around the projection, clipped to the image.
  const auto clip = [](double x, int size) { return static_cast<int>(std::clamp(x, 0.0, static_cast<double>(size))); };
  PixelWindow w{clip(std::floor(u0), in.width), clip(std::floor(v0), in.height), clip(std::ceil(u1) + 1, in.width),
                clip(std::ceil(v1) + 1, in.height)};
  if (w.empty()) w = PixelWindow{0, 0, 1, 1};  // off the image: nothing of it can be seen, but it is a window
  return w;
}

PixelWindow window_union(const PixelWindow& a, const PixelWindow& b) {
  if (a.empty() || b.empty()) return PixelWindow{};
  return {std::min(a.u0, b.u0), std::min(a.v0, b.v0), std::max(a.u1, b.u1), std::max(a.v1, b.v1)};
}

Cloud::Ptr sample_box_surface(const Eigen::Vector3d& size_m, double spacing_m) {
  auto cloud = std::make_shared<Cloud>();
  const Eigen::Vector3d h = 0.5 * size_m;
  for (int axis = 0; axis < 3; ++axis) {
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    const int na = std::max(1, static_cast<int>(std::ceil(size_m[a] / spacing_m)));
    const int nb = std::max(1, static_cast<int>(std::ceil(size_m[b] / spacing_m)));
    for (int side = -1; side <= 1; side += 2)
      for (int i = 0; i <= na; ++i)
        for (int j = 0; j <= nb; ++j) {
          Eigen::Vector3d p;
          p[axis] = side * h[axis];
          p[a] = -h[a] + size_m[a] * i / na;
          p[b] = -h[b] + size_m[b] * j / nb;
          cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                         static_cast<float>(p.z())));
        }
  }
  return cloud;
}

}  // namespace mmt::controlled
