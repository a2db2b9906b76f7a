#pragma once
// Depth images as a depth camera gives them: one 16-bit unsigned value per pixel, `scale` units per metre
// (TUM RGB-D and ICG use 5000: 0.2 mm steps, up to 13 m), 0 = no reading. The one home of the pinhole
// back-projection x = (u − cx)·z/fx, y = (v − cy)·z/fy that every organised cloud here follows (back_project:
// recordings, OpenNI2 and libfreenect frames), and of the 16-bit grayscale PNG files a recording stores them in
// (libpng: lossless, about a third of the raw size).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "domains/controlled/sensing/frame.hpp"

namespace mmt::controlled {

inline constexpr double kDepthScalePerMetre = 5000.0;

struct DepthImage {
  int width = 0, height = 0;
  std::vector<std::uint16_t> pixels;  //!< row-major, width·height
};

//! The pinhole back-projection: pixel (u, v) at depth `z` metres → (x, y, z) with x = (u − cx)·z/fx and
//! y = (v − cy)·z/fy, into `p`. A NaN depth (no reading) gives a NaN point.
inline void back_project(const Intrinsics& k, int u, int v, float z, pcl::PointXYZ& p) {
  p.x = static_cast<float>((u - k.cx) / k.fx) * z;
  p.y = static_cast<float>((v - k.cy) / k.fy) * z;
  p.z = z;
}

//! Makes `out` the organised width × height cloud of every pixel's back-projection, at the depth `metres(u, v)`
//! gives in metres (NaN: no reading). Allocates only when `out` has another size.
template <typename Metres>
void back_project_image(const Intrinsics& k, int width, int height, Metres&& metres, Cloud& out) {
  const auto w = static_cast<std::uint32_t>(width), h = static_cast<std::uint32_t>(height);
  if (out.size() != static_cast<std::size_t>(w) * h) out.resize(static_cast<std::size_t>(w) * h);
  out.width = w;  // resize() flattens; an organised cloud keeps its rows
  out.height = h;
  out.is_dense = false;
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u)
      back_project(k, u, v, metres(u, v), out[static_cast<std::size_t>(v) * w + static_cast<std::size_t>(u)]);
}

//! The organised cloud's depth (its z) as an image; ConfigError when the cloud is not organised.
DepthImage depth_from_cloud(const Cloud& cloud, double scale_per_metre = kDepthScalePerMetre);
//! Back-projects `depth` into an organised cloud (NaN where 0); ConfigError when the sizes disagree.
void cloud_from_depth(const DepthImage& depth, const Intrinsics& intrinsics, double scale_per_metre, Cloud& out);

//! 16-bit grayscale PNG; RuntimeError naming the file when it cannot be written.
void write_depth_png(const std::filesystem::path& file, const DepthImage& depth);
//! ConfigError naming the file when it is missing, corrupt, or not a 16-bit single-channel PNG.
DepthImage read_depth_png(const std::filesystem::path& file);

}  // namespace mmt::controlled
