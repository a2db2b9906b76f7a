#pragma once
// SpaceMouseDevice: a 3Dconnexion SpaceMouse (SpaceNavigator, SpaceMouse Compact/Pro/Wireless, …) read through
// hidapi (hidraw backend) as an input-only HapticDevice: it moves the proxy, renders no force.
//
// HID reports (Generic Desktop / Multi-axis Controller), little-endian int16 axes of about ±350 counts:
//   id 1  translation x, y, z (6 bytes); newer devices send 12 bytes: translation then rotation
//   id 2  rotation rx, ry, rz (6 bytes)
//   id 3  buttons, one bit each (bit 0 = left button)
// Other report ids (battery level, LEDs) are ignored. 3Dconnexion's axes are x right, y toward the user, z down;
// the device frame here is x right, y away from the user, z up, so (x, y, z)_device = (x, −y, −z)_HID.
//
// SpaceMouseMapper turns the latest axes into a DeviceState without clocks (dt is the caller's tick):
//   Position control: x = centre + deflection · half-extent of the workspace (the cap is a joystick around
//   the workspace centre; releasing it returns there).
//   Rate control: v = deflection · rate_speed_m_s, x integrates v and stays inside the workspace.
// deflection = axis / full_scale_counts per axis, clamped to [−1, 1], zero inside the dead band.
// Rotation axes are parsed and kept (rotation()) but do not drive the 3-DoF proxy.
// Real time: read() drains pending reports with non-blocking hid_read_timeout(…, 0) into a fixed buffer; no
// allocation.
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "domains/master/devices/haptic_device.hpp"

namespace mmt::master {

//! The raw axes and buttons, as the reports left them.
struct SpaceMouseAxes {
  std::array<std::int16_t, 3> translation{};  //!< HID counts, HID axes
  std::array<std::int16_t, 3> rotation{};     //!< HID counts
  std::uint32_t buttons = 0;
};

//! Applies one input report (report id first) to `axes`; false (axes untouched) for unknown or short reports.
bool parse_spacemouse_report(std::span<const std::uint8_t> report, SpaceMouseAxes& axes);

struct SpaceMouseConfig {
  bool rate_control = false;        //!< false: position control; true: rate control
  double full_scale_counts = 350.0; //!< deflection that counts as full, HID counts (> dead band)
  double dead_band_counts = 10.0;   //!< deflections below this are zero, HID counts (>= 0)
  double rate_speed_m_s = 0.05;     //!< rate control: speed at full deflection, device frame, m/s (> 0)
  double tick_s = 0.001;            //!< time between read() calls (the haptic period), s (> 0)
};

//! Axes → device state in position or rate control (pure; see the header comment).
class SpaceMouseMapper {
 public:
  //! Throws ConfigError on an invalid config or workspace.
  SpaceMouseMapper(const SpaceMouseConfig& config, const DeviceSpec& spec);
  //! Advances by config.tick_s and fills position, velocity and buttons.
  void update(const SpaceMouseAxes& axes, DeviceState& state);
  //! Deflection in [−1, 1] per device axis (x, y, z), dead band applied.
  Eigen::Vector3d deflection(const SpaceMouseAxes& axes) const;

 private:
  SpaceMouseConfig config_;
  Eigen::Vector3d centre_, half_extent_, min_, max_;
  Eigen::Vector3d position_;
};

class SpaceMouseDevice final : public HapticDevice {
 public:
  //! Opens the first SpaceMouse hidapi finds. Throws ConfigError naming what to check when none is there or it
  //! cannot be opened (permissions: a udev rule giving the user access to its /dev/hidraw node).
  explicit SpaceMouseDevice(const SpaceMouseConfig& config = {});
  ~SpaceMouseDevice() override;

  const DeviceSpec& spec() const override { return spec_; }
  //! Drains pending reports; false when the device is gone.
  bool read(DeviceState& state) override;
  //! No force output: accepts and ignores the force.
  bool write(const Eigen::Vector3d& force_n) override;

  const SpaceMouseAxes& axes() const { return axes_; }
  const std::string& product() const { return product_; }

 private:
  struct Handle;
  std::unique_ptr<Handle> handle_;
  DeviceSpec spec_;
  SpaceMouseMapper mapper_;
  SpaceMouseAxes axes_;
  std::string product_;
};

//! 3Dconnexion USB ids: the Logitech-era vendor 0x046d with the SpaceMouse product ids, or vendor 0x256f.
bool is_spacemouse(std::uint16_t vendor_id, std::uint16_t product_id);

}  // namespace mmt::master
