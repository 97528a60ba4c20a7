#include "drivers/joystick/joystick_config.hpp"

#include <algorithm>
#include <array>
#include <nlohmann/json.hpp>
#include <utility>

#include "drivers/json_file.hpp"

namespace bc::joystick {
namespace {

using nlohmann::json;

constexpr std::array<std::pair<TeleopButton, const char*>, 6> kActions = {{
    {kButtonRecord, "record"},
    {kButtonStop, "stop"},
    {kButtonDiscard, "discard"},
    {kButtonEStop, "estop"},
    {kButtonSuccess, "success"},
    {kButtonFailure, "failure"},
}};

// xpad's js numbering for an Xbox pad.
enum XboxAxis {
  kLeftX = 0,
  kLeftY = 1,
  kLeftTrigger = 2,
  kRightX = 3,
  kRightY = 4,
  kRightTrigger = 5,
  kDpadX = 6
};
enum XboxButton { kA = 0, kB = 1, kX = 2, kY = 3, kBack = 6, kStart = 7 };

[[noreturn]] void Fail(const std::string& source, const std::string& field,
                       const std::string& problem) {
  throw JoystickConfigError("joystick config " + source + ": " + field + ": " + problem);
}

int JointIndex(const json& v, const std::string& source, const std::string& field) {
  if (!v.is_string()) Fail(source, field, "expected a joint name");
  for (int j = 0; j < kJointCount; ++j) {
    if (kJointNames[j] == v.get<std::string>()) return j;
  }
  Fail(source, field, "unknown joint \"" + v.get<std::string>() + "\"");
}

int SmallIndex(const json& o, const char* key, const std::string& source, const std::string& path) {
  const auto it = o.find(key);
  if (it == o.end()) Fail(source, path + "." + key, "missing");
  if (!it->is_number_integer() || it->get<int>() < 0 || it->get<int>() > 255) {
    Fail(source, path + "." + key, "expected an integer 0..255");
  }
  return it->get<int>();
}

}  // namespace

std::string ActionName(TeleopButton b) {
  for (const auto& [button, name] : kActions) {
    if (button == b) return name;
  }
  return "?";
}

JoystickConfig JoystickConfig::XboxDefaults() {
  using K = AxisBinding::Kind;
  JoystickConfig c;
  // Stick up reads negative; pushing up leans the shoulder forward (+) and
  // bends the elbow down (+). Stick left reads negative and turns the base left (+).
  c.axes = {
      {kLeftX, 0, -1.0, K::kStick},
      {kLeftY, 1, -1.0, K::kStick},
      {kRightY, 2, -1.0, K::kStick},
      {kRightX, 3, 1.0, K::kStick},
      {kDpadX, 4, 1.0, K::kStick},
      {kRightTrigger, kGripper, 1.0, K::kTrigger},
      {kLeftTrigger, kGripper, -1.0, K::kTrigger},
  };
  // Ordered by button number, as FromJson orders them.
  c.buttons = {{kA, kButtonSuccess}, {kB, kButtonEStop},   {kX, kButtonDiscard},
               {kY, kButtonFailure}, {kBack, kButtonStop}, {kStart, kButtonRecord}};
  return c;
}

JoystickConfig JoystickConfig::FromJson(const json& j, const std::string& source) {
  JoystickConfig c = XboxDefaults();
  if (!j.is_object()) Fail(source, "(top level)", "expected an object");
  if (const auto it = j.find("deadzone"); it != j.end()) {
    if (!it->is_number() || it->get<double>() < 0.0 || it->get<double>() > 0.9) {
      Fail(source, "deadzone", "expected a number 0..0.9");
    }
    c.deadzone = it->get<double>();
  }
  if (const auto it = j.find("speed_rad_s"); it != j.end()) {
    if (!it->is_object()) Fail(source, "speed_rad_s", "expected an object of joint: rad/s");
    for (const auto& [name, v] : it->items()) {
      const int joint = JointIndex(json(name), source, "speed_rad_s." + name);
      if (!v.is_number() || v.get<double>() < 0.0 || v.get<double>() > 5.0) {
        Fail(source, "speed_rad_s." + name, "expected a number 0..5 (rad/s)");
      }
      c.speed_rad_s[joint] = v.get<double>();
    }
  }
  if (const auto it = j.find("axes"); it != j.end()) {
    if (!it->is_array()) Fail(source, "axes", "expected an array");
    c.axes.clear();
    for (std::size_t i = 0; i < it->size(); ++i) {
      const json& a = (*it)[i];
      const std::string path = "axes[" + std::to_string(i) + "]";
      if (!a.is_object()) Fail(source, path, "expected an object");
      AxisBinding b;
      b.axis = SmallIndex(a, "axis", source, path);
      if (!a.contains("joint")) Fail(source, path + ".joint", "missing");
      b.joint = JointIndex(a["joint"], source, path + ".joint");
      const json sign = a.value("sign", json(1));
      if (!sign.is_number() || (sign.get<double>() != 1.0 && sign.get<double>() != -1.0)) {
        Fail(source, path + ".sign", "must be 1 or -1");
      }
      b.sign = sign.get<double>();
      const json kind = a.value("kind", json("stick"));
      if (kind == "stick") {
        b.kind = AxisBinding::Kind::kStick;
      } else if (kind == "trigger") {
        b.kind = AxisBinding::Kind::kTrigger;
      } else {
        Fail(source, path + ".kind", "expected \"stick\" or \"trigger\"");
      }
      c.axes.push_back(b);
    }
  }
  if (const auto it = j.find("buttons"); it != j.end()) {
    if (!it->is_object()) Fail(source, "buttons", "expected an object of action: button");
    c.buttons.clear();
    for (const auto& [name, v] : it->items()) {
      TeleopButton action{};
      bool known = false;
      for (const auto& [button, action_name] : kActions) {
        if (name == action_name) action = button, known = true;
      }
      if (!known) Fail(source, "buttons." + name, "unknown action");
      if (!v.is_number_integer() || v.get<int>() < 0 || v.get<int>() > 255) {
        Fail(source, "buttons." + name, "expected an integer 0..255");
      }
      c.buttons.push_back({v.get<int>(), action});
    }
    std::sort(c.buttons.begin(), c.buttons.end(),
              [](const ButtonBinding& a, const ButtonBinding& b) {
                return a.button != b.button ? a.button < b.button : a.action < b.action;
              });
  }
  return c;
}

JoystickConfig JoystickConfig::Load(const std::string& path) {
  json j;
  if (const std::string problem = ReadJsonFile(path, j); !problem.empty()) {
    Fail(path, "(file)", problem);
  }
  return FromJson(j, path);
}

json JoystickConfig::ToJson() const {
  json speed = json::object();
  for (int j = 0; j < kJointCount; ++j) speed[std::string(kJointNames[j])] = speed_rad_s[j];
  json axes_json = json::array();
  for (const AxisBinding& a : axes) {
    axes_json.push_back({{"axis", a.axis},
                         {"joint", std::string(kJointNames[a.joint])},
                         {"sign", static_cast<int>(a.sign)},
                         {"kind", a.kind == AxisBinding::Kind::kStick ? "stick" : "trigger"}});
  }
  json buttons_json = json::object();
  for (const ButtonBinding& b : buttons) buttons_json[ActionName(b.action)] = b.button;
  return {{"deadzone", deadzone},
          {"speed_rad_s", speed},
          {"axes", axes_json},
          {"buttons", buttons_json}};
}

}  // namespace bc::joystick
