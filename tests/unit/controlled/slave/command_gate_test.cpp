#include "domains/controlled/slave/command_gate.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "tests/support/wire_samples.hpp"

namespace mmt::controlled {
namespace {

constexpr Nanos kT0 = 1'800'000'000'000'000'000;
constexpr Nanos kMs = 1'000'000;
using V = CommandGate::Verdict;
const WriterId kPrimary{1, 15, 1};   // GUID-like: vendor 01.0f, then any host/process bytes
const WriterId kStandby{1, 15, 2};
const WriterId kForeign{1, 15, 9};

TEST(CommandGate, HoldsUntilTheFirstCommandAndAfterTheTimeout) {
  CommandGate g(Workspace{}, 0.1, 0.0, 0.0);  // no settling: the rules alone
  EXPECT_FALSE(g.current(kT0).has_value());  // none yet: hold
  ASSERT_EQ(g.offer(test::valid_operator(1, kT0), kPrimary, kT0), V::kAccepted);
  ASSERT_TRUE(g.current(kT0 + 50 * kMs).has_value());
  EXPECT_EQ(g.current(kT0 + 50 * kMs)->seq, 1u);
  EXPECT_FALSE(g.current(kT0 + 101 * kMs).has_value());  // stale: hold
  ASSERT_EQ(g.offer(test::valid_operator(2, kT0), kPrimary, kT0 + 120 * kMs), V::kAccepted);
  EXPECT_TRUE(g.current(kT0 + 150 * kMs).has_value());  // arrival age counts, not the master's stamp
}

TEST(CommandGate, RefusesInvalidReplayedAndOutOfWorkspaceCommands) {
  CommandGate g(Workspace{}, 0.1, 0.0, 0.0);  // no settling: the rules alone
  ASSERT_EQ(g.offer(test::valid_operator(10, kT0), kPrimary, kT0), V::kAccepted);
  EXPECT_EQ(g.offer(test::valid_operator(10, kT0), kPrimary, kT0), V::kOutOfOrder);
  EXPECT_EQ(g.offer(test::valid_operator(9, kT0), kPrimary, kT0), V::kOutOfOrder);
  auto nan = test::valid_operator(11, kT0);
  nan.device_position(test::vec(std::numeric_limits<double>::quiet_NaN(), 0, 0));
  EXPECT_EQ(g.offer(nan, kPrimary, kT0), V::kInvalid);
  auto far = test::valid_operator(12, kT0);
  far.device_position(test::vec(0.0, 0.0, -0.2));  // below the floor
  EXPECT_EQ(g.offer(far, kPrimary, kT0), V::kOutOfWorkspace);
  EXPECT_EQ(g.rejected(), 4u);
  EXPECT_EQ(g.current(kT0)->seq, 10u);  // the refused ones changed nothing
  EXPECT_EQ(g.offer(test::valid_operator(13, kT0), kPrimary, kT0), V::kAccepted);
}

TEST(CommandGate, AnotherWritersHugeSeqNeitherMovesNorBlocksTheOwner) {
  CommandGate g(Workspace{}, 0.1, 0.0, 0.0);  // no settling: the rules alone
  ASSERT_EQ(g.offer(test::valid_operator(5, kT0), kPrimary, kT0), V::kAccepted);
  auto wild = test::valid_operator(std::numeric_limits<std::uint64_t>::max() - 1, kT0);
  wild.device_position(test::vec(0.4, 0.4, 0.4));  // in the workspace, far from the operator's hand
  EXPECT_EQ(g.offer(wild, kForeign, kT0 + kMs), V::kNotOwner);
  EXPECT_EQ(g.offer(test::valid_operator(6, kT0), kPrimary, kT0 + 2 * kMs), V::kAccepted);  // not out of order
  EXPECT_EQ(g.current(kT0 + 2 * kMs)->seq, 6u);
  EXPECT_EQ(g.current(kT0 + 2 * kMs)->writer, kPrimary);
  EXPECT_EQ(g.not_owner(), 1u);
  EXPECT_EQ(g.handovers(), 0u);
}

TEST(CommandGate, HandsOverOnlyOnceTheOwnerFellSilentAndOrdersEachWriterApart) {
  CommandGate g(Workspace{}, 0.1, 0.0, 0.0);  // no settling: the rules alone
  ASSERT_EQ(g.offer(test::valid_operator(1000, kT0), kPrimary, kT0), V::kAccepted);
  EXPECT_EQ(g.offer(test::valid_operator(3, kT0), kStandby, kT0 + 100 * kMs), V::kNotOwner);  // owner still live
  EXPECT_FALSE(g.current(kT0 + 101 * kMs).has_value());  // the owner fell silent: hold
  // The standby's seq is far below the primary's: its own sequence is all that counts.
  ASSERT_EQ(g.offer(test::valid_operator(4, kT0), kStandby, kT0 + 150 * kMs), V::kAccepted);
  EXPECT_EQ(g.owner(), kStandby);
  EXPECT_EQ(g.handovers(), 1u);
  EXPECT_EQ(g.last_handover().from, kPrimary);
  EXPECT_EQ(g.last_handover().to, kStandby);
  EXPECT_EQ(g.last_handover().first_to_ns - g.last_handover().last_from_ns, 150 * kMs);
  EXPECT_EQ(g.offer(test::valid_operator(4, kT0), kStandby, kT0 + 151 * kMs), V::kOutOfOrder);
  EXPECT_EQ(g.offer(test::valid_operator(1001, kT0), kPrimary, kT0 + 152 * kMs), V::kNotOwner);  // came back: waits
  EXPECT_EQ(g.current(kT0 + 152 * kMs)->writer, kStandby);
}

TEST(CommandGate, AnInvalidSampleOfAnotherWriterIsInvalidNotAHandover) {
  CommandGate g(Workspace{}, 0.1, 0.0, 0.0);  // no settling: the rules alone
  ASSERT_EQ(g.offer(test::valid_operator(1, kT0), kPrimary, kT0), V::kAccepted);
  auto nan = test::valid_operator(2, kT0);
  nan.device_position(test::vec(std::numeric_limits<double>::quiet_NaN(), 0, 0));
  EXPECT_EQ(g.offer(nan, kForeign, kT0 + 500 * kMs), V::kInvalid);
  auto far = test::valid_operator(3, kT0);
  far.device_position(test::vec(2.0, 0.0, 0.1));
  EXPECT_EQ(g.offer(far, kForeign, kT0 + 500 * kMs), V::kOutOfWorkspace);
  EXPECT_EQ(g.owner(), kPrimary);
  EXPECT_EQ(g.handovers(), 0u);
}

// At start DDS may hand over a weaker station's first samples before it matched the stronger one: a writer is
// followed only once its samples came alone for the settle time, so the stronger one's arrival is no hand-over.
TEST(CommandGate, SettlesOnOneWriterBeforeFollowingAny) {
  CommandGate g(Workspace{}, 0.1, 0.03, 0.03);
  EXPECT_EQ(g.offer(test::valid_operator(1, kT0), kStandby, kT0), V::kSettling);
  EXPECT_EQ(g.offer(test::valid_operator(2, kT0), kStandby, kT0 + 10 * kMs), V::kSettling);
  EXPECT_EQ(g.offer(test::valid_operator(7, kT0), kPrimary, kT0 + 12 * kMs), V::kSettling);  // DDS switched
  EXPECT_EQ(g.offer(test::valid_operator(8, kT0), kPrimary, kT0 + 40 * kMs), V::kSettling);
  EXPECT_FALSE(g.current(kT0 + 40 * kMs).has_value());  // holding meanwhile
  EXPECT_EQ(g.offer(test::valid_operator(9, kT0), kPrimary, kT0 + 42 * kMs), V::kAccepted);
  EXPECT_EQ(g.owner(), kPrimary);
  EXPECT_EQ(g.handovers(), 0u);
  EXPECT_EQ(g.settling(), 4u);
  // After a lapse the next writer settles too, then it is a hand-over.
  EXPECT_EQ(g.offer(test::valid_operator(3, kT0), kStandby, kT0 + 200 * kMs), V::kSettling);
  EXPECT_EQ(g.offer(test::valid_operator(4, kT0), kStandby, kT0 + 240 * kMs), V::kAccepted);
  EXPECT_EQ(g.handovers(), 1u);
}

// At start the stations' writers are matched one by one as discovery runs, here the primary 150 ms after the
// standby: the first settle is long enough that the slave follows the primary from the start, no hand-over.
TEST(CommandGate, AtStartAStrongerWriterMatchedLaterIsFollowedWithoutAHandover) {
  CommandGate g(Workspace{}, 0.1);  // the defaults: 30 ms after a lapse, 0.3 s at start
  for (int ms = 0; ms < 150; ms += 4)
    EXPECT_EQ(g.offer(test::valid_operator(1 + ms, kT0), kStandby, kT0 + ms * kMs), V::kSettling) << ms;
  for (int ms = 150; ms < 450; ms += 4)
    EXPECT_EQ(g.offer(test::valid_operator(1 + ms, kT0), kPrimary, kT0 + ms * kMs), V::kSettling) << ms;
  EXPECT_EQ(g.offer(test::valid_operator(500, kT0), kPrimary, kT0 + 452 * kMs), V::kAccepted);
  EXPECT_EQ(g.owner(), kPrimary);
  EXPECT_EQ(g.handovers(), 0u);
}

}  // namespace
}  // namespace mmt::controlled
