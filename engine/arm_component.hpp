#pragma once
// The arm's lifecycle and emergency-stop latch in one place, after
// ros2_control's hardware component: a wrapper that owns (or borrows) a
// driver, calls its lifecycle hooks and enforces
//
//   unconfigured --Configure--> inactive --Activate--> active
//   active --Deactivate or EmergencyStop--> inactive
//   any --a kDisconnected fault--> failed --Recover--> inactive
//
// Only an active arm takes a Write; the loops take the component as their Arm,
// so a driver never checks the state itself.
//
// Latch() is the operator's emergency stop (ISO 13850): it latches, then holds
// the pose. While latched every Write is refused (kEstop) and Activate too,
// whatever the state; Release() clears the latch, sends nothing to the driver
// and leaves the arm inactive, so releasing never moves the arm and motion
// needs a fresh Activate.
//
// Thread-safety: every member may be called from any thread. Driver calls are
// serialised by one mutex and Latch() sets the latch before taking it, so a
// Write waiting for the mutex finds the latch and is refused: once Latch()
// returns, no command reaches the driver until Release() and Activate().
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>

#include "engine/arm.hpp"

namespace bc {

enum class ArmState { kUnconfigured, kInactive, kActive, kFailed };
std::string_view ToString(ArmState s);

class ArmComponent final : public Arm {
 public:
  /// Owns `driver` (not null).
  explicit ArmComponent(std::unique_ptr<Arm> driver);
  /// Borrows `driver` (a simulated world owns its arm); it must outlive this.
  explicit ArmComponent(Arm& driver);
  ArmComponent(const ArmComponent&) = delete;
  ArmComponent& operator=(const ArmComponent&) = delete;

  Status Configure();
  /// Refused while latched (kEstop), unconfigured (kInactive) or failed (kDisconnected).
  Status Activate();
  Status Deactivate();
  /// Failed -> inactive through the driver's OnRecover (no move). Ok and no
  /// driver call in any other state.
  Status Recover();
  /// The operator's emergency stop: latch, then hold the pose. Returns what
  /// the driver's EmergencyStop returned (the latch holds either way).
  Status Latch();
  /// Clears the latch. Calls nothing on the driver; the arm stays inactive.
  void Release();

  ArmState state() const { return state_.load(); }
  bool latched() const { return latched_.load(); }

  /// Refused when unconfigured (kInactive) or failed (kDisconnected).
  Status Read(Joints& out) override;
  /// Only while active and not latched; otherwise refused (kEstop, kInactive,
  /// kDisconnected) without reaching the driver.
  Status Write(const Joints& target) override;
  /// Holds the pose (the driver's EmergencyStop, in any state) and leaves an
  /// active arm inactive. Does not latch: the loops call it when they end.
  Status EmergencyStop() override;
  const JointLimits& Limits() const override { return driver_->Limits(); }
  std::string Describe() const override { return driver_->Describe(); }

  Arm& driver() { return *driver_; }

 private:
  /// A kDisconnected fault from the driver fails the component.
  Status Track(Status s);
  Status StopLocked();
  /// The refusal while failed: the fault that failed the component.
  Status FailedLocked() const;

  std::unique_ptr<Arm> owned_;
  Arm* driver_;
  std::mutex mutex_;  // serialises every driver call
  std::atomic<ArmState> state_{ArmState::kUnconfigured};
  std::atomic<bool> latched_{false};
  std::string disconnected_;  // guarded by mutex_: why the component failed
};

}  // namespace bc
