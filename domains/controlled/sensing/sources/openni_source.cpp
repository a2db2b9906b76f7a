#include "domains/controlled/sensing/sources/openni_source.hpp"

#include <OpenNI.h>

#include <cmath>
#include <limits>

#include "common/error.hpp"
#include "domains/controlled/sensing/sources/depth_image.hpp"

namespace mmt::controlled {

namespace {
constexpr int kFrameTimeoutMs = 2000;  // a live camera delivers every 33 ms; 2 s without a frame is a failure
}  // namespace

struct OpenNiSource::Device {
  openni::Device device;
  openni::VideoStream depth;
  openni::VideoFrameRef frame;
  bool initialized = false;
  double metres_per_unit = 1e-3;

  ~Device() {
    frame.release();
    if (depth.isValid()) {
      depth.stop();
      depth.destroy();
    }
    if (device.isValid()) device.close();
    if (initialized) openni::OpenNI::shutdown();
  }
};

OpenNiSource::OpenNiSource(const OpenNiConfig& config) : config_(config), device_(std::make_unique<Device>()) {
  Device& d = *device_;
  const std::string where = "--source " + description();
  const auto reason = [] {  // OpenNI2's text comes with tabs and newlines around it
    std::string r = openni::OpenNI::getExtendedError();
    const auto b = r.find_first_not_of(" \t\r\n"), e = r.find_last_not_of(" \t\r\n");
    return b == std::string::npos ? std::string("unknown reason") : r.substr(b, e - b + 1);
  };
  if (openni::OpenNI::initialize() != openni::STATUS_OK)
    throw ConfigError(where + ": OpenNI2 did not initialize: " + reason());
  d.initialized = true;
  if (d.device.open(config.uri.empty() ? openni::ANY_DEVICE : config.uri.c_str()) != openni::STATUS_OK)
    throw ConfigError(where + ": " + reason() +
                      " (OpenNI2 drives PrimeSense/Xtion; a Kinect v1 needs the freenect OpenNI2 driver, or use "
                      "--source freenect)");
  if (d.depth.create(d.device, openni::SENSOR_DEPTH) != openni::STATUS_OK)
    throw ConfigError(where + ": the device has no depth sensor: " + reason());
  const openni::VideoMode mode = d.depth.getVideoMode();
  switch (mode.getPixelFormat()) {
    case openni::PIXEL_FORMAT_DEPTH_1_MM: d.metres_per_unit = 1e-3; break;
    case openni::PIXEL_FORMAT_DEPTH_100_UM: d.metres_per_unit = 1e-4; break;
    default: throw ConfigError(where + ": the depth stream is not in mm or 100 um units");
  }
  if (d.depth.start() != openni::STATUS_OK) throw RuntimeError(where + ": cannot start the depth stream: " + reason());
  intrinsics_.width = mode.getResolutionX();
  intrinsics_.height = mode.getResolutionY();
  intrinsics_.fps = mode.getFps() > 0 ? mode.getFps() : 30.0;
  intrinsics_.fx = intrinsics_.width / (2.0 * std::tan(0.5 * d.depth.getHorizontalFieldOfView()));
  intrinsics_.fy = intrinsics_.height / (2.0 * std::tan(0.5 * d.depth.getVerticalFieldOfView()));
  intrinsics_.cx = 0.5 * (intrinsics_.width - 1);
  intrinsics_.cy = 0.5 * (intrinsics_.height - 1);
}

OpenNiSource::~OpenNiSource() = default;

std::optional<Frame> OpenNiSource::next() {
  Device& d = *device_;
  openni::VideoStream* streams[] = {&d.depth};
  int ready = -1;
  if (openni::OpenNI::waitForAnyStream(streams, 1, &ready, kFrameTimeoutMs) != openni::STATUS_OK) {
    if (d.device.isFile()) return std::nullopt;  // the end of an .oni recording
    throw RuntimeError("openni: no depth frame for 2 s: " + std::string(openni::OpenNI::getExtendedError()));
  }
  if (d.depth.readFrame(&d.frame) != openni::STATUS_OK)
    throw RuntimeError("openni: readFrame failed: " + std::string(openni::OpenNI::getExtendedError()));
  const int w = d.frame.getWidth(), h = d.frame.getHeight();
  const auto* depth = static_cast<const openni::DepthPixel*>(d.frame.getData());
  const int stride = d.frame.getStrideInBytes() / static_cast<int>(sizeof(openni::DepthPixel));
  const Intrinsics& k = intrinsics_;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Frame f;
  f.seq = seq_++;
  f.cloud = std::make_shared<Cloud>(static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h));
  const auto metres = [&](int u, int v) {
    const openni::DepthPixel raw = depth[v * stride + u];
    return raw == 0 ? nan : static_cast<float>(raw * d.metres_per_unit);  // 0: no return
  };
  back_project_image(k, w, h, metres, *f.cloud);
  return f;
}

}  // namespace mmt::controlled
