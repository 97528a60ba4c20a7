// `bcstation collect --sim ...` records scripted-expert demos in the
// simulator; `bcstation demos show ID --png DIR --sheet FILE.png` writes what
// the camera saw so a person can look at it.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "app/cli.hpp"
#include "app/services.hpp"
#include "drivers/sim/frame_images.hpp"

namespace bc::app {
namespace {

struct CollectArgs {
  std::string db = kDefaultDb;
  bool sim = false;
  int count = 1;
  std::string placement = "alternate";
  std::uint64_t seed = 0;
  bool quiet = false;
};

void RunCollect(const CollectArgs& a) {
  if (!a.sim) {
    throw CliError(
        "collect records the simulated expert and needs --sim; record on the real arm from the "
        "console (bcstation console --arm ssc32 ...)");
  }
  const PlacementPlan plan(a.placement);  // validate before touching the store
  if (a.count < 1) throw CliError("--count must be at least 1");
  db::Store store(a.db);
  int complete = 0;
  const auto demos = CollectSimDemos(store, a.count, plan, a.seed, [&](const CollectProgress& p) {
    if (p.last.status == DemoStatus::kComplete) ++complete;
    if (!a.quiet) {
      std::fprintf(stderr, "\rcollect: %d/%d demos  (demo %lld %s, %d frames, %s)%s", p.done,
                   p.total, static_cast<long long>(p.last.id), p.last.placement.c_str(),
                   p.last.frame_count, std::string(ToString(p.last.status)).c_str(),
                   p.done == p.total ? "\n" : "   ");
    }
  });
  std::printf("recorded %zu demos (%d complete) into %s: ids %lld..%lld\n", demos.size(), complete,
              a.db.c_str(), demos.empty() ? 0LL : static_cast<long long>(demos.front().id),
              demos.empty() ? 0LL : static_cast<long long>(demos.back().id));
  if (complete != static_cast<int>(demos.size())) ExitCode() = 1;
}

struct ShowArgs {
  std::string db = kDefaultDb;
  std::int64_t id = 0;
  std::string png_dir;
  std::string sheet;
  int every = 5;
};

void RunShow(const ShowArgs& a) {
  db::Store store = db::Store::OpenExisting(a.db);
  const DemoInfo info = store.GetDemo(a.id);
  std::printf("demo %lld: %s, %d frames, %.1f Hz, %s, driver %s, seed %llu\n",
              static_cast<long long>(info.id), info.placement.c_str(), info.frame_count,
              info.achieved_hz, std::string(ToString(info.status)).c_str(), info.driver.c_str(),
              static_cast<unsigned long long>(info.seed));
  if (!info.fault.empty()) std::printf("  fault: %s\n", info.fault.c_str());
  const std::vector<FrameRecord> frames = store.LoadFrames(a.id);
  if (!a.png_dir.empty()) {
    std::filesystem::create_directories(a.png_dir);
    for (const FrameRecord& f : frames) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%04d.png", f.index);
      sim::WriteFramePng(f.frame, (std::filesystem::path(a.png_dir) / name).string());
    }
    std::printf("wrote %zu PNGs to %s\n", frames.size(), a.png_dir.c_str());
  }
  if (!a.sheet.empty()) {
    std::vector<Frame> images;
    images.reserve(frames.size());
    for (const FrameRecord& f : frames) images.push_back(f.frame);
    sim::WriteContactSheet(images, a.every, a.sheet);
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
  collect->add_flag("--sim", c->sim, "Use the simulated arm and expert (required)");
  collect->add_option("--count", c->count, "Number of demos")->check(CLI::Range(1, 100000));
  collect
      ->add_option("--placement", c->placement,
                   "left, right, alternate (balanced) or OFFSET in [-1,1]")
      ->default_val("alternate");
  collect->add_option("--seed", c->seed, "Base seed; demo i uses a seed derived from it");
  collect->add_flag("--quiet", c->quiet, "No progress line");
  collect->callback([c] { RunCollect(*c); });

  auto s = std::make_shared<ShowArgs>();
  CLI::App* demos = nullptr;
  try {
    demos = app.get_subcommand("demos");  // made by AddDbCommands (demos list)
  } catch (const CLI::OptionNotFound&) {
    demos = app.add_subcommand("demos", "Recorded demonstrations");
    demos->require_subcommand(1);
  }
  CLI::App* show = demos->add_subcommand("show", "Show one demo; write its frames as PNGs");
  AddDbOption(*show, s->db);
  show->add_option("id", s->id, "Demo id")->required();
  show->add_option("--png", s->png_dir, "Write every frame as DIR/frame_NNNN.png");
  show->add_option("--sheet", s->sheet, "Write a contact sheet of every k-th frame");
  show->add_option("--every", s->every, "k for --sheet")->check(CLI::Range(1, 1000));
  show->callback([s] { RunShow(*s); });
}

}  // namespace bc::app
