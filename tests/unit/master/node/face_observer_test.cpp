// FaceObserver: the slave's tool against the proxy of the command it executed, along the slave's contact force;
// only for the same touch, a firm one, and offsets a face (not another face or an edge) can have.
#include "domains/master/node/face_observer.hpp"

#include <gtest/gtest.h>

namespace mmt::master {
namespace {

TelemetrySample command(std::uint64_t tick, double proxy_x, int contact) {
  TelemetrySample t;
  t.tick = tick;
  t.stamp_ns = static_cast<Nanos>(tick) * 1'000'000;
  t.proxy = {proxy_x, 0.0, 0.03};
  t.contact_id = contact;
  return t;
}

SlaveSample executed(std::uint64_t seq, double tool_x, double force_x, int contact) {
  SlaveSample s;
  s.command_seq = seq;
  s.holding = false;
  s.tool_position = {tool_x, 0.001, 0.03};
  s.contact_force = {force_x, 0.0, 0.0};
  s.contact_id = contact;
  return s;
}

TEST(FaceObserver, TheOffsetIsTheToolAgainstTheProxyAlongTheSlavesForce) {
  FaceObserver o;
  o.sent(command(10, -0.1050, 1));
  // The box pushes the tool back along -x: the face's outward normal. The tool stopped 0.4 mm short of where the
  // proxy was, i.e. the real face is 0.4 mm further out than the model's.
  const auto f = o.on_slave_state(executed(10, -0.1054, -2.0, 1));
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->object_id, 1u);
  EXPECT_NEAR(f->sample.offset_m, 0.0004, 1e-12);
  EXPECT_NEAR(f->sample.normal[0], -1.0, 1e-12);
  EXPECT_EQ(f->sample.model_ns, 10'000'000);
}

TEST(FaceObserver, OnlyTheSameFirmTouchOfAFaceCounts) {
  FaceObserver o;
  o.sent(command(10, -0.1050, 1));
  o.sent(command(11, -0.1050, -1));
  EXPECT_FALSE(o.on_slave_state(executed(11, -0.1054, -2.0, 1)));   // the proxy touched nothing then
  EXPECT_FALSE(o.on_slave_state(executed(10, -0.1054, -2.0, 2)));   // another object
  EXPECT_FALSE(o.on_slave_state(executed(12, -0.1054, -2.0, 1)));   // a command never sent
  EXPECT_FALSE(o.on_slave_state(executed(10, -0.1054, -0.1, 1)));   // too light for a normal
  EXPECT_FALSE(o.on_slave_state(executed(10, -0.1150, -2.0, 1)));   // 1 cm off: another face
  SlaveSample holding = executed(10, -0.1054, -2.0, 1);
  holding.holding = true;
  EXPECT_FALSE(o.on_slave_state(holding));
  EXPECT_TRUE(o.on_slave_state(executed(10, -0.1054, -2.0, 1)));
}

}  // namespace
}  // namespace mmt::master
