#include "domains/controlled/tracking/object_likelihood.hpp"

#include <Eigen/Cholesky>
#include <array>
#include <algorithm>
#include <cmath>

#include "common/error.hpp"

namespace mmt::controlled {

ObjectLikelihood::ObjectLikelihood(const ObjectLikelihoodConfig& c) : config_(c) {
  MMT_THROW_UNLESS((c.box_size_m.array() > 0.0).all(), "box likelihood: box edges must be positive");
  MMT_THROW_UNLESS(c.coherence_weight > 0.0 && c.max_distance_m > 0.0, "box likelihood: w and max distance > 0");
  MMT_THROW_UNLESS(c.visibility_tolerance_m > 0.0 && c.model_points_per_face >= 0 && c.max_scene_points >= 10,
                   "box likelihood: visibility tolerance > 0, model points >= 0, max scene points >= 10");
  half_ = (0.5 * c.box_size_m).cast<float>();
  w_ = static_cast<float>(c.coherence_weight);
  d_max_ = static_cast<float>(c.max_distance_m);
  log_c_max_ = -std::log1p(w_ * d_max_ * d_max_);
  if (c.floor) {
    floor_n_ = c.floor->normal.cast<float>();
    floor_d_ = static_cast<float>(c.floor->d);
    floor_band_ = static_cast<float>(c.floor_band_m);
  }
  for (auto* v : {&xs_, &ys_, &zs_, &mask_}) v->reserve(c.max_scene_points + kBlock);
  for (auto* v : {&axs_, &ays_, &azs_, &amask_}) v->reserve(4 * c.max_scene_points + kBlock);

  mesh_ = c.mesh.get();
  if (mesh_) {
    MMT_THROW_UNLESS(mesh_->field.band() >= static_cast<float>(c.max_distance_m) - 1e-6f,
                     "object likelihood: the mesh's distance field must reach the maximum distance");
    model_points_ = mesh_->visibility_points;
    model_normals_ = mesh_->visibility_normals;
    const PrincipalBox box = object_box(*mesh_->mesh);  // the floor band's box, however the mesh is turned
    half_ = (0.5 * box.size_m).cast<float>();
    centre_ = box.pose.position.cast<float>();
    box_axes_ = box.pose.orientation.toRotationMatrix().cast<float>();
    return;
  }
  const int g = static_cast<int>(std::lround(std::sqrt(static_cast<double>(c.model_points_per_face))));
  for (int axis = 0; axis < 3 && g > 0; ++axis) {
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    for (int side = -1; side <= 1; side += 2)
      for (int i = 0; i < g; ++i)
        for (int j = 0; j < g; ++j) {
          Eigen::Vector3f p, n = Eigen::Vector3f::Zero();
          p[axis] = static_cast<float>(side) * half_[axis];
          // Inset from the edges: edge pixels are where depth sensors drop out.
          p[a] = half_[a] * (-0.8f + 1.6f * (static_cast<float>(i) + 0.5f) / static_cast<float>(g));
          p[b] = half_[b] * (-0.8f + 1.6f * (static_cast<float>(j) + 0.5f) / static_cast<float>(g));
          n[axis] = static_cast<float>(side);
          model_points_.push_back(p);
          model_normals_.push_back(n);
        }
  }
}

void ObjectLikelihood::set_frame(const Cloud& points, const Cloud* organized, const Intrinsics* intrinsics) {
  xs_.clear();
  ys_.clear();
  zs_.clear();
  for (auto* v : {&axs_, &ays_, &azs_, &amask_}) v->clear();
  for (const auto& p : points.points)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) {
      axs_.push_back(p.x);
      ays_.push_back(p.y);
      azs_.push_back(p.z);
      amask_.push_back(1.0f);
    }
  all_count_ = axs_.size();
  while (axs_.size() % kBlock != 0) {  // as the subsample: whole blocks, the padding weighs nothing
    axs_.push_back(0.0f);
    ays_.push_back(0.0f);
    azs_.push_back(0.0f);
    amask_.push_back(0.0f);
  }
  const std::size_t n = points.size();
  const std::size_t stride = std::max<std::size_t>(1, (n + config_.max_scene_points - 1) / config_.max_scene_points);
  for (std::size_t i = 0; i < n; i += stride) {
    const auto& p = points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    xs_.push_back(p.x);
    ys_.push_back(p.y);
    zs_.push_back(p.z);
  }
  count_ = xs_.size();
  mask_.assign(count_, 1.0f);
  while (xs_.size() % kBlock != 0) {  // whole blocks for the vectorised loop; the padding weighs nothing
    xs_.push_back(0.0f);
    ys_.push_back(0.0f);
    zs_.push_back(0.0f);
    mask_.push_back(0.0f);
  }
  have_depth_ = organized != nullptr && organized->height > 1 && intrinsics != nullptr && !xs_.empty();
  if (!have_depth_) return;
  // The organized frame is read in place: the few thousand lookups per frame fall in the object's image region.
  intrinsics_ = *intrinsics;
  organized_ = organized->points.data();
  image_w_ = static_cast<int>(organized->width);
  image_h_ = static_cast<int>(organized->height);
}

namespace {

// The frame about which `turns` (rotations in the frame) map the mesh best onto itself, from `frame`: a few
// Levenberg–Marquardt steps on the samples' distances to the surface once turned, F updated as F·(exp ω, t). A
// scanned box's centroid and principal axes sit a millimetre or two off the centre its faces are symmetric
// about (a bulge moves the centroid, not the faces), which would make the other of two equivalent poses look
// millimetres off.
Pose refine_symmetry_frame(const DistanceField& field, const std::vector<Eigen::Vector3d>& points,
                           const std::vector<Eigen::Quaterniond>& turns, Pose frame) {
  const auto residuals = [&](const Pose& f, Eigen::VectorXd& r) {
    r.resize(static_cast<Eigen::Index>(points.size() * turns.size()));
    Eigen::Index k = 0;
    for (const auto& q : turns) {
      Pose t;
      t.orientation = q;
      const Pose moved = f * t * f.inverse();
      for (const auto& p : points) {
        const Eigen::Vector3f m = (moved * p).cast<float>();
        r(k++) = field.signed_distance(m.x(), m.y(), m.z());
      }
    }
  };
  const auto step = [](const Pose& f, const Eigen::Matrix<double, 6, 1>& d) {
    Pose g = f;
    g.position += f.orientation * d.tail<3>();
    g.orientation = (f.orientation * so3_exp(d.head<3>())).normalized();
    return g;
  };
  Eigen::VectorXd r, rh;
  residuals(frame, r);
  double cost = r.squaredNorm(), lambda = 1e-3;
  for (int it = 0; it < 15; ++it) {
    Eigen::MatrixXd j(r.size(), 6);
    for (int a = 0; a < 6; ++a) {
      Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
      d(a) = a < 3 ? 1e-3 : 1e-4;  // rad, m
      residuals(step(frame, d), rh);
      j.col(a) = (rh - r) / d(a);
    }
    const Eigen::Matrix<double, 6, 6> jtj = j.transpose() * j;
    const Eigen::Matrix<double, 6, 1> jtr = j.transpose() * r;
    const Eigen::Matrix<double, 6, 6> damped = jtj + lambda * Eigen::Matrix<double, 6, 6>(jtj.diagonal().asDiagonal());
    const Eigen::Matrix<double, 6, 1> d = -damped.ldlt().solve(jtr);
    const Pose next = step(frame, d);
    residuals(next, rh);
    if (rh.squaredNorm() < cost) {
      frame = next, r = rh, cost = rh.squaredNorm(), lambda *= 0.3;
      if (d.norm() < 1e-6) break;
    } else {
      lambda *= 10;
    }
  }
  return frame;
}

}  // namespace

std::shared_ptr<const MeshShape> MeshShape::build(const TriangleMesh& mesh, double cell_m, double band_m,
                                                  double sample_spacing_m) {
  const double spacing =
      sample_spacing_m > 0.0 ? sample_spacing_m : std::sqrt(mesh.area() / MeshShape::kVisibilitySamples);
  const SurfaceSamples samples = sample_mesh_surface(mesh, spacing);
  auto shape = std::make_shared<MeshShape>(MeshShape{DistanceField(mesh, cell_m, band_m), {}, {}, mesh.bounds().sizes(),
                                                     std::make_shared<TriangleMesh>(mesh), Symmetry::None, Pose{}});
  for (std::size_t i = 0; i < samples.points.size(); ++i) {
    shape->visibility_points.push_back(samples.points[i].cast<float>());
    shape->visibility_normals.push_back(samples.normals[i].cast<float>());
  }
  const SurfaceSamples dense = sample_mesh_surface(mesh, 0.005, 7);
  // Turned about `frame`, all but `share` of the samples stay within `tol` of the surface. An axial mesh must be
  // one to 1 mm (99 %: the field's interpolation rounds its edges); a box-shaped scan is a box to the tracker
  // when 95 % stay within 3 % of its largest extent (the YCB boxes' bulges and rounded edges: 4 to 6 mm, below
  // what the depth noise on their faces tells apart; the L bracket turned is centimetres off).
  const auto invariant = [&](const Pose& frame, double deg, const Eigen::Vector3d& axis, double tol, double share) {
    Pose turn;
    turn.orientation = Eigen::AngleAxisd(deg * M_PI / 180.0, axis);
    const Pose moved = frame * turn * frame.inverse();
    std::size_t off = 0;
    for (const auto& p : dense.points) {
      const Eigen::Vector3f r = (moved * p).cast<float>();
      off += std::abs(shape->field.signed_distance(r.x(), r.y(), r.z())) > static_cast<float>(tol);
    }
    return static_cast<double>(off) <= share * static_cast<double>(dense.points.size());
  };
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(), z = Eigen::Vector3d::UnitZ();
  const Pose principal = principal_frame(mesh);
  Pose own_axes;  // the mesh's own axes through its centre
  own_axes.position = principal.position;
  // Axial about a principal axis (each tried as z), else a box's half-turns about the own or principal axes.
  const std::array<Eigen::Quaterniond, 3> as_z = {Eigen::Quaterniond::Identity(),
                                                  Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, y)),
                                                  Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, x))};
  for (const Pose& base : {own_axes, principal})
    for (const auto& q : as_z) {
      Pose f = base;
      f.orientation = (base.orientation * q).normalized();
      if (invariant(f, 17, z, 1e-3, 0.01) && invariant(f, 41, z, 1e-3, 0.01) && invariant(f, 97, z, 1e-3, 0.01)) {
        shape->symmetry = Symmetry::Axial;
        shape->symmetry_frame = f;
        return shape;
      }
    }
  const double box_tol = std::max(1e-3, 0.03 * shape->extent_m.maxCoeff());
  std::vector<Eigen::Vector3d> some;  // every 4th sample: the frame's 6 parameters need no more
  for (std::size_t i = 0; i < dense.points.size(); i += 4) some.push_back(dense.points[i]);
  const std::vector<Eigen::Quaterniond> half_turns = {Eigen::Quaterniond(0, 1, 0, 0), Eigen::Quaterniond(0, 0, 1, 0),
                                                      Eigen::Quaterniond(0, 0, 0, 1)};
  for (const Pose& start : {own_axes, principal})
    if (const Pose f = refine_symmetry_frame(shape->field, some, half_turns, start);
        invariant(f, 180, x, box_tol, 0.05) && invariant(f, 180, y, box_tol, 0.05) &&
        invariant(f, 180, z, box_tol, 0.05)) {
      shape->symmetry = Symmetry::Box;
      shape->symmetry_frame = f;
      return shape;
    }
  shape->symmetry_frame = principal;
  return shape;
}

namespace {

// Scene → object frame, p_obj = Rᵀ(p − t), as plain floats the vectorised loops read.
struct ToObject {
  float r00, r01, r02, r10, r11, r12, r20, r21, r22, ox, oy, oz;
  explicit ToObject(const Eigen::Isometry3f& t) {
    const Eigen::Matrix3f rt = t.linear().transpose();
    const Eigen::Vector3f o = -(rt * t.translation());
    r00 = rt(0, 0), r01 = rt(0, 1), r02 = rt(0, 2), r10 = rt(1, 0), r11 = rt(1, 1), r12 = rt(1, 2);
    r20 = rt(2, 0), r21 = rt(2, 1), r22 = rt(2, 2), ox = o.x(), oy = o.y(), oz = o.z();
  }
};

// The floor band of a block of N points (object frame bx, by, bz; sensor frame xs, ys, zs): 1 where the camera's
// ray to the point enters the box of half extents h less than floor[4] above the floor (n = floor[0..2], d = floor[3],
// sensor frame), else 0. The ray's entry is the slabs' latest entry t_in before their first exit t_out (t = 1 at the
// point, in the box frame c + t·(p − c)); a ray that misses the box: the point's own height. min/max as
// (a + b ∓ |a − b|)/2, the three slabs written out and no branch, so the loop vectorises.
template <std::size_t N>  // inlined into each of its caller's vector clones
[[gnu::always_inline]] inline void mark_floor_band(const float* bx, const float* by, const float* bz, const float* xs,
                                                   const float* ys, const float* zs, const float* camera,
                                                   const Eigen::Vector3f& h, const float* floor, float* low) {
  const auto slab = [](float p, float c, float half, float& near, float& far) {
    const float inv = 1.0f / (p - c);  // ±inf along a slab: NaN below, and the point's own height
    const float t1 = (-half - c) * inv, t2 = (half - c) * inv;
    near = 0.5f * (t1 + t2 - std::abs(t1 - t2));
    far = 0.5f * (t1 + t2 + std::abs(t1 - t2));
  };
  for (std::size_t k = 0; k < N; ++k) {
    float nx, fx, ny, fy, nz, fz;
    slab(bx[k], camera[0], h.x(), nx, fx);
    slab(by[k], camera[1], h.y(), ny, fy);
    slab(bz[k], camera[2], h.z(), nz, fz);
    const float nxy = 0.5f * (nx + ny + std::abs(nx - ny)), fxy = 0.5f * (fx + fy - std::abs(fx - fy));
    const float t_in = 0.5f * (nxy + nz + std::abs(nxy - nz)), t_out = 0.5f * (fxy + fz - std::abs(fxy - fz));
    const float hit = static_cast<float>((t_in <= t_out) & (t_in > 0.0f));
    const float t_entry = 1.0f + hit * (t_in - 1.0f);
    const float height = t_entry * (floor[0] * xs[k] + floor[1] * ys[k] + floor[2] * zs[k]) + floor[3];
    low[k] = static_cast<float>(height < floor[4]);
  }
}

}  // namespace

double ObjectLikelihood::box_data_term(const Eigen::Isometry3f& t) const {
  const ToObject m(t);
  const float d_max = d_max_, w = w_;
  const float* xs = xs_.data();
  const float* ys = ys_.data();
  const float* zs = zs_.data();
  // Σ log(1 + w·d²) as the log of products over blocks of 16 points: (1 + w·d_max²)^16 stays far from float
  // overflow, and one log per block instead of per point makes this loop several times faster. The inner loop is
  // branch-free over a fixed block so it vectorises (the file is built with -O3 -fno-math-errno).
  const float hx = half_.x(), hy = half_.y(), hz = half_.z();
  const float* mask = mask_.data();
  double sum = 0.0;
  for (std::size_t b = 0; b < xs_.size(); b += kBlock) {  // a multiple of kBlock: padded with masked-out points
    float factor[kBlock];
    for (std::size_t k = 0; k < kBlock; ++k) {
      const std::size_t i = b + k;
      const float x = m.r00 * xs[i] + m.r01 * ys[i] + m.r02 * zs[i] + m.ox;
      const float y = m.r10 * xs[i] + m.r11 * ys[i] + m.r12 * zs[i] + m.oy;
      const float z = m.r20 * xs[i] + m.r21 * ys[i] + m.r22 * zs[i] + m.oz;
      // |SDF| of the box: outside, the length of the positive part of q; inside, minus its largest component.
      // max/min as (a + b ± |a − b|)/2: without -ffinite-math-only GCC will not turn comparisons into vector
      // max/min, and the loop would stay scalar.
      const float qx = std::abs(x) - hx, qy = std::abs(y) - hy, qz = std::abs(z) - hz;
      const float ex = 0.5f * (qx + std::abs(qx)), ey = 0.5f * (qy + std::abs(qy)), ez = 0.5f * (qz + std::abs(qz));
      const float myz = 0.5f * (qy + qz + std::abs(qy - qz));
      const float mx = 0.5f * (qx + myz + std::abs(qx - myz));
      const float d = std::sqrt(ex * ex + ey * ey + ez * ez) - 0.5f * (mx - std::abs(mx));
      const float dc = 0.5f * (d + d_max - std::abs(d - d_max));
      factor[k] = 1.0f + w * dc * dc * mask[i];
    }
    float prod = 1.0f;
    for (std::size_t k = 0; k < kBlock; ++k) prod *= factor[k];
    sum += static_cast<double>(std::log(prod));
  }
  return -sum;
}

double ObjectLikelihood::mesh_data_term(const Eigen::Isometry3f& t) const {
  const ToObject m(t);
  const float d_max = d_max_, w = w_;
  const float* xs = xs_.data();
  const float* ys = ys_.data();
  const float* zs = zs_.data();
  const float* mask = mask_.data();
  constexpr std::size_t kBatch = DistanceField::kMaxBatch;
  static_assert(kBatch % kBlock == 0);
  double sum = 0.0;
  for (std::size_t b = 0; b < xs_.size(); b += kBatch) {  // a multiple of kBlock, so whole blocks
    const std::size_t n = std::min(kBatch, xs_.size() - b);
    alignas(64) float x[kBatch], y[kBatch], z[kBatch], d[kBatch];
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t i = b + k;
      x[k] = m.r00 * xs[i] + m.r01 * ys[i] + m.r02 * zs[i] + m.ox;
      y[k] = m.r10 * xs[i] + m.r11 * ys[i] + m.r12 * zs[i] + m.oy;
      z[k] = m.r20 * xs[i] + m.r21 * ys[i] + m.r22 * zs[i] + m.oz;
    }
    mesh_->field.abs_distances(x, y, z, n, d);
    for (std::size_t blk = 0; blk < n; blk += kBlock) {  // as the box's loop: one log per 16 points
      float prod = 1.0f;
      for (std::size_t k = blk; k < blk + kBlock; ++k) {
        const float dc = 0.5f * (d[k] + d_max - std::abs(d[k] - d_max));
        prod *= 1.0f + w * dc * dc * mask[b + k];
      }
      sum += static_cast<double>(std::log(prod));
    }
  }
  return -sum;
}

double ObjectLikelihood::visibility_term(const Eigen::Isometry3f& t) const {
  return static_cast<double>(log_c_max_) * free_space_misses(t);
}

int ObjectLikelihood::free_space_misses(const Eigen::Isometry3f& t) const {
  if (!have_depth_) return 0;
  const auto& in = intrinsics_;
  const auto tol = static_cast<float>(config_.visibility_tolerance_m);
  const Eigen::Matrix3f r = t.linear();
  const auto fx = static_cast<float>(in.fx), fy = static_cast<float>(in.fy);
  const auto cx = static_cast<float>(in.cx) + 0.5f;
  const auto cy = static_cast<float>(in.cy) + 0.5f;
  int misses = 0;
  for (std::size_t k = 0; k < model_points_.size(); ++k) {
    const Eigen::Vector3f p = r * model_points_[k] + t.translation();
    if ((r * model_normals_[k]).dot(p) >= 0.0f || p.z() <= 0.1f) continue;  // back face or behind the camera
    const float uf = fx * p.x() / p.z() + cx, vf = fy * p.y() / p.z() + cy;
    if (uf < 0.0f || vf < 0.0f) continue;  // outside the image: no evidence either way
    const int u = static_cast<int>(uf), v = static_cast<int>(vf);
    if (u >= image_w_ || v >= image_h_) continue;
    const float measured = organized_[static_cast<std::size_t>(v) * static_cast<std::size_t>(image_w_) + static_cast<std::size_t>(u)].z;
    misses += std::isfinite(measured) && measured > p.z() + tol;
  }
  return misses;
}

double ObjectLikelihood::log_likelihood(const Eigen::Isometry3f& t) const {
  return (mesh_ ? mesh_data_term(t) : box_data_term(t)) + visibility_term(t);
}

double ObjectLikelihood::inlier_fraction(const Pose& pose, double tol) const {
  if (count_ == 0) return 0.0;
  const Eigen::Isometry3f t = pose.inverse().isometry().cast<float>();
  std::size_t near = 0;
  for (std::size_t i = 0; i < count_; ++i) {
    const Eigen::Vector3f q = t * Eigen::Vector3f(xs_[i], ys_[i], zs_[i]);
    near += surface_distance(q.x(), q.y(), q.z()) < static_cast<float>(tol);
  }
  return static_cast<double>(near) / static_cast<double>(count_);
}

double ObjectLikelihood::local_fit(const Pose& pose, double tol, double near_m, std::size_t min_near) const {
  const Eigen::Isometry3f t = pose.inverse().isometry().cast<float>();
  std::size_t near = 0, in = 0;
  for (std::size_t i = 0; i < count_; ++i) {
    const Eigen::Vector3f q = t * Eigen::Vector3f(xs_[i], ys_[i], zs_[i]);
    const float d = surface_distance(q.x(), q.y(), q.z());
    near += d < static_cast<float>(near_m);
    in += d < static_cast<float>(tol);
  }
  return near >= min_near && near > 0 ? static_cast<double>(in) / static_cast<double>(near) : 0.0;
}

namespace {

// One block's signed distances to the box of half edges `half` (its frame) and their unit gradients, branch-free
// so that the loop vectorises.
template <std::size_t N>
[[gnu::always_inline]] inline void box_distance_block(const float* bx, const float* by, const float* bz,
                                                      const Eigen::Vector3f& half, float* s, float* gx, float* gy,
                                                      float* gz) {
  const float hx = half.x(), hy = half.y(), hz = half.z();
  for (std::size_t k = 0; k < N; ++k) {
    const float sx = bx[k] < 0.0f ? -1.0f : 1.0f, sy = by[k] < 0.0f ? -1.0f : 1.0f, sz = bz[k] < 0.0f ? -1.0f : 1.0f;
    const float qx = std::abs(bx[k]) - hx, qy = std::abs(by[k]) - hy, qz = std::abs(bz[k]) - hz;
    const float ox = 0.5f * (qx + std::abs(qx)), oy = 0.5f * (qy + std::abs(qy)), oz = 0.5f * (qz + std::abs(qz));
    const float out2 = ox * ox + oy * oy + oz * oz;
    const bool outside = out2 > 0.0f;
    const float out = std::sqrt(out2);
    const float inv = 1.0f / (outside ? out : 1.0f);
    // Inside: the nearest face is the axis of the largest q (ties to x, then y, as Eigen's maxCoeff).
    const bool ax = qx >= qy && qx >= qz, ay = !ax && qy >= qz, az = !ax && !ay;
    const float inside = ax ? qx : (ay ? qy : qz);
    s[k] = outside ? out : inside;
    gx[k] = outside ? ox * sx * inv : (ax ? sx : 0.0f);
    gy[k] = outside ? oy * sy * inv : (ay ? sy : 0.0f);
    gz[k] = outside ? oz * sz * inv : (az ? sz : 0.0f);
  }
}

}  // namespace

void ObjectLikelihood::accumulate_normal_equations(const float* xs, const float* ys, const float* zs,
                                                   const float* mask, std::size_t n, const Pose& pose, float cutoff,
                                                   Eigen::Matrix<double, 6, 6>& jtj,
                                                   Eigen::Matrix<double, 6, 1>& jtr) const {
  const Eigen::Matrix3f r = pose.orientation.toRotationMatrix().cast<float>();
  const Eigen::Vector3f t = pose.position.cast<float>();
  const float r00 = r(0, 0), r01 = r(0, 1), r02 = r(0, 2), r10 = r(1, 0), r11 = r(1, 1), r12 = r(1, 2);
  const float r20 = r(2, 0), r21 = r(2, 1), r22 = r(2, 2), tx = t.x(), ty = t.y(), tz = t.z();
  const float w = w_;
  // The camera centre in the box frame, Rᵀ(0 − t), and the floor's height function n·p + d (sensor frame).
  const float cx = -(r00 * tx + r10 * ty + r20 * tz), cy = -(r01 * tx + r11 * ty + r21 * tz);
  const float cz = -(r02 * tx + r12 * ty + r22 * tz);
  // A mesh's band is its bounding box's (centred on centre_, wherever the mesh's origin is).
  const Eigen::Vector3f cam = box_axes_.transpose() * (Eigen::Vector3f(cx, cy, cz) - centre_);
  const float camera[3] = {cam.x(), cam.y(), cam.z()};
  const Eigen::Matrix3f& a = box_axes_;
  const float floor[5] = {floor_n_.x(), floor_n_.y(), floor_n_.z(), floor_d_, floor_band_};
  const bool has_band = config_.floor.has_value();
  // The 21 entries of JᵀWJ's upper triangle and the 6 of JᵀWr, summed per lane of a block in float (vector adds,
  // no horizontal sum per block), the lanes at the end in double.
  alignas(64) float acc[27][kBlock] = {};
  for (std::size_t b = 0; b < n; b += kBlock) {
    alignas(64) float bx[kBlock], by[kBlock], bz[kBlock], s[kBlock], gx[kBlock], gy[kBlock], gz[kBlock];
    for (std::size_t k = 0; k < kBlock; ++k) {  // into the object frame: p_box = Rᵀ(p − t)
      const float dx = xs[b + k] - tx, dy = ys[b + k] - ty, dz = zs[b + k] - tz;
      bx[k] = r00 * dx + r10 * dy + r20 * dz;
      by[k] = r01 * dx + r11 * dy + r21 * dz;
      bz[k] = r02 * dx + r12 * dy + r22 * dz;
    }
    if (mesh_) {
      for (std::size_t k = 0; k < kBlock; ++k) {
        Eigen::Vector3f g;
        s[k] = mesh_->field.signed_distance(Eigen::Vector3f(bx[k], by[k], bz[k]), g);
        const float norm = g.norm();
        const float inv = norm > 0.1f ? 1.0f / norm : 0.0f;  // no gradient beyond the band: such a point does not pull
        gx[k] = g.x() * inv, gy[k] = g.y() * inv, gz[k] = g.z() * inv;
      }
    } else {
      box_distance_block<kBlock>(bx, by, bz, half_, s, gx, gy, gz);
    }
    alignas(64) float low[kBlock] = {};  // 1: in the band above the floor the fit leaves out
    if (has_band) {
      alignas(64) float ox[kBlock], oy[kBlock], oz[kBlock];  // about the band's box centre
      for (std::size_t k = 0; k < kBlock; ++k) {  // into the box's frame: Aᵀ(p − c)
        const float dx = bx[k] - centre_.x(), dy = by[k] - centre_.y(), dz = bz[k] - centre_.z();
        ox[k] = a(0, 0) * dx + a(1, 0) * dy + a(2, 0) * dz;
        oy[k] = a(0, 1) * dx + a(1, 1) * dy + a(2, 1) * dz;
        oz[k] = a(0, 2) * dx + a(1, 2) * dy + a(2, 2) * dz;
      }
      mark_floor_band<kBlock>(ox, oy, oz, xs + b, ys + b, zs + b, camera, half_, floor, low);
    }
    alignas(64) float j[6][kBlock], wk[kBlock];
    for (std::size_t k = 0; k < kBlock; ++k) {
      // p_box(ξ) = Rᵀ(p − t − δt + [p]× δθ) for a perturbation ξ = (δt, δθ) applied in the sensor frame:
      // J = (−R g, −p × R g).
      const float px = xs[b + k], py = ys[b + k], pz = zs[b + k];
      const float ux = r00 * gx[k] + r01 * gy[k] + r02 * gz[k];
      const float uy = r10 * gx[k] + r11 * gy[k] + r12 * gz[k];
      const float uz = r20 * gx[k] + r21 * gy[k] + r22 * gz[k];
      j[0][k] = -ux, j[1][k] = -uy, j[2][k] = -uz;
      j[3][k] = -(py * uz - pz * uy), j[4][k] = -(pz * ux - px * uz), j[5][k] = -(px * uy - py * ux);
      const bool pulls = std::abs(s[k]) <= cutoff && (gx[k] != 0.0f || gy[k] != 0.0f || gz[k] != 0.0f) &&
                         low[k] == 0.0f;
      wk[k] = pulls ? mask[b + k] / (1.0f + w * s[k] * s[k]) : 0.0f;  // outliers and padding do not pull
    }
    for (std::size_t k = 0; k < kBlock; ++k) {  // JᵀWJ as (√w·J)ᵀ(√w·J), JᵀWr as (√w·J)ᵀ(√w·r)
      const float sw = std::sqrt(wk[k]);
      for (int row = 0; row < 6; ++row) j[row][k] *= sw;
      s[k] *= sw;
    }
    int e = 0;
    for (int row = 0; row < 6; ++row) {
      for (int col = row; col < 6; ++col, ++e)
        for (std::size_t k = 0; k < kBlock; ++k) acc[e][k] += j[row][k] * j[col][k];
      for (std::size_t k = 0; k < kBlock; ++k) acc[21 + row][k] += j[row][k] * s[k];
    }
  }
  double total[27];
  for (int e = 0; e < 27; ++e) {
    total[e] = 0.0;
    for (std::size_t k = 0; k < kBlock; ++k) total[e] += static_cast<double>(acc[e][k]);
  }
  int e = 0;
  for (int row = 0; row < 6; ++row) {
    for (int col = row; col < 6; ++col, ++e) jtj(row, col) = jtj(col, row) = total[e];
    jtr(row) = total[21 + row];
  }
}

Pose ObjectLikelihood::refine(const Pose& start, int iterations, double reach_m, RefinePoints which) const {
  const bool all = which == RefinePoints::All;
  const float* xs = all ? axs_.data() : xs_.data();
  const float* ys = all ? ays_.data() : ys_.data();
  const float* zs = all ? azs_.data() : zs_.data();
  const float* mask = all ? amask_.data() : mask_.data();
  const std::size_t n = all ? axs_.size() : xs_.size(), count = all ? all_count_ : count_;
  Pose pose = start;
  const double first = std::max(reach_m, config_.max_distance_m);
  for (int it = 0; it < iterations && count >= 6; ++it) {
    const double u = iterations > 1 ? static_cast<double>(it) / (iterations - 1) : 1.0;
    const double cutoff = first + u * (config_.max_distance_m - first);
    Eigen::Matrix<double, 6, 6> jtj;
    Eigen::Matrix<double, 6, 1> jtr;
    accumulate_normal_equations(xs, ys, zs, mask, n, pose, static_cast<float>(cutoff), jtj, jtr);
    const double lambda = 1e-3 * (jtj.trace() / 6.0 + 1e-9);
    jtj.diagonal().array() += lambda;
    const Eigen::Matrix<double, 6, 1> xi = -jtj.ldlt().solve(jtr);
    if (!xi.allFinite()) break;
    const Eigen::Vector3d dtheta = xi.tail<3>();
    const Eigen::Quaterniond dq = so3_exp(dtheta);
    // T' = (I + [δθ]×, δt) T: rotate about the sensor origin, then translate.
    pose.orientation = (dq * pose.orientation).normalized();
    pose.position = dq * pose.position + xi.head<3>();
    if (xi.head<3>().norm() < 1e-5 && dtheta.norm() < 1e-5) break;
  }
  return pose;
}

}  // namespace mmt::controlled
