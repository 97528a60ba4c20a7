// `bcstation hw check` and `bcstation calibrate`: the real arm, camera and
// gamepad, opened one by one and reported, before anything is recorded.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "drivers/joystick/joystick_teleop.hpp"
#include "drivers/opencv_camera/opencv_camera.hpp"
#include "drivers/ssc32/calibration.hpp"
#include "drivers/ssc32/calibration_session.hpp"
#include "drivers/ssc32/ssc32_arm.hpp"

namespace bc::app {
namespace {

struct HwOptions {
  std::string port;
  int baud = 9600;
  std::string camera;
  std::string joystick;
  std::string calibration;
};

ssc32::Calibration LoadCalibrationOrDefault(const std::string& path, bool must_exist) {
  if (path.empty() || (!must_exist && !std::filesystem::exists(path))) {
    return ssc32::Calibration::Default();
  }
  return ssc32::Calibration::Load(path);
}

ssc32::Ssc32Options ArmOptions(const HwOptions& o, const ssc32::Calibration& cal) {
  ssc32::Ssc32Options a;
  a.port = o.port;
  a.baud = o.baud;
  a.calibration = cal;
  return a;
}

// Each check prints what it found and returns "" or why the device is missing.
std::string CheckArm(const HwOptions& o) {
  try {
    const ssc32::Calibration cal = LoadCalibrationOrDefault(o.calibration, true);
    ssc32::Ssc32Arm arm(ArmOptions(o, cal));
    std::cout << "arm: " << arm.Describe() << "\n";
    ssc32::Pulses pulses{};
    if (Status s = arm.ReadPulses(pulses); !s) return "QP read failed: " + s.what();
    for (int j = 0; j < kJointCount; ++j) {
      std::cout << "  " << kJointNames[j] << " channel " << cal.Channel(j) << ": ";
      if (pulses[j] == 0) {
        std::cout << "not driven\n";
      } else {
        std::cout << pulses[j] << " us (" << cal.PulseToAngle(j, pulses[j]) << " rad)\n";
      }
    }
    bool moving = false;
    if (Status s = arm.QueryMoving(moving); !s) return "Q failed: " + s.what();
    std::cout << "  moving: " << (moving ? "yes" : "no") << "\n";
    return "";
  } catch (const std::exception& e) {
    return e.what();
  }
}

std::string CheckCamera(const HwOptions& o) {
  try {
    camera::OpenCvCamera cam(camera::CameraOptions{.device = o.camera});
    Frame f;
    if (Status s = cam.Grab(f); !s) return s.what();
    double mean[3] = {0, 0, 0};
    for (int i = 0; i < kFrameBytes; ++i) mean[i % 3] += f.rgb[i];
    std::cout << "camera: " << cam.Describe() << ", one 64x64 frame grabbed, mean RGB "
              << static_cast<int>(mean[0] * 3 / kFrameBytes) << " "
              << static_cast<int>(mean[1] * 3 / kFrameBytes) << " "
              << static_cast<int>(mean[2] * 3 / kFrameBytes) << "\n";
    return "";
  } catch (const std::exception& e) {
    return e.what();
  }
}

std::string CheckJoystick(const HwOptions& o) {
  try {
    joystick::JoystickTeleop pad(o.joystick);
    std::cout << "joystick: " << pad.Describe() << "\n";
    if (pad.axis_count() < 0) std::cout << "  (not a js device: an event stream)\n";
    TeleopCommand c;
    if (Status s = pad.Poll(c); !s) return s.what();
    return "";
  } catch (const std::exception& e) {
    return e.what();
  }
}

void RunHwCheck(const HwOptions& o) {
  if (o.port.empty() && o.camera.empty() && o.joystick.empty()) {
    throw CliError("hw check: give at least one of --port, --camera, --joystick");
  }
  std::vector<std::string> missing;
  auto check = [&](const std::string& given, const char* what, auto fn) {
    if (given.empty()) return;
    const std::string why = fn(o);
    if (!why.empty()) {
      std::cout << what << ": MISSING: " << why << "\n";
      missing.push_back(std::string(what) + " (" + why + ")");
    }
  };
  check(o.port, "arm", CheckArm);
  check(o.camera, "camera", CheckCamera);
  check(o.joystick, "joystick", CheckJoystick);
  if (!missing.empty()) {
    std::string line = "hw check: missing ";
    for (std::size_t i = 0; i < missing.size(); ++i) line += (i ? "; " : "") + missing[i];
    std::cerr << "bcstation: " << line << "\n";
    ExitCode() = 1;
    return;
  }
  std::cout << "hw check: all given devices found\n";
}

void RunCalibrate(const HwOptions& o) {
  ssc32::Calibration cal = LoadCalibrationOrDefault(o.calibration, false);
  try {
    ssc32::Ssc32Arm arm(ArmOptions(o, cal));
    if (!ssc32::RunCalibrationSession(arm, cal, o.calibration, std::cin, std::cout)) {
      std::cout << "calibration not saved\n";
    }
  } catch (const ssc32::Ssc32Error& e) {
    throw CliError(std::string("calibrate: ") + e.what());
  }
}

void AddPortOptions(CLI::App& cmd, HwOptions& o) {
  cmd.add_option("--baud", o.baud, "SSC-32U baud (its jumpers)")
      ->default_val(9600)
      ->check(CLI::IsMember({9600, 38400, 115200}));
  cmd.add_option("--calibration", o.calibration, "arm calibration JSON");
}

}  // namespace

void AddHwCommands(CLI::App& app) {
  // Options must outlive parsing: CLI11 writes into them and the callbacks read them.
  static HwOptions check_opts;
  static HwOptions cal_opts;
  CLI::App* hw = app.add_subcommand("hw", "Real hardware: check the arm, camera and gamepad");
  hw->require_subcommand(1);
  CLI::App* check = hw->add_subcommand("check", "Open each given device and report what it is");
  check->add_option("--port", check_opts.port, "SSC-32U serial port (/dev/ttyUSB0)");
  check->add_option("--camera", check_opts.camera, "wrist camera: V4L2 index or path")
      ->check(CameraDevice());
  check->add_option("--joystick", check_opts.joystick, "gamepad (/dev/input/js0)");
  AddPortOptions(*check, check_opts);
  check->callback([] { RunHwCheck(check_opts); });

  CLI::App* cal =
      app.add_subcommand("calibrate", "Move one servo at a time and save the arm's calibration");
  cal->add_option("--port", cal_opts.port, "SSC-32U serial port")->required();
  AddPortOptions(*cal, cal_opts);
  cal->get_option("--calibration")->default_val("al5d-calibration.json");
  cal->callback([] { RunCalibrate(cal_opts); });
}

}  // namespace bc::app
