// `bcstation demos replay ID --arm sim|rehearsal|ssc32`: a stored demo's
// joint trajectory sent back at 10 Hz through the SafetyClamp, with the stop
// live (Ctrl-C), recorded as a replay linked to the demo and compared with it.
#include "app/services/replay.hpp"

#include <cstdio>
#include <iostream>
#include <memory>

#include "app/cli/cli.hpp"
#include "app/cli/flags.hpp"
#include "app/common/error.hpp"
#include "app/common/interrupt.hpp"
#include "drivers/opencv_camera/opencv_camera.hpp"
#include "drivers/ssc32/ssc32_arm.hpp"

namespace bc::app {
namespace {

struct ReplayArgs {
  std::string db = kDefaultDb;
  std::int64_t id = 0;
  std::string arm = "sim";
  std::string port;
  std::string camera = "0";
  std::optional<std::uint64_t> seed;
  RehearsalFlags rehearsal;  ///< --baud, --wire-fault, --calibration
};

void RunReplay(const ReplayArgs& a) {
  db::Store store = db::Store::OpenForWriting(a.db, db::Store::IfMissing::kRefuse);
  // A demo that cannot be replayed is refused before any device opens.
  const ReplayableDemo demo = LoadReplayable(store, a.id);
  const std::atomic<bool>& interrupted = InstallInterruptFlag();
  if (a.arm != "rehearsal" && !a.rehearsal.wire_faults.empty()) {
    throw CliError("--wire-fault needs --arm rehearsal");
  }
  ReplayReport r;
  if (a.arm == "sim") {
    r = ReplayInSim(store, demo, a.seed, &interrupted);
  } else if (a.arm == "rehearsal") {
    const auto rig = OpenRehearsal(a.rehearsal);
    std::printf("%s\n", rig->Describe().c_str());
    r = ReplayInRehearsal(
        store, *rig, demo, a.seed, [](const std::string& l) { std::printf("  %s\n", l.c_str()); },
        &interrupted);
    for (const std::string& e : rig->board().Events()) std::printf("  wire: %s\n", e.c_str());
  } else {
    if (a.port.empty()) throw CliError("--arm ssc32 needs --port DEV");
    if (a.seed) throw CliError("--seed draws a simulated scene; the real arm has its own");
    std::unique_ptr<ssc32::Ssc32Arm> arm;
    std::unique_ptr<camera::OpenCvCamera> cam;
    try {
      ssc32::Ssc32Options so;
      so.port = a.port;
      so.baud = a.rehearsal.baud;
      if (!a.rehearsal.calibration.empty()) {
        so.calibration = ssc32::Calibration::Load(a.rehearsal.calibration);
      }
      arm = std::make_unique<ssc32::Ssc32Arm>(std::move(so));
      cam = std::make_unique<camera::OpenCvCamera>(camera::CameraOptions{.device = a.camera});
    } catch (const std::exception& e) {
      throw CliError(std::string("replay: ") + e.what());
    }
    if (arm->NeedsBringUp()) {
      throw CliError(
          "replay: servos without a pulse; bring the arm up from the console (Home) first, "
          "so that no first move happens unannounced");
    }
    std::printf("replaying on %s\n", arm->Describe().c_str());
    r = ReplayOnArm(store, demo, *arm, *cam, "ssc32", "calibration " + arm->calibration().Hash(),
                    {}, &interrupted);
  }
  std::fputs(RenderReplayReport(r).c_str(), stdout);
  if (r.info.status != "complete") ExitCode() = interrupted ? 130 : 1;
}

}  // namespace

void AddReplayCommand(CLI::App& app) {
  auto a = std::make_shared<ReplayArgs>();
  CLI::App* demos = app.get_subcommand("demos");
  CLI::App* replay = demos->add_subcommand(
      "replay",
      "Send a stored demo's joints back to an arm at 10 Hz through the safety clamp (Ctrl-C "
      "stops it), record what the camera sees as a replay of the demo, and report how closely "
      "it reproduced the demo");
  AddDbOption(*replay, a->db);
  replay->add_option("id", a->id, "Demo id")->required()->check(RecordId());
  replay
      ->add_option("--arm", a->arm,
                   "sim (virtual clock), rehearsal (the real driver over a pty to the simulated "
                   "board, wall clock) or ssc32 (the real arm on --port)")
      ->check(CLI::IsMember({"sim", "rehearsal", "ssc32"}))
      ->default_val("sim");
  replay->add_option("--port", a->port, "ssc32: the SSC-32U's serial port");
  replay->add_option("--camera", a->camera, "ssc32: the wrist camera")->check(CameraDevice());
  replay
      ->add_option_function<std::uint64_t>(
          "--seed", [a](const std::uint64_t& s) { a->seed = s; },
          "sim, rehearsal: a fresh draw of the demo's scene (default: the demo's own)")
      ->check(Seed());
  AddRehearsalOptions(*replay, a->rehearsal);
  replay->callback([a] { RunReplay(*a); });
}

}  // namespace bc::app
