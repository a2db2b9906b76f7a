#include "domains/controlled/slave/contact_fusion.hpp"

#include <gtest/gtest.h>

namespace mmt::controlled {
namespace {

constexpr Nanos kFrame = 33'333'333;
const Eigen::Vector3d kSize(0.21, 0.09, 0.06);

Pose at_x(double x) {
  Pose p;
  p.position = {x, 0.0, 0.03};
  return p;
}

// The tracker sees the box 2 mm too far along −x; the tool rests on the true −x face (x = −0.105) and senses
// the face pushing it back along −x. The published pose converges onto the touched face and fades after release.
TEST(ContactFusion, TouchesPullTheTrackedFaceOntoTheTouchedOneAndFadeAfterRelease) {
  ContactFusion f;
  const Eigen::Vector3d tool(-0.105 - 0.005, 0.0, 0.03);
  const Eigen::Vector3d push_back(-1.5, 0.0, 0.0);
  Eigen::Vector3d offset;
  Nanos t = 1'000'000'000;
  for (int i = 0; i < 30; ++i) offset = f.update(tool, push_back, 1, 1, at_x(-0.002), kSize, 0.005, t += kFrame);
  EXPECT_NEAR(offset.x(), 0.002, 1e-4);
  EXPECT_NEAR(offset.y(), 0.0, 1e-9);
  EXPECT_EQ(f.contact_frames(), 30u);
  for (int i = 0; i < 90; ++i) offset = f.update(tool, Eigen::Vector3d::Zero(), -1, 1, at_x(-0.002), kSize, 0.005, t += kFrame);
  EXPECT_LT(offset.norm(), 0.002 * 0.2);  // 3 s after release, two fade time constants
}

// The same box as a mesh whose origin is 23 mm behind its centre along x (its bounding box centred on +23 mm in
// its frame, the pose the origin's): the touched face is met where it is, and the tracked pose is only pulled the
// 2 mm it was off (taken as centred on the origin, the face was 23 mm off: the offset ran to its bound).
TEST(ContactFusion, AMeshWhoseOriginIsOffItsCentreIsPulledOnlyAsFarAsItWasOff) {
  ContactFusion f;
  const Eigen::Vector3d tool(-0.105 - 0.005, 0.0, 0.03), push_back(-1.5, 0.0, 0.0);
  Pose centre;
  centre.position = {0.023, 0.0, 0.0};
  Eigen::Vector3d offset;
  Nanos t = 1'000'000'000;
  for (int i = 0; i < 30; ++i)
    offset = f.update(tool, push_back, 1, 1, at_x(-0.002 - 0.023), kSize, 0.005, t += kFrame, centre);
  EXPECT_NEAR(offset.x(), 0.002, 1e-4);
}

TEST(ContactFusion, IgnoresOtherObjectsWeakTouchesAndBoundsTheOffset) {
  ContactFusion f;
  const Eigen::Vector3d far_tool(-0.105 - 0.005 + 0.05, 0.0, 0.03);  // 5 cm inside the estimate: absurd
  Nanos t = 1'000'000'000;
  f.update(far_tool, Eigen::Vector3d(-1.5, 0, 0), 2, 1, at_x(0.0), kSize, 0.005, t += kFrame);  // another object
  f.update(far_tool, Eigen::Vector3d(-0.05, 0, 0), 1, 1, at_x(0.0), kSize, 0.005, t += kFrame);  // too weak
  EXPECT_EQ(f.contact_frames(), 0u);
  Eigen::Vector3d offset;
  for (int i = 0; i < 100; ++i) offset = f.update(far_tool, Eigen::Vector3d(-1.5, 0, 0), 1, 1, at_x(0.0), kSize, 0.005, t += kFrame);
  EXPECT_LE(offset.norm(), 0.01 + 1e-12);
}

}  // namespace
}  // namespace mmt::controlled
