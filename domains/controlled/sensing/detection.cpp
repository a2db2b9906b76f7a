#include "domains/controlled/sensing/detection.hpp"

#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "common/error.hpp"
#include "domains/controlled/sensing/preprocess.hpp"

namespace mmt::controlled {
namespace {


double quantile(std::vector<double>& v, double q) {
  const auto k = static_cast<std::ptrdiff_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[static_cast<std::size_t>(k)];
}

// Orders three (edge, axis) pairs longest first and makes the frame right-handed (a box is symmetric under
// flipping an axis, so negating z is free).
OrientedBox make_box(const Eigen::Vector3d& centre, std::array<std::pair<double, Eigen::Vector3d>, 3> edges) {
  std::sort(edges.begin(), edges.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  Eigen::Matrix3d r;
  r.col(0) = edges[0].second.normalized();
  r.col(1) = edges[1].second.normalized();
  r.col(2) = r.col(0).cross(r.col(1));
  OrientedBox box;
  box.pose.position = centre;
  box.pose.orientation = Eigen::Quaterniond(r).normalized();
  box.size = Eigen::Vector3d(edges[0].first, edges[1].first, edges[2].first);
  return box;
}

// Floor-plane basis: e1, e2 span the floor, n is its (upward) normal.
struct FloorBasis {
  Eigen::Vector3d e1, e2, n;
  explicit FloorBasis(const Plane& floor) : n(floor.normal.normalized()) {
    const Eigen::Vector3d seed = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    e1 = (seed - seed.dot(n) * n).normalized();
    e2 = n.cross(e1);
  }
};

// A cluster that cannot be a box of edges `size` (sorted) resting on the floor: higher than its longest edge, or
// wider along either floor axis than its footprint's diagonal, by more than `margin`. One pass, no fit.
bool unlike_box(const Cloud& part, const Plane& floor, const FloorBasis& basis, const Eigen::Vector3d& size,
                double margin) {
  double top = -INFINITY;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = -lo;
  for (const auto& p : part.points) {
    const Eigen::Vector3d v(p.x, p.y, p.z);
    top = std::max(top, floor.signed_distance(v));
    const Eigen::Vector2d xy(basis.e1.dot(v), basis.e2.dot(v));
    lo = lo.cwiseMin(xy);
    hi = hi.cwiseMax(xy);
  }
  const double diagonal = std::hypot(size.x(), size.y());
  return top > size.x() + margin || (hi - lo).maxCoeff() > diagonal + margin;
}

}  // namespace

OrientedBox fit_oriented_box(const Cloud& cloud) {
  std::vector<Eigen::Vector3d> pts;
  for (const auto& p : cloud.points)
    if (finite(p)) pts.emplace_back(p.x, p.y, p.z);
  MMT_THROW_UNLESS(pts.size() >= 4, "an oriented box needs at least 4 finite points");
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  std::array<std::pair<double, Eigen::Vector3d>, 3> edges;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector3d axis = eig.eigenvectors().col(a);
    double lo = INFINITY, hi = -INFINITY;
    for (const auto& p : pts) {
      lo = std::min(lo, axis.dot(p));
      hi = std::max(hi, axis.dot(p));
    }
    edges[static_cast<std::size_t>(a)] = {hi - lo, axis};
    centre += 0.5 * (lo + hi) * axis;
  }
  return make_box(centre, edges);
}

OrientedBox fit_box_on_floor(const Cloud& cloud, const Plane& floor, double q) {
  const FloorBasis basis(floor);
  std::vector<Eigen::Vector2d> xy;
  std::vector<double> h;
  for (const auto& p : cloud.points) {
    if (!finite(p)) continue;
    const Eigen::Vector3d v(p.x, p.y, p.z);
    xy.emplace_back(basis.e1.dot(v), basis.e2.dot(v));
    h.push_back(floor.signed_distance(v));
  }
  MMT_THROW_UNLESS(xy.size() >= 4, "a box on the floor needs at least 4 finite points");

  // Robust extents of the footprint along direction angle t (and its perpendicular).
  std::vector<double> s(xy.size()), u(xy.size());
  const auto extents = [&](double t, std::array<double, 4>& out) {
    const Eigen::Vector2d a(std::cos(t), std::sin(t)), b(-std::sin(t), std::cos(t));
    for (std::size_t i = 0; i < xy.size(); ++i) {
      s[i] = a.dot(xy[i]);
      u[i] = b.dot(xy[i]);
    }
    out = {quantile(s, q), quantile(s, 1 - q), quantile(u, q), quantile(u, 1 - q)};
    return (out[1] - out[0]) * (out[3] - out[2]);
  };
  // PCA angle as the start, then the minimum-area rectangle: coarse 1° scan over the quarter turn, then 0.05°.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : xy) mean += p;
  mean /= static_cast<double>(xy.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : xy) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Vector2d major = eig.eigenvectors().col(1);
  const double pca = std::atan2(major.y(), major.x());
  std::array<double, 4> ext{};
  double best_t = pca, best_area = extents(pca, ext);
  constexpr double kDeg = M_PI / 180.0;
  for (int k = -45; k < 45; ++k) {
    const double t = pca + k * kDeg, area = extents(t, ext);
    if (area < best_area) best_area = area, best_t = t;
  }
  const double coarse = best_t;
  for (int k = -20; k <= 20; ++k) {
    const double t = coarse + k * 0.05 * kDeg, area = extents(t, ext);
    if (area < best_area) best_area = area, best_t = t;
  }
  extents(best_t, ext);

  // Height: the top surface is the points near the highest ones; its median is robust to noise both ways.
  std::vector<double> hs = h;
  const double top = quantile(hs, 1 - q);
  std::vector<double> top_h;
  for (double v : h)
    if (v > top - 0.15 * top - 0.004) top_h.push_back(v);
  const double height = quantile(top_h, 0.5);

  const Eigen::Vector3d a = std::cos(best_t) * basis.e1 + std::sin(best_t) * basis.e2;
  const Eigen::Vector3d b = basis.n.cross(a);
  const Eigen::Vector3d origin = -floor.d * basis.n;  // foot of the sensor's origin on the floor
  const Eigen::Vector3d centre =
      origin + 0.5 * (ext[0] + ext[1]) * a + 0.5 * (ext[2] + ext[3]) * b + 0.5 * height * basis.n;
  return make_box(centre, {{{ext[1] - ext[0], a}, {ext[3] - ext[2], b}, {height, basis.n}}});
}

std::string Detection::describe() const {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%.3f x %.3f x %.3f m at [%.3f %.3f %.3f] (sensor), %zu points, %zu clusters",
                box.size.x(), box.size.y(), box.size.z(), box.pose.position.x(), box.pose.position.y(),
                box.pose.position.z(), points->size(), candidates);
  return buf;
}

std::string Detection::closest() const {
  char line[200];
  std::string text = "the closest: ";
  for (std::size_t i = 0; i < best.size(); ++i) {
    const DetectionCandidate& k = best[i];
    std::snprintf(line, sizeof line, "%s%.3f x %.3f x %.3f m at [%.2f %.2f %.2f] (%zu points)", i ? "; " : "",
                  k.size.x(), k.size.y(), k.size.z(), k.position.x(), k.position.y(), k.position.z(), k.points);
    text += line;
  }
  return text;
}

std::string Detection::mismatch(const std::string& name, const Eigen::Vector3d& expected) const {
  char line[200];
  std::snprintf(line, sizeof line, "no cluster in the first frame is like '%s' (%.3f x %.3f x %.3f m); ",
                name.c_str(), expected.x(), expected.y(), expected.z());
  return line + closest() + ". Give the object's size (--object box:LxWxH or a library entry), aim the camera, or pass "
                "--accept-size-mismatch to track the closest anyway";
}

std::optional<Detection> detect_box(const Cloud& frame, const Plane& floor, double floor_cut_m,
                                    const DetectionConfig& c) {
  MMT_THROW_UNLESS(c.leaf_m > 0 && c.cluster_tolerance_m > c.leaf_m && c.min_cluster_points > 0 &&
                       c.max_height_m > floor_cut_m && c.search_radius_m > 0 && c.size_tolerance_m > 0,
                   "detection: leaf > 0, tolerance > leaf, min points > 0, max height above the cut, radius > 0");
  const auto in_band = [&](const pcl::PointXYZ& p) {
    if (!finite(p)) return false;
    const double h = floor.signed_distance(Eigen::Vector3d(p.x, p.y, p.z));
    return h > floor_cut_m && h < c.max_height_m;
  };
  Cloud above;
  for (const auto& p : frame.points)
    if (in_band(p)) above.push_back(p);
  auto down = std::make_shared<Cloud>();
  VoxelGrid(c.leaf_m).filter(above, *down);
  if (down->size() < static_cast<std::size_t>(c.min_cluster_points)) return std::nullopt;

  std::vector<pcl::PointIndices> clusters;
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  ec.setClusterTolerance(c.cluster_tolerance_m);
  ec.setMinClusterSize(c.min_cluster_points);
  ec.setMaxClusterSize(static_cast<int>(down->size()));
  ec.setSearchMethod(tree);
  ec.setInputCloud(down);
  ec.extract(clusters);

  const FloorBasis basis(floor);
  const auto along_floor = [&](const Eigen::Vector3d& v) { return v - basis.n.dot(v) * basis.n; };
  double best_score = INFINITY;
  std::optional<OrientedBox> best;
  std::size_t candidates = 0;
  std::vector<std::pair<double, DetectionCandidate>> weighed;
  for (const auto& idx : clusters) {
    Cloud part;
    for (int i : idx.indices) part.push_back((*down)[static_cast<std::size_t>(i)]);
    if (c.skip_unlike_clusters && c.expected_size &&
        unlike_box(part, floor, basis, *c.expected_size, 2 * c.size_tolerance_m))
      continue;
    const OrientedBox box = fit_box_on_floor(part, floor, 0.0);
    double score = -static_cast<double>(part.size()) * 1e-6;  // all else equal, the biggest cluster
    if (c.expected_position_in_sensor) {
      const double dist = along_floor(box.pose.position - *c.expected_position_in_sensor).norm();
      if (dist > c.search_radius_m) continue;
      score += dist;
    }
    if (c.expected_size) score += 4.0 * (box.size - *c.expected_size).cwiseAbs().sum();
    ++candidates;
    weighed.push_back({score, {box.size, box.pose.position, part.size()}});
    if (score < best_score) best_score = score, best = box;
  }
  if (!best) return std::nullopt;

  // Refit at full resolution on every point inside the chosen footprint, widened by one clustering distance.
  const Pose to_box = best->pose.inverse();
  const Eigen::Vector3d half = 0.5 * best->size + Eigen::Vector3d::Constant(c.cluster_tolerance_m);
  Detection d;
  d.points = std::make_shared<Cloud>();
  for (const auto& p : above.points) {
    const Eigen::Vector3d b = to_box * Eigen::Vector3d(p.x, p.y, p.z);
    if ((b.cwiseAbs().array() <= half.array()).all()) d.points->push_back(p);
  }
  d.box = fit_box_on_floor(*d.points, floor);
  d.candidates = candidates;
  std::sort(weighed.begin(), weighed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (std::size_t i = 0; i < weighed.size() && i < 3; ++i) d.best.push_back(weighed[i].second);
  if (c.expected_size) {
    d.size_error_m = (d.box.size - *c.expected_size).cwiseAbs().maxCoeff();
    d.size_matches = d.size_error_m <= c.size_tolerance_m;
  }
  return d;
}

}  // namespace mmt::controlled
