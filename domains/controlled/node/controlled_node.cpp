// The controlled node's run: the source, DDS and the slave set up, the start-up stages, the acquisition and slave
// threads started, the tracking loop on this thread (stages 4 and 5), then the report. The stages are in their own
// files: startup, acquisition, tracking_step, report, teleop; the IDL mapping in wire.
#include "domains/controlled/node/controlled_node.hpp"

#include <atomic>
#include <chrono>
#include <exception>
#include <thread>

#include "common/dds/participant.hpp"
#include "common/log.hpp"
#include "domains/controlled/node/acquisition.hpp"
#include "domains/controlled/node/report.hpp"
#include "domains/controlled/node/startup.hpp"
#include "domains/controlled/node/teleop.hpp"
#include "domains/controlled/node/tracking_step.hpp"
#include "domains/controlled/node/view.hpp"

namespace mmt::controlled {
namespace {

using namespace node;  // the node's stages

// The recording's last frames reach the disk; what went wrong, or nothing.
std::string flush_recording(Recorder& recorder) {
  try {
    recorder.flush();
    return "";
  } catch (const std::exception& e) {
    return std::string("recording: ") + e.what();
  }
}

}  // namespace

nlohmann::json run_controlled(const ControlledConfig& c) {
  // The source first: a missing device or recording is a configuration error, reported before DDS starts.
  std::unique_ptr<RemoteWorld> world = make_remote_world(c);
  std::unique_ptr<FrameSource> source = make_source(c, live_view(c, world.get(), c.slave));
  dds::Participant participant(c.common.qos_file, c.common.domain,
                               {.netem = c.common.netem,
                                .interface_address = c.common.interface_address,
                                .discovery_server = c.common.discovery_server});
  Writers out(participant);
  std::unique_ptr<Slave> slave = c.slave ? std::make_unique<Slave>(slave_config(c), *world, participant) : nullptr;
  std::vector<Pose> world_start;
  for (int i = 0; world && i < world->object_count(); ++i) world_start.push_back(world->object_pose(i));
  const Intrinsics in = source->intrinsics();
  Preprocessor pre(PreprocessConfig{c.tracker.leaf_m, c.roi, c.floor});
  std::unique_ptr<Recorder> recorder;
  if (!c.record_dir.empty()) recorder = std::make_unique<Recorder>(c.record_dir, in);
  std::unique_ptr<ControlledView> view;
  if (c.view.enabled()) view = std::make_unique<ControlledView>(c.view, in, c.box_size_m, c.tracker.leaf_m);

  TrackedScene st = initial_poses(c, *source, pre);
  announce(*source, pre, st, out);
  log_start(pre, st);

  const Nanos start = mono_now_ns();
  const Nanos end = c.common.duration_s > 0 ? start + from_seconds(c.common.duration_s) : 0;
  Acquisition acq(c, *source, pre, recorder.get(), slave.get());
  std::atomic<bool> stop_slave{false};
  std::thread slave_thread;
  if (slave) slave_thread = std::thread([&] { slave->run(stop_slave); });
  std::thread acquisition([&] { acq.run(std::move(*st.first), end); });
  // Scripts and tests start the other node on this line (an event, not a guessed sleep).
  log::info("running on domain %d%s", c.common.domain, slave ? ": the slave executes the operator's commands" : "");

  // Tracking on this thread. An exception here must not leave the acquisition thread running (std::thread
  // would terminate the process): it is caught, the acquisition stopped, and the run ends with the reason.
  TrackingStep step(st, in, out, c.tool_radius_m, slave.get(), c.common.log_dir, &acq.window);
  if (slave && c.slave_config.estimation) arm_deadbands(st, *world, c.deadband);
  Histogram track_ns, particles;
  std::uint64_t tracked = 0, status_seq = 0;
  double quality = 1.0;
  std::string fault;
  try {
    Nanos next_status = mono_now_ns();
    while (true) {
      auto item = acq.slot.take(std::chrono::milliseconds(100));
      if (!item) {
        if (acq.slot.closed()) break;
        continue;
      }
      acq.taken.fetch_add(1);
      const Nanos t0 = mono_now_ns();
      std::optional<double> error_mm;
      const TrackResult r = step.run(*item, error_mm);
      if (slave) publish_model_updates(st, *slave, out);
      const Nanos track_time = mono_now_ns() - t0;
      track_ns.record(track_time);
      ++tracked;
      particles.record(r.particles);
      quality = r.quality;
      if (view)
        view->offer({item->frame, item->object, r.pose_in_sensor, item->truth_in_sensor, item->capture_ns,
                     static_cast<double>(tracked) / to_seconds(mono_now_ns() - start), to_millis(track_time),
                     r.particles, error_mm});
      if (mono_now_ns() >= next_status) {
        next_status += from_seconds(c.status_period_s);
        publish_status(out, status_seq++, start, tracked, track_ns, acq, st, quality, "");
      }
    }
  } catch (const std::exception& e) {
    fault = std::string("tracking: ") + e.what();
  }
  acq.abort();
  acquisition.join();
  stop_slave = true;
  if (slave_thread.joinable()) slave_thread.join();
  const bool config_fault = fault.empty() && acq.config_error();
  if (fault.empty()) fault = acq.error();
  if (fault.empty() && slave) fault = slave->error();
  if (recorder && fault.empty()) fault = flush_recording(*recorder);
  if (!fault.empty()) publish_status(out, status_seq++, start, tracked, track_ns, acq, st, quality, fault);

  const double elapsed = to_seconds(mono_now_ns() - start);
  // After the run's clock stops: the final render and the PNG are not tracking time.
  const std::optional<view::ViewStats> view_stats = view ? std::optional(view->stop()) : std::nullopt;
  nlohmann::json j = summary_json(c, *source, pre, st, acq, track_ns, particles, tracked, elapsed, out, participant,
                                  recorder.get());
  if (view_stats) j["view"] = view::view_json(*view_stats);
  if (slave) j["slave"] = slave->summary();
  if (slave && c.slave_config.estimation) j["estimation"] = estimation_json(st, *slave);
  if (world) j["world"] = world_json(*world, world_start);
  if (!fault.empty()) {
    j["error"] = fault;
    j["error_kind"] = config_fault ? "config" : "runtime";  // main exits 2 or 1
  }
  return j;
}

}  // namespace mmt::controlled
