#pragma once
// AL5D forward kinematics for the joint convention of bc::kAl5dLimits.
//
// World frame (mm): origin on the table top under the base axis, x forward
// (base at 0 rad), y to the arm's left, z up. The shoulder axis sits
// `base_height` above the table on the base axis. In the arm's vertical plane
// the links' elevations above horizontal are
//   humerus  90deg - shoulder
//   ulna     -shoulder - elbow
//   gripper  -shoulder - elbow - wrist
// so all-zero joints give a vertical humerus and a horizontal ulna and
// gripper pointing forward. wrist_rotate rolls the gripper (and the camera)
// about the gripper axis; + rolls the camera image clockwise.
//
// The wrist camera is fixed to the wrist: `camera_forward` mm along the
// gripper axis from the wrist joint and `camera_up` mm above it (towards the
// gripper's top side), looking parallel to the gripper axis. Its frame is
// OpenCV's: x right, y down, z along the optical axis.
#include "drivers/sim/geometry.hpp"
#include "engine/types.hpp"

namespace bc::sim {

/// Link lengths, axis to axis, mm (DESIGN.md defaults), and the camera mount.
struct ArmGeometry {
  double base_height = 70.0;
  double humerus = 146.0;
  double ulna = 187.0;
  double wrist_to_gripper = 100.0;  ///< wrist joint to the fingertips
  double camera_forward = 30.0;     ///< mm along the gripper axis from the wrist joint
  double camera_up = 30.0;          ///< mm above the gripper axis
};

/// Joint centres of one configuration, world frame, mm.
struct ArmPoints {
  Vec3 shoulder, elbow, wrist, tip;
};

ArmPoints ForwardKinematics(const Joints& q, const ArmGeometry& g = {});

/// The wrist camera's pose in the world (OpenCV axes: x right, y down, z forward).
Pose CameraPose(const Joints& q, const ArmGeometry& g = {});

}  // namespace bc::sim
