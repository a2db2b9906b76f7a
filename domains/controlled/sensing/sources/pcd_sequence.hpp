#pragma once
// On-disk layout of a recorded sequence (../shared/DESIGN.md, "pcd:DIR"): the frames as depth_%06d.png (16-bit
// depth, depth_scale units per metre, default 5000: the TUM/ICG layout; what Recorder writes, 0.6 MB a frame) or
// frame_%06d.pcd (organized or not; ascii, binary or binary_compressed), an optional frames.csv
// "frame,capture_ns" (the capture stamps; a replay keeps their spacing), an optional ground_truth.motion — one row-major 3×4 [R|t] per line, the
// box pose in the camera frame (box frame at the box centre, x along the longest edge, z along the shortest), the
// layout of the Choi & Christensen benchmark's motion files — and an optional intrinsics.json
// {"width","height","fx","fy","cx","cy","fps","depth_scale"} (Kinect v1 defaults when absent).
// PcdSource replays such a directory; Recorder writes one from any source, so a user captures once and replays
// every experiment.
#include <condition_variable>
#include <deque>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>
#include <vector>

#include "domains/controlled/sensing/source.hpp"
#include "domains/controlled/sensing/sources/pcd_header.hpp"

namespace mmt::controlled {

//! "frame_000042.pcd"
std::string pcd_frame_name(std::uint64_t index);
//! "depth_000042.png"
std::string png_frame_name(std::uint64_t index);
//! frames.csv: one capture stamp per frame; ConfigError naming the file and line when a line is malformed or the
//! stamps go back in time.
std::vector<Nanos> read_stamps_file(const std::filesystem::path& path);
//! Poses of a ground_truth.motion file; ConfigError naming the file and line when a line is not 12 numbers or
//! its rotation is not orthonormal.
std::vector<Pose> read_motion_file(const std::filesystem::path& path);
//! One line of a motion file: R row by row, each followed by its t component.
std::string motion_line(const Pose& pose);
//! intrinsics.json; ConfigError naming the file and field when a value is missing or not positive.
Intrinsics read_intrinsics_json(const std::filesystem::path& path);
void write_intrinsics_json(const std::filesystem::path& path, const Intrinsics& in);

struct PcdSourceConfig {
  std::filesystem::path dir;
  std::string option = "--source pcd:";  //!< how the user named it, for errors (mmt-track-eval: "--sequence ")
};

//! Replays DIR frame by frame (loaded lazily); ends after the last frame. Caller-paced at intrinsics().fps. With
//! frames.csv each frame's capture stamp is the first frame's delivery time plus its recorded offset, so a
//! tracker's motion model sees the recording's time, however fast it is replayed.
class PcdSource final : public FrameSource {
 public:
  //! ConfigError when DIR has no frames, a frame number is missing, a frame is corrupt or truncated
  //! (check_pcd_file), or ground_truth.motion has another count.
  explicit PcdSource(const PcdSourceConfig& config);
  std::optional<Frame> next() override;
  const Intrinsics& intrinsics() const override { return intrinsics_; }
  bool self_paced() const override { return false; }
  std::string description() const override { return "pcd:" + config_.dir.string(); }
  std::size_t frame_count() const { return files_.size(); }

 private:
  PcdSourceConfig config_;
  Intrinsics intrinsics_;
  std::vector<std::filesystem::path> files_;
  std::vector<PcdHeader> headers_;  // of files_, checked once when opened (PCD frames)
  bool png_ = false;                 // depth_NNNNNN.png frames
  double depth_scale_ = 5000.0;      // their units per metre
  std::vector<Pose> truth_;  // empty, or one per frame
  std::vector<Nanos> stamps_;  // empty, or one per frame
  Nanos first_delivered_ns_ = 0;
  std::size_t index_ = 0;
};

//! Writes frames as a pcd:DIR sequence (16-bit depth PNG for organised frames, binary PCD otherwise; the capture
//! stamps; the truth when the source knows it) on its own thread, so disk writes never slow the acquisition: write() queues the frame (blocking only when
//! kMaxQueued frames are waiting) and the destructor drains the queue. The truth file is all-or-nothing: a
//! frame without truth after frames with it is a RuntimeError, so a replay never misaligns.
class Recorder {
 public:
  static constexpr std::size_t kMaxQueued = 64;
  //! Creates DIR (ConfigError when it exists and holds frames, or cannot be created) and its intrinsics.json.
  Recorder(const std::filesystem::path& dir, const Intrinsics& intrinsics);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;
  //! Queues `frame`; throws the writer's RuntimeError if an earlier frame could not be written.
  void write(const Frame& frame);
  //! Waits until every queued frame is on disk; throws the writer's error, if any.
  void flush();
  std::uint64_t frames_written() const;

 private:
  void run();
  void write_now(const Frame& frame);

  std::filesystem::path dir_;
  std::ofstream motion_, stamps_;
  bool with_truth_ = false;
  bool png_ = true;  // the format, fixed by the first frame
  bool created_dir_ = false;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Frame> queue_;
  std::uint64_t written_ = 0;
  bool busy_ = false, stop_ = false;
  std::exception_ptr error_;
  std::thread writer_;
};

}  // namespace mmt::controlled
