#pragma once
// SimOperatorDevice: a simulated operator holding a simulated Falcon, behind the HapticDevice interface.
// Device frame, SI units. Deterministic: no clocks; every write() advances the simulation by tick_s, and all
// randomness comes from std::mt19937_64 streams seeded from the config (the same seed and the same call
// sequence give the same trajectory, bit for bit).
//
// The hand is a mass on a spring-damper to a scripted set-point, also pushed by the rendered force (what write()
// commanded, after saturation), so rendered forces feed back into the motion:
//   m·a = k_h·(set_point − x) + b_h·(set_point_velocity − v) + F_rendered      (semi-implicit Euler).
// The script cycles forever (small seeded variations per cycle: approach offset, press force, press speed,
// slide distance):
//   Approach  set-point moves to approach_height above the target (show_target; it waits up to 3 s for one to be
//             shown, then takes the workspace centre-bottom)
//   Press     descends at press_speed until the felt upward force F_z reaches the cycle's press force
//   Hold      keeps that force for hold_s (z force controller: set-point velocity ∝ force error)
//   Slide     moves slide_distance along +x, still under the z force controller
//   Lift      rises to the approach height, then the next cycle starts with Approach.
// A Press or Slide that descends press_travel_m below the approach height without finding the force gives up
// and lifts. read() reports the hand position plus Gaussian noise, quantised to spec().position_resolution_m and
// clamped to the workspace; velocity is the true hand velocity. read() and write() never allocate.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <random>

#include "domains/master/devices/haptic_device.hpp"

namespace mmt::master {

enum class SimPhase { Approach, Press, Hold, Slide, Lift, Reach, Descend, Push, Release, Retreat, Rest, Done };
//! press: the script above (touch the top, slide on it); push: push the box in teleoperation, along +x
//! (PushPattern::Forward) or along +y and −y in turn (Alternate: the first push goes half as far, then the box
//! shuttles ±push_distance/2 about its start, so any number of pushes fits the workspace) —
//!   Reach    (up first, then across) above a point `push_gap_m` before the middle of the face the push starts
//!            from, `push_offset_m`
//!            to the left of the push's direction (the box's centre
//!            and extent from show_target and show_extent)
//!   Descend  to the face's mid height (at most push_height_m above the body's bottom)
//!   Push     along the direction at push_speed (surging by ±push_speed_variation at push_speed_hz, as a hand
//!            does) until the box (as the local model shows it) moved push_distance
//!   Release  back by push_gap, Retreat up to the reach height, Rest for rest_s, then the next push; Done when the
//!            next reach point is outside the workspace.
enum class SimScript { Press, Push };
enum class PushPattern { Forward, Alternate };
const char* to_string(SimPhase phase);

struct SimOperatorConfig {
  std::uint64_t seed = 1;                 //!< seeds every random stream
  double tick_s = 0.001;                  //!< simulated time per write(), s (> 0)
  double press_force_n = 2.0;             //!< upward push-back to reach and keep, N (> 0, < spec max force)
  double approach_height_m = 0.03;        //!< approach point above the target, m (>= 0)
  double approach_speed_m_s = 0.05;       //!< set-point speed in Approach and Lift, m/s (> 0)
  double press_speed_m_s = 0.01;          //!< set-point descent speed in Press, m/s (> 0)
  double slide_distance_m = 0.02;         //!< along +x, m (>= 0)
  double slide_speed_m_s = 0.02;          //!< m/s (> 0)
  double hold_s = 0.5;                    //!< s (>= 0)
  double hand_mass_kg = 0.2;              //!< kg (> 0)
  double hand_stiffness_n_per_m = 300.0;  //!< hand spring to the set-point, N/m (> 0)
  double hand_damping_n_s_per_m = 8.0;    //!< hand damper to the set-point, N·s/m (>= 0)
  double position_noise_m = 2e-5;         //!< σ of the noise on read() positions, m (>= 0)
  double force_gain_m_s_per_n = 0.02;     //!< z force controller: set-point speed per N of error, m/(s·N) (> 0)
  double variation = 0.1;                 //!< relative per-cycle variation of force, press speed, slide, [0, 0.5]
  double target_jitter_m = 0.002;         //!< per-cycle uniform x/y offset of the approach point, m (>= 0)
  double press_travel_m = 0.05;           //!< give up after descending this far below the approach point, m (> 0)
  std::uint64_t fault_at_tick = 0;        //!< 0: never; from this write() on, read()/write() return false
  SimScript script = SimScript::Press;
  double push_distance_m = 0.10 / 3.0;    //!< push: how far to push the box, device m (> 0)
  double push_speed_m_s = 0.05 / 3.0;     //!< push: set-point speed while pushing, device m/s (> 0)
  double push_gap_m = 0.02 / 3.0;         //!< push: start this far before the face, device m (> 0)
  double rest_s = 1.0;                    //!< push: still time after each push, s (>= 0)
  PushPattern push_pattern = PushPattern::Forward;
  double push_speed_variation = 0.5;      //!< push: relative amplitude of the hand's surges, [0, 0.9]
  double push_speed_hz = 2.0;             //!< push: their rate, Hz (> 0)
  double push_height_m = 0.03 / 3.0;      //!< push: aim at most this high above the body's bottom (its middle
                                          //!< if lower), device m (> 0)
  double push_offset_m = 0.0;             //!< push: aim this far beside the face's middle (left of the push
                                          //!< direction, device m): the pushed body turns
};

class SimOperatorDevice final : public HapticDevice {
 public:
  //! Throws ConfigError on an invalid config or spec. The hand starts at rest at the workspace centre.
  explicit SimOperatorDevice(const SimOperatorConfig& config = {}, const DeviceSpec& spec = {});

  const DeviceSpec& spec() const override { return spec_; }
  bool read(DeviceState& state) override;
  //! Saturates to spec().max_force_n (counted), stores the force and advances the simulation by tick_s.
  //! A non-finite force is refused (false) and the hand feels zero force this tick.
  bool write(const Eigen::Vector3d& force_n) override;
  void show_target(const Eigen::Vector3d& target_device_frame) override;
  void show_extent(const Eigen::Vector3d& half_extent_device_frame) override;
  //! Out of command the script stands still (its set-point held, no phase advances); it resumes where it was.
  void show_in_command(bool in_command) override { in_command_ = in_command; }
  std::uint64_t pushes() const { return pushes_; }            //!< completed pushes (push script)

  SimPhase phase() const { return phase_; }
  double phase_time_s() const { return phase_time_s_; }       //!< simulated time spent in the current phase
  std::uint64_t cycles() const { return cycles_; }            //!< completed script cycles
  std::uint64_t ticks() const { return ticks_; }              //!< write() calls that advanced the simulation
  std::uint64_t saturation_count() const { return saturations_; }
  std::uint64_t aborted_presses() const { return aborted_; }  //!< presses or slides that gave up
  const Eigen::Vector3d& applied_force() const { return felt_; }   //!< the last force after saturation, N
  const Eigen::Vector3d& hand_position() const { return hand_x_; } //!< true position (no noise), m
  const Eigen::Vector3d& hand_velocity() const { return hand_v_; } //!< m/s
  const Eigen::Vector3d& set_point() const { return set_point_; }  //!< m
  const Eigen::Vector3d& target() const { return target_; }        //!< m
  double cycle_press_force_n() const { return cycle_force_; }      //!< this cycle's press force, N
  const SimOperatorConfig& config() const { return config_; }

 private:
  void start_cycle();
  void run_script(double dt);
  void z_force_control(double dt);
  void run_push_script(double dt);
  Eigen::Vector3d reach_point() const;
  Eigen::Vector3d direction_of(std::uint64_t push) const;  // push number `push`'s direction, device frame
  Eigen::Vector3d face() const;            // the middle of the face this push starts from, device frame
  Eigen::Vector3d approach_point() const;

  SimOperatorConfig config_;
  DeviceSpec spec_;
  std::mt19937_64 script_rng_;
  std::mt19937_64 noise_rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};

  Eigen::Vector3d target_;
  Eigen::Vector3d hand_x_;
  Eigen::Vector3d hand_v_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d set_point_;
  Eigen::Vector3d set_point_min_;
  Eigen::Vector3d set_point_max_;
  Eigen::Vector3d felt_ = Eigen::Vector3d::Zero();

  SimPhase phase_ = SimPhase::Approach;
  double phase_time_s_ = 0.0;
  double slide_start_x_ = 0.0;
  Eigen::Vector2d cycle_offset_ = Eigen::Vector2d::Zero();
  double cycle_force_ = 0.0;
  double cycle_press_speed_ = 0.0;
  double cycle_slide_ = 0.0;

  Eigen::Vector3d half_extent_ = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  bool target_shown_ = false;
  double waited_s_ = 0.0;  // press script: time waited for a target
  static constexpr double kTargetWaitS = 3.0;
  bool in_command_ = true;
  double push_start_ = 0.0;      // the face's coordinate along the push when Push began
  double push_set_start_ = 0.0;  // the set-point's coordinate along the push when Push began
  std::uint64_t pushes_ = 0;
  std::uint64_t cycles_ = 0;
  std::uint64_t ticks_ = 0;
  std::uint64_t saturations_ = 0;
  std::uint64_t aborted_ = 0;
};

}  // namespace mmt::master
