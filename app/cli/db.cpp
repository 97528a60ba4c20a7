// `bcstation db check` and `db migrate`.
#include <cstdio>
#include <ctime>
#include <iostream>
#include <map>
#include <memory>
#include <string>

#include "app/cli/cli.hpp"
#include "app/cli/flags.hpp"
#include "app/common/progress.hpp"
#include "app/sweep/rules.hpp"
#include "db/schema.hpp"
#include "db/store.hpp"
#include "engine/recorder.hpp"
#include "reports/escape.hpp"

namespace bc::app {
namespace {

std::string Census(const std::map<std::string, int>& counts) {
  std::string out;
  for (const auto& [name, n] : counts) {
    if (!out.empty()) out += ", ";
    out += reports::TerminalText(name) + " " + std::to_string(n);  // a stored placement
  }
  return out.empty() ? "none" : out;
}

std::string CellLine(const db::ExperimentCell& c) {
  return "experiment " + std::to_string(c.experiment_id) + " cell " + std::to_string(c.number) +
         " (" + std::to_string(c.demo_count) + " demos " + std::string(ToString(c.rep)) + " seed " +
         std::to_string(c.seed) + ")";
}

void PrintCheck(const std::string& path, const db::CheckReport& r) {
  std::cout << "store: " << path << " (schema " << db::kSchemaVersion << ")\n"
            << "integrity_check: " << r.integrity << "\n"
            << "foreign_key_check: "
            << (r.foreign_key_violations == 0
                    ? "ok"
                    : std::to_string(r.foreign_key_violations) + " violations")
            << "\n"
            << "demos: " << r.demos << " (" << Census(r.demos_by_status) << "), by placement ("
            << Census(r.demos_by_placement) << "), frames " << r.frames << "\n"
            << "models: " << r.models << "\n"
            << "trials: " << r.trials << " (" << Census(r.trials_by_outcome) << ")\n"
            << "experiments: " << r.experiments << ", cells " << r.cells << " ("
            << Census(r.cells_by_status) << ")\n";
  if (r.unverified_frames > 0) {
    std::cout << "frames without checksum: " << r.unverified_frames
              << " (stored before schema 2, not verified)\n";
  }
  for (const db::ExperimentCell& c : r.claimed_cells) {
    std::cout << "claimed: " << CellLine(c) << " by pid " << c.holder_pid << " on "
              << reports::TerminalText(c.holder_host) << ", heartbeat "
              << Duration((UnixMsNow() - c.heartbeat_ms) / 1000.0) << " ago\n";
  }
  for (const db::ExperimentCell& c : r.stale_claims) {
    std::cout << "stale claim: " << CellLine(c) << " by pid " << c.holder_pid << " on "
              << reports::TerminalText(c.holder_host)
              << " (holder gone); the next run of the experiment takes it over\n";
  }
  for (const DemoInfo& d : r.interrupted_demos) {
    std::cout << "cut short: demo " << d.id << " interrupted (status recording, writer "
              << d.writer_pid << " gone), " << d.frame_count << " frames kept\n";
  }
  for (const DemoInfo& d : r.cut_short_demos) {
    std::cout << "cut short: demo " << d.id << " ended by a fault ("
              << reports::TerminalText(d.fault) << "), " << d.frame_count << " frames kept\n";
  }
  for (const TrialInfo& t : r.interrupted_trials) {
    std::cout << "cut short: trial " << t.id << " interrupted (outcome running, writer "
              << t.writer_pid << " gone), " << t.step_count << " steps kept\n";
  }
  for (const TrialInfo& t : r.cut_short_trials) {
    const bool counted = IsScored(t.outcome);
    std::cout << "cut short: trial " << t.id << " "
              << (counted ? ToString(t.reason) : ToString(t.outcome)) << " ("
              << reports::TerminalText(StopDescription(t)) << "), " << t.step_count << " steps kept"
              << (counted ? "" : ", not counted in k/n") << "\n";
  }
  for (const DemoInfo& d : r.excluded_demos) {
    std::cout << "excluded: demo " << d.id << " (" << reports::TerminalText(d.placement) << ", "
              << ToString(d.status) << ") since " << LocalTime(d.excluded->at_ms) << ": "
              << reports::TerminalText(d.excluded->reason) << "\n";
  }
  // Sound records whose 10 Hz loop ran late: listed, not problems.
  for (const DemoInfo& d : r.late_demos) {
    std::cout << "late: demo " << d.id << ": " << LoopTiming(d.late_ticks, d.worst_period_ms)
              << "\n";
  }
  for (const TrialInfo& t : r.late_trials) {
    std::cout << "late: trial " << t.id << ": "
              << LoopTiming(t.late_ticks.value_or(0), t.worst_period_ms) << "\n";
  }
  for (const std::string& p : r.problems) {
    std::cout << "problem: " << reports::TerminalText(p) << "\n";  // may quote stored text
  }
  std::cout << (r.healthy ? "healthy"
                          : "unhealthy: " + std::to_string(r.problems.size()) + " problem(s)")
            << "\n";
}

}  // namespace

void AddDbCommands(CLI::App& app) {
  auto* db_cmd = app.add_subcommand("db", "Store maintenance");
  db_cmd->require_subcommand(1);
  auto* check = db_cmd->add_subcommand(
      "check",
      "Integrity and foreign-key checks, record counts, cut-short demos and trials, and those "
      "whose loop ran late. Exit 1 when the file has problems; cut-short and late records are "
      "listed but are not problems.");
  // shared_ptr: the option writes the path and the callback reads it; both
  // live as long as the CLI::App, which outlives this function.
  auto check_db = std::make_shared<std::string>();
  AddDbOption(*check, *check_db);
  check->callback([check_db] {
    const db::Store store = db::Store::OpenReadOnly(*check_db);
    const SweepRules rules;
    const db::CheckReport report = store.Check(&rules);
    PrintCheck(store.path(), report);
    if (const std::optional<db::ShardInfo> shard = store.GetShardInfo()) {
      std::cout << "shard: of experiment " << shard->experiment_id << " of "
                << reports::TerminalText(shard->main_path) << ", made on "
                << reports::TerminalText(shard->host) << " (its demos' frames are there)\n";
    }
    if (!report.healthy) ExitCode() = 1;
  });
  auto* migrate = db_cmd->add_subcommand(
      "migrate", "Upgrade a store to this bcstation's schema (recording commands do it too)");
  auto migrate_db = std::make_shared<std::string>();
  AddDbOption(*migrate, *migrate_db);
  migrate->callback([migrate_db] {
    const db::Store store = db::Store::OpenForWriting(*migrate_db, db::Store::IfMissing::kRefuse);
    std::cout << "store: " << store.path() << " (schema " << db::kSchemaVersion << ")\n";
  });

}

}  // namespace bc::app
