// `bcstation trials list [--experiment ID]` and `trials show ID [--csv]`: the
// stored trials, one line each or every step of one.
#include <cstdio>
#include <memory>

#include "app/cli/cli.hpp"
#include "app/cli/flags.hpp"
#include "app/common/progress.hpp"
#include "db/store.hpp"
#include "reports/escape.hpp"
#include "reports/format.hpp"

namespace bc::app {
namespace {

struct TrialsArgs {
  std::string db = kDefaultDb;
  std::int64_t id = 0;
  std::int64_t experiment = 0;
  bool csv = false;
};

void RunTrialsList(const TrialsArgs& a) {
  db::Store store = db::Store::OpenReadOnly(a.db);
  std::optional<std::int64_t> experiment;
  if (a.experiment > 0) experiment = a.experiment;
  const auto trials = store.ListTrials(experiment);
  if (trials.empty()) {
    std::printf("no trials in %s\n", a.db.c_str());
    return;
  }
  std::printf("%5s %6s %-8s %6s %5s %-10s  %-8s %-16s %-8s  %s\n", "id", "model", "placement",
              "steps", "close", "at", "outcome", "reason", "scorer", "loop");
  for (const TrialInfo& t : trials) {
    // The loop's timing on the wall clock (the arm, or the sim in real time);
    // a virtual clock is never late.
    const std::string loop =
        t.clock == "wall" ? LoopTiming(t.late_ticks.value_or(0), t.worst_period_ms) : "";
    std::printf("%5lld %6lld %-8s %6d %5zu %-10s  %-8s %-16s %-8s  %s\n",
                static_cast<long long>(t.id), static_cast<long long>(t.model_id),
                reports::TerminalText(t.placement).c_str(), t.step_count, t.closures.size(),
                ClosureTimes(t).c_str(), std::string(ToString(t.outcome)).c_str(),
                std::string(ToString(t.reason)).c_str(), reports::TerminalText(t.scorer).c_str(),
                loop.c_str());
  }
}

// "dx +8.0 px, dy -0.5 px, 100% in view; largest settle step 0.050 rad (base,
// on the servo horns)".
std::string JudgementText(const ClosureJudgement& j) {
  char buf[160];
  std::string out;
  if (j.dx_px && j.dy_px && j.visible) {
    std::snprintf(buf, sizeof buf, "dx %+.1f px, dy %+.1f px, %.0f%% in view; ", *j.dx_px, *j.dy_px,
                  100 * *j.visible);
    out += buf;
  }
  if (j.settle_step_rad && j.settle_joint) {
    std::snprintf(buf, sizeof buf, "largest settle step %.3f rad (%s, on the %s)",
                  *j.settle_step_rad, kJointNames[*j.settle_joint].data(),
                  j.settled_on == SettleOn::kHorns ? "servo horns" : "commanded angles");
    out += buf;
  } else {
    out += "closed before the settle window was complete";
  }
  return out;
}

void RunTrialsShow(const TrialsArgs& a) {
  db::Store store = db::Store::OpenReadOnly(a.db);
  const TrialInfo t = store.GetTrial(a.id);
  const auto steps = store.LoadTrialSteps(a.id);
  if (!a.csv) {
    std::printf(
        "trial %lld: model %lld, %s, %s, %d steps, closures %zu at %s -> %s %s (scored %s)\n",
        static_cast<long long>(t.id), static_cast<long long>(t.model_id),
        reports::TerminalText(t.placement).c_str(), reports::TerminalText(t.driver).c_str(),
        t.step_count, t.closures.size(), ClosureTimes(t).c_str(),
        std::string(ToString(t.outcome)).c_str(), std::string(ToString(t.reason)).c_str(),
        reports::TerminalText(t.scorer).c_str());
    if (!t.fault.empty()) std::printf("  fault: %s\n", reports::TerminalText(t.fault).c_str());
    if (t.rule) std::printf("  rule: %s\n", reports::RuleText(*t.rule).c_str());
    if (t.judgement) std::printf("  at the closure: %s\n", JudgementText(*t.judgement).c_str());
  }
  const char* sep = a.csv ? "," : " ";
  std::printf("step%st_ms", sep);
  for (const auto& n : kJointNames) std::printf("%s%s", sep, n.data());
  for (const auto& n : kJointNames) std::printf("%scmd_%s", sep, n.data());
  std::printf("%scentre_x%scentre_y%svisible", sep, sep, sep);
  for (const auto& n : kJointNames) std::printf("%shorn_%s", sep, n.data());
  std::printf("\n");
  for (const TrialStep& s : steps) {
    std::printf("%d%s%lld", s.index, sep, static_cast<long long>(s.t_ms));
    for (double v : s.joints) std::printf("%s%.4f", sep, v);
    for (double v : s.command) std::printf("%s%.4f", sep, v);
    if (s.truth) {
      std::printf("%s%.2f%s%.2f%s%.3f", sep, s.truth->centre_x, sep, s.truth->centre_y, sep,
                  s.truth->visible);
    } else {
      std::printf("%s%s%s", sep, sep, sep);
    }
    for (int j = 0; j < kJointCount; ++j) {
      if (s.truth && s.truth->horns) {
        std::printf("%s%.4f", sep, (*s.truth->horns)[j]);
      } else {
        std::printf("%s", sep);
      }
    }
    std::printf("\n");
  }
}

}  // namespace

void AddTrialsCommands(CLI::App& app) {
  // Shared with the callbacks, which CLI11 keeps until parsing is done.
  auto a = std::make_shared<TrialsArgs>();
  CLI::App* trials = app.add_subcommand("trials", "Stored trials");
  trials->require_subcommand(1);
  CLI::App* list = trials->add_subcommand(
      "list", "One line per trial; on the wall clock, its late ticks and worst tick");
  AddDbOption(*list, a->db);
  list->add_option("--experiment", a->experiment, "Only this experiment's trials")
      ->check(RecordId());
  list->callback([a] { RunTrialsList(*a); });
  CLI::App* show = trials->add_subcommand("show", "Every step of one trial");
  AddDbOption(*show, a->db);
  show->add_option("id", a->id, "Trial id")->required()->check(RecordId());
  show->add_flag("--csv", a->csv, "CSV output");
  show->callback([a] { RunTrialsShow(*a); });
}

}  // namespace bc::app
