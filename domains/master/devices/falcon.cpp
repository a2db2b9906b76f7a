#include "domains/master/devices/falcon.hpp"

#include <libusb.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <thread>
#include <vector>

#include "common/error.hpp"
#include "common/thread.hpp"
#include "common/log.hpp"

namespace mmt::master {
namespace falcon {
namespace {

void put_int16(Frame& f, std::size_t at, std::int16_t value) {
  const auto v = static_cast<std::uint16_t>(value);
  for (std::size_t i = 0; i < 4; ++i) f[at + i] = static_cast<std::uint8_t>(((v >> (4 * i)) & 0xf) + kNibbleOffset);
}

bool nibble(std::uint8_t byte, std::uint16_t& out) {
  if (byte < kNibbleOffset || byte > kNibbleOffset + 0xf) return false;
  out = static_cast<std::uint16_t>(byte - kNibbleOffset);
  return true;
}

}  // namespace

Frame encode(const Command& c) {
  Frame f{};
  f[0] = '<';
  for (std::size_t m = 0; m < 3; ++m) put_int16(f, 1 + 4 * m, c.motor[m]);
  const auto flags = static_cast<std::uint8_t>((c.leds & 0x7) | (c.homing ? kHomingModeBit : 0));
  f[13] = static_cast<std::uint8_t>(flags + kNibbleOffset);
  f[14] = kNibbleOffset;
  f[15] = '>';
  return f;
}

bool decode(std::span<const std::uint8_t, kFrameSize> f, Input& input) {
  if (f[0] != '<' || f[15] != '>') return false;
  std::array<std::uint16_t, 14> n{};
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (!nibble(f[1 + i], n[i])) return false;
  }
  for (std::size_t m = 0; m < 3; ++m) {
    std::uint16_t v = 0;
    for (std::size_t i = 0; i < 4; ++i) v = static_cast<std::uint16_t>(v | (n[4 * m + i] << (4 * i)));
    input.encoder[m] = static_cast<std::int16_t>(v);
  }
  input.homed = static_cast<std::uint8_t>(n[12]);
  input.buttons = static_cast<std::uint8_t>(n[13]);
  return true;
}

std::size_t strip_ftdi_status(std::span<const std::uint8_t> in, std::span<std::uint8_t> out,
                              std::size_t packet_size) {
  std::size_t written = 0;
  for (std::size_t start = 0; start < in.size(); start += packet_size) {
    const std::size_t end = std::min(in.size(), start + packet_size);
    for (std::size_t i = start + 2; i < end && written < out.size(); ++i) out[written++] = in[i];
  }
  return written;
}

int FrameAssembler::feed(std::span<const std::uint8_t> bytes, Frame& latest) {
  int complete = 0;
  for (const std::uint8_t b : bytes) {
    if (b == '<') filled_ = 0;  // a frame start always restarts: recovers from a lost byte
    if (filled_ == 0 && b != '<') continue;
    partial_[filled_++] = b;
    if (filled_ == kFrameSize) {
      if (b == '>') {
        latest = partial_;
        ++complete;
      }
      filled_ = 0;
    }
  }
  return complete;
}

}  // namespace falcon

namespace {

// Delta frame (x right, y down, z away) → device frame (x right, y away, z up).
Eigen::Matrix3d delta_to_device() {
  Eigen::Matrix3d m;
  m << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  return m;
}

Eigen::Vector3d radial(double azimuth) { return {std::cos(azimuth), std::sin(azimuth), 0.0}; }

}  // namespace

FalconKinematics::FalconKinematics(const FalconGeometry& g) : g_(g) {
  MMT_THROW_UNLESS(g.upper_arm_m > 0.0 && g.lower_arm_m > g.upper_arm_m * 0.5 && g.base_radius_m > 0.0 &&
                       g.effector_radius_m >= 0.0,
                   "FalconGeometry: arm lengths and radii must be positive");
  MMT_THROW_UNLESS(g.counts_per_rad > 0.0 && g.max_torque_nm > 0.0 && g.command_per_nm > 0.0,
                   "FalconGeometry: counts_per_rad, max_torque_nm and command_per_nm must be > 0");
  const auto centre = forward_delta(Eigen::Vector3d::Constant(g.home_angle_rad));
  MMT_THROW_UNLESS(centre.has_value(), "FalconGeometry: the arms cannot close at home_angle_rad");
  centre_delta_ = *centre;
}

Eigen::Vector3d FalconKinematics::elbow(int arm, double theta) const {
  const Eigen::Vector3d u = radial(g_.azimuth_rad[static_cast<std::size_t>(arm)]);
  return (g_.base_radius_m - g_.effector_radius_m + g_.upper_arm_m * std::cos(theta)) * u -
         g_.upper_arm_m * std::sin(theta) * Eigen::Vector3d::UnitZ();
}

std::optional<Eigen::Vector3d> FalconKinematics::forward_delta(const Eigen::Vector3d& theta) const {
  // The effector centre is b from each (elbow − joint offset): intersect three equal spheres.
  const Eigen::Vector3d c1 = elbow(0, theta[0]), c2 = elbow(1, theta[1]), c3 = elbow(2, theta[2]);
  const Eigen::Vector3d n = (c2 - c1).cross(c3 - c1);
  if (n.norm() < 1e-12) return std::nullopt;
  Eigen::Matrix3d a;
  a.row(0) = 2.0 * (c2 - c1);
  a.row(1) = 2.0 * (c3 - c1);
  a.row(2) = n;
  const Eigen::Vector3d rhs(c2.squaredNorm() - c1.squaredNorm(), c3.squaredNorm() - c1.squaredNorm(), n.dot(c1));
  const Eigen::Vector3d p0 = a.partialPivLu().solve(rhs);  // on the line of points equidistant from all three
  const Eigen::Vector3d d = p0 - c1;
  const double qa = n.squaredNorm(), qb = 2.0 * d.dot(n), qc = d.squaredNorm() - g_.lower_arm_m * g_.lower_arm_m;
  const double disc = qb * qb - 4.0 * qa * qc;
  if (disc < 0.0) return std::nullopt;
  const double t1 = (-qb + std::sqrt(disc)) / (2.0 * qa), t2 = (-qb - std::sqrt(disc)) / (2.0 * qa);
  const Eigen::Vector3d p1 = p0 + t1 * n, p2 = p0 + t2 * n;
  return p1.z() < p2.z() ? p1 : p2;  // the effector hangs in front of the plate (z < 0)
}

std::optional<Eigen::Vector3d> FalconKinematics::forward(const Eigen::Vector3d& theta) const {
  const auto p = forward_delta(theta);
  if (!p) return std::nullopt;
  return Eigen::Vector3d(delta_to_device() * (*p - centre_delta_));
}

std::optional<Eigen::Vector3d> FalconKinematics::inverse(const Eigen::Vector3d& position) const {
  const Eigen::Vector3d p = delta_to_device().transpose() * position + centre_delta_;
  Eigen::Vector3d theta;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d u = radial(g_.azimuth_rad[static_cast<std::size_t>(i)]);
    const Eigen::Vector3d t = Eigen::Vector3d::UnitZ().cross(u);
    const double rho = p.dot(u) - (g_.base_radius_m - g_.effector_radius_m);
    const double w = p.dot(t), zc = p.z(), a = g_.upper_arm_m, b = g_.lower_arm_m;
    // |p − C(θ)|² = b²  ⇔  ρ·cosθ − z·sinθ = K  ⇔  A·cos(θ + δ) = K.
    const double k = (rho * rho + w * w + zc * zc + a * a - b * b) / (2.0 * a);
    const double amp = std::hypot(rho, zc);
    if (amp < 1e-12 || std::abs(k) > amp) return std::nullopt;
    const double delta = std::atan2(zc, rho);
    const double c = std::acos(k / amp);
    const double r1 = c - delta, r2 = -c - delta;
    // The branch nearer home is the assembled one (the other folds the elbow through the plate).
    auto wrap = [](double x) { return std::remainder(x, 2.0 * M_PI); };
    theta[i] = std::abs(wrap(r1 - g_.home_angle_rad)) < std::abs(wrap(r2 - g_.home_angle_rad)) ? wrap(r1) : wrap(r2);
  }
  return theta;
}

std::optional<Eigen::Matrix3d> FalconKinematics::jacobian(const Eigen::Vector3d& theta) const {
  const auto p = forward_delta(theta);
  if (!p) return std::nullopt;
  // g_i(p, θ_i) = |p − C_i(θ_i)|² − b² = 0  ⇒  A·dp + diag(B)·dθ = 0.
  Eigen::Matrix3d a;
  Eigen::Vector3d b;
  for (int i = 0; i < 3; ++i) {
    const double th = theta[i];
    const Eigen::Vector3d r = *p - elbow(i, th);
    const Eigen::Vector3d u = radial(g_.azimuth_rad[static_cast<std::size_t>(i)]);
    const Eigen::Vector3d dc = -g_.upper_arm_m * std::sin(th) * u - g_.upper_arm_m * std::cos(th) * Eigen::Vector3d::UnitZ();
    a.row(i) = 2.0 * r.transpose();
    b[i] = -2.0 * r.dot(dc);
  }
  if (std::abs(a.determinant()) < 1e-12) return std::nullopt;
  const Eigen::Matrix3d j_delta = -a.inverse() * b.asDiagonal();
  return Eigen::Matrix3d(delta_to_device() * j_delta);
}

Eigen::Vector3d FalconKinematics::torques(const Eigen::Vector3d& theta, const Eigen::Vector3d& force_n) const {
  const auto j = jacobian(theta);
  if (!j || !force_n.allFinite()) return Eigen::Vector3d::Zero();
  return j->transpose() * force_n;
}

std::array<std::int16_t, 3> FalconKinematics::commands(const Eigen::Vector3d& torques_nm) const {
  Eigen::Vector3d t = torques_nm.allFinite() ? torques_nm : Eigen::Vector3d::Zero();
  const double largest = t.cwiseAbs().maxCoeff();
  if (largest > g_.max_torque_nm) t *= g_.max_torque_nm / largest;  // keeps the force direction
  std::array<std::int16_t, 3> out{};
  for (int i = 0; i < 3; ++i) {
    const double c = std::clamp(std::round(t[i] * g_.command_per_nm), -32768.0, 32767.0);
    out[static_cast<std::size_t>(i)] = static_cast<std::int16_t>(c);
  }
  return out;
}

Eigen::Vector3d FalconKinematics::angles(const std::array<std::int16_t, 3>& encoder) const {
  Eigen::Vector3d theta;
  for (int i = 0; i < 3; ++i) theta[i] = g_.home_angle_rad + encoder[static_cast<std::size_t>(i)] / g_.counts_per_rad;
  return theta;
}

// --- USB (FTDI over libusb) -------------------------------------------------------------------------------

namespace {

constexpr std::uint16_t kFtdiVendor = 0x0403;
constexpr std::uint16_t kFalconProduct = 0xcb48;
constexpr unsigned char kOutEndpoint = 0x02;
constexpr unsigned char kInEndpoint = 0x81;
constexpr std::uint16_t kInterfaceIndex = 1;  // FTDI's interface A
// FTDI vendor requests.
constexpr std::uint8_t kReset = 0, kModemCtrl = 1, kSetBaud = 3, kSetData = 4, kSetLatency = 9;
constexpr std::uint16_t kPurgeRx = 1, kPurgeTx = 2;
constexpr std::uint16_t kDtrLow = 0x0100, kDtrHigh = 0x0101, kRtsLow = 0x0200;
constexpr std::uint16_t kBaud9600 = 0x4138, kBaudFirmware = 0x15, kBaudIo = 0x2;
constexpr std::uint16_t k8N1 = 0x0008;
constexpr std::size_t kFirmwareBlock = 128;

std::vector<std::uint8_t> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError("--falcon-firmware: cannot read '" + path + "'");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

namespace falcon {

IoLoop::IoLoop(Transport& transport) : transport_(transport) {
  command_.store(encode(Command{}));
  thread_ = std::thread([this] { run(); });
}

IoLoop::~IoLoop() {
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
}

bool IoLoop::latest(Input& input, std::uint64_t& frames) const {
  Decoded d;
  if (decoded_.try_load(d, 16) != SeqLock<Decoded>::Read::kValue) return false;
  input = d.input;
  frames = d.frames;
  return true;
}

void IoLoop::run() {
  set_thread_name("mmt-falcon-io");
  FrameAssembler assembler;
  Decoded d;
  std::array<std::uint8_t, 64> bytes{};
  while (!stop_.load(std::memory_order_acquire)) {
    const Frame out = command_.load().value_or(encode(Command{}));
    const int n = transport_.write(out) ? transport_.read(bytes) : -1;
    if (n < 0) {
      failed_.store(true, std::memory_order_release);
      return;
    }
    Frame frame{};
    if (assembler.feed(std::span<const std::uint8_t>(bytes.data(), static_cast<std::size_t>(n)), frame) > 0 &&
        decode(frame, d.input)) {
      ++d.frames;
      decoded_.store(d);
    }
    cycles_.fetch_add(1, std::memory_order_relaxed);
  }
}

}  // namespace falcon

struct FalconDevice::Port final : falcon::Transport {
  libusb_context* context = nullptr;
  libusb_device_handle* handle = nullptr;
  bool claimed = false;

  ~Port() {
    if (claimed) libusb_release_interface(handle, 0);
    if (handle != nullptr) libusb_close(handle);
    if (context != nullptr) libusb_exit(context);
  }
  bool write(std::span<const std::uint8_t> bytes) override { return write(bytes, 1); }
  int read(std::span<std::uint8_t> out) override { return read(out, 1); }  // the FTDI latency timer: 1 ms
  bool control(std::uint8_t request, std::uint16_t value, std::uint16_t index_high = 0) const {
    return libusb_control_transfer(handle, 0x40, request, value, static_cast<std::uint16_t>(index_high | kInterfaceIndex),
                                   nullptr, 0, 100) >= 0;
  }
  bool write(std::span<const std::uint8_t> bytes, unsigned timeout_ms) const {  // NOLINT: overload by timeout
    int sent = 0;
    const int rc = libusb_bulk_transfer(handle, kOutEndpoint, const_cast<std::uint8_t*>(bytes.data()),
                                        static_cast<int>(bytes.size()), &sent, timeout_ms);
    return rc == 0 && sent == static_cast<int>(bytes.size());
  }
  // One bulk read (status bytes stripped); -1 on an error other than a timeout.
  int read(std::span<std::uint8_t> out, unsigned timeout_ms) const {
    std::array<std::uint8_t, 64> raw{};
    int got = 0;
    const int rc = libusb_bulk_transfer(handle, kInEndpoint, raw.data(), static_cast<int>(raw.size()), &got, timeout_ms);
    if (rc != 0 && rc != LIBUSB_ERROR_TIMEOUT) return -1;
    return static_cast<int>(
        falcon::strip_ftdi_status(std::span<const std::uint8_t>(raw.data(), static_cast<std::size_t>(got)), out));
  }
  // Reads exactly out.size() payload bytes within timeout_ms.
  bool read_exactly(std::span<std::uint8_t> out, int timeout_ms) const {
    std::size_t have = 0;
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (have < out.size() && std::chrono::steady_clock::now() < end) {
      const int n = read(out.subspan(have), 10);
      if (n < 0) return false;
      have += static_cast<std::size_t>(n);
    }
    return have == out.size();
  }
  void set_mode(std::uint16_t latency_ms, std::uint16_t baud_divisor) const {
    if (!(control(kReset, 0) && control(kReset, kPurgeRx) && control(kReset, kPurgeTx) &&
          control(kSetLatency, latency_ms) && control(kSetData, k8N1) && control(kSetBaud, baud_divisor)))
      throw RuntimeError("Novint Falcon: FTDI configuration failed (USB control transfer)");
  }
};

FalconDevice::FalconDevice(const FalconConfig& config)
    : port_(std::make_unique<Port>()), tick_s_(config.tick_s), kinematics_(config.geometry) {
  MMT_THROW_UNLESS(config.homing_timeout_s > 0.0, "FalconConfig.homing_timeout_s must be > 0");
  MMT_THROW_UNLESS(config.tick_s > 0.0, "FalconConfig.tick_s must be > 0");
  spec_.name = "novint-falcon";
  Port& p = *port_;
  if (libusb_init(&p.context) != 0) {
    p.context = nullptr;
    throw ConfigError("--device falcon: libusb could not initialise (no USB access here?); use --device sim");
  }
  libusb_device** list = nullptr;
  const ssize_t n = libusb_get_device_list(p.context, &list);
  libusb_device* found = nullptr;
  for (ssize_t i = 0; i < n; ++i) {
    libusb_device_descriptor d{};
    if (libusb_get_device_descriptor(list[i], &d) == 0 && d.idVendor == kFtdiVendor && d.idProduct == kFalconProduct) {
      found = list[i];
      break;
    }
  }
  const int open_rc = found != nullptr ? libusb_open(found, &p.handle) : LIBUSB_ERROR_NO_DEVICE;
  if (n >= 0) libusb_free_device_list(list, 1);
  if (found == nullptr)
    throw ConfigError("--device falcon: no Novint Falcon found (USB 0403:cb48); plug it in and power it, or use "
                      "--device sim");
  if (open_rc != 0) {
    p.handle = nullptr;
    throw ConfigError(std::string("--device falcon: cannot open the Falcon (") + libusb_error_name(open_rc) +
                      "); add a udev rule giving your user access to 0403:cb48");
  }
  if (config.firmware_file.empty())
    throw ConfigError("--device falcon: the Falcon needs its firmware after every power-up; pass "
                      "--falcon-firmware FILE (Novint's image, not shipped with mmt)");
  const std::vector<std::uint8_t> firmware = read_file(config.firmware_file);
  if (firmware.empty()) throw ConfigError("--falcon-firmware: '" + config.firmware_file + "' is empty");
  libusb_set_auto_detach_kernel_driver(p.handle, 1);
  if (libusb_claim_interface(p.handle, 0) != 0) throw ConfigError("--device falcon: the Falcon is in use");
  p.claimed = true;

  // Firmware mode: slow link, reset pulse on DTR/RTS, handshake, then 128-byte blocks echoed back.
  p.set_mode(16, kBaud9600);
  if (!(p.control(kModemCtrl, kDtrLow) && p.control(kModemCtrl, kRtsLow) && p.control(kModemCtrl, kDtrHigh)))
    throw RuntimeError("Novint Falcon: cannot toggle DTR/RTS");
  const std::array<std::uint8_t, 3> hello{0x0a, 0x43, 0x0d};
  std::array<std::uint8_t, 5> hello_reply{};
  if (!p.write(hello, 100) || !p.read_exactly(hello_reply, 1000))
    throw RuntimeError("Novint Falcon: no answer to the firmware handshake (power-cycle it and retry)");
  if (!p.control(kSetBaud, kBaudFirmware)) throw RuntimeError("Novint Falcon: cannot set the firmware baud rate");
  const std::array<std::uint8_t, 1> start{0x41};
  std::array<std::uint8_t, 1> start_reply{};
  if (!p.write(start, 100) || !p.read_exactly(start_reply, 1000) || start_reply[0] != 0x41)
    throw RuntimeError("Novint Falcon: firmware upload refused");
  std::array<std::uint8_t, kFirmwareBlock> echo{};
  for (std::size_t at = 0; at < firmware.size(); at += kFirmwareBlock) {
    const std::span<const std::uint8_t> block(firmware.data() + at, std::min(kFirmwareBlock, firmware.size() - at));
    const std::span<std::uint8_t> reply(echo.data(), block.size());
    if (!p.write(block, 1000) || !p.read_exactly(reply, 1000) || !std::equal(block.begin(), block.end(), reply.begin()))
      throw RuntimeError("Novint Falcon: firmware block at byte " + std::to_string(at) + " was not echoed back");
  }
  // I/O mode: 1 ms latency, fast link.
  p.set_mode(1, kBaudIo);
  log::info("Novint Falcon: firmware loaded (%zu bytes); homing: move the grip all the way in and out", firmware.size());

  // Homing: no force, red LED, until every arm has passed its index mark.
  command_ = {};
  command_.homing = true;
  command_.leds = falcon::kLedRed;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(config.homing_timeout_s);
  DeviceState ignored;
  while (!input_.all_homed()) {
    if (std::chrono::steady_clock::now() > deadline)
      throw RuntimeError("Novint Falcon: not homed within the homing timeout; move the grip all the way in and out");
    if (!sync_cycle()) throw RuntimeError("Novint Falcon: I/O failed while homing");
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  command_.homing = false;
  command_.leds = falcon::kLedGreen;
  log::info("Novint Falcon: homed");
  command_.motor = {};
  io_ = std::make_unique<falcon::IoLoop>(*port_);  // from now on no tick touches USB
  io_->command(falcon::encode(command_));
}

// Before the I/O loop runs (homing): one synchronous write and read on the constructing thread.
bool FalconDevice::sync_cycle() {
  if (!port_->write(falcon::encode(command_), 1)) return false;
  std::array<std::uint8_t, 64> bytes{};
  const int n = port_->read(bytes, 1);
  if (n < 0) return false;
  falcon::Frame frame{};
  if (assembler_.feed(std::span<const std::uint8_t>(bytes.data(), static_cast<std::size_t>(n)), frame) > 0)
    falcon::decode(frame, input_);
  return true;
}

FalconDevice::~FalconDevice() {
  io_.reset();  // the I/O thread stops before the last frame goes out
  if (port_ && port_->claimed) {
    command_.motor = {};
    const falcon::Frame off = falcon::encode(command_);
    port_->write(off, 10);
  }
}

bool FalconDevice::read(DeviceState& state) {
  if (io_->failed()) return false;
  ++ticks_since_;
  std::uint64_t frames = frames_seen_;
  if (io_->latest(input_, frames) && frames != frames_seen_) {
    theta_ = kinematics_.angles(input_.encoder);
    if (const auto p = kinematics_.forward(theta_)) {
      const double dt = static_cast<double>(ticks_since_) * tick_s_;
      state.velocity = have_position_ ? Eigen::Vector3d((*p - position_) / dt) : Eigen::Vector3d::Zero();
      position_ = *p;
      have_position_ = true;
    }
    frames_seen_ = frames;
    ticks_since_ = 0;
  }
  state.position = position_;
  state.buttons = input_.buttons;
  return true;
}

bool FalconDevice::write(const Eigen::Vector3d& force_n) {
  Eigen::Vector3d f = force_n.allFinite() ? force_n : Eigen::Vector3d::Zero();
  if (f.norm() > spec_.max_force_n) f *= spec_.max_force_n / f.norm();
  // No force before homing: the angles are not known yet.
  command_.motor = input_.all_homed() ? kinematics_.commands(kinematics_.torques(theta_, f)) : std::array<std::int16_t, 3>{};
  io_->command(falcon::encode(command_));
  return !io_->failed();
}

}  // namespace mmt::master
