#pragma once
// The controlled node's stage 3 (internal to mmt::controlled): acquisition and preprocessing at the source rate on
// their own thread, into a latest-value slot the tracking thread takes from (a frame the tracker is too slow for is
// replaced, and counted as dropped). With --record every acquired frame is written; with --log DIR one CSV row each.
#include <atomic>
#include <cstdint>
#include <string>

#include "common/csv_log.hpp"
#include "common/histogram.hpp"
#include "common/latest.hpp"
#include "common/signals.hpp"
#include "domains/controlled/node/controlled_node.hpp"
#include "domains/controlled/node/preprocess_window.hpp"
#include "domains/controlled/node/tracked_scene.hpp"
#include "domains/controlled/sensing/sources/pcd_sequence.hpp"

namespace mmt::controlled::node {

//! Stage 3: acquisition and preprocessing at the source rate on their own thread; the tracker takes the latest.
class Acquisition {
 public:
  Acquisition(const ControlledConfig& c, FrameSource& source, Preprocessor& pre, Recorder* recorder,
              const Slave* slave)
      : window(c.window_margin_m, source.intrinsics().fps), c_(c), source_(source), pre_(pre), recorder_(recorder),
        slave_(slave),
        log_(c.common.log_dir, "acquisition", "frame,capture_ns,preprocess_ms,roi_ms,floor_ms,voxel_ms,object_points,"
                                              "replaced_unread") {}

  //! Runs on its own thread until the source ends, a limit, a signal or abort(); never throws (the error is
  //! kept for error()).
  void run(Frame first, Nanos end);
  void abort() { abort_ = true; }
  //! After the thread joined: why it stopped on an error (empty when it did not).
  const std::string& error() const { return error_; }
  bool config_error() const { return config_error_; }

  //! Where the tracking thread says the objects can be: each frame is preprocessed only there (see the class).
  PreprocessWindow window;
  LatestSlot<Prepared> slot;
  std::atomic<std::uint64_t> acquired{0}, dropped{0};
  std::atomic<std::uint64_t> taken{0};      // --fast: the acquisition waits for the tracker
  Histogram preprocess_ns, roi_ns, floor_ns, voxel_ns;  // this thread only; read after join
  Histogram window_permille;  // of the frames preprocessed in a window: its area, ‰ of the image; read after join

 private:
  bool stopping() const { return stop_requested() || abort_.load(); }
  void process(Frame& frame);

  const ControlledConfig& c_;
  FrameSource& source_;
  Preprocessor& pre_;
  Recorder* recorder_;
  const Slave* slave_;
  CsvLog log_;
  std::atomic<bool> abort_{false};
  std::string error_;
  bool config_error_ = false;
};

}  // namespace mmt::controlled::node
