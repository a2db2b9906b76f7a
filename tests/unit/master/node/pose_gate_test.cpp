#include "domains/master/node/pose_gate.hpp"

#include <gtest/gtest.h>

namespace mmt::master {
namespace {

using V = PoseGate::Verdict;
constexpr std::int64_t kNow = 1'800'000'000'000'000'000;  // ns, 2027
constexpr std::int64_t kMs = 1'000'000;

TEST(PoseGate, AcceptsAnIncreasingStream) {
  PoseGate g;
  EXPECT_EQ(g.check(1, 1, kNow - 90 * kMs, kNow), V::kAccept);
  EXPECT_EQ(g.check(1, 2, kNow - 60 * kMs, kNow), V::kAccept);
  EXPECT_EQ(g.check(1, 5, kNow - 30 * kMs, kNow), V::kAccept);  // frames lost in between: fine
}

TEST(PoseGate, RejectsDuplicatesAndOvertakenPoses) {
  PoseGate g;
  ASSERT_EQ(g.check(1, 10, kNow - 30 * kMs, kNow), V::kAccept);
  EXPECT_EQ(g.check(1, 10, kNow - 30 * kMs, kNow), V::kDuplicate);
  EXPECT_EQ(g.check(1, 10, kNow - 40 * kMs, kNow), V::kDuplicate);  // its number, no newer stamp
  EXPECT_EQ(g.check(1, 9, kNow - 60 * kMs, kNow), V::kOutOfOrder);   // older frame arrives late
  EXPECT_EQ(g.check(1, 11, kNow - 40 * kMs, kNow), V::kOutOfOrder);  // newer seq, older stamp: inconsistent
  EXPECT_EQ(g.check(1, 11, kNow - 10 * kMs, kNow), V::kAccept);      // a rejected pose leaves the state alone
}

TEST(PoseGate, ObjectsAreIndependent) {
  PoseGate g;
  ASSERT_EQ(g.check(1, 10, kNow - 30 * kMs, kNow), V::kAccept);
  EXPECT_EQ(g.check(2, 1, kNow - 60 * kMs, kNow), V::kAccept);
}

TEST(PoseGate, RejectsAbsurdStamps) {
  PoseGate g;
  EXPECT_EQ(g.check(1, 1, 0, kNow), V::kBadStamp);
  EXPECT_EQ(g.check(1, 1, -5, kNow), V::kBadStamp);
  EXPECT_EQ(g.check(1, 1, kNow + PoseGate::kMaxFutureNs + 1, kNow), V::kBadStamp);
  EXPECT_EQ(g.check(1, 1, kNow - PoseGate::kMaxAgeNs - 1, kNow), V::kBadStamp);
  EXPECT_EQ(g.check(1, 1, INT64_MAX, kNow), V::kBadStamp);
  EXPECT_EQ(g.check(1, 1, kNow + PoseGate::kMaxFutureNs / 2, kNow), V::kAccept);  // small clock skew is fine
}

TEST(PoseGate, ARestartedPublisherIsAcceptedAndCounted) {
  PoseGate g;
  ASSERT_EQ(g.check(1, 500, kNow - 2000 * kMs, kNow), V::kAccept);
  EXPECT_EQ(g.check(1, 1, kNow - 30 * kMs, kNow), V::kRestart);  // counter starts again, newer stamp
  EXPECT_EQ(g.check(1, 2, kNow - 10 * kMs, kNow), V::kAccept);
}

// Killed after its first frames and started again, a publisher repeats their numbers with newer stamps: a
// restart, not duplicates (the master had refused the new node's first poses).
TEST(PoseGate, APublisherRestartedAtTheSameFrameNumberIsARestartNotADuplicate) {
  PoseGate g;
  ASSERT_EQ(g.check(1, 2, kNow - 900 * kMs, kNow), V::kAccept);
  EXPECT_EQ(g.check(1, 2, kNow - 30 * kMs, kNow), V::kRestart);
  EXPECT_EQ(g.check(1, 2, kNow - 30 * kMs, kNow), V::kDuplicate);  // that one delivered twice
  EXPECT_EQ(g.check(1, 3, kNow - 10 * kMs, kNow), V::kAccept);
}

}  // namespace
}  // namespace mmt::master
