#pragma once
// The controlled node's preprocessing window (internal to mmt::controlled): the tracking thread (stage 4) says after
// each frame where the tracked objects can be in the next ones (TrackSet::window); the acquisition thread (stage 3)
// preprocesses only there. The whole frame before the first tracked frame, while an object is lost (re-detection
// looks everywhere), with a zero margin, and for a frame further ahead than the window was swept for.
#include <cstdint>

#include "common/lockfree.hpp"

#include "domains/controlled/sensing/frame.hpp"
#include "domains/controlled/tracking/track_set.hpp"

namespace mmt::controlled::node {

//! The window handed from the tracking thread to the acquisition thread (a SeqLock copy: neither waits on the other).
class PreprocessWindow {
 public:
  //! The acquisition preprocesses frame n + 1 while the tracker is on frame n (and, paced, frame n + 1 after it), so
  //! a window is swept over this many frames of each object's motion and serves at most this many frames after
  //! the one it was computed from.
  static constexpr std::uint64_t kAheadFrames = 2;

  //! `margin_m` around each object's bounding box (0: always the whole frame); `fps` the source's frame rate.
  PreprocessWindow(double margin_m, double fps) : margin_m_(margin_m), fps_(fps) {}

  //! Tracking thread, after frame `seq` was tracked: where `set`'s objects can be in the next kAheadFrames frames.
  void update(const TrackSet& set, const Intrinsics& intrinsics, std::uint64_t seq);
  //! Acquisition thread: the window to preprocess frame `seq` in; empty: the whole frame.
  PixelWindow for_frame(std::uint64_t seq) const;
  double margin_m() const { return margin_m_; }

 private:
  const double margin_m_;
  const double fps_;
  struct Latest {
    PixelWindow window;
    std::uint64_t after_seq = 0;  // the frame it was computed after
  };
  SeqLock<Latest> latest_;  // empty before the first tracked frame
};

}  // namespace mmt::controlled::node
