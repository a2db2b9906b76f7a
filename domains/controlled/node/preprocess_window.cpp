// The preprocessing window between the node's tracking and acquisition threads.
#include "domains/controlled/node/preprocess_window.hpp"

namespace mmt::controlled::node {

void PreprocessWindow::update(const TrackSet& set, const Intrinsics& intrinsics, std::uint64_t seq) {
  if (margin_m_ <= 0.0) return;
  const PixelWindow w = set.window(intrinsics, static_cast<double>(kAheadFrames) / fps_, margin_m_);
  latest_.store({w, seq});
}

PixelWindow PreprocessWindow::for_frame(std::uint64_t seq) const {
  const std::optional<Latest> l = latest_.load();
  if (!l || seq <= l->after_seq || seq - l->after_seq > kAheadFrames) return PixelWindow{};
  return l->window;
}

}  // namespace mmt::controlled::node
