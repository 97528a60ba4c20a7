// `bcstation collect --sim ...` records scripted-expert demos in the
// simulator; `bcstation demos show ID --png DIR --sheet FILE.png` writes what
// the camera saw so a person can look at it.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "app/cli/cli.hpp"
#include "app/cli/flags.hpp"
#include "app/common/error.hpp"
#include "app/common/inputs.hpp"
#include "app/common/interrupt.hpp"
#include "app/common/limits.hpp"
#include "app/common/output_file.hpp"
#include "app/common/progress.hpp"
#include "app/services/recording.hpp"
#include "app/services/rehearsal.hpp"
#include "drivers/sim/frame_images.hpp"
#include "reports/escape.hpp"

namespace bc::app {
namespace {

struct CollectArgs {
  std::string db = kDefaultDb;
  ArmChoice arm;
  int count = 1;
  std::string placement = "alternate";
  std::uint64_t seed = 0;
  std::string bench = "bench:1";  ///< a fixed bench unless randomised scenes are asked for
  int camera_latency_ms = 0;
  std::string sim_operator = "human-like";
  bool quiet = false;
};

void RunCollect(CollectArgs& a) {
  RequireArm(a.arm, "collect",
             "collect records the simulated operator; record on the real arm from the console "
             "(bcstation console --arm ssc32 ...)");
  // Parsed before the store is touched.
  const PlacementPlan plan = ParsePlacementPlan(a.placement);
  const sim::Bench bench = ParseBench(a.bench);
  const sim::SimOperator op = *sim::ParseSimOperator(a.sim_operator);
  if (a.count < 1) throw CliError("--count must be at least 1");
  std::unique_ptr<rehearsal::RehearsalRig> rig;
  if (a.arm.rehearsing()) {
    a.arm.rehearsal.camera_latency_ms = a.camera_latency_ms;
    rig = OpenRehearsal(a.arm.rehearsal);
    std::printf("%s\n", rig->Describe().c_str());
  }
  db::Store store = db::Store::OpenForWriting(a.db);
  int complete = 0;
  ProgressLine line(!a.quiet && !rig);
  const auto report = [&](const CollectProgress& p) {
    if (p.last.status == DemoStatus::kComplete) ++complete;
    char buf[200];
    std::snprintf(buf, sizeof buf, "collect: %d/%d demos  (demo %lld %s, %d frames, %s)", p.done,
                  p.total, static_cast<long long>(p.last.id), p.last.placement.c_str(),
                  p.last.frame_count, std::string(ToString(p.last.status)).c_str());
    if (rig) {
      // The wall clock's record of the demo: how many ticks came late.
      std::printf("%s  late ticks %d, worst period %.1f ms\n", buf, p.last.late_ticks,
                  p.last.worst_period_ms.value_or(0.0));
      if (!p.last.fault.empty()) std::printf("  fault: %s\n", p.last.fault.c_str());
      std::fflush(stdout);
    } else {
      line.Update(buf, p.done == p.total, static_cast<double>(p.done) / std::max(1, p.total));
    }
  };
  std::vector<DemoInfo> demos;
  std::string failed;
  if (rig) {
    const std::atomic<bool>& interrupted = InstallInterruptFlag();
    demos = CollectRehearsalDemos(
        store, *rig, a.count, plan, a.seed, report, &interrupted, bench, op,
        [](const std::string& l) { std::printf("  %s\n", l.c_str()); }, &failed);
    for (const std::string& e : rig->board().Events()) std::printf("  wire: %s\n", e.c_str());
  } else {
    demos = CollectSimDemos(store, a.count, plan, a.seed, report, nullptr, bench,
                            a.camera_latency_ms, op);
  }
  line.Done();
  std::printf("recorded %zu demos (%d complete) into %s: ids %lld..%lld\n", demos.size(), complete,
              a.db.c_str(), demos.empty() ? 0LL : static_cast<long long>(demos.front().id),
              demos.empty() ? 0LL : static_cast<long long>(demos.back().id));
  if (!failed.empty()) std::fprintf(stderr, "bcstation: collect: %s\n", failed.c_str());
  if (complete != a.count) ExitCode() = 1;
}

struct ShowArgs {
  std::string db = kDefaultDb;
  std::int64_t id = 0;
  std::string png_dir;
  std::string sheet;
  int every = 5;
  bool force = false;  ///< replace existing PNGs / sheet
};

/// --png DIR: a folder (made when missing), never reached through a symlink.
void CheckPngFolder(const std::string& dir) {
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::symlink_status(dir, ec);
  if (std::filesystem::is_symlink(st)) {
    throw CliError(dir + ": is a symlink; refusing to write through it (name the real folder)");
  }
  if (std::filesystem::exists(st) && !std::filesystem::is_directory(st)) {
    throw CliError(dir + ": is not a folder");
  }
}

void RunShow(const ShowArgs& a) {
  // Every target is checked before anything is written, so a refusal changes nothing.
  const OutputPolicy policy{a.force, a.db};
  if (!a.sheet.empty()) CheckOutputTarget(a.sheet, policy);
  if (!a.png_dir.empty()) CheckPngFolder(a.png_dir);
  db::Store store = db::Store::OpenReadOnly(a.db);
  const DemoInfo info = store.GetDemo(a.id);
  const std::vector<FrameRecord> frames = store.LoadFrames(a.id);
  std::vector<std::string> pngs;
  if (!a.png_dir.empty()) {
    for (const FrameRecord& f : frames) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%04d.png", f.index);
      pngs.push_back((std::filesystem::path(a.png_dir) / name).string());
      CheckOutputTarget(pngs.back(), policy);
    }
  }
  std::printf("demo %lld: %s, %d frames, %.1f Hz, %s, driver %s, seed %llu\n",
              static_cast<long long>(info.id), reports::TerminalText(info.placement).c_str(),
              info.frame_count, info.achieved_hz, std::string(ToString(info.status)).c_str(),
              reports::TerminalText(info.driver).c_str(),
              static_cast<unsigned long long>(info.seed));
  if (!info.fault.empty()) std::printf("  fault: %s\n", reports::TerminalText(info.fault).c_str());
  if (!a.png_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(a.png_dir, ec);
    if (ec) throw CliError(a.png_dir + ": cannot make the folder (" + ec.message() + ")");
    for (std::size_t i = 0; i < frames.size(); ++i) {
      WriteOutputFile(pngs[i], sim::EncodeFramePng(frames[i].frame), policy);
    }
    std::printf("wrote %zu PNGs to %s\n", frames.size(), a.png_dir.c_str());
  }
  if (!a.sheet.empty()) {
    std::vector<Frame> images;
    images.reserve(frames.size());
    for (const FrameRecord& f : frames) images.push_back(f.frame);
    std::vector<std::uint8_t> png;
    try {
      png = sim::EncodeContactSheet(images, a.every);
    } catch (const std::runtime_error& e) {
      throw CliError(a.sheet + ": " + e.what());
    }
    WriteOutputFile(a.sheet, png, policy);
    std::printf("wrote contact sheet (every %d frames) to %s\n", a.every, a.sheet.c_str());
  }
  if (a.png_dir.empty() && a.sheet.empty()) {
    for (const FrameRecord& f : frames) {
      std::printf("%4d %6lld ms  joints", f.index, static_cast<long long>(f.t_ms));
      for (double j : f.joints) std::printf(" %+.3f", j);
      std::printf("  cmd");
      for (double v : f.command.velocity) std::printf(" %+.2f", v);
      std::printf("  buttons %u\n", f.command.buttons);
    }
  }
}

}  // namespace

void AddCollectCommand(CLI::App& app) {
  // Shared with the callbacks, which CLI11 keeps until parsing is done.
  auto c = std::make_shared<CollectArgs>();
  CLI::App* collect = app.add_subcommand("collect", "Record demonstrations of the scripted expert");
  AddDbOption(*collect, c->db);
  collect->add_flag("--sim", c->arm.sim, "In the simulator on a virtual clock (= --arm sim)");
  AddArmOptions(*collect, c->arm);
  collect->add_option("--count", c->count, "Number of demos")
      ->check(IntIn(1, kMaxDemos, kMaxDemosWhy));
  collect
      ->add_option("--placement", c->placement,
                   "left, right, alternate (balanced) or OFFSET in [-1,1]")
      ->default_val("alternate");
  collect->add_option("--seed", c->seed, "Base seed; demo i uses a seed derived from it")
      ->check(Seed());
  collect
      ->add_option("--bench", c->bench,
                   "bench:SEED (one fixed bench) or randomised (a new plant and light per "
                   "episode)")
      ->default_val("bench:1");
  collect
      ->add_option("--camera-latency", c->camera_latency_ms,
                   "ms the sim camera's frame lags the arm, 0..100 (100: one tick; default 0)")
      ->check(IntIn(0, 100));
  collect
      ->add_option("--operator", c->sim_operator,
                   "human-like (default) or scripted (the earlier scripted expert)")
      ->check(SimOperatorName());
  collect->add_flag("--quiet", c->quiet, "No progress line");
  collect->callback([c] { RunCollect(*c); });

  auto s = std::make_shared<ShowArgs>();
  CLI::App* demos = nullptr;
  try {
    demos = app.get_subcommand("demos");  // made by AddDemosCommands (demos list)
  } catch (const CLI::OptionNotFound&) {
    demos = app.add_subcommand("demos", "Recorded demonstrations");
    demos->require_subcommand(1);
  }
  CLI::App* show = demos->add_subcommand("show", "Show one demo; write its frames as PNGs");
  AddDbOption(*show, s->db);
  show->add_option("id", s->id, "Demo id")->required()->check(RecordId());
  show->add_option("--png", s->png_dir, "Write every frame as DIR/frame_NNNN.png");
  show->add_option("--sheet", s->sheet, "Write a contact sheet of every k-th frame");
  show->add_option("--every", s->every, "k for --sheet")->check(IntIn(1, 1000));
  show->add_flag("--force", s->force, "Replace existing PNGs and sheet");
  show->callback([s] { RunShow(*s); });
}

}  // namespace bc::app
