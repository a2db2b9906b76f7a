#include "domains/controlled/tracking/loss_monitor.hpp"

#include <algorithm>

namespace mmt::controlled {

double LossMonitor::update(double fit, std::size_t points, std::uint64_t frame) {
  if (lost_) {
    ++lost_frames_;
    return 0.0;
  }
  const double inliers = fit * static_cast<double>(points);
  if (reference_ <= 0.0 && fit >= config_.well_tracked_fit) reference_ = inliers;  // the first good frame
  const double support = reference_ > 0.0 ? std::min(1.0, inliers / reference_) : 1.0;
  const bool low = support < config_.min_support || inliers < config_.min_inliers;
  low_frames_ = low ? low_frames_ + 1 : 0;
  if (!low && fit >= config_.well_tracked_fit)
    reference_ += config_.reference_rate * (inliers - reference_);
  if (low_frames_ >= config_.lost_after_frames) {
    lost_ = true;
    ++lost_frames_;
    windows_.push_back({frame, 0});
    return 0.0;
  }
  return std::clamp(fit * support, 0.0, 1.0);
}

void LossMonitor::found(std::uint64_t frame) {
  lost_ = false;
  low_frames_ = 0;
  if (!windows_.empty() && windows_.back().to_frame == 0) windows_.back().to_frame = frame;
}

}  // namespace mmt::controlled
