// TransparencyMeter: pairs each slave state with the command it executed (by seq, never by time), counts only
// pairs in contact, and splits the error into contact onset, steady contact and release. PushMeter: cuts the run
// into pushes with their local and remote distances (the estimation experiment's figures).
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
  // In JNDs: the rms over 10 % of the mean felt force in contact ((1 + 1 + 1.2 + 0) / 4 = 0.8 N).
  EXPECT_NEAR(j["force_error_jnd"].get<double>(), std::sqrt(total / 4.0) / (0.1 * 0.8), 1e-6);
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

namespace mmt::master {
namespace {

Pose at_x(double x) {
  Pose p;
  p.position = {x, 0.0, 0.03};
  return p;
}

// One box (object 7) in the model, and its truth board.
struct OneBox {
  ModelMailbox mailbox;
  TruthBoard truth;
  OneBox() {
    EXPECT_TRUE(mailbox.add_object(7, PhysicsWorld::prepare_box(7, Eigen::Vector3d(0.2, 0.1, 0.06), 0.3, 0.5, 0.0,
                                                                at_x(0.0))).has_value());
  }
};

// PushMeter: a push is the operator touching one object, gaps under kGapS merged; its local distance is the
// model's, its remote one the truth's from its start to the next push's start (or the run's end).
TEST(PushMeter, CutsTheRunIntoPushesAndMeasuresLocalAndRemoteDistances) {
  OneBox box;
  ModelMailbox& mailbox = box.mailbox;
  TruthBoard& truth = box.truth;
  PushMeter meter;
  TransparencyMeter transparency;
  constexpr Nanos kMs = 1'000'000;
  const auto sample = [&](Nanos t_ms, int contact, double model_x, double truth_x) {
    mailbox.model(0).store(PoseSample::from(at_x(model_x)));
    truth.slot(0).store(PoseSample::from(at_x(truth_x), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), t_ms * kMs));
    return meter.on_sample(t_ms * kMs, contact, mailbox, &truth);
  };
  EXPECT_EQ(sample(0, -1, 0.0, 0.0), -1);      // free motion: no push
  EXPECT_EQ(sample(100, 7, 0.0, 0.0), 0);      // the first push starts
  EXPECT_EQ(sample(300, -1, 0.04, 0.03), 0);   // a 0.2 s gap is still the same push
  EXPECT_EQ(sample(400, 7, 0.05, 0.04), 0);
  EXPECT_EQ(sample(1000, -1, 0.05, 0.05), -1); // 0.6 s without contact: it ended
  EXPECT_EQ(sample(2000, 7, 0.05, 0.06), 1);   // the second push; the truth closes the first at 60 mm
  mailbox.parameters(0).store({0.6, 0.8, 1});  // a learned update arrives during it
  EXPECT_EQ(sample(2500, 7, 0.08, 0.08), 1);
  meter.finish(&truth);                         // the truth now closes the second: 80 - 60 = 20 mm
  const nlohmann::json j = meter.summary(transparency);
  ASSERT_EQ(j.size(), 2u) << j.dump(1);
  EXPECT_NEAR(j[0]["local_push_mm"].get<double>(), 50.0, 1e-9);
  EXPECT_NEAR(j[0]["remote_push_mm"].get<double>(), 60.0, 1e-9);
  EXPECT_NEAR(j[0]["mismatch_mm"].get<double>(), 10.0, 1e-9);
  EXPECT_NEAR(j[0]["duration_s"].get<double>(), 0.3, 1e-9);
  EXPECT_NEAR(j[1]["start_s"].get<double>(), 1.9, 1e-9);
  EXPECT_NEAR(j[1]["local_push_mm"].get<double>(), 30.0, 1e-9);
  EXPECT_NEAR(j[1]["remote_push_mm"].get<double>(), 20.0, 1e-9);
  EXPECT_EQ(j[0]["model_revision"].get<int>(), 0);  // felt with the library's parameters
  EXPECT_EQ(j[1]["model_revision"].get<int>(), 1);  // the learned ones had arrived
  EXPECT_FALSE(j[0]["cut_by_end"].get<bool>());      // it had ended well before the run
  EXPECT_TRUE(j[1]["cut_by_end"].get<bool>());       // still touched at the run's end: not a whole push
}

// A push still going on after the remote side stopped (its truth with it) and that saw no truth after its start
// has no remote distance: the model went on while nothing remote could follow.
TEST(PushMeter, APushThatOutlivedTheRemoteSideHasNoRemoteDistance) {
  OneBox box;
  ModelMailbox& mailbox = box.mailbox;
  TruthBoard& truth = box.truth;
  PushMeter meter;
  TransparencyMeter transparency;
  constexpr Nanos kMs = 1'000'000;
  truth.slot(0).store(PoseSample::from(at_x(0.0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 100 * kMs));
  mailbox.model(0).store(PoseSample::from(at_x(0.0)));
  meter.on_sample(100 * kMs, 7, mailbox, &truth);
  mailbox.model(0).store(PoseSample::from(at_x(0.04)));
  meter.on_sample(2000 * kMs, 7, mailbox, &truth);  // the last truth was captured 1.9 s before
  meter.finish(&truth);
  const nlohmann::json j = meter.summary(transparency);
  ASSERT_EQ(j.size(), 1u);
  EXPECT_NEAR(j[0]["local_push_mm"].get<double>(), 40.0, 1e-9);
  EXPECT_FALSE(j[0].contains("remote_push_mm")) << j.dump();
  EXPECT_FALSE(j[0].contains("mismatch_mm"));
}

// One that saw the truth for a while is compared up to the last truth it saw: the remote distance then against
// the model's then (not its distance at the end), and it says how much of the push that covers.
TEST(PushMeter, APushThatOutlivedTheRemoteSideIsComparedUpToTheLastTruthItSaw) {
  OneBox box;
  PushMeter meter;
  TransparencyMeter transparency;
  constexpr Nanos kMs = 1'000'000;
  const auto sample = [&](Nanos t_ms, double model_x) {
    box.mailbox.model(0).store(PoseSample::from(at_x(model_x)));
    meter.on_sample(t_ms * kMs, 7, box.mailbox, &box.truth);
  };
  const auto truth_at = [&](Nanos t_ms, double x) {
    box.truth.slot(0).store(PoseSample::from(at_x(x), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), t_ms * kMs));
  };
  truth_at(100, 0.0);
  sample(100, 0.0);
  truth_at(1000, 0.02);  // the remote side's last pose
  sample(1000, 0.025);
  sample(3000, 0.04);  // the model pushed on; the truth is 2 s old
  meter.finish(&box.truth);
  const nlohmann::json j = meter.summary(transparency);
  ASSERT_EQ(j.size(), 1u);
  EXPECT_NEAR(j[0]["local_push_mm"].get<double>(), 40.0, 1e-9) << j.dump();
  EXPECT_NEAR(j[0]["remote_push_mm"].get<double>(), 20.0, 1e-9);
  EXPECT_NEAR(j[0]["mismatch_mm"].get<double>(), 5.0, 1e-9);  // 25 mm of the model then against 20
  EXPECT_NEAR(j[0]["observed_s"].get<double>(), 0.9, 1e-9);
  EXPECT_TRUE(j[0]["cut_by_end"].get<bool>());
}

}  // namespace
}  // namespace mmt::master
