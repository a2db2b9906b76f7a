#pragma once
// LossMonitor: says when tracking is lost instead of hiding it. The published quality is the tracker's fit (the
// fraction of its input points on the model's surface) times the support of the estimate: the inlier count
// against what the object showed while it was well tracked (a slow running reference). After lost_after_frames
// frames of support below min_support the object is lost: the caller then holds the last good pose, publishes
// it with quality 0 (the master holds the body still and flags it stale) and tries detection each frame until
// the object is found again (found()). Bounded: a tracker never coasts on constant velocity for longer than
// lost_after_frames frames without support. Pure computation, one per tracked object.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace mmt::controlled {

struct LossConfig {
  double min_support = 0.25;        //!< inliers / reference below this is "low support"
  int min_inliers = 15;             //!< fewer inliers than this is low support whatever the reference
  int lost_after_frames = 5;        //!< consecutive low-support frames before the object is lost (> 0)
  double reference_rate = 0.05;     //!< per well-tracked frame, how fast the reference follows the inliers
  double well_tracked_fit = 0.5;    //!< a frame with at least this fit updates the reference
};

class LossMonitor {
 public:
  explicit LossMonitor(const LossConfig& config = {}) : config_(config) {}
  //! One frame's fit (fraction of `points` on the surface); returns the quality to publish (0 once lost).
  double update(double fit, std::size_t points, std::uint64_t frame);
  bool lost() const { return lost_; }
  //! Detection found the object again at `frame`.
  void found(std::uint64_t frame);

  struct Window {
    std::uint64_t from_frame = 0, to_frame = 0;  //!< lost at from_frame, found again at to_frame (0: not yet)
  };
  const std::vector<Window>& windows() const { return windows_; }
  std::uint64_t lost_frames() const { return lost_frames_; }

 private:
  LossConfig config_;
  double reference_ = 0.0;
  int low_frames_ = 0;
  bool lost_ = false;
  std::uint64_t lost_frames_ = 0;
  std::vector<Window> windows_;
};

}  // namespace mmt::controlled
