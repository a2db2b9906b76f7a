// TransparencyMeter: pairs each slave state with the command it executed (by seq, never by time), counts only
// pairs in contact, and splits the error into contact onset, steady contact and release.
#include "domains/master/node/transparency.hpp"

#include <gtest/gtest.h>

namespace mmt::master {
namespace {

SlaveSample executed(std::uint64_t seq, double fx, int contact) {
  SlaveSample s;
  s.command_seq = seq;
  s.holding = false;
  s.contact_force = {fx, 0.0, 0.0};
  s.contact_id = contact;
  return s;
}

TEST(TransparencyMeter, PairsBySeqAndSplitsOnsetSteadyAndRelease) {
  TransparencyMeter m;
  // seq 1: free on both sides (not counted); 2: felt only (onset); 3, 4: both (steady); 5: slave only (release).
  m.sent(1, Eigen::Vector3d::Zero(), -1);
  m.sent(2, Eigen::Vector3d(1.0, 0, 0), 1);
  m.sent(3, Eigen::Vector3d(1.0, 0, 0), 1);
  m.sent(4, Eigen::Vector3d(1.2, 0, 0), 1);
  m.sent(5, Eigen::Vector3d::Zero(), -1);
  m.received(executed(1, 0.0, -1));
  m.received(executed(2, 0.0, -1));
  m.received(executed(4, 1.0, 1));  // out of order is fine: pairing is by seq
  m.received(executed(3, 1.0, 1));
  m.received(executed(5, 0.5, 1));
  m.received(executed(9999, 0.5, 1));  // never sent: unmatched
  EXPECT_EQ(m.pairs(), 4u);
  const nlohmann::json j = m.summary();
  EXPECT_EQ(j["unmatched"].get<int>(), 1);
  const auto& p = j["force_error_phases"];
  EXPECT_EQ(p["onset"]["pairs"].get<int>(), 1);
  EXPECT_NEAR(p["onset"]["rms_n"].get<double>(), 1.0, 1e-6);
  EXPECT_EQ(p["steady"]["pairs"].get<int>(), 2);
  EXPECT_NEAR(p["steady"]["rms_n"].get<double>(), std::sqrt((0.0 + 0.04) / 2.0), 1e-6);
  EXPECT_EQ(p["release"]["pairs"].get<int>(), 1);
  EXPECT_NEAR(p["release"]["rms_n"].get<double>(), 0.5, 1e-6);
  const double total = 1.0 + 0.04 + 0.25;
  EXPECT_NEAR(p["onset"]["share"].get<double>(), 1.0 / total, 1e-9);
  EXPECT_NEAR(j["force_error_n"]["rms"].get<double>(), std::sqrt(total / 4.0), 1e-6);
}

TEST(TransparencyMeter, HoldingStatesAndUnsentSeqsAreNotPaired) {
  TransparencyMeter m;
  m.sent(7, Eigen::Vector3d(2.0, 0, 0), 1);
  SlaveSample holding = executed(7, 0.0, 1);
  holding.holding = true;
  m.received(holding);
  EXPECT_EQ(m.pairs(), 0u);
  m.received(executed(7, 2.0, 1));
  EXPECT_EQ(m.pairs(), 1u);
  EXPECT_NEAR(m.rms_n(), 0.0, 1e-9);
}

}  // namespace
}  // namespace mmt::master
