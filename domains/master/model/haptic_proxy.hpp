#pragma once
// GodObjectProxy: a finite-radius god-object (Zilles & Salisbury 1995; Ruspini et al. 1997) rendered against a
// PhysicsWorld with Bullet sphere sweeps. World frame, SI units. Each update():
//   1. carry: if the proxy touched a body last tick, it moves with that body's latest step (PhysicsWorld::carried),
//      so a moving or pushed body takes the proxy along instead of sliding under it;
//   2. push-out: if a body moved into the proxy (a pose correction), move the proxy out along the deepest
//      contact normal, up to 4 times;
//   3. up to three sweeps from the proxy toward the goal: free motion → slide on one plane → slide along the line
//      of two planes → fixed at three. Each hit adds the body's tangent plane, offset by radius + epsilon (the
//      proxy rests epsilon off the surface). Planes whose Lagrange multiplier turns negative (the device is in
//      front of them, they would pull) are released before every sweep, so leaving a surface frees the proxy;
//   4. friction (CHAI3D's cone): the frictionless goal g is where the proxy would slide to; d = |g − x| is the
//      depth (normal force / k). The proxy stays where it is (sticks) while |p − g| ≤ μs·d, and once it slips it
//      follows at |p − g| = μd·d until the goal is back inside μd·d (hysteresis: μs > μd). The tangential force
//      is then exactly k·|p − g| ≤ μ·|F_normal|;
//   5. force on the operator F = k·(x_proxy − x_device) (+ optional damping along it), which points out of the
//      surface, saturated at max_force.
// Constraint planes are rebuilt every tick; the carried contact and the stick/slip state are the only memory.
//
// Precision: the sweeps use radius + epsilon, so a hit means the segment reaches the epsilon skin. Bullet's
// fraction can be early by up to 1 mm (conservative advancement), so the proxy moves to the hit's tangent plane
// instead (exact on faces, conservative on edges and corners) and ignores that body in later sweeps of the same
// tick (valid because every shape is convex: motion within its tangent plane cannot enter it).
// Measured (2-core dev machine, Release): update() + PhysicsWorld::step() ≈ 3.5 µs per tick, three bodies.
// Where bodies leave a gap narrower than the proxy (2·(radius + epsilon)) no position is free: the push-out then
// settles where it can and the proxy may overlap by up to the shortfall.
// Contact ids are PhysicsWorld's: kNoContact (-1), kFloorContact (0), else the object id (>= 1).
// Real time: no allocation, no clock, no exceptions in update() after construction (non-finite input gives zero
// force). Cost: 1 contact test per push-out iteration plus up to 3 sweeps per tick.
#include <Eigen/Core>
#include <cstdint>

#include "domains/master/model/physics_world.hpp"

namespace mmt::master {

struct ProxyConfig {
  double radius_m = 0.005;            //!< proxy sphere radius, m (> 0)
  double stiffness_n_per_m = 500.0;   //!< coupling spring k, N/m (> 0)
  double max_force_n = 8.0;           //!< saturation of the rendered force, N (> 0)
  double damping_n_s_per_m = 0.0;     //!< opposes device velocity along the force while in contact, N·s/m (>= 0)
  double epsilon_m = 1e-4;            //!< distance kept between proxy and surface, m (in (0, radius))
  double static_friction = 0.0;       //!< μs of the friction cone (>= μd); 0 with μd 0: frictionless
  double dynamic_friction = 0.0;      //!< μd, in [0, μs]
};

struct ProxyOutput {
  Eigen::Vector3d proxy_position = Eigen::Vector3d::Zero();   //!< world, m
  Eigen::Vector3d device_position = Eigen::Vector3d::Zero();  //!< world, m (the input)
  Eigen::Vector3d force = Eigen::Vector3d::Zero();            //!< on the operator, world, N
  Eigen::Vector3d contact_normal = Eigen::Vector3d::Zero();   //!< unit, out of the surface; zero when free
  Eigen::Vector3d contact_point = Eigen::Vector3d::Zero();    //!< on the primary surface, world, m
  int constraints = 0;             //!< active constraint planes (0 … 3)
  int contact_id = kNoContact;     //!< the body taking most of the force (largest multiplier)
  bool in_contact = false;         //!< constraints > 0
  bool saturated = false;          //!< |force| was clipped to max_force_n
  double push_out_m = 0.0;         //!< how far a moving body pushed the proxy this tick, m
  double carried_m = 0.0;          //!< how far the touched body carried the proxy this tick, m
  bool slipping = false;           //!< in contact and sliding (dynamic friction); false while stuck or free
  int sweeps = 0;                  //!< sweeps used this tick (0 … 3)
};

class GodObjectProxy {
 public:
  //! Throws ConfigError on an invalid config.
  explicit GodObjectProxy(const ProxyConfig& config = {});

  //! One haptic tick. device_pos (world, m) is the goal; device_velocity (world, m/s) is used by damping only.
  //! The first call (or the first after reset()) starts the proxy at device_pos, pushed out of any geometry.
  ProxyOutput update(const PhysicsWorld& world, const Eigen::Vector3d& device_pos,
                     const Eigen::Vector3d& device_velocity = Eigen::Vector3d::Zero());
  //! Forget the proxy position: the next update() starts again at the device.
  void reset() {
    initialized_ = false;
    last_contact_ = kNoContact;
    slipping_ = false;
  }

  bool initialized() const { return initialized_; }
  const Eigen::Vector3d& proxy_position() const { return proxy_; }
  std::uint64_t saturation_count() const { return saturations_; }
  const ProxyConfig& config() const { return config_; }

 private:
  ProxyConfig config_;
  Eigen::Vector3d proxy_ = Eigen::Vector3d::Zero();
  bool initialized_ = false;
  int last_contact_ = kNoContact;  // the body touched last tick, which carries the proxy
  bool slipping_ = false;
  std::uint64_t saturations_ = 0;
};

}  // namespace mmt::master
