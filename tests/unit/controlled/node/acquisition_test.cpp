// Acquisition (stage 3): every frame of the source is preprocessed on the acquisition thread into the latest-value
// slot; a frame the tracker did not take is replaced and counted as dropped; with --fast it waits for the tracker
// instead and drops nothing; the frame limit ends it and closes the slot, so the tracker's loop ends too.
#include "domains/controlled/node/acquisition.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace mmt::controlled::node {
namespace {

struct Rig {
  ControlledConfig c;
  std::unique_ptr<FrameSource> source;
  std::unique_ptr<Preprocessor> pre;
  Frame first;
  explicit Rig(int frames, bool fast) {
    c.frames = static_cast<std::uint64_t>(frames);
    c.fast = fast;
    source = make_source(c);
    pre = std::make_unique<Preprocessor>(PreprocessConfig{c.tracker.leaf_m, c.roi, c.floor});
    std::optional<Frame> f = source->next();
    EXPECT_TRUE(f.has_value());
    EXPECT_TRUE(pre->learn(*f->cloud));  // the floor of the first frame, as the start-up does
    first = std::move(*f);
  }
};

TEST(Acquisition, AFrameTheTrackerDidNotTakeIsReplacedAndCounted) {
  Rig r(6, false);
  Acquisition acq(r.c, *r.source, *r.pre, nullptr, nullptr);
  acq.run(std::move(r.first), 0);  // nobody takes: every frame but the last is replaced
  EXPECT_TRUE(acq.error().empty()) << acq.error();
  EXPECT_EQ(acq.acquired.load(), 6u);
  EXPECT_EQ(acq.dropped.load(), 5u);
  EXPECT_EQ(acq.preprocess_ns.count(), 6u);
  const auto last = acq.slot.take(std::chrono::milliseconds(0));
  ASSERT_TRUE(last.has_value());
  EXPECT_EQ(last->seq, 5u);
  EXPECT_GT(last->object->size(), 100u) << "the box's points, the floor cut away";
  EXPECT_LT(last->object->size(), last->frame->size() / 10);
  EXPECT_TRUE(last->truth_in_sensor.has_value());  // the synthetic source knows it (evaluation only)
  EXPECT_TRUE(acq.slot.closed());
}

TEST(Acquisition, FastWaitsForTheTrackerAndDropsNothing) {
  Rig r(8, true);
  Acquisition acq(r.c, *r.source, *r.pre, nullptr, nullptr);
  std::thread producer([&] { acq.run(std::move(r.first), 0); });
  std::uint64_t expected = 0, got = 0;
  while (true) {
    auto item = acq.slot.take(std::chrono::milliseconds(100));
    if (!item) {
      if (acq.slot.closed()) break;
      continue;
    }
    EXPECT_EQ(item->seq, expected++);  // in order, none skipped
    ++got;
    acq.taken.fetch_add(1);
  }
  producer.join();
  EXPECT_EQ(got, 8u);
  EXPECT_EQ(acq.dropped.load(), 0u);
}

TEST(Acquisition, AbortEndsTheRunAndClosesTheSlot) {
  Rig r(0, false);  // no frame limit
  Acquisition acq(r.c, *r.source, *r.pre, nullptr, nullptr);
  std::thread producer([&] { acq.run(std::move(r.first), 0); });
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  acq.abort();
  producer.join();
  EXPECT_GE(acq.acquired.load(), 2u);
  EXPECT_TRUE(acq.slot.take(std::chrono::milliseconds(0)).has_value());  // the newest frame is still there ...
  EXPECT_TRUE(acq.slot.closed());  // ... and then the slot says it is closed: the tracker's loop ends
}

}  // namespace
}  // namespace mmt::controlled::node
