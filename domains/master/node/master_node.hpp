#pragma once
// The master domain (mmt-master): DDS → Bullet local model G' → god-object proxy at 1 kHz → haptic device.
// Three threads: the network thread (all DDS input, on one WaitSet), the haptic thread (HapticLoop, real time)
// and the telemetry thread (operator state and status out, model-error monitoring, at a low rate).
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "common/cli.hpp"
#include "common/view/scene_view.hpp"
#include "domains/master/devices/falcon.hpp"
#include "domains/master/model/haptic_loop.hpp"
#include "domains/master/devices/sim_device.hpp"
#include "domains/master/devices/spacemouse.hpp"

namespace mmt::master {

//! Whether the operator may push bodies in the local model.
enum class PushMode { kWithSlave, kOn, kOff };

struct MasterConfig {
  CommonOptions common;
  std::string device = "sim";      //!< sim | hid | falcon
  double rate_hz = 1000.0;         //!< haptic loop rate
  int rt_priority = 80;            //!< SCHED_FIFO priority of the haptic thread; 0 = normal scheduling
  PushMode push = PushMode::kWithSlave;  //!< --push / --no-push; default: once an mmt/slave writer is matched
  bool evaluate = true;            //!< read mmt/ground_truth for the model error (telemetry only); --no-evaluate
  int operator_strength = 10;      //!< --operator-strength: mmt/operator's ownership strength (the strongest live
                                   //!< station commands the slave)
  bool observe = false;            //!< --observe: no mmt/operator writer, the device moves nothing remote
  bool slave_faces = true;         //!< where the slave met a face corrects the model along its normal
                                   //!< (--no-slave-faces: the tracker alone places it)
  double telemetry_rate_hz = 250;  //!< OperatorState (the slave's commands) and model-error sampling rate
  double correction_force_rate_n_per_s = 40.0;  //!< in contact a correction changes the force at most this fast
                                                //!< (0.04 N per 1 ms tick, below the ~7 % force JND of 1 N)
  ProxyConfig proxy{.static_friction = 0.3, .dynamic_friction = 0.2};
  PhysicsConfig physics;
  SimOperatorConfig sim;
  std::string sim_target;          //!< --sim-target: the object the push script aims at, by name or --object index
                                   //!< (empty: the first)
  SpaceMouseConfig hid;
  FalconConfig falcon;
  WorkspaceMapping mapping;
  view::ViewOptions view;          //!< --view, --screenshot
};

std::optional<MasterConfig> parse_master_args(int argc, const char* const* argv);

//! Runs until the duration or a stop signal; returns the summary (see README "Summary JSON").
nlohmann::json run_master(const MasterConfig& config);

}  // namespace mmt::master
