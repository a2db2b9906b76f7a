#include "domains/controlled/slave/command_gate.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "tests/support/wire_samples.hpp"

namespace mmt::controlled {
namespace {

constexpr Nanos kT0 = 1'800'000'000'000'000'000;
constexpr Nanos kMs = 1'000'000;
using V = CommandGate::Verdict;

TEST(CommandGate, HoldsUntilTheFirstCommandAndAfterTheTimeout) {
  CommandGate g(Workspace{}, 0.1);
  EXPECT_FALSE(g.current(kT0).has_value());  // none yet: hold
  ASSERT_EQ(g.offer(test::valid_operator(1, kT0), kT0), V::kAccepted);
  ASSERT_TRUE(g.current(kT0 + 50 * kMs).has_value());
  EXPECT_EQ(g.current(kT0 + 50 * kMs)->seq, 1u);
  EXPECT_FALSE(g.current(kT0 + 101 * kMs).has_value());  // stale: hold
  ASSERT_EQ(g.offer(test::valid_operator(2, kT0), kT0 + 120 * kMs), V::kAccepted);
  EXPECT_TRUE(g.current(kT0 + 150 * kMs).has_value());  // arrival age counts, not the master's stamp
}

TEST(CommandGate, RefusesInvalidReplayedAndOutOfWorkspaceCommands) {
  CommandGate g(Workspace{}, 0.1);
  ASSERT_EQ(g.offer(test::valid_operator(10, kT0), kT0), V::kAccepted);
  EXPECT_EQ(g.offer(test::valid_operator(10, kT0), kT0), V::kOutOfOrder);
  EXPECT_EQ(g.offer(test::valid_operator(9, kT0), kT0), V::kOutOfOrder);
  auto nan = test::valid_operator(11, kT0);
  nan.device_position(test::vec(std::numeric_limits<double>::quiet_NaN(), 0, 0));
  EXPECT_EQ(g.offer(nan, kT0), V::kInvalid);
  auto far = test::valid_operator(12, kT0);
  far.device_position(test::vec(0.0, 0.0, -0.2));  // below the floor
  EXPECT_EQ(g.offer(far, kT0), V::kOutOfWorkspace);
  EXPECT_EQ(g.rejected(), 4u);
  EXPECT_EQ(g.current(kT0)->seq, 10u);  // the refused ones changed nothing
  EXPECT_EQ(g.offer(test::valid_operator(13, kT0), kT0), V::kAccepted);
}

}  // namespace
}  // namespace mmt::controlled
