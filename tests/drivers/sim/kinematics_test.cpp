#include "drivers/sim/kinematics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace bc::sim {
namespace {

constexpr double kTol = 1e-9;

void ExpectNear(const Vec3& a, const Vec3& b) {
  EXPECT_NEAR(a.x, b.x, kTol);
  EXPECT_NEAR(a.y, b.y, kTol);
  EXPECT_NEAR(a.z, b.z, kTol);
}

TEST(Kinematics, ZeroPoseHasVerticalHumerusAndHorizontalForearm) {
  const ArmPoints p = ForwardKinematics({0, 0, 0, 0, 0, 0});
  ExpectNear(p.shoulder, {0, 0, 70});
  ExpectNear(p.elbow, {0, 0, 216});    // 70 + 146
  ExpectNear(p.wrist, {187, 0, 216});  // ulna forward
  ExpectNear(p.tip, {287, 0, 216});    // + 100
}

TEST(Kinematics, BaseTurnsLeftForPositiveAngle) {
  const double h = std::numbers::pi / 2;
  const ArmPoints p = ForwardKinematics({h, 0, 0, 0, 0, 0});
  ExpectNear(p.tip, {0, 287, 216});
}

TEST(Kinematics, ShoulderLeansForwardAndJointsPitchDown) {
  const double h = std::numbers::pi / 2;
  // Shoulder +90 deg: humerus horizontal forward, ulna then points down.
  const ArmPoints a = ForwardKinematics({0, h, 0, 0, 0, 0});
  ExpectNear(a.elbow, {146, 0, 70});
  ExpectNear(a.wrist, {146, 0, 70 - 187});
  // Elbow +90 deg with a vertical humerus: ulna straight down.
  const ArmPoints b = ForwardKinematics({0, 0, h, 0, 0, 0});
  ExpectNear(b.wrist, {0, 0, 216 - 187});
  // Wrist +90 deg: gripper pitched straight down from a horizontal ulna.
  const ArmPoints c = ForwardKinematics({0, 0, 0, h, 0, 0});
  ExpectNear(c.tip, {187, 0, 216 - 100});
}

TEST(Kinematics, CameraLooksAlongGripperWithMountOffset) {
  const ArmGeometry g;
  const Pose cam = CameraPose({0, 0, 0, 0, 0, 0}, g);
  ExpectNear(cam.position, {187 + g.camera_forward, 0, 216 + g.camera_up});
  ExpectNear(cam.axis_z, {1, 0, 0});   // optical axis forward
  ExpectNear(cam.axis_x, {0, -1, 0});  // image right = arm's right
  ExpectNear(cam.axis_y, {0, 0, -1});  // image down = world down
  // Pitching the wrist down by 30 deg tilts the optical axis by the same.
  const double d = std::numbers::pi / 6;
  const Pose down = CameraPose({0, 0, 0, d, 0, 0}, g);
  ExpectNear(down.axis_z, {std::cos(d), 0, -std::sin(d)});
}

TEST(Kinematics, WristRotateRollsTheImage) {
  const double h = std::numbers::pi / 2;
  const Pose cam = CameraPose({0, 0, 0, 0, h, 0});
  ExpectNear(cam.axis_z, {1, 0, 0});
  ExpectNear(cam.axis_x, {0, 0, -1});  // image right now points down
}

TEST(Kinematics, LinkLengthsAreConfigurable) {
  ArmGeometry g;
  g.humerus = 100;
  g.ulna = 200;
  g.base_height = 50;
  g.wrist_to_gripper = 80;
  const ArmPoints p = ForwardKinematics({0, 0, 0, 0, 0, 0}, g);
  ExpectNear(p.tip, {280, 0, 150});
}

}  // namespace
}  // namespace bc::sim
