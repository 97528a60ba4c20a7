// `bcstation hw check` and `bcstation calibrate`: the real arm, camera and
// gamepad, opened one by one and reported, before anything is recorded.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "app/cli/cli.hpp"
#include "app/cli/flags.hpp"
#include "app/common/error.hpp"
#include "app/services/rehearsal.hpp"
#include "drivers/joystick/joystick_teleop.hpp"
#include "drivers/opencv_camera/opencv_camera.hpp"
#include "drivers/ssc32/calibration.hpp"
#include "drivers/ssc32/calibration_session.hpp"
#include "drivers/ssc32/ssc32_arm.hpp"

namespace bc::app {
namespace {

struct HwOptions {
  std::string arm = "ssc32";  ///< or rehearsal: the same checks on the simulated board's pty
  std::vector<std::string> wire_faults;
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

constexpr const char* kBaudHow =
    "set 115200 with the board's baud push button or register R4 (SSC-32U User Guide p.34) "
    "and pass --baud 115200";

// One tick's traffic: the QP round trip measured, plus a six-joint group move's
// wire time (10 bits a byte); warns when it leaves little of the 100 ms tick.
void CheckTiming(ssc32::Ssc32Arm& arm, int baud) {
  using Ms = std::chrono::duration<double, std::milli>;
  Ms worst{0};
  ssc32::Pulses pulses{};
  for (int i = 0; i < 3; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    if (!arm.ReadPulses(pulses)) return;
    worst = std::max(worst, Ms(std::chrono::steady_clock::now() - t0));
  }
  const std::string move = "#0P1500#1P1500#2P1500#3P1500#4P1500#5P1500T100\r";
  const double move_ms = move.size() * 10.0 * 1000.0 / baud;
  const double tick_ms = worst.count() + move_ms;
  std::printf(
      "  tick traffic: QP round trip %.1f ms + group move %.1f ms on the wire = %.1f ms "
      "of the %lld ms tick at %d baud\n",
      worst.count(), move_ms, tick_ms, static_cast<long long>(kTickMs), baud);
  if (tick_ms > 0.5 * static_cast<double>(kTickMs)) {
    std::printf(
        "  WARNING: one tick's traffic takes %.0f%% of the tick (plus the USB-serial "
        "chip's latency timer); %s\n",
        100.0 * tick_ms / static_cast<double>(kTickMs), kBaudHow);
  }
}

// R0 (guide p.36-37) and the startup string (p.39): either can drive servos
// at power-up, before anything here has been confirmed.
void CheckPowerUp(ssc32::Ssc32Arm& arm) {
  std::string r0, ss;
  if (Status s = arm.QueryLine("R0", r0); !s) {
    std::cout << "  R0: no answer (" << s.what() << ")\n";
    return;
  }
  const long enable = std::strtol(r0.c_str(), nullptr, 10);
  const bool global_off = (enable & 0x8000) != 0;
  const bool startup = !global_off && (enable & 1) != 0;
  const bool initial = !global_off && (enable & 8) != 0;
  std::cout << "  R0 (enable register) = " << r0 << ": startup string "
            << (startup ? "ENABLED" : "off") << ", initial pulse widths "
            << (initial ? "enabled (servos driven from power-up)" : "off (no pulse at power-up)")
            << "\n";
  if (arm.QueryLine("SS", ss)) std::cout << "  startup string: " << ss << "\n";
  if (startup && ss.size() > 2) {
    std::cout << "  WARNING: the startup string runs at every power-up and may move servos "
                 "before the park pose is confirmed; clear it (SSDEL 255) or disable it in R0\n";
  }
}

// Each check prints what it found and returns "" or why the device is missing.
std::string CheckArm(const HwOptions& o) {
  try {
    const ssc32::Calibration cal = LoadCalibrationOrDefault(o.calibration, true);
    ssc32::Ssc32Arm arm(ArmOptions(o, cal));
    std::cout << "arm: " << arm.Describe() << "\n";
    ssc32::Pulses pulses{};
    if (Status s = arm.ReadPulses(pulses); !s) return "QP read failed: " + s.what();
    std::cout << "  (QP reads the pulse the board sends, its commanded ramp, not the servo's "
                 "angle: a stalled servo reads as arrived)\n";
    for (int j = 0; j < kJointCount; ++j) {
      std::cout << "  " << kJointNames[j] << " channel " << cal.Channel(j) << ": ";
      if (pulses[j] == 0) {
        std::cout << "not driven\n";
      } else {
        std::cout << pulses[j] << " us commanded (" << cal.PulseToAngle(j, pulses[j]) << " rad)\n";
      }
    }
    std::cout << "  park pose: " << ssc32::ParkText(cal) << "\n";
    CheckPowerUp(arm);
    CheckTiming(arm, o.baud);
    bool moving = false;
    if (Status s = arm.QueryMoving(moving); !s) return "Q failed: " + s.what();
    std::cout << "  moving: " << (moving ? "yes" : "no") << "\n";
    return "";
  } catch (const std::exception& e) {
    return e.what();
  }
}

std::string CheckFrame(Camera& cam) {
  Frame f;
  if (Status s = cam.Grab(f); !s) return s.what();
  double mean[3] = {0, 0, 0};
  for (int i = 0; i < kFrameBytes; ++i) mean[i % 3] += f.rgb[i];
  std::cout << "camera: " << cam.Describe() << ", one 64x64 frame grabbed, mean RGB "
            << static_cast<int>(mean[0] * 3 / kFrameBytes) << " "
            << static_cast<int>(mean[1] * 3 / kFrameBytes) << " "
            << static_cast<int>(mean[2] * 3 / kFrameBytes) << "\n";
  return "";
}

std::string CheckCamera(const HwOptions& o) {
  try {
    camera::OpenCvCamera cam(camera::CameraOptions{.device = o.camera});
    return CheckFrame(cam);
  } catch (const std::exception& e) {
    return e.what();
  }
}

/// `--arm rehearsal`: the simulated board on a pty, its port left for the
/// command to open as it opens a real one.
std::unique_ptr<rehearsal::RehearsalRig> RehearsalFor(HwOptions& o, const char* command) {
  if (o.arm != "rehearsal") {
    if (!o.wire_faults.empty())
      throw CliError(std::string(command) + ": --wire-fault needs --arm rehearsal");
    return nullptr;
  }
  if (!o.port.empty())
    throw CliError(std::string(command) + ": --arm rehearsal makes its own port; drop --port");
  RehearsalFlags flags;
  flags.baud = o.baud;
  flags.wire_faults = o.wire_faults;
  // The limp arm rests where this calibration's park pose says (if it has one yet).
  if (!o.calibration.empty() && std::filesystem::exists(o.calibration)) {
    flags.calibration = o.calibration;
  }
  auto rig = OpenRehearsal(flags, /*connect=*/false);
  o.port = rig->board().port();
  std::cout << "rehearsal: a simulated SSC-32U at " << o.baud << " baud on " << o.port << "\n";
  return rig;
}

std::string CheckJoystick(const HwOptions& o) {
  try {
    joystick::JoystickTeleop pad(o.joystick);
    std::cout << "joystick: " << pad.Describe() << "\n";
    if (pad.axis_count() < 0) std::cout << "  (not a js device: an event stream)\n";
    // The default mapping is xpad's: 8 axes, 11 buttons (Bluetooth pads and
    // pads with triggers as buttons number them differently).
    if (pad.axis_count() >= 0 && (pad.axis_count() != 8 || pad.button_count() != 11)) {
      return "reports " + std::to_string(pad.axis_count()) + " axes and " +
             std::to_string(pad.button_count()) +
             " buttons; the default mapping assumes 8 axes and 11 buttons (an Xbox pad on "
             "xpad): map it in a file for console --joystick-config";
    }
    TeleopCommand c;
    if (Status s = pad.Poll(c); !s) return s.what();
    return "";
  } catch (const std::exception& e) {
    return e.what();
  }
}

void RunHwCheck(HwOptions& o) {
  const auto rig = RehearsalFor(o, "hw check");
  if (o.port.empty() && o.camera.empty() && o.joystick.empty()) {
    throw CliError(
        "hw check: give at least one of --port, --camera, --joystick (or --arm rehearsal)");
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
  if (rig && o.camera.empty()) {
    // The rehearsal's wrist camera renders the simulated bench.
    if (const std::string why = CheckFrame(rig->camera()); !why.empty())
      missing.push_back("camera (" + why + ")");
  }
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

void RunCalibrate(HwOptions& o) {
  const auto rig = RehearsalFor(o, "calibrate");
  if (o.port.empty()) throw CliError("calibrate: give --port DEV (or --arm rehearsal)");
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
  cmd.add_option("--arm", o.arm,
                 "ssc32 (the real board on --port) or rehearsal (a simulated SSC-32U on a pty)")
      ->check(CLI::IsMember({"ssc32", "rehearsal"}))
      ->default_val("ssc32");
  cmd.add_option("--wire-fault", o.wire_faults,
                 "rehearsal: lost-reply@S, garbled@S, unplug@S[+D] or brownout@S[+D] (repeatable)")
      ->check(WireFaultSpec());
  cmd.add_option("--baud", o.baud,
                 "SSC-32U baud: 9600 as shipped; set by its push button or register R4")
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
  cal->add_option("--port", cal_opts.port, "SSC-32U serial port");
  AddPortOptions(*cal, cal_opts);
  cal->get_option("--calibration")->default_val("al5d-calibration.json");
  cal->callback([] { RunCalibrate(cal_opts); });
}

}  // namespace bc::app
