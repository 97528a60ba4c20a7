// `bcstation console [--arm sim|ssc32 ...] [--db F]`, and plain `bcstation`.
// Every driver is opened before the terminal is taken over, so a missing
// port, camera or gamepad is a one-line error on a terminal left untouched.
#include <unistd.h>

#include <chrono>
#include <functional>
#include <memory>

#include "app/cli/cli.hpp"
#include "app/cli/flags.hpp"
#include "app/common/error.hpp"
#include "app/console/console_app.hpp"
#include "app/console/curses_ui.hpp"
#include "app/services/rehearsal.hpp"
#include "drivers/joystick/joystick_teleop.hpp"
#include "drivers/opencv_camera/opencv_camera.hpp"
#include "drivers/ssc32/ssc32_arm.hpp"
#include "engine/recorder.hpp"

namespace bc::app {
namespace {

struct ConsoleArgs {
  std::string db = kDefaultDb;
  std::string arm = "sim";
  std::string port;
  int baud = 9600;
  std::string calibration;
  std::string camera = "0";
  std::string joystick;
  std::string joystick_config;
  std::uint64_t seed = 0;
  bool seed_given = false;
  std::vector<std::string> wire_faults;
};

/// A camera that forwards to the rehearsal rig's, which the console's
/// Hardware keeps alive (Hardware::owner).
class RigCamera final : public Camera {
 public:
  explicit RigCamera(rehearsal::RehearsalRig& rig) : rig_(rig) {}
  Status Grab(Frame& out) override { return rig_.camera().Grab(out); }
  std::string Describe() const override { return rig_.camera().Describe(); }

 private:
  rehearsal::RehearsalRig& rig_;
};

/// The console's hardware around an SSC-32U driver (the real board's or the
/// rehearsal's), which the rig worker wraps in an ArmComponent (lifecycle,
/// e-stop latch, reconnect through Ssc32Arm::OnRecover).
std::unique_ptr<console::Hardware> Ssc32Hardware(std::unique_ptr<ssc32::Ssc32Arm> arm,
                                                 std::unique_ptr<Camera> camera,
                                                 const std::string& driver_name) {
  auto hw = std::make_unique<console::Hardware>();
  ssc32::Ssc32Arm* driver = arm.get();  // owned by the rig worker's ArmComponent
  hw->needs_bring_up = [driver] { return driver->NeedsBringUp(); };
  hw->bring_up = [driver](const std::function<bool()>& cancelled) {
    return driver->BringUp(cancelled);
  };
  hw->park_text = ssc32::ParkText(driver->calibration());
  hw->config = "calibration " + driver->calibration().Hash();
  hw->arm = std::move(arm);
  hw->camera = std::move(camera);
  hw->driver = driver_name;
  return hw;
}

/// The rig's driver behind the console, as the real arm's is, with the
/// rig's simulated world placing the plant.
std::unique_ptr<console::Hardware> RehearsalHardware(const ConsoleArgs& a) {
  RehearsalFlags flags;
  flags.baud = a.baud;
  flags.calibration = a.calibration;
  flags.wire_faults = a.wire_faults;
  std::shared_ptr<rehearsal::RehearsalRig> rig = OpenRehearsal(flags);
  auto hw =
      Ssc32Hardware(rig->ReleaseDriver(), std::make_unique<RigCamera>(*rig), kRehearsalDriver);
  rehearsal::RehearsalRig* r = rig.get();
  // The operator's y to "arm by hand near park ...?" stands for having put
  // the limp simulated arm there.
  hw->bring_up = [r, up = std::move(hw->bring_up)](const std::function<bool()>& cancelled) {
    r->RestLimpArmAtPark();
    return up(cancelled);
  };
  hw->place_scene = [r](double offset, std::uint64_t seed, const sim::Bench& bench) {
    r->PlaceScene(offset, seed, bench);
    return r->ConfigJson();
  };
  hw->owner = std::move(rig);
  return hw;
}

void RunConsole(const ConsoleArgs& a) {
  if (a.arm != "sim" && a.arm != "ssc32" && a.arm != "rehearsal") {
    throw CliError("--arm '" + a.arm + "': use sim, ssc32 or rehearsal");
  }
  if (a.arm != "rehearsal" && !a.wire_faults.empty())
    throw CliError("--wire-fault needs --arm rehearsal");
  console::ConsoleOptions options;
  options.db_path = a.db;
  // Sim scenes differ from session to session unless a seed is given; each
  // demo and trial stores the seed it used either way.
  options.seed = a.seed_given ? a.seed : static_cast<std::uint64_t>(UnixMsNow());
  try {
    if (a.arm == "rehearsal") options.hardware = RehearsalHardware(a);
    if (a.arm == "ssc32") {
      if (a.port.empty()) throw CliError("--arm ssc32 needs --port DEV");
      ssc32::Ssc32Options so;
      so.port = a.port;
      so.baud = a.baud;
      if (!a.calibration.empty()) so.calibration = ssc32::Calibration::Load(a.calibration);
      auto arm =
          std::make_unique<ssc32::Ssc32Arm>(std::move(so));  // the port first, then the camera
      camera::CameraOptions co;
      co.device = a.camera;
      options.hardware =
          Ssc32Hardware(std::move(arm), std::make_unique<camera::OpenCvCamera>(co), "ssc32");
    }
    if (!a.joystick.empty()) {
      options.gamepad = std::make_unique<joystick::JoystickTeleop>(
          a.joystick, a.joystick_config.empty()
                          ? joystick::JoystickConfig::XboxDefaults()
                          : joystick::JoystickConfig::Load(a.joystick_config));
    }
  } catch (const CliError&) {
    throw;
  } catch (const std::exception& e) {
    throw CliError(e.what());
  }
  if (isatty(STDIN_FILENO) == 0 || isatty(STDOUT_FILENO) == 0) {
    throw CliError("the console needs a terminal (run a subcommand for scripts; see --help)");
  }
  console::ConsoleApp app(std::move(options));
  // A quit forced by Ctrl-C over the quit question exits 130 (interrupted).
  if (const int status = console::RunCursesConsole(app); status != 0) ExitCode() = status;
}

}  // namespace

void AddConsoleCommand(CLI::App& app) {
  auto a = std::make_shared<ConsoleArgs>();
  CLI::App* c = app.add_subcommand("console", "The operator console (ncurses)");
  AddDbOption(*c, a->db);
  c->add_option("--arm", a->arm,
                "sim, ssc32 (the real arm on --port) or rehearsal (the real SSC-32U driver over "
                "a pty to the simulated board)")
      ->default_val("sim");
  c->add_option("--wire-fault", a->wire_faults,
                "rehearsal: lost-reply@S, garbled@S, unplug@S[+D] or brownout@S[+D] (repeatable)")
      ->check(WireFaultSpec());
  c->add_option("--port", a->port, "SSC-32U serial port (with --arm ssc32)");
  c->add_option("--baud", a->baud, "SSC-32U baud rate")
      ->check(CLI::IsMember({9600, 38400, 115200}));
  c->add_option("--calibration", a->calibration, "Servo calibration file (JSON)");
  c->add_option("--camera", a->camera, "Wrist camera: V4L2 index, device or video file")
      ->check(CameraDevice());
  c->add_option("--joystick", a->joystick, "Gamepad device (/dev/input/jsN)");
  c->add_option("--joystick-config", a->joystick_config, "Gamepad mapping (JSON)");
  c->add_option("--seed", a->seed, "Base seed of the simulated scenes")
      ->check(Seed())
      ->each([a](const std::string&) { a->seed_given = true; });
  c->callback([a] { RunConsole(*a); });
}

void RunDefaultConsole() { RunConsole(ConsoleArgs{}); }

}  // namespace bc::app
