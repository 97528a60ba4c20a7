#pragma once
// How a gamepad's axes and buttons become a TeleopCommand: deadzone, per-joint
// speed, axis -> joint and button -> action maps. JSON, with Xbox defaults
// (the xpad driver's numbering through /dev/input/jsN).
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/teleop.hpp"
#include "engine/types.hpp"

namespace bc::joystick {

/// A bad config file or value: "joystick config FILE: FIELD: problem".
struct JoystickConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// One axis driving one joint. A stick rests at 0 and spans -32767..32767; a
/// trigger rests at -32767 and reads 0..1 of its travel.
struct AxisBinding {
  enum class Kind { kStick, kTrigger };
  int axis = 0;       ///< js_event number
  int joint = 0;      ///< 0..5, base..gripper
  double sign = 1.0;  ///< +1 or -1: which deflection moves the joint +
  Kind kind = Kind::kStick;
  bool operator==(const AxisBinding&) const = default;
};

struct ButtonBinding {
  int button = 0;  ///< js_event number
  TeleopButton action = kButtonRecord;
  bool operator==(const ButtonBinding&) const = default;
};

struct JoystickConfig {
  double deadzone = 0.15;  ///< fraction of full deflection ignored around rest (0..0.9)
  /// rad/s at full deflection, base..gripper.
  Joints speed_rad_s = {0.8, 0.6, 0.6, 0.8, 1.0, 1.5};
  std::vector<AxisBinding> axes;
  std::vector<ButtonBinding> buttons;

  /// Xbox 360/One pad under xpad: left stick X/Y -> base/shoulder, right stick
  /// Y/X -> elbow/wrist, d-pad X -> wrist_rotate, RT closes and LT opens the
  /// gripper; Start record, Back stop (keep), X discard, B e-stop, A success,
  /// Y failure.
  static JoystickConfig XboxDefaults();
  /// Keys left out of the file keep their Xbox defaults. Throws JoystickConfigError.
  static JoystickConfig Load(const std::string& path);
  static JoystickConfig FromJson(const nlohmann::json& j, const std::string& source);
  nlohmann::json ToJson() const;
  bool operator==(const JoystickConfig&) const = default;
};

/// Name of a button action in config files ("record", "estop", ...).
std::string ActionName(TeleopButton b);

}  // namespace bc::joystick
