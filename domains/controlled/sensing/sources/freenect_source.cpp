#include "domains/controlled/sensing/sources/freenect_source.hpp"

#include <libfreenect.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <vector>

#include "common/error.hpp"
#include "common/log.hpp"
#include "domains/controlled/sensing/sources/depth_image.hpp"
#include "domains/controlled/sensing/sources/kinect_depth.hpp"

namespace mmt::controlled {

namespace {
constexpr int kWidth = 640, kHeight = 480;  // FREENECT_RESOLUTION_MEDIUM, the only depth resolution
constexpr int kEventsWithoutFrame = 40;     // × 50 ms: a device that stops delivering for 2 s has failed
}  // namespace

struct FreenectSource::Device {
  freenect_context* context = nullptr;
  freenect_device* device = nullptr;
  std::vector<std::uint16_t> raw;  // latest depth codes, written by the callback inside process_events
  std::uint32_t stamp = 0;
  bool fresh = false;

  static void on_depth(freenect_device* dev, void* depth, std::uint32_t timestamp) {
    auto* self = static_cast<Device*>(freenect_get_user(dev));
    std::memcpy(self->raw.data(), depth, self->raw.size() * sizeof(std::uint16_t));
    self->stamp = timestamp;
    self->fresh = true;
  }

  ~Device() {
    if (device != nullptr) {
      freenect_stop_depth(device);
      freenect_close_device(device);
    }
    if (context != nullptr) freenect_shutdown(context);
  }
};

FreenectSource::FreenectSource(const FreenectConfig& config)
    : config_(config), device_(std::make_unique<Device>()) {
  MMT_THROW_UNLESS(config.intrinsics.width == kWidth && config.intrinsics.height == kHeight,
                   "freenect: the Kinect v1 depth stream is 640x480");
  Device& d = *device_;
  if (freenect_init(&d.context, nullptr) < 0)
    throw ConfigError("--source freenect: libfreenect could not start (no USB access?); connect a Kinect v1");
  freenect_set_log_level(d.context, FREENECT_LOG_ERROR);
  freenect_select_subdevices(d.context, FREENECT_DEVICE_CAMERA);
  const int n = freenect_num_devices(d.context);
  if (n <= config.device_index)
    throw ConfigError("--source freenect: libfreenect found " + std::to_string(std::max(n, 0)) +
                      " Kinect device(s), need index " + std::to_string(config.device_index) +
                      "; connect a Kinect v1 (045e:02ae) or use --source synthetic");
  if (freenect_open_device(d.context, &d.device, config.device_index) < 0) {
    d.device = nullptr;
    throw ConfigError("--source freenect: cannot open Kinect " + std::to_string(config.device_index) +
                      " (permissions? see the udev rules of libfreenect0.5)");
  }
  d.raw.assign(static_cast<std::size_t>(kWidth * kHeight), kinect::kNoReturn);
  freenect_set_user(d.device, &d);
  freenect_set_depth_callback(d.device, &Device::on_depth);
  if (freenect_set_depth_mode(d.device, freenect_find_depth_mode(FREENECT_RESOLUTION_MEDIUM, FREENECT_DEPTH_11BIT)) < 0 ||
      freenect_start_depth(d.device) < 0)
    throw RuntimeError("freenect: cannot start the 11-bit depth stream");
}

FreenectSource::~FreenectSource() = default;

std::optional<Frame> FreenectSource::next() {
  Device& d = *device_;
  d.fresh = false;
  for (int i = 0; !d.fresh; ++i) {
    timeval timeout{0, 50'000};
    if (freenect_process_events_timeout(d.context, &timeout) < 0) {
      log::warn("freenect: the event loop ended after %llu frames", static_cast<unsigned long long>(seq_));
      return std::nullopt;  // device unplugged, or the end of a fakenect dump
    }
    if (i >= kEventsWithoutFrame) throw RuntimeError("freenect: no depth frame for 2 s");
  }
  const Intrinsics& k = config_.intrinsics;
  Frame f;
  f.seq = seq_++;
  f.cloud = std::make_shared<Cloud>(static_cast<std::uint32_t>(kWidth), static_cast<std::uint32_t>(kHeight));
  const auto metres = [&](int u, int v) {
    return kinect::raw_to_metres(d.raw[static_cast<std::size_t>(v * kWidth + u)]);  // NaN: no return
  };
  back_project_image(k, kWidth, kHeight, metres, *f.cloud);
  return f;
}

void write_fakenect_dump(const std::filesystem::path& dir, FrameSource& frames, std::uint64_t count) {
  std::filesystem::create_directories(dir);
  std::ofstream index(dir / "INDEX.txt");
  const double fps = frames.intrinsics().fps;
  std::vector<std::uint16_t> raw(static_cast<std::size_t>(kWidth * kHeight));
  for (std::uint64_t n = 0; n < count; ++n) {
    const std::optional<Frame> f = frames.next();
    if (!f) break;
    MMT_THROW_UNLESS(f->cloud->width == kWidth && f->cloud->height == kHeight,
                     "fakenect dump: frames must be organized 640x480");
    for (std::size_t i = 0; i < raw.size(); ++i) raw[i] = kinect::metres_to_raw((*f->cloud)[i].z);
    // fakenect parses "<type>-<seconds>-<device stamp>-..." and sleeps the recorded gaps; it skips one header
    // line and memcpy()s the rest, so the codes go in host byte order (as libfreenect's own recorder writes them).
    char name[64];
    const double t = 1.0 + static_cast<double>(n) / fps;
    std::snprintf(name, sizeof name, "d-%.6f-%u-%06llu.pgm", t, static_cast<unsigned>(t * 1e4),
                  static_cast<unsigned long long>(n));
    std::ofstream pgm(dir / name, std::ios::binary);
    pgm << "P5 " << kWidth << " " << kHeight << " 65535\n";
    pgm.write(reinterpret_cast<const char*>(raw.data()), static_cast<std::streamsize>(raw.size() * 2));
    if (!pgm) throw RuntimeError("cannot write " + (dir / name).string());
    index << name << "\n";
  }
  if (!index) throw RuntimeError("cannot write " + (dir / "INDEX.txt").string());
}

}  // namespace mmt::controlled
