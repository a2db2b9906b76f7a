#pragma once
// OpenNI2 depth camera (PrimeSense Carmine, Asus Xtion; a Kinect v1 only through the freenect OpenNI2 driver,
// which Debian does not ship) or an .oni recording: the depth stream in mm → metres → an organized cloud with
// pinhole intrinsics from the stream's fields of view (fx = width / (2·tan(hfov/2))). Self-paced: next() waits
// for the device's next frame. OpenNI2's handles live in a RAII facade and never leave this unit.
// Without a device (or with a missing file) construction throws ConfigError carrying OpenNI2's own reason.
#include <memory>
#include <string>

#include "domains/controlled/sensing/source.hpp"

namespace mmt::controlled {

struct OpenNiConfig {
  std::string uri;  //!< empty = the first device; else a device URI or an .oni path
};

class OpenNiSource final : public FrameSource {
 public:
  explicit OpenNiSource(const OpenNiConfig& config);
  ~OpenNiSource() override;
  std::optional<Frame> next() override;
  const Intrinsics& intrinsics() const override { return intrinsics_; }
  bool self_paced() const override { return true; }
  std::string description() const override { return config_.uri.empty() ? "openni" : "openni:" + config_.uri; }

  struct Device;  // openni::Device + VideoStream

 private:
  OpenNiConfig config_;
  std::unique_ptr<Device> device_;
  Intrinsics intrinsics_;
  std::uint64_t seq_ = 0;
};

}  // namespace mmt::controlled
