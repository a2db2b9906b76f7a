#include "domains/controlled/tracking/loss_monitor.hpp"

#include <gtest/gtest.h>

namespace mmt::controlled {
namespace {

// A well-tracked box shows ~400 inliers; a full occlusion leaves a few stray points that may even fit well
// (quality as a fraction alone would stay high): support says "lost" after lost_after_frames frames.
TEST(LossMonitor, QualityFallsWithSupportAndTheObjectIsLostAfterTheBound) {
  LossMonitor m;
  std::uint64_t f = 0;
  for (; f < 30; ++f) EXPECT_GT(m.update(0.9, 450, f), 0.8);
  EXPECT_LT(m.update(0.9, 200, f++), 0.5);  // half hidden: quality halves, still tracked
  EXPECT_FALSE(m.lost());
  for (int i = 0; i < 4; ++i) {
    EXPECT_LT(m.update(1.0, 8, f++), 0.05);  // 8 points that fit perfectly: no support
    EXPECT_FALSE(m.lost()) << "lost only after the bound";
  }
  EXPECT_EQ(m.update(1.0, 8, f++), 0.0);
  EXPECT_TRUE(m.lost());
  EXPECT_EQ(m.update(0.9, 450, f++), 0.0);  // lost until found: no coasting back on its own
  m.found(f);
  EXPECT_FALSE(m.lost());
  EXPECT_GT(m.update(0.9, 450, f++), 0.8);
  ASSERT_EQ(m.windows().size(), 1u);
  EXPECT_EQ(m.windows()[0].from_frame, 35u);
  EXPECT_EQ(m.windows()[0].to_frame, 37u);
}

TEST(LossMonitor, ABriefDropoutIsNotALoss) {
  LossMonitor m;
  std::uint64_t f = 0;
  for (; f < 30; ++f) m.update(0.9, 450, f);
  for (int i = 0; i < 3; ++i) m.update(0.2, 50, f++);
  for (int i = 0; i < 3; ++i) EXPECT_GT(m.update(0.9, 450, f++), 0.8);
  EXPECT_TRUE(m.windows().empty());
}

}  // namespace
}  // namespace mmt::controlled
