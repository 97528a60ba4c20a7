#include "app/console/keyboard_teleop.hpp"

#include <algorithm>

#include "engine/records.hpp"

namespace bc::app::console {

KeyboardTeleop::KeyboardTeleop(std::unique_ptr<Teleop> gamepad) : gamepad_(std::move(gamepad)) {}

void KeyboardTeleop::Nudge(int joint, double direction) {
  if (joint < 0 || joint >= kJointCount) return;
  std::lock_guard lock(mutex_);
  const double dir = direction >= 0 ? 1.0 : -1.0;
  if (joint == kGripper) {
    direction_[joint] = dir;
    ticks_[joint] = kGripperTicks;
    return;
  }
  // Reversing cancels what was queued the other way.
  if (direction_[joint] != dir) ticks_[joint] = 0;
  direction_[joint] = dir;
  ticks_[joint] = std::min(kMaxBacklog, ticks_[joint] + kTicksPerPress);
}

void KeyboardTeleop::Halt() {
  std::lock_guard lock(mutex_);
  ticks_.fill(0);
}

void KeyboardTeleop::Press(TeleopButton button) {
  std::lock_guard lock(mutex_);
  buttons_ |= button;
}

void KeyboardTeleop::Reset() {
  std::lock_guard lock(mutex_);
  ticks_.fill(0);
  direction_ = {};
  buttons_ = 0;
  keys_moved_ = pad_moved_ = false;
}

Status KeyboardTeleop::Poll(TeleopCommand& out) {
  out = {};
  Status status;
  if (gamepad_) {
    status = gamepad_->Poll(out);
    if ((out.buttons & kButtonEStop) != 0 && on_gamepad_estop_) on_gamepad_estop_();
  }
  std::lock_guard lock(mutex_);
  for (int j = 0; j < kJointCount; ++j) {
    if (out.velocity[j] != 0.0) pad_moved_ = true;
  }
  for (int j = 0; j < kJointCount; ++j) {
    if (ticks_[j] > 0) {
      keys_moved_ = true;
      out.velocity[j] += direction_[j] * kSpeed[j];
      --ticks_[j];
    }
  }
  out.buttons |= buttons_;
  buttons_ = 0;
  return status;
}

void KeyboardTeleop::PollGamepad() {
  if (!gamepad_) return;
  TeleopCommand c;
  gamepad_->Poll(c);  // a failed read reports nothing pressed; the next poll tries again
  if ((c.buttons & kButtonEStop) != 0 && on_gamepad_estop_) on_gamepad_estop_();
}

std::string KeyboardTeleop::Source() const {
  std::lock_guard lock(mutex_);
  if (keys_moved_ && pad_moved_) return std::string(kSourceKeyboard) + " + " + kSourceGamepad;
  if (pad_moved_) return kSourceGamepad;
  if (keys_moved_ || !gamepad_) return kSourceKeyboard;
  return std::string(kSourceKeyboard) + " + " + kSourceGamepad;
}

std::string KeyboardTeleop::Describe() const {
  return gamepad_ ? "keyboard + " + gamepad_->Describe() : "keyboard";
}

}  // namespace bc::app::console
