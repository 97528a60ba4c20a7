#pragma once
// Teleoperation from the console's keys. A terminal reports key presses but
// never releases, so a press moves its joint for a few ticks and the
// keyboard's auto-repeat keeps a held key moving; the backlog is capped so
// the arm stops soon after the key is let go. The gripper keys run the
// gripper all the way (one press = one closure). Optionally wraps a gamepad:
// its sticks and buttons, plus the keys.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>

#include "engine/teleop.hpp"

namespace bc::app::console {

/// Thread-safe: the UI thread calls Nudge/Halt/Press*, the recording loop Poll.
class KeyboardTeleop final : public Teleop {
 public:
  static constexpr int kTicksPerPress = 2;
  static constexpr int kMaxBacklog = 5;         ///< ticks of motion queued at most
  static constexpr int kGripperTicks = 6;       ///< a full close or open at kGripperSpeed
  static constexpr double kGripperSpeed = 2.0;  ///< rad/s
  /// rad/s per joint while a key moves it (base..wrist_rotate).
  static constexpr Joints kSpeed = {0.5, 0.4, 0.4, 0.5, 0.6, kGripperSpeed};

  /// `gamepad` (may be null) is polled from the loop thread only.
  explicit KeyboardTeleop(std::unique_ptr<Teleop> gamepad = nullptr);

  /// Moves `joint` (0..5) in `direction` (+1 / -1) for the next few ticks.
  void Nudge(int joint, double direction);
  /// Stops every joint now.
  void Halt();
  /// The next Poll carries this button (Stop, Discard, ...).
  void Press(TeleopButton button);
  /// Drops queued motion and buttons (a new demo starts from rest).
  void Reset();

  Status Poll(TeleopCommand& out) override;
  /// Polls the gamepad alone (no key motion, nothing returned) so that its
  /// e-stop button is seen while no demo reads the teleop. Loop thread only.
  void PollGamepad();
  /// Called from the loop thread, outside every lock here, whenever the
  /// gamepad reports its e-stop button. Set before the loop thread starts.
  void set_on_gamepad_estop(std::function<void()> f) { on_gamepad_estop_ = std::move(f); }
  std::string Describe() const override;
  bool has_gamepad() const { return gamepad_ != nullptr; }
  /// Who moved the arm since Reset: "keyboard", "gamepad" or "keyboard +
  /// gamepad" (DemoInfo::source); with no motion at all, the devices there.
  std::string Source() const;

 private:
  std::unique_ptr<Teleop> gamepad_;
  std::function<void()> on_gamepad_estop_;
  mutable std::mutex mutex_;  // guards the fields below
  std::array<int, kJointCount> ticks_{};
  Joints direction_{};
  std::uint32_t buttons_ = 0;
  bool keys_moved_ = false, pad_moved_ = false;  // since Reset
};

}  // namespace bc::app::console
