#include "domains/master/model/haptic_proxy.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <span>

#include "common/error.hpp"

namespace mmt::master {
namespace {

constexpr int kMaxSweeps = 3;
constexpr int kMaxPushOuts = 4;
constexpr int kMaxHitsPerSweep = 8;
constexpr double kParallel = 1e-6;  // |n0 × n1| (or |det|) below this: the planes do not constrain independently

// Half-space n·y >= offset for the proxy centre (offset = surface plane + radius + epsilon).
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  Surface surface;  // the body, or the compound's part, that holds it
};

// At most three planes constrain the proxy; surfaces whose plane duplicates one of them are only skipped. A body
// is convex or a compound of convex parts: each surface lies behind its plane, so a sweep that skips it loses
// nothing, while the other parts of the same compound are still met.
struct ActiveSet {
  std::array<Plane, 3> planes;
  std::size_t count = 0;
  std::array<Surface, 6> ignore{};  // skipped by the sweeps: the planes' surfaces, then redundant ones
  std::size_t ignored = 0;
  std::array<Surface, 3> redundant{};
  std::size_t redundant_count = 0;

  const Plane& operator[](std::size_t i) const { return planes[i]; }
  std::span<const Surface> ignore_list() const { return {ignore.data(), ignored}; }
  void remove(std::size_t i) {
    for (std::size_t j = i; j + 1 < count; ++j) planes[j] = planes[j + 1];
    --count;
    redundant_count = 0;  // they shadowed a plane that may be the one released; the sweeps find them again
    rebuild_ignore();
  }
  void rebuild_ignore() {
    ignored = 0;
    for (std::size_t i = 0; i < count; ++i) ignore[ignored++] = planes[i].surface;
    for (std::size_t i = 0; i < redundant_count; ++i) ignore[ignored++] = redundant[i];
  }
};

// Lagrange multipliers of the active planes for the goal x, all planes taken through p (the force on the device
// is k·Σ μ_i n_i). Returns false when the normals are dependent (then mu holds the single-plane values).
bool multipliers(const ActiveSet& s, const Eigen::Vector3d& p, const Eigen::Vector3d& x, std::array<double, 3>& mu) {
  const Eigen::Vector3d e = x - p;
  for (std::size_t i = 0; i < s.count; ++i) mu[i] = -s[i].normal.dot(e);
  if (s.count == 2) {
    const double c = s[0].normal.dot(s[1].normal);
    const double det = 1.0 - c * c;
    if (det < kParallel * kParallel) return false;
    const double b0 = mu[0];
    const double b1 = mu[1];
    mu[0] = (b0 - c * b1) / det;
    mu[1] = (b1 - c * b0) / det;
  } else if (s.count == 3) {
    Eigen::Matrix3d n;
    n << s[0].normal, s[1].normal, s[2].normal;  // columns
    if (std::abs(n.determinant()) < kParallel) return false;
    const Eigen::Vector3d m = -(n.inverse() * e);  // x = p − N·μ with p fixed on all three planes
    mu = {m[0], m[1], m[2]};
  }
  return true;
}

// `point` projected onto the intersection of the active planes taken through `through`.
Eigen::Vector3d project(const ActiveSet& s, const Eigen::Vector3d& through, const Eigen::Vector3d& point) {
  const Eigen::Vector3d e = point - through;
  if (s.count == 0) return point;
  if (s.count == 1) return point - s[0].normal * s[0].normal.dot(e);
  if (s.count == 2) {
    const Eigen::Vector3d u = s[0].normal.cross(s[1].normal);
    const double len = u.norm();
    if (len < kParallel) return point - s[0].normal * s[0].normal.dot(e);  // opposite faces: slide in their plane
    const Eigen::Vector3d dir = u / len;
    return through + dir * dir.dot(e);
  }
  return through;  // three independent planes: fixed
}

// The friction cone on the frictionless goal g (see the header): returns the goal with friction and updates
// `slipping` (true on entry: the proxy was slipping, so the dynamic cone decides when it sticks again).
Eigen::Vector3d apply_friction(const ActiveSet& s, const Eigen::Vector3d& g, const Eigen::Vector3d& x,
                               const Eigen::Vector3d& anchor, double mu_static, double mu_dynamic, bool& slipping) {
  const Eigen::Vector3d held = project(s, g, anchor);  // sticking keeps the proxy where it was
  const Eigen::Vector3d tangential = held - g;
  const double offset = tangential.norm();
  const double depth = (g - x).norm();
  slipping = offset > (slipping ? mu_dynamic : mu_static) * depth;
  if (!slipping) return held;
  return g + tangential * (mu_dynamic * depth / offset);
}

// Drops planes with a negative multiplier (most negative first) and returns the goal: x projected onto the
// intersection of the remaining planes through p.
Eigen::Vector3d release_and_project(ActiveSet& s, const Eigen::Vector3d& p, const Eigen::Vector3d& x,
                                    std::array<double, 3>& mu) {
  for (;;) {
    if (s.count == 0) return x;
    multipliers(s, p, x, mu);
    std::size_t worst = 0;
    for (std::size_t i = 1; i < s.count; ++i) {
      if (mu[i] < mu[worst]) worst = i;
    }
    if (mu[worst] >= 0.0) break;
    s.remove(worst);
  }
  return project(s, p, x);
}

// Adds the plane of a new hit, or records its body as redundant when the plane adds no independent constraint.
void add_plane(ActiveSet& s, const Plane& plane) {
  bool independent = true;
  for (std::size_t i = 0; i < s.count; ++i) {
    // Same plane again (another body flush with the first): moving within one stays within the other.
    if (s[i].normal.cross(plane.normal).norm() < kParallel && s[i].normal.dot(plane.normal) > 0.0) independent = false;
  }
  if (independent && s.count == 2) {
    Eigen::Matrix3d n;
    n << s[0].normal, s[1].normal, plane.normal;
    // A third normal coplanar with the first two is perpendicular to their line: sliding along it is allowed.
    if (std::abs(n.determinant()) < kParallel) independent = false;
  }
  if (independent && s.count < s.planes.size()) {
    s.planes[s.count++] = plane;
  } else if (s.redundant_count < s.redundant.size()) {
    s.redundant[s.redundant_count++] = plane.surface;
  }
  s.rebuild_ignore();
}

// A compound's parts share faces where they meet (the bracket's top spans both arms), and Bullet rounds every
// part's edges by its margin: at the seam a sweep meets the next part's rounded edge, whose tilted tangent plane
// would stop the proxy on a face that runs on (a 40 µm snag, unit-tested). A hit on one part whose point lies on a
// differently-tilted, near-parallel face of another part of the same body — an active plane or another hit of
// this sweep — continues that face, and is skipped. Two hits at one point, each on the other's plane: the one
// that opposes the motion `d` more is the rounded edge, and is skipped.
bool continues_a_face(const ActiveSet& s, std::span<const SweepHit> hits, const SweepHit& h, double skin,
                      const Eigen::Vector3d& d) {
  constexpr double kOnFace = 5e-5;  // m: the rounded edge's point lies within ~10 µm of the face it continues
  constexpr double kAlike = 0.9;    // the tilt seen at a seam is ~10°; real creases between parts are not skipped
  if (h.part < 0) return false;
  const auto on = [](const Eigen::Vector3d& n, double surface_offset, const Eigen::Vector3d& p) {
    return std::abs(n.dot(p) - surface_offset) < kOnFace;
  };
  const auto alike = [&](const Eigen::Vector3d& n, int id, int part) {
    const double c = n.dot(h.normal);
    return id == h.contact_id && part != h.part && c > kAlike && c < 1.0 - 1e-9;
  };
  for (std::size_t i = 0; i < s.count; ++i)
    if (alike(s[i].normal, s[i].surface.contact_id, s[i].surface.part) && on(s[i].normal, s[i].offset - skin, h.point))
      return true;
  for (const SweepHit& o : hits) {
    if (&o == &h || o.part < 0 || !alike(o.normal, o.contact_id, o.part) || !on(o.normal, o.normal.dot(o.point), h.point))
      continue;
    const bool mutual = on(h.normal, h.normal.dot(h.point), o.point);
    if (!mutual || std::abs(h.normal.dot(d)) > std::abs(o.normal.dot(d))) return true;
  }
  return false;
}

// Stages 3 and 4 of GodObjectProxy::update: the proxy moves toward the device position `x` through up to
// kMaxSweeps sweeps, each hit adding a constraint plane, with friction holding it where it touched (`anchored`:
// it was in contact last tick). Leaves `proxy` where it stops.
struct Constrained {
  ActiveSet active;
  std::array<double, 3> mu{};  // the planes' final multipliers: which still push
  bool slipping = false;
  int sweeps = 0;
};

Constrained constrain(const PhysicsWorld& world, const ProxyConfig& config, Eigen::Vector3d& proxy,
                      const Eigen::Vector3d& x, bool anchored, bool was_slipping) {
  const double r = config.radius_m;
  const double eps = config.epsilon_m;
  // Friction holds the proxy where it was in contact: last tick's position, or where it lands this tick.
  Eigen::Vector3d anchor = proxy;
  Constrained c;
  c.slipping = was_slipping;
  ActiveSet& active = c.active;
  std::array<SweepHit, kMaxHitsPerSweep> hits;
  for (int sweep = 0; sweep < kMaxSweeps; ++sweep) {
    Eigen::Vector3d goal = release_and_project(active, proxy, x, c.mu);
    if (active.count > 0 && active.count < 3 && config.static_friction > 0.0) {
      goal = apply_friction(active, goal, x, anchor, config.static_friction, config.dynamic_friction, c.slipping);
    }
    const Eigen::Vector3d d = goal - proxy;
    if (d.squaredNorm() < 1e-24) break;
    ++c.sweeps;
    // The swept sphere includes the ε skin: Bullet reports a hit only where the segment really reaches contact.
    const int n = world.sweep_sphere_all(r + eps, proxy, goal, active.ignore_list(), hits);
    // Earliest contact along the sweep, measured on each hit's tangent plane: exact on faces, and never past
    // the body, since a convex body lies behind its tangent plane.
    double best_t = 1.0;
    Plane best;
    for (int i = 0; i < n; ++i) {
      const SweepHit& h = hits[static_cast<std::size_t>(i)];
      const double approach = h.normal.dot(d);
      if (approach >= 0.0) continue;  // not moving toward this surface
      if (continues_a_face(active, {hits.data(), static_cast<std::size_t>(n)}, h, r + eps, d)) continue;
      const double offset = h.normal.dot(h.point) + r + eps;  // h.point is on the real surface
      const double t = std::max(0.0, (offset - h.normal.dot(proxy)) / approach);
      if (t < best_t) {
        best_t = t;
        best = Plane{h.normal, offset, {h.contact_id, h.part}};
      }
    }
    if (best.surface.contact_id == kNoContact) {
      proxy = goal;
      break;
    }
    proxy += best_t * d;
    add_plane(active, best);
    if (!anchored) {
      anchor = proxy;
      anchored = true;
    }
    if (active.count == 3) break;
  }
  release_and_project(active, proxy, x, c.mu);  // final multipliers: which planes still push
  return c;
}

}  // namespace

GodObjectProxy::GodObjectProxy(const ProxyConfig& config) : config_(config) {
  MMT_THROW_UNLESS(config.radius_m > 0.0 && std::isfinite(config.radius_m), "ProxyConfig.radius_m must be > 0");
  MMT_THROW_UNLESS(config.stiffness_n_per_m > 0.0 && std::isfinite(config.stiffness_n_per_m),
                   "ProxyConfig.stiffness_n_per_m must be > 0");
  MMT_THROW_UNLESS(config.max_force_n > 0.0 && std::isfinite(config.max_force_n),
                   "ProxyConfig.max_force_n must be > 0");
  MMT_THROW_UNLESS(config.damping_n_s_per_m >= 0.0 && std::isfinite(config.damping_n_s_per_m),
                   "ProxyConfig.damping_n_s_per_m must be >= 0");
  MMT_THROW_UNLESS(config.epsilon_m > 0.0 && config.epsilon_m < config.radius_m,
                   "ProxyConfig.epsilon_m must be in (0, radius_m)");
  MMT_THROW_UNLESS(config.dynamic_friction >= 0.0 && config.static_friction >= config.dynamic_friction &&
                       std::isfinite(config.static_friction),
                   "ProxyConfig friction must satisfy 0 <= dynamic_friction <= static_friction");
}

ProxyOutput GodObjectProxy::update(const PhysicsWorld& world, const Eigen::Vector3d& device_pos,
                                   const Eigen::Vector3d& device_velocity) {
  ProxyOutput out;
  out.device_position = device_pos;
  if (!device_pos.allFinite()) {
    out.proxy_position = proxy_;
    return out;
  }
  const double r = config_.radius_m;
  const double eps = config_.epsilon_m;
  if (!initialized_) {
    proxy_ = device_pos;
    initialized_ = true;
  }

  // 1. The body touched last tick carries the proxy along.
  if (last_contact_ != kNoContact) {
    const Eigen::Vector3d carried = world.carried(last_contact_, proxy_);
    out.carried_m = (carried - proxy_).norm();
    proxy_ = carried;
  }

  // 2. A body that moved into the proxy pushes it out (deepest contact first).
  const Eigen::Vector3d before_push = proxy_;
  for (int i = 0; i < kMaxPushOuts; ++i) {
    const Penetration pen = world.penetration(r, proxy_);
    if (pen.depth_m <= 0.0) break;
    proxy_ += pen.direction * (pen.depth_m + eps);
  }
  out.push_out_m = (proxy_ - before_push).norm();

  // 3. Up to three sweeps toward the goal, each hit adding a constraint plane; 4. friction on the goal.
  const Constrained c = constrain(world, config_, proxy_, device_pos, last_contact_ != kNoContact, slipping_);
  const ActiveSet& active = c.active;
  const std::array<double, 3>& mu = c.mu;
  const bool slipping = c.slipping;
  out.sweeps = c.sweeps;
  const Eigen::Vector3d& x = device_pos;

  // 5. Force on the operator.
  const double k = config_.stiffness_n_per_m;
  Eigen::Vector3d force = k * (proxy_ - x);
  out.constraints = static_cast<int>(active.count);
  out.in_contact = active.count > 0;
  if (out.in_contact) {
    std::size_t primary = 0;
    for (std::size_t i = 1; i < active.count; ++i) {
      if (mu[i] > mu[primary]) primary = i;
    }
    out.contact_id = active[primary].surface.contact_id;
    out.slipping = slipping;
    const double magnitude = force.norm();
    out.contact_normal = magnitude > 0.0 ? Eigen::Vector3d(force / magnitude) : active[primary].normal;
    out.contact_point = proxy_ - active[primary].normal * (r + eps);
    if (config_.damping_n_s_per_m > 0.0 && device_velocity.allFinite()) {
      // Damps the approach velocity along the force; never turns the force into a pull.
      const double along = magnitude - config_.damping_n_s_per_m * out.contact_normal.dot(device_velocity);
      force = out.contact_normal * std::max(0.0, along);
    }
  }
  const double magnitude = force.norm();
  if (magnitude > config_.max_force_n) {
    force *= config_.max_force_n / magnitude;
    out.saturated = true;
    ++saturations_;
  }
  out.force = force;
  out.proxy_position = proxy_;
  last_contact_ = out.contact_id;
  slipping_ = out.in_contact && slipping;
  return out;
}


}  // namespace mmt::master
