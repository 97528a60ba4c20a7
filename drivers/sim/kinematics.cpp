#include "drivers/sim/kinematics.hpp"

#include <cmath>
#include <numbers>

namespace bc::sim {
namespace {

// Point at radial distance r (mm, along the base heading) and height z.
Vec3 FromPlane(double r, double z, double base) {
  return {r * std::cos(base), r * std::sin(base), z};
}

}  // namespace

ArmPoints ForwardKinematics(const Joints& q, const ArmGeometry& g) {
  const double base = q[0];
  const double humerus_elev = std::numbers::pi / 2 - q[1];
  const double ulna_elev = -q[1] - q[2];
  const double grip_elev = ulna_elev - q[3];
  const double r1 = g.humerus * std::cos(humerus_elev);
  const double z1 = g.base_height + g.humerus * std::sin(humerus_elev);
  const double r2 = r1 + g.ulna * std::cos(ulna_elev);
  const double z2 = z1 + g.ulna * std::sin(ulna_elev);
  const double r3 = r2 + g.wrist_to_gripper * std::cos(grip_elev);
  const double z3 = z2 + g.wrist_to_gripper * std::sin(grip_elev);
  return {FromPlane(0.0, g.base_height, base), FromPlane(r1, z1, base), FromPlane(r2, z2, base),
          FromPlane(r3, z3, base)};
}

Pose CameraPose(const Joints& q, const ArmGeometry& g) {
  const ArmPoints p = ForwardKinematics(q, g);
  const double base = q[0];
  const double elev = -q[1] - q[2] - q[3];
  const Vec3 heading{std::cos(base), std::sin(base), 0.0};
  const Vec3 left{-std::sin(base), std::cos(base), 0.0};
  // Gripper frame before the roll: forward along the gripper, up in the arm's plane.
  const Vec3 forward = heading * std::cos(elev) + Vec3{0, 0, std::sin(elev)};
  const Vec3 up = heading * -std::sin(elev) + Vec3{0, 0, std::cos(elev)};
  const double c = std::cos(q[4]);
  const double s = std::sin(q[4]);
  // Image right and down, rolled about the optical axis by wrist_rotate.
  const Vec3 right0 = left * -1.0;
  const Vec3 down0 = up * -1.0;
  Pose pose;
  pose.axis_x = right0 * c + down0 * s;
  pose.axis_y = down0 * c - right0 * s;
  pose.axis_z = forward;
  pose.position = p.wrist + forward * g.camera_forward + up * g.camera_up;
  return pose;
}

}  // namespace bc::sim
