#include "domains/master/devices/spacemouse.hpp"

#include <hidapi.h>

#include <algorithm>
#include <cmath>
#include <cwchar>

#include "common/error.hpp"

namespace mmt::master {
namespace {

constexpr std::uint16_t kLogitechVendor = 0x046d;
constexpr std::uint16_t k3DconnexionVendor = 0x256f;
// SpaceNavigator, SpaceExplorer, SpaceNavigator for Notebooks, SpacePilot Pro, SpaceMouse Pro, SpaceTraveler,
// SpacePilot, SpaceBall 5000, SpaceMouse Plus XT.
constexpr std::array<std::uint16_t, 9> kLogitechSpaceMice{0xc626, 0xc627, 0xc628, 0xc629, 0xc62b,
                                                          0xc623, 0xc625, 0xc621, 0xc603};

std::int16_t le16(std::span<const std::uint8_t> b, std::size_t at) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>(b[at] | (b[at + 1] << 8)));
}

DeviceSpec spacemouse_spec() {
  DeviceSpec s;
  s.name = "spacemouse";
  s.force_output = false;
  s.max_force_n = 0.0;
  s.position_resolution_m = 0.0;
  return s;
}

std::string narrow(const wchar_t* w) {
  std::string out;
  for (; w != nullptr && *w != L'\0'; ++w) out.push_back(*w < 128 ? static_cast<char>(*w) : '?');
  return out;
}

}  // namespace

bool is_spacemouse(std::uint16_t vendor_id, std::uint16_t product_id) {
  if (vendor_id == k3DconnexionVendor) return true;
  return vendor_id == kLogitechVendor &&
         std::find(kLogitechSpaceMice.begin(), kLogitechSpaceMice.end(), product_id) != kLogitechSpaceMice.end();
}

bool parse_spacemouse_report(std::span<const std::uint8_t> report, SpaceMouseAxes& axes) {
  if (report.empty()) return false;
  switch (report[0]) {
    case 1:
      if (report.size() < 7) return false;
      for (std::size_t i = 0; i < 3; ++i) axes.translation[i] = le16(report, 1 + 2 * i);
      if (report.size() >= 13) {  // combined report of the newer devices
        for (std::size_t i = 0; i < 3; ++i) axes.rotation[i] = le16(report, 7 + 2 * i);
      }
      return true;
    case 2:
      if (report.size() < 7) return false;
      for (std::size_t i = 0; i < 3; ++i) axes.rotation[i] = le16(report, 1 + 2 * i);
      return true;
    case 3: {
      if (report.size() < 2) return false;
      std::uint32_t buttons = 0;
      const std::size_t bytes = std::min<std::size_t>(report.size() - 1, 4);
      for (std::size_t i = 0; i < bytes; ++i) buttons |= static_cast<std::uint32_t>(report[1 + i]) << (8 * i);
      axes.buttons = buttons;
      return true;
    }
    default:
      return false;
  }
}

SpaceMouseMapper::SpaceMouseMapper(const SpaceMouseConfig& c, const DeviceSpec& spec) : config_(c) {
  MMT_THROW_UNLESS(c.dead_band_counts >= 0.0 && c.full_scale_counts > c.dead_band_counts,
                   "SpaceMouseConfig: need 0 <= dead_band_counts < full_scale_counts");
  MMT_THROW_UNLESS(c.rate_speed_m_s > 0.0 && std::isfinite(c.rate_speed_m_s),
                   "SpaceMouseConfig.rate_speed_m_s must be > 0");
  MMT_THROW_UNLESS(c.tick_s > 0.0 && std::isfinite(c.tick_s), "SpaceMouseConfig.tick_s must be > 0");
  MMT_THROW_UNLESS((spec.workspace_max - spec.workspace_min).minCoeff() > 0.0,
                   "DeviceSpec.workspace_min must be below workspace_max on every axis");
  min_ = spec.workspace_min;
  max_ = spec.workspace_max;
  centre_ = 0.5 * (min_ + max_);
  half_extent_ = 0.5 * (max_ - min_);
  position_ = centre_;
}

Eigen::Vector3d SpaceMouseMapper::deflection(const SpaceMouseAxes& axes) const {
  const std::array<double, 3> sign{1.0, -1.0, -1.0};  // HID (x right, y toward the user, z down) → device
  Eigen::Vector3d d;
  for (std::size_t i = 0; i < 3; ++i) {
    const double counts = axes.translation[i];
    const double magnitude = std::abs(counts) <= config_.dead_band_counts
                                 ? 0.0
                                 : (std::abs(counts) - config_.dead_band_counts) /
                                       (config_.full_scale_counts - config_.dead_band_counts);
    d[static_cast<Eigen::Index>(i)] = sign[i] * std::copysign(std::min(1.0, magnitude), counts);
  }
  return d;
}

void SpaceMouseMapper::update(const SpaceMouseAxes& axes, DeviceState& state) {
  const Eigen::Vector3d d = deflection(axes);
  const Eigen::Vector3d previous = position_;
  if (config_.rate_control) {
    position_ = (position_ + d * (config_.rate_speed_m_s * config_.tick_s)).cwiseMax(min_).cwiseMin(max_);
  } else {
    position_ = centre_ + d.cwiseProduct(half_extent_);
  }
  state.position = position_;
  state.velocity = (position_ - previous) / config_.tick_s;
  state.buttons = axes.buttons;
}

struct SpaceMouseDevice::Handle {
  hid_device* device = nullptr;
  ~Handle() {
    if (device != nullptr) hid_close(device);
    hid_exit();
  }
};

SpaceMouseDevice::SpaceMouseDevice(const SpaceMouseConfig& config)
    : spec_(spacemouse_spec()), mapper_(config, spec_) {
  if (hid_init() != 0) throw ConfigError("--device hid: hidapi could not initialise (is /dev/hidraw* available?)");
  handle_ = std::make_unique<Handle>();
  std::string path;
  hid_device_info* list = hid_enumerate(0, 0);
  for (const hid_device_info* d = list; d != nullptr; d = d->next) {
    // Composite devices expose several interfaces; the axes come on Generic Desktop / Multi-axis Controller.
    const bool axes_interface = d->usage_page == 0 || (d->usage_page == 0x01 && d->usage == 0x08);
    if (is_spacemouse(d->vendor_id, d->product_id) && axes_interface) {
      path = d->path;
      product_ = narrow(d->product_string);
      break;
    }
  }
  hid_free_enumeration(list);
  if (path.empty())
    throw ConfigError("--device hid: no 3Dconnexion SpaceMouse found (USB vendor 046d or 256f); plug one in, "
                      "give your user access to its /dev/hidraw node (udev rule), or use --device sim");
  handle_->device = hid_open_path(path.c_str());
  if (handle_->device == nullptr)
    throw ConfigError("--device hid: cannot open " + path + " (" + product_ +
                      "); check the permissions of the /dev/hidraw node (udev rule)");
  hid_set_nonblocking(handle_->device, 1);
}

SpaceMouseDevice::~SpaceMouseDevice() = default;

bool SpaceMouseDevice::read(DeviceState& state) {
  std::array<std::uint8_t, 64> report{};
  for (;;) {
    const int n = hid_read_timeout(handle_->device, report.data(), report.size(), 0);
    if (n < 0) return false;  // unplugged
    if (n == 0) break;
    parse_spacemouse_report(std::span<const std::uint8_t>(report.data(), static_cast<std::size_t>(n)), axes_);
  }
  mapper_.update(axes_, state);
  return true;
}

bool SpaceMouseDevice::write(const Eigen::Vector3d& force_n) {
  (void)force_n;
  return true;
}

}  // namespace mmt::master
