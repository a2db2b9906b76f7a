#include "domains/controlled/sensing/preprocess.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <sstream>

#include "common/cli.hpp"
#include "common/error.hpp"

namespace mmt::controlled {
namespace {

constexpr std::uint64_t kEmpty = ~std::uint64_t{0};


std::uint64_t hash_key(std::uint64_t k) {
  k ^= k >> 33;
  k *= 0xff51afd7ed558ccdull;
  k ^= k >> 33;
  return k;
}

}  // namespace

VoxelGrid::VoxelGrid(double leaf_m, std::size_t expected_voxels) : leaf_(leaf_m) {
  MMT_THROW_UNLESS(leaf_m > 1e-4 && leaf_m < 1.0, "voxel leaf must be in (0.1 mm, 1 m)");
  inv_leaf_ = static_cast<float>(1.0 / leaf_m);
  std::size_t n = 1024;
  while (n < 2 * expected_voxels) n <<= 1;
  cells_.assign(n, Cell{kEmpty, 0, 0, 0, 0});
  used_.reserve(expected_voxels);
}

void VoxelGrid::clear() {
  for (auto slot : used_) cells_[slot].key = kEmpty;
  used_.clear();
}

void VoxelGrid::grow() {
  std::vector<Cell> old;
  old.swap(cells_);
  std::vector<std::uint32_t> order;
  order.swap(used_);
  cells_.assign(old.size() * 2, Cell{kEmpty, 0, 0, 0, 0});
  used_.reserve(order.size() * 2);
  const std::size_t mask = cells_.size() - 1;
  for (auto slot : order) {
    const Cell& c = old[slot];
    std::size_t i = hash_key(c.key) & mask;
    while (cells_[i].key != kEmpty) i = (i + 1) & mask;
    cells_[i] = c;
    used_.push_back(static_cast<std::uint32_t>(i));
  }
}

void VoxelGrid::add(const pcl::PointXYZ& p) {
  // 21 bits per axis: +-1e6 leaves, far beyond any depth camera's range at millimetre leaves.
  const auto ix = static_cast<std::int64_t>(std::floor(p.x * inv_leaf_)) + (1 << 20);
  const auto iy = static_cast<std::int64_t>(std::floor(p.y * inv_leaf_)) + (1 << 20);
  const auto iz = static_cast<std::int64_t>(std::floor(p.z * inv_leaf_)) + (1 << 20);
  const std::uint64_t key = (static_cast<std::uint64_t>(ix) << 42) | (static_cast<std::uint64_t>(iy) << 21) |
                            static_cast<std::uint64_t>(iz);
  // Points come in scan order, so most fall in the leaf of the point before (a 10 mm leaf spans ~5 pixels of a
  // row at 1 m): that leaf is tried first, without hashing or probing the table.
  if (!used_.empty() && cells_[last_].key == key) {
    Cell& c = cells_[last_];
    c.sx += p.x;
    c.sy += p.y;
    c.sz += p.z;
    ++c.n;
    return;
  }
  if (2 * (used_.size() + 1) > cells_.size()) grow();
  const std::size_t mask = cells_.size() - 1;
  std::size_t i = hash_key(key) & mask;
  while (cells_[i].key != kEmpty && cells_[i].key != key) i = (i + 1) & mask;
  Cell& c = cells_[i];
  if (c.key == kEmpty) {
    c = Cell{key, 0, 0, 0, 0};
    used_.push_back(static_cast<std::uint32_t>(i));
  }
  last_ = i;
  c.sx += p.x;
  c.sy += p.y;
  c.sz += p.z;
  ++c.n;
}

void VoxelGrid::emit(Cloud& out) const {
  out.clear();
  out.reserve(used_.size());
  for (auto slot : used_) {
    const Cell& c = cells_[slot];
    const float inv = 1.0f / static_cast<float>(c.n);
    out.push_back(pcl::PointXYZ(c.sx * inv, c.sy * inv, c.sz * inv));
  }
  out.width = static_cast<std::uint32_t>(out.size());
  out.height = 1;
  out.is_dense = true;
}

void VoxelGrid::filter(const Cloud& in, Cloud& out) {
  clear();
  for (const auto& p : in.points)
    if (finite(p)) add(p);
  emit(out);
}

void VoxelGrid::filter(const Cloud& in, const PixelWindow& w, const std::vector<std::uint8_t>& keep, Cloud& out) {
  MMT_DEMAND(keep.size() == static_cast<std::size_t>(w.area()), "one keep flag per window pixel");
  clear();
  const auto width = static_cast<std::size_t>(w.u1 - w.u0);
  for (int v = w.v0; v < w.v1; ++v) {
    const pcl::PointXYZ* row = in.points.data() + static_cast<std::size_t>(v) * in.width + static_cast<std::size_t>(w.u0);
    const std::uint8_t* flags = keep.data() + static_cast<std::size_t>(v - w.v0) * width;
    for (std::size_t u = 0; u < width; ++u)
      if (flags[u]) add(row[u]);
  }
  emit(out);
}

void VoxelGrid::filter(const Cloud& in, const std::vector<std::uint8_t>& keep, Cloud& out) {
  MMT_DEMAND(keep.size() == in.size(), "one keep flag per point");
  clear();
  // Few points survive the floor cut: skip eight flags at a time where none is set.
  const std::size_t n = in.size();
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    std::uint64_t word;
    std::memcpy(&word, keep.data() + i, sizeof word);
    if (word == 0) continue;
    for (std::size_t j = i; j < i + 8; ++j)
      if (keep[j]) add(in[j]);
  }
  for (; i < n; ++i)
    if (keep[i]) add(in[i]);
  emit(out);
}

std::optional<PlaneFit> fit_plane_ransac(const Cloud& cloud, const PlaneFitConfig& config,
                                         double min_inlier_fraction) {
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(cloud.size());
  for (const auto& p : cloud.points)
    if (finite(p)) pts.emplace_back(p.x, p.y, p.z);
  if (pts.size() < 3) return std::nullopt;

  std::mt19937_64 rng(config.seed);
  std::uniform_int_distribution<std::size_t> pick(0, pts.size() - 1);
  Plane best;
  std::size_t best_count = 0;
  for (int it = 0; it < config.iterations; ++it) {
    const auto& a = pts[pick(rng)];
    const auto& b = pts[pick(rng)];
    const auto& c = pts[pick(rng)];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-9) continue;
    n.normalize();
    const double d = -n.dot(a);
    std::size_t count = 0;
    for (const auto& p : pts) count += std::abs(n.dot(p) + d) < config.inlier_distance_m;
    if (count > best_count) {
      best_count = count;
      best = Plane{n, d};
    }
  }
  if (best_count < 3 || static_cast<double>(best_count) < min_inlier_fraction * static_cast<double>(pts.size()))
    return std::nullopt;

  // Least-squares refit: the normal is the smallest-eigenvalue eigenvector of the inliers' covariance.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::size_t n_in = 0;
  for (const auto& p : pts)
    if (std::abs(best.signed_distance(p)) < config.inlier_distance_m) {
      mean += p;
      ++n_in;
    }
  mean /= static_cast<double>(n_in);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts)
    if (std::abs(best.signed_distance(p)) < config.inlier_distance_m) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Vector3d n = eig.eigenvectors().col(0).normalized();
  if (n.dot(best.normal) < 0) n = -n;
  PlaneFit fit;
  fit.plane = Plane{n, -n.dot(mean)};
  fit.inliers = n_in;
  return fit;
}

FloorRemoval::FloorRemoval(const FloorRemovalConfig& config) : config_(config) {
  MMT_THROW_UNLESS(config.cut_quantile > 0.5 && config.cut_quantile <= 1.0, "floor cut quantile in (0.5, 1]");
  MMT_THROW_UNLESS(config.cut_margin_m >= 0.0, "floor cut margin must be >= 0");
  MMT_THROW_UNLESS(config.noise_sigmas >= 0.0 && config.axial_noise_a_m >= 0.0 &&
                       config.axial_noise_b_per_m >= 0.0 && config.quantization_per_m >= 0.0,
                   "floor noise model: sigmas, a, b and quantization must be >= 0");
  MMT_THROW_UNLESS(config.ransac.inlier_distance_m > 0.0 && config.ransac.iterations > 0,
                   "floor RANSAC: positive threshold and iterations");
}

bool FloorRemoval::learn(const Cloud& first) {
  const auto fit = fit_plane_ransac(first, config_.ransac);
  if (!fit) return false;
  const Plane floor = fit->plane.facing(Eigen::Vector3d::Zero());
  std::vector<double> heights;
  for (const auto& p : first.points) {
    if (!finite(p)) continue;
    const double h = floor.signed_distance(Eigen::Vector3d(p.x, p.y, p.z));
    if (std::abs(h) < config_.ransac.inlier_distance_m) heights.push_back(h);
  }
  const auto k = static_cast<std::size_t>(config_.cut_quantile * static_cast<double>(heights.size() - 1));
  std::nth_element(heights.begin(), heights.begin() + static_cast<std::ptrdiff_t>(k), heights.end());
  cut_height_ = heights[k] + config_.cut_margin_m;
  floor_ = floor;
  return true;
}

std::size_t FloorRemoval::mark_above(const Cloud& cloud, std::vector<std::uint8_t>& keep) const {
  keep.resize(cloud.size());
  return mark_above(cloud.points.data(), cloud.size(), keep.data());
}

std::size_t FloorRemoval::mark_above(const pcl::PointXYZ* pts, std::size_t n, std::uint8_t* out) const {
  MMT_DEMAND(floor_.has_value(), "learn() the floor before removing it");
  const float nx = static_cast<float>(floor_->normal.x()), ny = static_cast<float>(floor_->normal.y()),
              nz = static_cast<float>(floor_->normal.z());
  const auto d = static_cast<float>(floor_->d);
  const auto cut = static_cast<float>(cut_height_);
  const auto k2 = static_cast<float>(config_.noise_sigmas * config_.noise_sigmas);
  const auto a = static_cast<float>(config_.axial_noise_a_m);
  const auto b = static_cast<float>(config_.axial_noise_b_per_m);
  const auto q = static_cast<float>(config_.quantization_per_m / std::sqrt(12.0));  // σ of a uniform step
  // Above the cut: h > max(cut, k·σ(z)·|n·p|/|p|). Squared (both sides are ≥ 0 once h > 0), so there is no sqrt
  // and no branch, and the loop vectorises; NaN points compare false and are dropped without a test of their own.
  std::size_t kept = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const float x = pts[i].x, y = pts[i].y, z = pts[i].z;
    const float along = nx * x + ny * y + nz * z;
    const float h = along + d;
    const float z2 = z * z;
    const float s = a + b * z2, qz = q * z2;
    const float sigma2 = s * s + qz * qz;
    const float r2 = x * x + y * y + z2;
    const bool above = (h > cut) & (h > 0.0f) & (h * h * r2 > k2 * sigma2 * along * along);
    out[i] = above;
    kept += above;
  }
  return kept;
}

Roi parse_roi(const std::string& spec) {
  const std::string fix = "; use XMIN,XMAX,YMIN,YMAX,ZMIN,ZMAX in metres (sensor frame), e.g. -0.5,0.5,-0.5,0.5,0.4,2";
  std::vector<double> d = parse_number_list("--roi", spec, 6, ',', fix);
  std::array<float, 6> v{};
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<float>(d[i]);
  Roi roi;
  roi.min = Eigen::Vector3f(v[0], v[2], v[4]);
  roi.max = Eigen::Vector3f(v[1], v[3], v[5]);
  if (!(roi.min.array() < roi.max.array()).all())
    throw ConfigError("--roi '" + spec + "': each minimum must be below its maximum" + fix);
  return roi;
}

Preprocessor::Preprocessor(const PreprocessConfig& config)
    : config_(config), grid_(config.leaf_m), floor_(config.floor) {
  MMT_THROW_UNLESS((config.roi.min.array() <= config.roi.max.array()).all(), "ROI: min <= max on every axis");
}

bool Preprocessor::learn(const Cloud& first_frame) {
  cropped_.clear();
  for (const auto& p : first_frame.points)
    if (config_.roi.contains(p)) cropped_.push_back(p);
  Cloud down;
  grid_.filter(cropped_, down);
  return floor_.learn(down);
}

void Preprocessor::crop(const pcl::PointXYZ* pts, std::size_t n, std::uint8_t* flags) const {
  // Bounds in locals: the byte stores may alias anything, and the compiler would reload them every point.
  const float x0 = config_.roi.min.x(), x1 = config_.roi.max.x(), y0 = config_.roi.min.y(),
              y1 = config_.roi.max.y(), z0 = config_.roi.min.z(), z1 = config_.roi.max.z();
  for (std::size_t i = 0; i < n; ++i) {
    const float x = pts[i].x, y = pts[i].y, z = pts[i].z;
    flags[i] = (x >= x0) & (x <= x1) & (y >= y0) & (y <= y1) & (z >= z0) & (z <= z1);
  }
}

void Preprocessor::process(const Cloud& frame, Cloud& out, StageTimes& times) {
  process(frame, PixelWindow{}, out, times);
}

void Preprocessor::process(const Cloud& frame, PixelWindow w, Cloud& out, StageTimes& times) {
  using Clock = std::chrono::steady_clock;
  const auto ns = [](Clock::duration d) { return std::chrono::duration_cast<std::chrono::nanoseconds>(d).count(); };
  w.u0 = std::max(w.u0, 0);
  w.v0 = std::max(w.v0, 0);
  w.u1 = std::min(w.u1, static_cast<int>(frame.width));
  w.v1 = std::min(w.v1, static_cast<int>(frame.height));
  const bool windowed = frame.height > 1 && !w.empty();
  // Row by row within the window, else the whole cloud as one row; flags are per pixel processed.
  const std::size_t rows = windowed ? static_cast<std::size_t>(w.v1 - w.v0) : 1;
  const std::size_t width = windowed ? static_cast<std::size_t>(w.u1 - w.u0) : frame.size();
  const auto row_start = [&](std::size_t r) {
    return windowed ? frame.points.data() + (static_cast<std::size_t>(w.v0) + r) * frame.width + static_cast<std::size_t>(w.u0)
                    : frame.points.data();
  };
  const auto t0 = Clock::now();
  // The crop flags points rather than copying them, so the later stages see the cloud's own layout.
  const bool crop_roi = (config_.roi.min.array().isFinite() || config_.roi.max.array().isFinite()).any();
  if (crop_roi) {
    in_roi_.resize(rows * width);
    for (std::size_t r = 0; r < rows; ++r) crop(row_start(r), width, in_roi_.data() + r * width);
  }
  const auto t1 = Clock::now();
  keep_.resize(rows * width);
  for (std::size_t r = 0; r < rows; ++r) floor_.mark_above(row_start(r), width, keep_.data() + r * width);
  if (crop_roi)
    for (std::size_t i = 0; i < keep_.size(); ++i) keep_[i] &= in_roi_[i];
  const auto t2 = Clock::now();
  if (windowed)
    grid_.filter(frame, w, keep_, out);
  else
    grid_.filter(frame, keep_, out);
  const auto t3 = Clock::now();
  times.roi_ns = ns(t1 - t0);
  times.floor_ns = ns(t2 - t1);
  times.voxel_ns = ns(t3 - t2);
}

}  // namespace mmt::controlled
