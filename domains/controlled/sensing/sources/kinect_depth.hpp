#pragma once
// Kinect v1 raw depth: an 11-bit disparity code per pixel (2047 = no return). Metres from the code with the
// widely used OpenKinect fit z = 1 / (a·raw + b) (N. Burrus' calibration), valid for codes below kMaxValidRaw
// (about 0.33 m to 10 m). One code step is 1/8 px of disparity, so the depth step grows as ≈ 3.1e-3·z² m —
// the quantisation the synthetic scene models.
#include <cmath>
#include <cstdint>
#include <limits>

namespace mmt::controlled::kinect {

constexpr std::uint16_t kNoReturn = 2047;
constexpr std::uint16_t kMaxValidRaw = 1080;   //!< codes above map to more than ~10 m or to nonsense
constexpr double kA = -0.0030711016;           //!< 1/m per code
constexpr double kB = 3.3309495161;            //!< 1/m

//! Metres for a raw code; NaN for no return or a code outside the calibrated range.
inline float raw_to_metres(std::uint16_t raw) {
  if (raw >= kMaxValidRaw) return std::numeric_limits<float>::quiet_NaN();
  return static_cast<float>(1.0 / (kA * raw + kB));
}

//! The raw code whose depth is nearest `z_m`; kNoReturn for non-finite or out-of-range depths.
inline std::uint16_t metres_to_raw(double z_m) {
  if (!std::isfinite(z_m) || z_m <= 0) return kNoReturn;
  const double raw = std::round((1.0 / z_m - kB) / kA);
  if (raw < 0 || raw >= kMaxValidRaw) return kNoReturn;
  return static_cast<std::uint16_t>(raw);
}

}  // namespace mmt::controlled::kinect
