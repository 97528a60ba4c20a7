#pragma once
// The station's vocabulary: joints, frames, limits. Units are radians and
// milliseconds throughout; joint order is always base..gripper (DESIGN.md).
#include <array>
#include <cstdint>
#include <string_view>

namespace bc {

inline constexpr int kJointCount = 6;
inline constexpr int kBase = 0;     ///< index of the base (yaw) joint
inline constexpr int kGripper = 5;  ///< index of the gripper joint
inline constexpr std::array<std::string_view, kJointCount> kJointNames = {
    "base", "shoulder", "elbow", "wrist", "wrist_rotate", "gripper"};

/// Joint positions or velocities: radians (rad/s), order base..gripper.
using Joints = std::array<double, kJointCount>;

inline constexpr int kFrameSide = 64;                            ///< pixels
inline constexpr int kFrameBytes = kFrameSide * kFrameSide * 3;  ///< 12,288

/// One wrist-camera image: 64x64 RGB, row-major, interleaved (HWC), uint8.
struct Frame {
  std::array<std::uint8_t, kFrameBytes> rgb{};
  std::uint8_t* Pixel(int row, int col) { return rgb.data() + (row * kFrameSide + col) * 3; }
  const std::uint8_t* Pixel(int row, int col) const {
    return rgb.data() + (row * kFrameSide + col) * 3;
  }
  bool operator==(const Frame&) const = default;
};

inline constexpr double kTickSeconds = 0.1;  ///< the 10 Hz control period
inline constexpr std::int64_t kTickMs = 100;

/// Per-joint bounds applied to every command (real arm and sim alike).
struct JointLimits {
  Joints lo;        ///< radians
  Joints hi;        ///< radians
  Joints max_step;  ///< largest change of one command per 100 ms tick, radians
};

/// AL5D defaults for the station's joint convention (0 rad = servo centre):
/// base turns left (+) / right (-); shoulder 0 = humerus vertical, + leans
/// forward; elbow 0 = ulna at right angles to humerus, + bends down; wrist 0 =
/// gripper in line with ulna, + pitches down; gripper 0 = open, + closes.
inline constexpr JointLimits kAl5dLimits{
    .lo = {-1.50, -0.60, -0.80, -1.40, -1.50, 0.00},
    .hi = {1.50, 1.20, 1.50, 1.40, 1.50, 1.20},
    .max_step = {0.15, 0.15, 0.15, 0.15, 0.15, 0.30},
};

/// Gripper closure detection (DESIGN.md): a closure is the gripper crossing
/// kCloseAbove from the open side; it must fall below kOpenBelow to re-arm.
inline constexpr double kGripperCloseAbove = 0.80;  ///< radians
inline constexpr double kGripperOpenBelow = 0.50;   ///< radians
inline constexpr double kGripperOpen = 0.0;
inline constexpr double kGripperClosed = 1.10;

}  // namespace bc
