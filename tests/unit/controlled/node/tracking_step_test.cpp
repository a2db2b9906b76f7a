// TrackingStep (stage 4): each frame steps every track and publishes its pose in the environment frame on
// mmt/poses (the frame's sequence and capture stamp, the tracker's quality), the truth apart on mmt/ground_truth,
// and measures the error against the truth; it tells the acquisition (stage 3) where to preprocess the next
// frames: the tracked object's image window, the whole frame while it is lost. A real DDS participant on a test
// domain, the synthetic Kinect.
#include "domains/controlled/node/tracking_step.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "domains/controlled/node/acquisition.hpp"
#include "domains/controlled/node/startup.hpp"
#include "tests/support/unit_domains.hpp"
#include "tests/support/wait_for.hpp"

namespace mmt::controlled::node {
namespace {

const std::string kQos = std::string(MMT_SOURCE_DIR) + "/qos/mmt.xml";

using test::wait_for;

TEST(TrackingStep, EveryFramePublishesThePoseInTheEnvironmentFrameAndTheTruthApart) {
  ControlledConfig c;
  c.synthetic.scenario = parse_scenario("translate");
  std::unique_ptr<FrameSource> source = make_source(c);
  Preprocessor pre(PreprocessConfig{c.tracker.leaf_m, c.roi, c.floor});
  TrackedScene st = initial_poses(c, *source, pre);
  ASSERT_EQ(st.tracks.size(), 1u);
  dds::Participant participant(kQos, test::unit_domain::kTrackingStepPoses);
  Writers out(participant);
  auto poses = participant.make_reader<mmt::msg::ObjectPose>(dds::topic::kPoses, dds::profile::kPosesReader);
  auto truth = participant.make_reader<mmt::msg::ObjectPose>(dds::topic::kGroundTruth, dds::profile::kPosesReader);
  ASSERT_TRUE(wait_for([&] { return poses->matched() > 0 && truth->matched() > 0; }, std::chrono::seconds(5)));

  TrackingStep step(st, source->intrinsics(), out, c.tool_radius_m, nullptr, "");
  constexpr int kFrames = 20;
  double worst_mm = 0.0;
  int got = 0, got_truth = 0;
  for (int i = 0; i < kFrames; ++i) {
    std::optional<Frame> frame = source->next();
    ASSERT_TRUE(frame.has_value());
    Prepared item;
    item.seq = frame->seq;
    item.capture_ns = frame->capture_ns > 0 ? frame->capture_ns : wall_now_ns();
    item.truth_in_sensor = frame->truth_in_sensor;
    item.frame = frame->cloud;
    item.object = std::make_shared<Cloud>();
    StageTimes times;
    pre.process(*frame->cloud, *item.object, times);
    std::optional<double> error_mm;
    const TrackResult r = step.run(item, error_mm);
    EXPECT_GT(r.quality, 0.5) << "frame " << i;
    ASSERT_TRUE(error_mm.has_value());
    worst_mm = std::max(worst_mm, *error_mm);
    // The readers keep each object's newest sample: this frame's pose and truth, tagged with its sequence.
    mmt::msg::ObjectPose p;
    bool pose_seen = false, truth_seen = false;
    ASSERT_TRUE(wait_for([&] {
      while (poses->take(p)) {
        EXPECT_EQ(p.object_id(), st.set->tracks()[0].id);
        EXPECT_EQ(p.frame_seq(), item.seq);
        EXPECT_EQ(p.capture_stamp_ns(), item.capture_ns);
        // The environment frame: the box rests on the floor (z = 0), its centre half its height above it.
        EXPECT_NEAR(p.pose().position().z(), 0.03, 0.003);
        pose_seen = true;
      }
      while (truth->take(p)) truth_seen = p.frame_seq() == item.seq;
      return pose_seen && truth_seen;
    }, std::chrono::seconds(5))) << "frame " << i;
    got += pose_seen ? 1 : 0;
    got_truth += truth_seen ? 1 : 0;
  }
  EXPECT_LT(worst_mm, 3.0);
  EXPECT_EQ(got, kFrames);
  EXPECT_EQ(got_truth, kFrames);
}

// Where a point of the sensor frame falls in the image, px (pixel u covers [u - 1/2, u + 1/2)).
bool in_window(const pcl::PointXYZ& p, const Intrinsics& in, const PixelWindow& w) {
  const double u = in.fx * p.x / p.z + in.cx, v = in.fy * p.y / p.z + in.cy;
  constexpr double kTolPx = 0.5;
  return u >= w.u0 - kTolPx && u < w.u1 + kTolPx && v >= w.v0 - kTolPx && v < w.v1 + kTolPx;
}

std::size_t points_outside(const Cloud& cloud, const Intrinsics& in, const PixelWindow& w) {
  std::size_t n = 0;
  for (const pcl::PointXYZ& p : cloud.points) n += in_window(p, in, w) ? 0 : 1;
  return n;
}

// The node's two stages as run_controlled runs them (--fast: the acquisition waits for the tracker, so every frame
// is tracked, and preprocesses the next frame while the tracker is on this one); per frame what it was
// preprocessed in, whether the object was lost after its step, the frame's points outside its own window and
// outside the last window used, and the error against the truth (-1: none recorded).
struct WindowRun {
  Intrinsics in;
  std::vector<PixelWindow> windows;
  std::vector<bool> lost;
  std::vector<std::size_t> outside_own_window, outside_last_window;
  std::vector<double> error_mm;
};

WindowRun run_node(ControlledConfig c, int frames, int domain) {
  c.fast = true;
  c.frames = static_cast<std::uint64_t>(frames);
  std::unique_ptr<FrameSource> source = make_source(c);
  Preprocessor pre(PreprocessConfig{c.tracker.leaf_m, c.roi, c.floor});
  TrackedScene st = initial_poses(c, *source, pre);
  dds::Participant participant(kQos, domain);
  Writers out(participant);
  Acquisition acq(c, *source, pre, nullptr, nullptr);
  WindowRun r;
  r.in = source->intrinsics();
  const Intrinsics& in = r.in;
  TrackingStep step(st, in, out, c.tool_radius_m, nullptr, "", &acq.window);
  std::thread producer([&] { acq.run(std::move(*st.first), 0); });
  PixelWindow last;
  while (true) {
    auto item = acq.slot.take(std::chrono::milliseconds(100));
    if (!item) {
      if (acq.slot.closed()) break;
      continue;
    }
    acq.taken.fetch_add(1);
    EXPECT_EQ(item->seq, r.windows.size());
    r.windows.push_back(item->window);
    r.outside_own_window.push_back(item->window.empty() ? 0 : points_outside(*item->object, in, item->window));
    r.outside_last_window.push_back(last.empty() ? 0 : points_outside(*item->object, in, last));
    if (!item->window.empty()) last = item->window;
    std::optional<double> error_mm;
    step.run(*item, error_mm);
    r.lost.push_back(st.set->tracks()[0].loss.lost());
    r.error_mm.push_back(error_mm.value_or(-1.0));
  }
  producer.join();
  EXPECT_TRUE(acq.error().empty()) << acq.error();
  return r;
}

TEST(TrackingStep, TheNextFramesArePreprocessedInTheTrackedWindowAndWholeWhileLost) {
  ControlledConfig c;
  c.synthetic.scenario = parse_scenario("hidden");  // a panel hides the box from 2 to 3 s (frames 60 to 90)
  const WindowRun r = run_node(c, 130, test::unit_domain::kTrackingStepWindow);
  const Intrinsics& in = r.in;
  ASSERT_EQ(r.windows.size(), 130u);
  EXPECT_TRUE(r.windows[0].empty()) << "the first frame: nothing tracked yet, the whole frame";
  int windowed = 0, whole_while_lost = 0, lost_seen_beyond = 0, windowed_after_refound = 0;
  bool was_lost = false;
  for (std::size_t n = 2; n < r.windows.size(); ++n) {
    const PixelWindow& w = r.windows[n];
    // Frame n's window comes from the step of frame n - 1 or n - 2 (whichever the tracker had finished).
    if (!r.lost[n - 1] && !r.lost[n - 2]) {
      ASSERT_FALSE(w.empty()) << "frame " << n << ": tracked, so only the window is preprocessed";
      EXPECT_LT(w.area(), in.width * in.height / 5) << "frame " << n;
      // Every point handed to the tracker lies in the window: nothing outside it was read.
      EXPECT_EQ(r.outside_own_window[n], 0u) << "frame " << n;
      ++windowed;
      if (was_lost) ++windowed_after_refound;
    }
    if (r.lost[n - 1] && r.lost[n - 2]) {
      EXPECT_TRUE(w.empty()) << "frame " << n << ": lost, so the whole frame (re-detection looks everywhere)";
      ++whole_while_lost;
      if (r.outside_last_window[n] > 0) ++lost_seen_beyond;  // the panel's points beyond the box's window
      was_lost = true;
    }
  }
  EXPECT_GT(windowed, 50);
  EXPECT_GT(whole_while_lost, 10) << "the panel hides the box long enough to be said lost";
  EXPECT_GT(lost_seen_beyond, 0) << "the whole frame read while lost: points beyond the box's last window";
  EXPECT_GT(windowed_after_refound, 5) << "found again, and the window again";
  for (std::size_t n = 0; n < 30; ++n)  // the first second, before the box nears the panel's place
    EXPECT_LT(r.error_mm[n], 3.0) << "frame " << n << ": tracked in the window";
}

TEST(TrackingStep, AZeroWindowMarginPreprocessesEveryFrameWhole) {
  ControlledConfig c;
  c.synthetic.scenario = parse_scenario("translate");
  c.window_margin_m = 0.0;  // --window-mm 0
  const WindowRun r = run_node(c, 12, test::unit_domain::kTrackingStepWhole);
  ASSERT_EQ(r.windows.size(), 12u);
  for (std::size_t n = 0; n < r.windows.size(); ++n) {
    EXPECT_TRUE(r.windows[n].empty()) << "frame " << n;
    EXPECT_FALSE(r.lost[n]) << "frame " << n;
  }
}

}  // namespace
}  // namespace mmt::controlled::node
