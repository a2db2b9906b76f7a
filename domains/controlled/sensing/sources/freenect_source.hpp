#pragma once
// Kinect v1 through libfreenect (OpenKinect): the 640×480 11-bit depth stream, raw codes → metres
// (kinect_depth.hpp) → an organized cloud with the depth camera's pinhole intrinsics. libfreenect delivers
// frames on its own event loop; next() pumps that loop until the callback has produced a frame, so the source
// is self-paced at the device's 30 Hz. The libfreenect handles live in a RAII facade and never leave this unit.
// Without a Kinect, construction throws ConfigError saying so. libfreenect's fakenect library (same soname,
// FAKENECT_PATH=dump) replays a dump written by write_fakenect_dump() through this same code path.
#include <filesystem>
#include <memory>

#include "domains/controlled/sensing/source.hpp"

namespace mmt::controlled {

struct FreenectConfig {
  int device_index = 0;
  Intrinsics intrinsics;  //!< of the Kinect v1 depth camera (640×480, f ≈ 525 px)
};

class FreenectSource final : public FrameSource {
 public:
  explicit FreenectSource(const FreenectConfig& config);
  ~FreenectSource() override;
  std::optional<Frame> next() override;
  const Intrinsics& intrinsics() const override { return config_.intrinsics; }
  bool self_paced() const override { return true; }
  std::string description() const override { return "freenect:" + std::to_string(config_.device_index); }

  struct Device;  // the libfreenect context, device and latest-frame buffer

 private:
  FreenectConfig config_;
  std::unique_ptr<Device> device_;
  std::uint64_t seq_ = 0;
};

//! Writes `frames` as a fakenect dump (INDEX.txt plus one d-<t>-<stamp>-<n>.pgm per frame holding the raw 11-bit
//! codes) that libfreenect's fakenect library replays at the frames' fps.
void write_fakenect_dump(const std::filesystem::path& dir, FrameSource& frames, std::uint64_t count);

}  // namespace mmt::controlled
