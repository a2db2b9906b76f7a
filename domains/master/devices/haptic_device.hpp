#pragma once
// HapticDevice: what the haptic loop needs from a force-feedback device (Falcon, simulated operator, …).
// Device frame, SI units: positions in m, velocities in m/s, forces in N. The loop is the one clocked owner of the
// IO: it calls read() then write() once per tick; neither call blocks for long, allocates or throws. A false
// return means a device fault (the loop decides what to do, e.g. command zero force and stop).
// Drivers: SimOperatorDevice (sim_device.hpp), SpaceMouseDevice (spacemouse.hpp, input only) and FalconDevice
// (falcon.hpp); master_node.cpp picks one by the --device name.
#include <Eigen/Core>
#include <cstdint>
#include <string>

namespace mmt::master {

//! Capabilities of a device (defaults: Novint Falcon-like, from CHAI3D's spec table and the H3D wiki).
struct DeviceSpec {
  double max_force_n = 8.0;                                          //!< saturation of write(), N
  double max_stiffness_n_per_m = 3000.0;                             //!< highest stable stiffness at 1 kHz, N/m
  Eigen::Vector3d workspace_min = Eigen::Vector3d::Constant(-0.05);  //!< device frame, m
  Eigen::Vector3d workspace_max = Eigen::Vector3d::Constant(0.05);   //!< device frame, m
  double position_resolution_m = 6.4e-5;                             //!< encoder quantum (≈ 400 dpi), m; 0: exact
  bool force_output = true;                                          //!< false: input only, write() renders nothing
  std::string name = "falcon-like";
};

//! One sample of the device, device frame.
struct DeviceState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  //!< m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  //!< m/s
  std::uint32_t buttons = 0;                           //!< bit i = button i pressed
};

class HapticDevice {
 public:
  HapticDevice() = default;
  HapticDevice(const HapticDevice&) = delete;
  HapticDevice& operator=(const HapticDevice&) = delete;
  virtual ~HapticDevice() = default;

  //! Fixed for the device's lifetime (returned by reference so the loop never copies the name).
  virtual const DeviceSpec& spec() const = 0;
  //! Latest sample; false on a device fault (state is then unspecified).
  virtual bool read(DeviceState& state) = 0;
  //! Commands a force (device frame, N), saturated by the device to spec().max_force_n; false on a fault.
  virtual bool write(const Eigen::Vector3d& force_n) = 0;
  //! Where the operator is looking (device frame, m), e.g. the object to touch. Real hands ignore it; only
  //! simulated operators use it to aim their script.
  virtual void show_target(const Eigen::Vector3d& target_device_frame) { (void)target_device_frame; }
  //! The same object's axis-aligned half extents (device frame, m): where a simulated operator finds the face
  //! to push.
  virtual void show_extent(const Eigen::Vector3d& half_extent_device_frame) { (void)half_extent_device_frame; }
  //! Whether this station's commands move the slave (false: another station is in command, or this one only
  //! observes). Real hands ignore it (the view says it); a simulated operator waits at rest until it commands.
  virtual void show_in_command(bool in_command) { (void)in_command; }
};

}  // namespace mmt::master
