// `bcstation report [--experiment ID] --format F [-o FILE]`: the results tables;
// `report --figure KIND --format pgfplots|svg|png [-o FILE]`: the figures;
// `report --card [--experiment ID]`: an experiment's dataset card. Without
// --experiment each reports the newest experiment (a sweep or the console's
// work); --all, the whole store.
#include <cstdio>
#include <memory>

#include "app/cli/cli.hpp"
#include "app/cli/flags.hpp"
#include "app/common/error.hpp"
#include "app/common/output_file.hpp"
#include "app/services/report_data.hpp"
#include "app/sweep/ablation.hpp"
#include "app/sweep/card.hpp"
#include "reports/card.hpp"
#include "reports/figure.hpp"
#include "reports/format.hpp"

namespace bc::app {
namespace {

struct ReportArgs {
  std::string db = kDefaultDb;
  std::int64_t experiment = 0;
  bool all = false;
  std::string format;   ///< empty: table (pgfplots with --figure)
  std::string section;  ///< empty: all
  std::string figure;   ///< empty: tables
  std::string size;     ///< empty: column
  bool paper = false;
  std::vector<std::int64_t> models;
  bool card = false;
  std::string output;
  bool force = false;
};

/// The experiment a report covers: --experiment, else the newest; none
/// with --all (or when the store holds no experiment).
std::optional<std::int64_t> Scope(const db::Store& store, const ReportArgs& a) {
  if (a.experiment > 0) {
    store.GetExperiment(a.experiment);  // "no experiment 12", before any work
    return a.experiment;
  }
  if (a.all) return std::nullopt;
  return DefaultReportScope(store);
}

/// " (experiment 3)" for the line that names what was written.
std::string ScopeNote(const std::optional<std::int64_t>& experiment) {
  return experiment ? " (experiment " + std::to_string(*experiment) + ")" : " (the whole store)";
}

/// A rendered text to standard output, or to -o FILE with the line that names
/// it and what it covers (`scope`, " (experiment 3)").
void Deliver(const ReportArgs& a, const OutputPolicy& policy, const std::string& text,
             const std::string& scope) {
  if (a.output.empty()) {
    std::fputs(text.c_str(), stdout);
    return;
  }
  WriteOutputFile(a.output, text, policy);
  std::printf("wrote %s%s\n", a.output.c_str(), scope.c_str());
}

void RunCard(const ReportArgs& a) {
  if (a.all) throw CliError("--card is one experiment's: leave out --all");
  if (!a.figure.empty() || !a.section.empty() || !a.format.empty() || a.paper ||
      !a.models.empty() || !a.size.empty()) {
    throw CliError(
        "--card is a whole page: leave out --figure, --table, --format, --paper, --models, "
        "--size");
  }
  const OutputPolicy policy{a.force, a.db};
  if (!a.output.empty()) CheckOutputTarget(a.output, policy);  // before any work
  db::Store store = db::Store::OpenReadOnly(a.db);
  const std::optional<std::int64_t> experiment = Scope(store, a);
  if (!experiment) throw CliError(a.db + " holds no experiment; a card is one experiment's");
  Deliver(a, policy, reports::RenderCard(LoadCardData(store, *experiment)), ScopeNote(experiment));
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
  const auto size = reports::ParseFigureSize(a.size.empty() ? "column" : a.size);
  if (!size) throw CliError("--size '" + a.size + "': use column (3.5 in) or page (7.16 in)");
  if (!a.models.empty() && *kind != reports::FigureKind::kCurves) {
    throw CliError("--models only with --figure curves");
  }
  if (*format != reports::FigureFormat::kPgfplots && a.output.empty()) {
    throw CliError("--format " + format_name + " writes a file: give -o FILE");
  }
  const OutputPolicy policy{a.force, a.db};
  if (!a.output.empty()) CheckOutputTarget(a.output, policy);  // before any work
  db::Store store = db::Store::OpenReadOnly(a.db);
  const std::optional<std::int64_t> experiment = Scope(store, a);
  reports::FigureOptions options;
  options.size = *size;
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
  std::printf("wrote %s%s\n", a.output.c_str(), ScopeNote(experiment).c_str());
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
  if (a.paper || !a.models.empty() || !a.size.empty()) {
    throw CliError(std::string(a.paper             ? "--paper"
                               : !a.models.empty() ? "--models"
                                                   : "--size") +
                   " only with --figure");
  }
  const std::string format_name = a.format.empty() ? "table" : a.format;
  if (format_name == "pgfplots" || format_name == "svg" || format_name == "png") {
    throw CliError("--format " + format_name + " is for figures: add --figure KIND");
  }
  const auto format = reports::ParseFormat(format_name);
  if (!format) {
    throw CliError("--format '" + format_name + "': use table, markdown, csv or latex");
  }
  if (a.section == "ablation") {
    if (a.experiment > 0 || a.all) {
      throw CliError("--table ablation compares every sweep in the store: leave out " +
                     std::string(a.all ? "--all" : "--experiment"));
    }
    const OutputPolicy policy{a.force, a.db};
    if (!a.output.empty()) CheckOutputTarget(a.output, policy);  // before any work
    db::Store store = db::Store::OpenReadOnly(a.db);
    const std::vector<reports::AblationArm> arms = LoadAblation(store);
    if (arms.empty()) throw CliError(a.db + " holds no sweep: run bcstation experiment --sim");
    Deliver(a, policy, reports::RenderAblation(arms, *format), " (every sweep)");
    return;
  }
  const auto section = reports::ParseSection(a.section.empty() ? "all" : a.section);
  if (!section) {
    throw CliError("--table '" + a.section +
                   "': use all, table1, wilson, generalisation, behaviour, paper, seeds, reasons, "
                   "rule, ablation or trials");
  }
  const OutputPolicy policy{a.force, a.db};
  if (!a.output.empty()) CheckOutputTarget(a.output, policy);  // before any work
  db::Store store = db::Store::OpenReadOnly(a.db);
  const std::optional<std::int64_t> experiment = Scope(store, a);
  Deliver(a, policy, reports::RenderReport(LoadReportData(store, experiment), *format, *section),
          ScopeNote(experiment));
}

}  // namespace

void AddReportCommand(CLI::App& app) {
  // Shared with the callback, which CLI11 keeps until parsing is done.
  auto r = std::make_shared<ReportArgs>();
  CLI::App* report =
      app.add_subcommand("report", "Table I, the other results tables and the figures");
  AddDbOption(*report, r->db);
  CLI::Option* experiment =
      report
          ->add_option("--experiment", r->experiment,
                       "Experiment id (default: the newest, a sweep or the console's work)")
          ->check(RecordId());
  report->add_flag("--all", r->all, "The whole store: per cell its newest model nothing supersedes")
      ->excludes(experiment);
  report->add_option("--format", r->format,
                     "table (default), markdown, csv or latex; with --figure: pgfplots "
                     "(default), svg or png");
  report->add_option("--table", r->section,
                     "all (default), table1, wilson, generalisation, behaviour, paper, seeds, "
                     "reasons (why trials failed, what the rule measured), rule (success under "
                     "other tolerances), ablation (every sweep: bench x operator), trials");
  report->add_option("--figure", r->figure, "mse, success, behaviour or curves (not with --table)");
  report->add_option("--size", r->size,
                     "With --figure: column (3.5 in, panels stacked; default) or page (7.16 in, "
                     "side by side), 8 pt text");
  report->add_flag("--paper", r->paper, "With --figure mse or success: the paper's values, dashed");
  report->add_option("--models", r->models, "With --figure curves: these model ids (default: all)")
      ->delimiter(',')
      ->check(RecordId());
  report->add_option("-o,--output", r->output, "Write to FILE instead of standard output");
  report->add_flag("--force", r->force, "With -o: replace the file if it exists");
  report->add_flag("--card", r->card,
                   "The experiment's dataset card, Markdown (default: the newest experiment)");
  report->callback([r] { RunReport(*r); });
}

}  // namespace bc::app
