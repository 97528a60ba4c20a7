#pragma once
// Hardware interfaces the loops are written against (ros2_control-shaped:
// narrow read/write plus lifecycle hooks; ArmComponent, engine/arm_component.hpp,
// owns a driver and is the one place that calls the hooks and keeps the state,
// so drivers never check it themselves).
#include <string>

#include "engine/status.hpp"
#include "engine/types.hpp"

namespace bc {

/// A 6-joint arm. Joint state is the commanded position as the controller
/// reports it (hobby servos have no encoders; the SSC-32U's QP gives the pulse
/// it is sending). Not thread-safe, except EmergencyStop().
class Arm {
 public:
  virtual ~Arm() = default;
  /// Current joint positions, radians, base..gripper.
  virtual Status Read(Joints& out) = 0;
  /// Move toward `target` (radians). Callers clamp first (SafetyClamp); drivers
  /// clamp again to their own limits.
  virtual Status Write(const Joints& target) = 0;
  /// Hold the present pose (stop any motion in progress). Must work even
  /// after a failed Read or Write. Safe to call from any thread.
  virtual Status EmergencyStop() = 0;
  virtual const JointLimits& Limits() const = 0;
  /// One line for the console and the store ("sim", "ssc32 /dev/ttyUSB0 ...").
  virtual std::string Describe() const = 0;

  // Lifecycle hooks, called by ArmComponent only. None of them moves the arm.
  /// Unconfigured -> inactive: open and check the device (drivers that do it
  /// in their constructor keep the default).
  virtual Status OnConfigure() { return Status::Ok(); }
  /// Inactive -> active: about to take commands.
  virtual Status OnActivate() { return Status::Ok(); }
  /// Active -> inactive: commands end (the pose is left as it is).
  virtual Status OnDeactivate() { return Status::Ok(); }
  /// After a kDisconnected fault: reopen the device and repeat the handshake;
  /// sends no move. Default: this driver cannot reconnect.
  virtual Status OnRecover() {
    return Status::Fault(StatusCode::kDisconnected, Describe() + ": cannot reconnect");
  }
};

}  // namespace bc
