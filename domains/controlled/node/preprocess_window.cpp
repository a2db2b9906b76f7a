// The preprocessing window between the node's tracking and acquisition threads.
#include "domains/controlled/node/preprocess_window.hpp"

namespace mmt::controlled::node {

void PreprocessWindow::update(const TrackSet& set, const Intrinsics& intrinsics, std::uint64_t seq) {
  if (margin_m_ <= 0.0) return;
  const PixelWindow w = set.window(intrinsics, static_cast<double>(kAheadFrames) / fps_, margin_m_);
  std::lock_guard lock(mutex_);
  window_ = w;
  after_seq_ = seq;
  known_ = true;
}

PixelWindow PreprocessWindow::for_frame(std::uint64_t seq) const {
  std::lock_guard lock(mutex_);
  if (!known_ || seq <= after_seq_ || seq - after_seq_ > kAheadFrames) return PixelWindow{};
  return window_;
}

}  // namespace mmt::controlled::node
