#include "engine/arm_component.hpp"

#include <stdexcept>

namespace bc {

std::string_view ToString(ArmState s) {
  switch (s) {
    case ArmState::kUnconfigured:
      return "unconfigured";
    case ArmState::kInactive:
      return "inactive";
    case ArmState::kActive:
      return "active";
    case ArmState::kFailed:
      return "failed";
  }
  return "?";
}

ArmComponent::ArmComponent(std::unique_ptr<Arm> driver)
    : owned_(std::move(driver)), driver_(owned_.get()) {
  if (driver_ == nullptr) throw std::invalid_argument("ArmComponent: no driver");
}

ArmComponent::ArmComponent(Arm& driver) : driver_(&driver) {}

Status ArmComponent::Track(Status s) {
  if (s.code() == StatusCode::kDisconnected) {
    state_ = ArmState::kFailed;
    disconnected_ = s.what();
  }
  return s;
}

Status ArmComponent::FailedLocked() const {
  return Status::Fault(StatusCode::kDisconnected, disconnected_);
}

Status ArmComponent::Configure() {
  std::lock_guard lock(mutex_);
  if (state_ != ArmState::kUnconfigured) return Status::Ok();
  Status s = Track(driver_->OnConfigure());
  if (s) state_ = ArmState::kInactive;
  return s;
}

Status ArmComponent::Activate() {
  std::lock_guard lock(mutex_);
  if (latched_) {
    return Status::Fault(StatusCode::kEstop, "emergency stop latched: the arm stays inactive");
  }
  switch (state_.load()) {
    case ArmState::kActive:
      return Status::Ok();
    case ArmState::kUnconfigured:
      return Status::Fault(StatusCode::kInactive, Describe() + ": not configured");
    case ArmState::kFailed:
      return FailedLocked();
    case ArmState::kInactive:
      break;
  }
  Status s = Track(driver_->OnActivate());
  if (s) state_ = ArmState::kActive;
  return s;
}

Status ArmComponent::Deactivate() {
  std::lock_guard lock(mutex_);
  if (state_ != ArmState::kActive) return Status::Ok();
  state_ = ArmState::kInactive;
  return Track(driver_->OnDeactivate());
}

Status ArmComponent::Recover() {
  std::lock_guard lock(mutex_);
  if (state_ != ArmState::kFailed) return Status::Ok();
  Status s = driver_->OnRecover();
  if (s) state_ = ArmState::kInactive;
  return s;
}

Status ArmComponent::StopLocked() {
  if (state_ == ArmState::kActive) state_ = ArmState::kInactive;
  return Track(driver_->EmergencyStop());
}

Status ArmComponent::Latch() {
  latched_ = true;  // before the lock: a Write waiting for it is refused
  std::lock_guard lock(mutex_);
  return StopLocked();
}

void ArmComponent::Release() { latched_ = false; }

Status ArmComponent::EmergencyStop() {
  std::lock_guard lock(mutex_);
  return StopLocked();
}

Status ArmComponent::Read(Joints& out) {
  std::lock_guard lock(mutex_);
  switch (state_.load()) {
    case ArmState::kUnconfigured:
      return Status::Fault(StatusCode::kInactive, Describe() + ": not configured");
    case ArmState::kFailed:
      return FailedLocked();
    case ArmState::kInactive:
    case ArmState::kActive:
      break;
  }
  return Track(driver_->Read(out));
}

Status ArmComponent::Write(const Joints& target) {
  std::lock_guard lock(mutex_);
  if (latched_) {
    return Status::Fault(StatusCode::kEstop, "emergency stop latched: the command was not sent");
  }
  switch (state_.load()) {
    case ArmState::kActive:
      break;
    case ArmState::kFailed:
      return FailedLocked();
    case ArmState::kUnconfigured:
    case ArmState::kInactive:
      return Status::Fault(StatusCode::kInactive,
                           Describe() + ": not active, the command was not sent");
  }
  return Track(driver_->Write(target));
}

}  // namespace bc
