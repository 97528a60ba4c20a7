#pragma once
#include <cstdint>
#include <string>

#include "engine/status.hpp"
#include "engine/types.hpp"

namespace bc {

/// Operator buttons, a bitmask in TeleopCommand::buttons.
enum TeleopButton : std::uint32_t {
  kButtonRecord = 1u << 0,   ///< start a demo
  kButtonStop = 1u << 1,     ///< end the demo, keep it (complete)
  kButtonDiscard = 1u << 2,  ///< end the demo, mark it discarded
  kButtonEStop = 1u << 3,    ///< emergency stop
  kButtonSuccess = 1u << 4,  ///< operator scores "settled on the plant"
  kButtonFailure = 1u << 5,
};

/// The operator's command for one tick. `velocity` is rad/s per joint
/// (base..gripper; the gripper's + closes). Stored with every frame.
struct TeleopCommand {
  Joints velocity{};
  std::uint32_t buttons = 0;
  bool Has(TeleopButton b) const { return (buttons & b) != 0; }
  bool operator==(const TeleopCommand&) const = default;
};

/// Where teleop commands come from: a gamepad, the keyboard, or the sim's
/// scripted expert. Poll is called once per tick and must not block.
class Teleop {
 public:
  virtual ~Teleop() = default;
  virtual Status Poll(TeleopCommand& out) = 0;
  virtual std::string Describe() const = 0;
};

}  // namespace bc
