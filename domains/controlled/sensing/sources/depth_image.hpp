#pragma once
// Depth images as a depth camera gives them: one 16-bit unsigned value per pixel, `scale` units per metre
// (TUM RGB-D and ICG use 5000: 0.2 mm steps, up to 13 m), 0 = no reading. The one home of the pinhole
// back-projection x = (u − cx)·z/fx, y = (v − cy)·z/fy that every organised cloud here follows, and of the
// 16-bit grayscale PNG files a recording stores them in (libpng: lossless, about a third of the raw size).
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

//! The organised cloud's depth (its z) as an image; ConfigError when the cloud is not organised.
DepthImage depth_from_cloud(const Cloud& cloud, double scale_per_metre = kDepthScalePerMetre);
//! Back-projects `depth` into an organised cloud (NaN where 0); ConfigError when the sizes disagree.
void cloud_from_depth(const DepthImage& depth, const Intrinsics& intrinsics, double scale_per_metre, Cloud& out);

//! 16-bit grayscale PNG; RuntimeError naming the file when it cannot be written.
void write_depth_png(const std::filesystem::path& file, const DepthImage& depth);
//! ConfigError naming the file when it is missing, corrupt, or not a 16-bit single-channel PNG.
DepthImage read_depth_png(const std::filesystem::path& file);

}  // namespace mmt::controlled
