#pragma once
// Novint Falcon: a 3-DoF delta-robot haptic device behind an FTDI USB-serial chip (USB 0403:cb48), driven over
// libusb-1.0 (it is not HID). Three parts, the first two pure and unit-tested:
//
// 1. Protocol (namespace falcon): 16-byte frames '<' … '>' whose payload bytes carry 4-bit nibbles offset by
//    0x41 ('A' = 0), least significant nibble first.
//      out: [0] '<', [1..12] three int16 motor commands (4 nibbles each), [13] LED bits (red 1, green 2,
//           blue 4) | homing-mode bit 8, [14] 'A', [15] '>'
//      in:  [0] '<', [1..12] three int16 encoder counts, [13] homing status (bit i: motor i homed),
//           [14] grip buttons (bit i: button i), [15] '>'
//    The FTDI chip prefixes every 64-byte bulk-in packet with two modem-status bytes: strip_ftdi_status()
//    removes them, FrameAssembler re-synchronises on '<' and yields whole frames.
// 2. Kinematics (FalconKinematics): a rotary delta robot. Arm i turns about a motor axis tangent to a circle
//    of radius base_radius_m at azimuth azimuth_rad[i] in the plate plane; its upper arm (upper_arm_m) ends at an
//    elbow from which a parallelogram (lower_arm_m) reaches the effector joint at effector_radius_m from the
//    effector centre. Delta frame: x right, y down, z away from the operator (the effector hangs at z < 0).
//    The device frame is the delta frame rotated to x right, y away from the operator, z up, centred on the
//    effector position with all arms at home_angle_rad. Forward kinematics intersects three spheres (closed
//    form); the Jacobian J = ∂x/∂θ comes from the loop-closure constraints; motor torques are τ = Jᵀ·F, scaled
//    down together (direction kept) when one exceeds max_torque_nm, then × command_per_nm. The dimensions are
//    nominal Falcon values: calibrate forces with a scale before trusting "N".
// 3. FalconDevice: opens the first Falcon, uploads the firmware from a user-supplied file (Novint's, under its
//    own licence: never committed here), switches the FTDI link to the fast I/O mode, then homes: forces off,
//    red LED, until every arm reports homed (the operator moves the grip all the way in and out), then green.
//    read() does one non-blocking I/O exchange per tick (the haptic loop is the one clocked owner of the I/O).
#include <Eigen/Core>
#include <array>
#include <atomic>
#include <thread>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "common/lockfree.hpp"
#include "domains/master/devices/haptic_device.hpp"

namespace mmt::master {
namespace falcon {

inline constexpr std::size_t kFrameSize = 16;
inline constexpr std::uint8_t kNibbleOffset = 0x41;
using Frame = std::array<std::uint8_t, kFrameSize>;

enum Led : std::uint8_t { kLedRed = 1, kLedGreen = 2, kLedBlue = 4 };
inline constexpr std::uint8_t kHomingModeBit = 8;

struct Command {
  std::array<std::int16_t, 3> motor{};  //!< motor commands (nominal torque units)
  std::uint8_t leds = 0;                //!< Led bits
  bool homing = false;                  //!< arms seek their index marks
};

struct Input {
  std::array<std::int16_t, 3> encoder{};  //!< encoder counts, relative to the index mark once homed
  std::uint8_t homed = 0;                 //!< bit i: motor i homed
  std::uint8_t buttons = 0;               //!< bit i: grip button i
  bool all_homed() const { return (homed & 0x7) == 0x7; }
};

Frame encode(const Command& command);
//! False (input untouched) unless the frame is '<' … '>' with every payload byte a valid nibble.
bool decode(std::span<const std::uint8_t, kFrameSize> frame, Input& input);

//! Copies `in` to `out` without the two status bytes at the start of every `packet_size`-byte FTDI bulk-in
//! packet; returns the bytes written (at most out.size()).
std::size_t strip_ftdi_status(std::span<const std::uint8_t> in, std::span<std::uint8_t> out,
                              std::size_t packet_size = 64);

//! Byte stream → frames, re-synchronising on '<' after garbage or a lost byte. Fixed storage.
class FrameAssembler {
 public:
  //! Feeds bytes; the latest complete frame, if any, ends up in `latest` (older complete ones are dropped:
  //! only the newest sample matters). Returns how many frames completed.
  int feed(std::span<const std::uint8_t> bytes, Frame& latest);

 private:
  Frame partial_{};
  std::size_t filled_ = 0;
};

//! The byte pipe to the device (the FTDI bulk endpoints; a scripted device in the tests).
class Transport {
 public:
  virtual ~Transport() = default;
  //! One frame out; false on an I/O error.
  virtual bool write(std::span<const std::uint8_t> bytes) = 0;
  //! Whatever arrived (status bytes stripped) into `out`, waiting at most about a millisecond; -1 on an error.
  virtual int read(std::span<std::uint8_t> out) = 0;
};

//! The Falcon's USB traffic on its own thread, so a haptic tick never waits for a bulk transfer (two 1 ms
//! transfers per cycle). The I/O thread writes the newest command frame, reads what the device sent, assembles
//! frames and publishes the newest decoded input; the haptic thread only swaps plain data through SeqLocks
//! (never blocks, never allocates). An I/O error stops the loop and raises failed().
class IoLoop {
 public:
  explicit IoLoop(Transport& transport);
  ~IoLoop();
  IoLoop(const IoLoop&) = delete;
  IoLoop& operator=(const IoLoop&) = delete;

  //! Haptic thread: the frame to send from the next cycle on.
  void command(const Frame& frame) { command_.store(frame); }
  //! Haptic thread: the newest decoded input and how many frames have been decoded so far; false before the
  //! first (or while a store is in progress: the caller keeps its last input).
  bool latest(Input& input, std::uint64_t& frames) const;
  bool failed() const { return failed_.load(std::memory_order_acquire); }
  std::uint64_t cycles() const { return cycles_.load(std::memory_order_relaxed); }

 private:
  void run();
  struct Decoded {
    Input input;
    std::uint64_t frames = 0;
  };
  Transport& transport_;
  SeqLock<Frame> command_;
  SeqLock<Decoded> decoded_;
  std::atomic<bool> stop_{false}, failed_{false};
  std::atomic<std::uint64_t> cycles_{0};
  std::thread thread_;  // last: started once the members above exist
};

}  // namespace falcon

struct FalconGeometry {
  double upper_arm_m = 0.060;        //!< motor axis to elbow
  double lower_arm_m = 0.1025;       //!< elbow to effector joint (parallelogram length)
  double base_radius_m = 0.040;      //!< plate centre to a motor axis
  double effector_radius_m = 0.015;  //!< effector centre to an effector joint
  std::array<double, 3> azimuth_rad{1.8326, -0.2618, 3.9270};  //!< arm directions in the plate plane (105°, −15°, 225°)
  double home_angle_rad = 0.65;      //!< arm angle (down from the plate plane) at the workspace centre
  double counts_per_rad = 2240.0;    //!< encoder counts per radian of arm angle (1280 counts/rev × ≈11 gearing / 2π)
  double max_torque_nm = 0.3;        //!< per motor; larger τ vectors are scaled down together
  double command_per_nm = 10000.0;   //!< motor command per N·m (nominal)
};

class FalconKinematics {
 public:
  //! Throws ConfigError on a geometry that cannot close (lengths <= 0).
  explicit FalconKinematics(const FalconGeometry& geometry = {});

  //! Effector position in the device frame (m) for arm angles θ (rad); nothing when the arms cannot close.
  std::optional<Eigen::Vector3d> forward(const Eigen::Vector3d& theta) const;
  //! Arm angles for a device-frame position; nothing when it is out of reach.
  std::optional<Eigen::Vector3d> inverse(const Eigen::Vector3d& position) const;
  //! ∂position/∂θ at θ (device frame); nothing at a singular pose.
  std::optional<Eigen::Matrix3d> jacobian(const Eigen::Vector3d& theta) const;
  //! Motor torques τ = Jᵀ·F for a device-frame force (N) at θ; zero at a singular pose.
  Eigen::Vector3d torques(const Eigen::Vector3d& theta, const Eigen::Vector3d& force_n) const;
  //! Torques → motor commands (direction-preserving limit, then command_per_nm, rounded, int16-clamped).
  std::array<std::int16_t, 3> commands(const Eigen::Vector3d& torques_nm) const;
  //! Encoder counts (relative to home) → arm angles.
  Eigen::Vector3d angles(const std::array<std::int16_t, 3>& encoder) const;
  const FalconGeometry& geometry() const { return g_; }

 private:
  std::optional<Eigen::Vector3d> forward_delta(const Eigen::Vector3d& theta) const;
  Eigen::Vector3d elbow(int arm, double theta) const;  // elbow minus the effector joint offset, delta frame
  FalconGeometry g_;
  Eigen::Vector3d centre_delta_;  // effector at home, delta frame
};

struct FalconConfig {
  std::string firmware_file;     //!< Novint firmware image; required
  double homing_timeout_s = 60;  //!< give up homing after this long, s (> 0)
  double tick_s = 0.001;         //!< time between read() calls (the haptic period), for the velocity, s (> 0)
  FalconGeometry geometry;
};

class FalconDevice final : public HapticDevice {
 public:
  //! Finds, initialises and homes the first Falcon. Throws ConfigError when there is none, it cannot be
  //! opened, or no firmware file was given (each message names the fix); RuntimeError when the firmware upload
  //! or homing fails.
  explicit FalconDevice(const FalconConfig& config);
  ~FalconDevice() override;

  const DeviceSpec& spec() const override { return spec_; }
  bool read(DeviceState& state) override;
  bool write(const Eigen::Vector3d& force_n) override;

 private:
  bool sync_cycle();
  struct Port;
  std::unique_ptr<Port> port_;
  double tick_s_;
  DeviceSpec spec_;
  FalconKinematics kinematics_;
  falcon::FrameAssembler assembler_;
  falcon::Input input_;
  falcon::Command command_;
  Eigen::Vector3d theta_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d position_ = Eigen::Vector3d::Zero();
  bool have_position_ = false;
  std::uint64_t frames_seen_ = 0;    // decoded frames used so far (IoLoop's count)
  std::uint64_t ticks_since_ = 0;    // read() calls since the last new frame: the velocity's time base
  std::unique_ptr<falcon::IoLoop> io_;  // after homing: all USB traffic on its thread
};

}  // namespace mmt::master
