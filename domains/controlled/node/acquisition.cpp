// The controlled node's acquisition thread: paced by the source rate (or self-paced, or, with --fast, by the
// tracker), stops at the frame or duration limit, a signal or abort(), and keeps the reason of an error.
#include "domains/controlled/node/acquisition.hpp"

#include <chrono>
#include <exception>
#include <thread>

#include "common/error.hpp"
#include "common/rate_loop.hpp"
#include "common/thread.hpp"

namespace mmt::controlled::node {

void Acquisition::run(Frame first, Nanos end) {
  set_thread_name("mmt-acquire");
  try {
    MonotonicClock clock;
    RateLoop loop(clock, from_seconds(1.0 / source_.intrinsics().fps));
    loop.start();
    process(first);
    for (std::uint64_t i = 1; !stopping(); ++i) {
      if (c_.fast) {
        while (taken.load() < acquired.load() && !stopping()) std::this_thread::sleep_for(std::chrono::microseconds(200));
      } else if (!source_.self_paced()) {
        loop.wait();
      }
      if (c_.frames > 0 && i >= c_.frames) break;
      if (end > 0 && mono_now_ns() >= end) break;
      std::optional<Frame> frame = source_.next();
      if (!frame) break;  // a recording ended
      process(*frame);
    }
  } catch (const ConfigError& e) {  // e.g. a recording's frame is malformed: the user can fix that
    error_ = std::string("acquisition: ") + e.what();
    config_error_ = true;
  } catch (const std::exception& e) {
    error_ = std::string("acquisition: ") + e.what();
  } catch (...) {
    error_ = "acquisition: unknown exception";
  }
  slot.close();
}

void Acquisition::process(Frame& frame) {
  if (frame.capture_ns == 0) frame.capture_ns = wall_now_ns();
  if (recorder_) recorder_->write(frame);
  const Nanos t0 = mono_now_ns();
  Prepared p;
  p.seq = frame.seq;
  p.capture_ns = frame.capture_ns;
  p.truth_in_sensor = frame.truth_in_sensor;
  p.more_truth_in_sensor = frame.more_truth_in_sensor;
  if (slave_) p.tool = slave_->reading();
  p.frame = frame.cloud;
  p.object = std::make_shared<Cloud>();
  // Empty (the whole frame) until tracked and while an object is lost; an unorganized frame is read whole anyway.
  p.window = frame.cloud->isOrganized() ? window.for_frame(frame.seq) : PixelWindow{};
  StageTimes stages;
  pre_.process(*frame.cloud, p.window, *p.object, stages);
  preprocess_ns.record(mono_now_ns() - t0);
  const std::int64_t image = static_cast<std::int64_t>(frame.cloud->width) * frame.cloud->height;
  if (!p.window.empty() && image > 0) window_permille.record(std::int64_t{1000} * p.window.area() / image);
  roi_ns.record(stages.roi_ns);
  floor_ns.record(stages.floor_ns);
  voxel_ns.record(stages.voxel_ns);
  acquired.fetch_add(1);
  const std::size_t points = p.object->size();
  const bool replaced = slot.put(std::move(p));  // the tracker had not taken the previous frame: it is dropped
  if (replaced) dropped.fetch_add(1);
  if (log_.enabled())  // --log DIR: one row per acquired frame
    log_.row("%llu,%lld,%.3f,%.3f,%.3f,%.3f,%zu,%d", static_cast<unsigned long long>(frame.seq),
             static_cast<long long>(frame.capture_ns), to_millis(mono_now_ns() - t0), to_millis(stages.roi_ns),
             to_millis(stages.floor_ns), to_millis(stages.voxel_ns), points, replaced ? 1 : 0);
}

}  // namespace mmt::controlled::node
