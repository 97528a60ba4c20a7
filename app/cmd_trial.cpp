// `bcstation trial --model ID --sim [--placement P] [--count N]` and
// `bcstation report [--experiment ID] --format F [-o FILE]` and
// `bcstation report --figure KIND --format pgfplots|svg|png [-o FILE]`.
#include <cstdio>
#include <memory>

#include "app/bench_choice.hpp"
#include "app/card.hpp"
#include "app/cli.hpp"
#include "app/interrupt.hpp"
#include "app/output_file.hpp"
#include "app/services.hpp"
#include "reports/card.hpp"
#include "reports/escape.hpp"
#include "reports/figure.hpp"
#include "reports/format.hpp"

namespace bc::app {
namespace {

struct TrialArgs {
  std::string db = kDefaultDb;
  std::int64_t model = 0;
  bool sim = false;
  std::string placement = "alternate";
  int count = 1;
  std::uint64_t seed = 0;
  bool frames = false;
  std::string bench;  ///< empty: the bench of the model's demos
  int camera_latency_ms = 0;
};

std::string ClosureTimes(const TrialInfo& t) {
  std::string s;
  for (const ClosureEvent& c : t.closures) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%s%.1fs", s.empty() ? "" : ",", c.t_ms / 1000.0);
    s += buf;
  }
  return s.empty() ? "-" : s;
}

void RunTrials(const TrialArgs& a) {
  if (!a.sim) {
    throw CliError(
        "trial on the command line runs the simulator and needs --sim; run trials on "
        "the real arm from the console (bcstation console --arm ssc32 ...)");
  }
  const PlacementPlan plan(a.placement);
  const std::optional<sim::Bench> bench =
      a.bench.empty() ? std::nullopt : std::optional<sim::Bench>(ParseBench(a.bench));
  db::Store store = db::Store::OpenForWriting(a.db, db::Store::IfMissing::kRefuse);
  const ModelRecord model = store.GetModel(a.model);
  reports::SuccessCount tally;
  const std::atomic<bool>& interrupted = InstallInterruptFlag();
  for (int i = 0; i < a.count && !interrupted; ++i) {
    SimTrialRequest req;
    req.model_id = a.model;
    req.offset = plan.OffsetFor(i);
    req.seed = DeriveSeed(a.seed ^ 0x7472696131ull, static_cast<std::uint64_t>(i));
    req.store_frames = a.frames;
    req.bench = bench;
    req.camera_latency_ms = a.camera_latency_ms;
    const TrialResult r = RunSimTrialAndStore(store, model, req, &interrupted);
    const TrialInfo& t = r.info;
    tally.Add(t.outcome);
    const GroundTruth last =
        r.steps.empty() || !r.steps.back().truth ? GroundTruth{} : *r.steps.back().truth;
    std::printf(
        "trial %lld: model %lld %s  %-7s closures %zu at %s  -> %s%s%s  (final centre %+.1f px, "
        "visible %.0f%%)\n",
        static_cast<long long>(t.id), static_cast<long long>(a.model),
        std::string(ToString(model.rep)).c_str(), t.placement.c_str(), t.closures.size(),
        ClosureTimes(t).c_str(), std::string(ToString(t.outcome)).c_str(),
        t.reason == FailureReason::kNone ? "" : " ", std::string(ToString(t.reason)).c_str(),
        last.centre_x - kImageCentrePx, 100.0 * last.visible);
    if (!t.fault.empty()) std::printf("  fault: %s\n", t.fault.c_str());
  }
  const std::string excluded = tally.Excluded();
  std::printf("success %d/%d%s\n", tally.successes, tally.trials,
              excluded.empty() ? "" : ("  (" + excluded + ", not counted)").c_str());
}

struct ReportArgs {
  std::string db = kDefaultDb;
  std::int64_t experiment = 0;
  std::string format;   ///< empty: table (pgfplots with --figure)
  std::string section;  ///< empty: all
  std::string figure;   ///< empty: tables
  bool paper = false;
  std::vector<std::int64_t> models;
  bool card = false;
  std::string output;
  bool force = false;
};

void RunCard(const ReportArgs& a) {
  if (a.experiment <= 0) throw CliError("--card needs --experiment ID: a card is one experiment's");
  if (!a.figure.empty() || !a.section.empty() || !a.format.empty() || a.paper ||
      !a.models.empty()) {
    throw CliError(
        "--card is a whole page: leave out --figure, --table, --format, --paper, --models");
  }
  const OutputPolicy policy{a.force, a.db};
  if (!a.output.empty()) CheckOutputTarget(a.output, policy);  // before any work
  db::Store store = db::Store::OpenReadOnly(a.db);
  const std::string text = reports::RenderCard(LoadCardData(store, a.experiment));
  if (a.output.empty()) {
    std::fputs(text.c_str(), stdout);
    return;
  }
  WriteOutputFile(a.output, text, policy);
  std::printf("wrote %s\n", a.output.c_str());
}

void RunFigure(const ReportArgs& a) {
  const auto kind = reports::ParseFigureKind(a.figure);
  if (!kind) throw CliError("--figure '" + a.figure + "': use mse, success, behaviour or curves");
  if (!a.section.empty()) throw CliError("--figure and --table are exclusive: ask for one");
  const std::string format_name = a.format.empty() ? "pgfplots" : a.format;
  const auto format = reports::ParseFigureFormat(format_name);
  if (!format) {
    throw CliError("--format '" + format_name + "' with --figure: use pgfplots, svg or png");
  }
  if (a.paper && *kind != reports::FigureKind::kMse && *kind != reports::FigureKind::kSuccess) {
    throw CliError("--paper only with --figure mse or success (the paper has no other figure)");
  }
  if (!a.models.empty() && *kind != reports::FigureKind::kCurves) {
    throw CliError("--models only with --figure curves");
  }
  if (*format != reports::FigureFormat::kPgfplots && a.output.empty()) {
    throw CliError("--format " + format_name + " writes a file: give -o FILE");
  }
  const OutputPolicy policy{a.force, a.db};
  if (!a.output.empty()) CheckOutputTarget(a.output, policy);  // before any work
  db::Store store = db::Store::OpenReadOnly(a.db);
  std::optional<std::int64_t> experiment;
  if (a.experiment > 0) experiment = a.experiment;
  reports::FigureOptions options;
  options.paper = a.paper;
  options.models = a.models;
  try {
    const reports::Figure figure =
        reports::BuildFigure(LoadReportData(store, experiment), *kind, options);
    if (*format == reports::FigureFormat::kPgfplots) {
      const std::string text = reports::RenderPgfplots(figure);
      if (a.output.empty()) {
        std::fputs(text.c_str(), stdout);
        return;
      }
      WriteOutputFile(a.output, text, policy);
    } else {
      OutputFile out(a.output, policy);
      reports::PlotFigure(figure, *format, out.temp_path());
      out.Commit();
    }
  } catch (const reports::FigureError& e) {
    throw CliError(std::string("figure ") + a.figure + ": " + e.what());
  }
  std::printf("wrote %s\n", a.output.c_str());
}

void RunReport(const ReportArgs& a) {
  if (a.card) {
    RunCard(a);
    return;
  }
  if (!a.figure.empty()) {
    RunFigure(a);
    return;
  }
  if (a.paper || !a.models.empty()) {
    throw CliError(std::string(a.paper ? "--paper" : "--models") + " only with --figure");
  }
  const std::string format_name = a.format.empty() ? "table" : a.format;
  if (format_name == "pgfplots" || format_name == "svg" || format_name == "png") {
    throw CliError("--format " + format_name + " is for figures: add --figure KIND");
  }
  const auto format = reports::ParseFormat(format_name);
  if (!format) {
    throw CliError("--format '" + format_name + "': use table, markdown, csv or latex");
  }
  const auto section = reports::ParseSection(a.section.empty() ? "all" : a.section);
  if (!section) {
    throw CliError("--table '" + a.section +
                   "': use all, table1, wilson, generalisation, behaviour, paper, seeds or trials");
  }
  const OutputPolicy policy{a.force, a.db};
  if (!a.output.empty()) CheckOutputTarget(a.output, policy);  // before any work
  db::Store store = db::Store::OpenReadOnly(a.db);
  std::optional<std::int64_t> experiment;
  if (a.experiment > 0) experiment = a.experiment;
  const std::string text =
      reports::RenderReport(LoadReportData(store, experiment), *format, *section);
  if (a.output.empty()) {
    std::fputs(text.c_str(), stdout);
    return;
  }
  WriteOutputFile(a.output, text, policy);
  std::printf("wrote %s\n", a.output.c_str());
}

}  // namespace

void AddTrialCommands(CLI::App& app) {
  // Shared with the callbacks, which CLI11 keeps until parsing is done.
  auto t = std::make_shared<TrialArgs>();
  CLI::App* trial = app.add_subcommand("trial", "Run timed 10 s closed-loop trials of a model");
  AddDbOption(*trial, t->db);
  trial->add_option("--model", t->model, "Model id")->required()->check(RecordId());
  trial->add_flag("--sim", t->sim, "In the simulator, scored from ground truth (required)");
  trial->add_option("--placement", t->placement, "left, right, alternate or OFFSET in [-1,1]")
      ->default_val("alternate");
  trial->add_option("--count", t->count, "Number of trials")->check(IntIn(1, kMaxTrials));
  trial->add_option("--seed", t->seed, "Base seed of the trial scenes")->check(Seed());
  trial->add_flag("--frames", t->frames, "Store each step's frame with the trial");
  trial->add_option("--bench", t->bench,
                    "randomised or bench:SEED (default: the bench of the model's demos)");
  trial
      ->add_option("--camera-latency", t->camera_latency_ms,
                   "ms the sim camera's frame lags the arm, 0..100 (100: one tick; default 0)")
      ->check(IntIn(0, 100));
  trial->callback([t] { RunTrials(*t); });

  auto r = std::make_shared<ReportArgs>();
  CLI::App* report =
      app.add_subcommand("report", "Table I, the other results tables and the figures");
  AddDbOption(*report, r->db);
  report->add_option("--experiment", r->experiment, "Experiment id (default: the whole store)")
      ->check(RecordId());
  report->add_option("--format", r->format,
                     "table (default), markdown, csv or latex; with --figure: pgfplots "
                     "(default), svg or png");
  report->add_option("--table", r->section,
                     "all (default), table1, wilson, generalisation, behaviour, paper, seeds, "
                     "trials");
  report->add_option("--figure", r->figure, "mse, success, behaviour or curves (not with --table)");
  report->add_flag("--paper", r->paper, "With --figure mse or success: the paper's values, dashed");
  report->add_option("--models", r->models, "With --figure curves: these model ids (default: all)")
      ->delimiter(',')
      ->check(RecordId());
  report->add_option("-o,--output", r->output, "Write to FILE instead of standard output");
  report->add_flag("--force", r->force, "With -o: replace the file if it exists");
  report->add_flag("--card", r->card,
                   "The experiment's dataset card, Markdown (needs --experiment)");
  report->callback([r] { RunReport(*r); });
}

}  // namespace bc::app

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
  std::printf("%5s %6s %-8s %6s %5s %-10s  %-8s %-16s %s\n", "id", "model", "placement", "steps",
              "close", "at", "outcome", "reason", "scorer");
  for (const TrialInfo& t : trials) {
    std::printf("%5lld %6lld %-8s %6d %5zu %-10s  %-8s %-16s %s\n", static_cast<long long>(t.id),
                static_cast<long long>(t.model_id), reports::TerminalText(t.placement).c_str(),
                t.step_count, t.closures.size(), ClosureTimes(t).c_str(),
                std::string(ToString(t.outcome)).c_str(), std::string(ToString(t.reason)).c_str(),
                reports::TerminalText(t.scorer).c_str());
  }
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
  }
  const char* sep = a.csv ? "," : " ";
  std::printf("step%st_ms", sep);
  for (const auto& n : kJointNames) std::printf("%s%s", sep, n.data());
  for (const auto& n : kJointNames) std::printf("%scmd_%s", sep, n.data());
  std::printf("%scentre_x%scentre_y%svisible\n", sep, sep, sep);
  for (const TrialStep& s : steps) {
    std::printf("%d%s%lld", s.index, sep, static_cast<long long>(s.t_ms));
    for (double v : s.joints) std::printf("%s%.4f", sep, v);
    for (double v : s.command) std::printf("%s%.4f", sep, v);
    if (s.truth) {
      std::printf("%s%.2f%s%.2f%s%.3f\n", sep, s.truth->centre_x, sep, s.truth->centre_y, sep,
                  s.truth->visible);
    } else {
      std::printf("%s%s%s\n", sep, sep, sep);
    }
  }
}

}  // namespace

void AddTrialsCommands(CLI::App& app) {
  // Shared with the callbacks, which CLI11 keeps until parsing is done.
  auto a = std::make_shared<TrialsArgs>();
  CLI::App* trials = app.add_subcommand("trials", "Stored trials");
  trials->require_subcommand(1);
  CLI::App* list = trials->add_subcommand("list", "One line per trial");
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
