// TrackingStep (stage 4): each frame steps every track and publishes its pose in the environment frame on
// mmt/poses (the frame's sequence and capture stamp, the tracker's quality), the truth apart on mmt/ground_truth,
// and measures the error against the truth; a real DDS participant on a test domain, the synthetic Kinect.
#include "domains/controlled/node/tracking_step.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "domains/controlled/node/startup.hpp"
#include "tests/support/wait_for.hpp"

namespace mmt::controlled::node {
namespace {

constexpr int kDomain = 97;  // away from the executables' default domain and the other tests'
const std::string kQos = std::string(MMT_SOURCE_DIR) + "/qos/mmt.xml";

using test::wait_for;

TEST(TrackingStep, EveryFramePublishesThePoseInTheEnvironmentFrameAndTheTruthApart) {
  ControlledConfig c;
  c.synthetic.scenario = parse_scenario("translate");
  std::unique_ptr<FrameSource> source = make_source(c);
  Preprocessor pre(PreprocessConfig{c.tracker.leaf_m, c.roi, c.floor});
  TrackedScene st = initial_poses(c, *source, pre);
  ASSERT_EQ(st.tracks.size(), 1u);
  dds::Participant participant(kQos, kDomain);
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

}  // namespace
}  // namespace mmt::controlled::node
