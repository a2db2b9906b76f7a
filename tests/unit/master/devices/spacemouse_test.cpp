// SpaceMouse report parsing on byte strings in the layout the devices send (report id first, int16
// little-endian axes), and the position/rate mapping into the device workspace.
#include "domains/master/devices/spacemouse.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "common/error.hpp"

namespace mmt::master {
namespace {

using Bytes = std::vector<std::uint8_t>;

TEST(SpaceMouse, ParsesTranslationRotationAndButtonReports) {
  SpaceMouseAxes axes;
  // SpaceNavigator (046d:c626): translation x = +350, y = −344, z = +5.
  ASSERT_TRUE(parse_spacemouse_report(Bytes{0x01, 0x5e, 0x01, 0xa8, 0xfe, 0x05, 0x00}, axes));
  EXPECT_EQ(axes.translation, (std::array<std::int16_t, 3>{350, -344, 5}));
  ASSERT_TRUE(parse_spacemouse_report(Bytes{0x02, 0x10, 0x00, 0xf0, 0xff, 0x20, 0x00}, axes));
  EXPECT_EQ(axes.rotation, (std::array<std::int16_t, 3>{16, -16, 32}));
  EXPECT_EQ(axes.translation[0], 350);  // a rotation report leaves translation alone
  ASSERT_TRUE(parse_spacemouse_report(Bytes{0x03, 0x02, 0x00}, axes));
  EXPECT_EQ(axes.buttons, 2u);  // right button
  ASSERT_TRUE(parse_spacemouse_report(Bytes{0x03, 0x00, 0x00}, axes));
  EXPECT_EQ(axes.buttons, 0u);
}

TEST(SpaceMouse, ParsesCombinedReportOfNewerDevices) {
  SpaceMouseAxes axes;
  // SpaceMouse Wireless (256f:c62e): one report id 1 carrying translation then rotation.
  const Bytes combined{0x01, 0x9c, 0xff, 0x64, 0x00, 0x00, 0x00, 0x01, 0x00, 0xff, 0xff, 0x5e, 0x01};
  ASSERT_TRUE(parse_spacemouse_report(combined, axes));
  EXPECT_EQ(axes.translation, (std::array<std::int16_t, 3>{-100, 100, 0}));
  EXPECT_EQ(axes.rotation, (std::array<std::int16_t, 3>{1, -1, 350}));
}

TEST(SpaceMouse, RejectsUnknownAndShortReportsWithoutTouchingState) {
  SpaceMouseAxes axes;
  axes.translation = {1, 2, 3};
  EXPECT_FALSE(parse_spacemouse_report(Bytes{0x17, 0x64}, axes));  // battery level
  EXPECT_FALSE(parse_spacemouse_report(Bytes{0x01, 0x5e, 0x01}, axes));
  EXPECT_FALSE(parse_spacemouse_report(Bytes{}, axes));
  EXPECT_EQ(axes.translation, (std::array<std::int16_t, 3>{1, 2, 3}));
}

TEST(SpaceMouse, RecognisesThe3DconnexionIds) {
  EXPECT_TRUE(is_spacemouse(0x046d, 0xc626));
  EXPECT_TRUE(is_spacemouse(0x256f, 0xc635));
  EXPECT_FALSE(is_spacemouse(0x046d, 0xc52b));  // a Logitech receiver, not a SpaceMouse
  EXPECT_FALSE(is_spacemouse(0x0403, 0xcb48));  // the Falcon
}

TEST(SpaceMouse, PositionControlMapsFullDeflectionToTheWorkspaceEdge) {
  DeviceSpec spec;  // ±5 cm
  SpaceMouseMapper mapper(SpaceMouseConfig{}, spec);
  SpaceMouseAxes axes;
  axes.translation = {350, 350, -350};  // right, toward the user, up (HID z is down)
  DeviceState s;
  mapper.update(axes, s);
  EXPECT_NEAR(s.position.x(), 0.05, 1e-12);
  EXPECT_NEAR(s.position.y(), -0.05, 1e-12);  // device y points away from the user
  EXPECT_NEAR(s.position.z(), 0.05, 1e-12);
  axes.translation = {5, -9, 0};  // inside the dead band: back to the centre
  mapper.update(axes, s);
  EXPECT_LT(s.position.norm(), 1e-12);
  axes.translation = {1000, 0, 0};  // beyond full scale clamps
  mapper.update(axes, s);
  EXPECT_NEAR(s.position.x(), 0.05, 1e-12);
}

TEST(SpaceMouse, RateControlIntegratesAndStaysInTheWorkspace) {
  DeviceSpec spec;
  SpaceMouseConfig c;
  c.rate_control = true;
  c.rate_speed_m_s = 0.05;
  SpaceMouseMapper mapper(c, spec);
  SpaceMouseAxes axes;
  axes.translation = {350, 0, 0};
  DeviceState s;
  for (int i = 0; i < 500; ++i) mapper.update(axes, s);  // 0.5 s at full speed
  EXPECT_NEAR(s.position.x(), 0.025, 1e-9);
  EXPECT_NEAR(s.velocity.x(), 0.05, 1e-9);
  axes.translation = {0, 0, 0};
  mapper.update(axes, s);
  EXPECT_NEAR(s.position.x(), 0.025, 1e-9);  // released: it stays
  EXPECT_NEAR(s.velocity.x(), 0.0, 1e-12);
  axes.translation = {350, 0, 0};
  for (int i = 0; i < 5000; ++i) mapper.update(axes, s);
  EXPECT_NEAR(s.position.x(), 0.05, 1e-12);
}

TEST(SpaceMouse, ConfigIsValidated) {
  SpaceMouseConfig c;
  c.full_scale_counts = 5.0;  // below the dead band
  EXPECT_THROW(SpaceMouseMapper(c, DeviceSpec{}), ConfigError);
  c = SpaceMouseConfig{};
  c.tick_s = 0.0;
  EXPECT_THROW(SpaceMouseMapper(c, DeviceSpec{}), ConfigError);
}

}  // namespace
}  // namespace mmt::master
