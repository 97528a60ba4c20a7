// `bcstation demos list`, `demos exclude ID --reason TEXT`, `demos include ID`:
// the demonstrations and the operator's exclusions (`demos show` is in
// collect.cpp).
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "app/cli/cli.hpp"
#include "app/cli/flags.hpp"
#include "app/common/error.hpp"
#include "app/common/progress.hpp"
#include "db/store.hpp"
#include "reports/escape.hpp"

namespace bc::app {
namespace {

/// "10.0 Hz" on the wall clock, "virtual" for the simulator's own clock
/// (it runs as fast as it computes; its rate says nothing).
std::string RateText(const DemoInfo& d) {
  if (d.clock == "virtual") return "virtual";
  char buf[24];
  std::snprintf(buf, sizeof buf, "%5.1f Hz", d.achieved_hz);
  return buf;
}

/// The loop's timing of a wall-clock demo ("3 late ticks, worst tick 180 ms").
std::string TimingText(const DemoInfo& d) {
  return d.clock == "wall" ? LoopTiming(d.late_ticks, d.worst_period_ms) : "";
}

void ListDemos(const db::Store& store) {
  for (const DemoInfo& d : store.ListDemos()) {
    const bool interrupted = d.status == DemoStatus::kRecording && !db::WriterAlive(d.writer_pid);
    char line[200];
    std::snprintf(line, sizeof line, "%6lld  %-6s  %5d frames  %8s  %-11s  %s  %-12s",
                  static_cast<long long>(d.id), reports::TerminalText(d.placement).c_str(),
                  d.frame_count, RateText(d).c_str(),
                  interrupted ? "interrupted" : ToString(d.status).data(),
                  LocalTime(d.started_ms).c_str(),
                  d.source.empty() ? "-" : reports::TerminalText(d.source).c_str());
    std::string tail;
    if (const std::string t = TimingText(d); !t.empty()) tail += "  " + t;
    // Where it came from: an imported demo says so, whatever its file claimed.
    if (d.imported) tail += "  imported";
    if (d.excluded) tail += "  EXCLUDED: " + reports::TerminalText(d.excluded->reason);
    std::string text = line + tail;
    text.erase(text.find_last_not_of(' ') + 1);
    std::cout << text << "\n";
  }
}

struct ExcludeArgs {
  std::string db = kDefaultDb;
  std::int64_t id = 0;
  std::string reason;
};

}  // namespace

void AddDemosCommands(CLI::App& app) {
  auto* demos = app.add_subcommand("demos", "Recorded demonstrations");
  demos->require_subcommand(1);
  auto* list = demos->add_subcommand(
      "list",
      "One line per demo: id, placement, frames, rate (\"virtual\": the simulator's clock), "
      "status (\"interrupted\" = recording by a process that is gone), start (local time), who "
      "drove it (sim operator, keyboard, gamepad, file), on the wall clock its late ticks and "
      "worst tick, \"imported\", and \"EXCLUDED: why\"");
  auto list_db = std::make_shared<std::string>();
  AddDbOption(*list, *list_db);
  list->callback([list_db] { ListDemos(db::Store::OpenReadOnly(*list_db)); });

  auto x = std::make_shared<ExcludeArgs>();
  auto* exclude = demos->add_subcommand(
      "exclude",
      "Leave a demo out of training, new experiments' pools and exports, saying why; it is "
      "kept, listed as excluded, and `demos include` takes it back");
  AddDbOption(*exclude, x->db);
  exclude->add_option("id", x->id, "Demo id")->required()->check(RecordId());
  exclude->add_option("--reason", x->reason, "Why, one line (\"never closed while centred\")")
      ->required();
  exclude->callback([x] {
    if (x->reason.find_first_not_of(" \t\r\n") == std::string::npos) {
      throw CliError("--reason: say why the demo is excluded (not empty)");
    }
    db::Store store = db::Store::OpenForWriting(x->db, db::Store::IfMissing::kRefuse);
    const DemoInfo d = store.ExcludeDemo(x->id, x->reason);
    std::cout << "demo " << d.id << " excluded: " << reports::TerminalText(d.excluded->reason)
              << "\n";
  });

  auto in = std::make_shared<ExcludeArgs>();
  auto* include = demos->add_subcommand(
      "include", "Take an excluded demo back: training and new pools may use it again");
  AddDbOption(*include, in->db);
  include->add_option("id", in->id, "Demo id")->required()->check(RecordId());
  include->callback([in] {
    db::Store store = db::Store::OpenForWriting(in->db, db::Store::IfMissing::kRefuse);
    const DemoInfo d = store.IncludeDemo(in->id);
    std::cout << "demo " << d.id << " included again\n";
  });
}

}  // namespace bc::app
