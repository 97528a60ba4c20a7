#pragma once
// Renders the report tables as a terminal table, Markdown, CSV or a LaTeX
// (booktabs) fragment in the paper's column layout. Pure functions of the
// records: the same data always gives the same bytes (golden-file tested).
// Stored text (the title, placements, scorers) is escaped for the format by
// reports/escape.hpp, so no record can inject markup, formulas or terminal
// control sequences.
#include <optional>
#include <string>
#include <string_view>

#include "reports/table1.hpp"

namespace bc::reports {

enum class Format { kTable, kMarkdown, kCsv, kLatex };
std::optional<Format> ParseFormat(std::string_view s);

/// Which part of the report to render.
enum class Section {
  kAll,
  kTable1,
  kWilson,
  kGeneralisation,
  kBehaviour,
  kPaper,
  kSeeds,
  kTrials,
  kReasons,
  kRule
};
std::optional<Section> ParseSection(std::string_view s);

/// The sentence under a Table I about the trials it left out of k/n:
/// "Aborted and e-stopped trials are not counted in k/n (8 demos delta: 2
/// aborted, 1 e-stopped)." Plain text; empty when none were.
std::string NotCountedNote(const std::vector<Table1Row>& rows);

/// The success rule in words, for captions and the card: "the plant is
/// centred within 5 px with at least 90% of it in view, and no joint of
/// base..wrist_rotate moved more than 0.02 rad in a tick over the 5 ticks
/// before it (on the servo horns: the arm an observer sees)". Plain text.
std::string RuleText(const SuccessRule& rule);

/// The rules trials were judged by, as one clause: RuleText of the first,
/// then " (or, for some trials, ...)" for the others. Empty for none.
std::string RulesText(const std::vector<SuccessRule>& rules);

/// The station's account of the trials behind a report, for captions: how
/// many trials a model ran at the demonstrated placements, over how many
/// model seeds, on which bench, how success was scored. Plain text, one or
/// two sentences; empty without trials.
std::string TrialContext(const ReportData& data);

// Each Render* below takes the TrialContext as `context`: LaTeX captions
// end with it, so a table says what it shows without the store beside it.

/// Table I: Demo Count | Delta Train, Test, Success | Position Train, Test,
/// Success; MSE x1e-3 (radians^2 scaled by 1e3), success k/n.
std::string RenderTable1(const std::vector<Table1Row>& rows, Format f,
                         const std::string& context = {});
/// Success k/n with Wilson 95% intervals per cell.
std::string RenderWilson(const std::vector<Table1Row>& rows, Format f,
                         const std::string& context = {});
/// Success at never-demonstrated placements, per demo count and offset.
std::string RenderGeneralisation(const std::vector<GeneralisationRow>& rows, Format f,
                                 const std::string& context = {});
/// The paper's Table I beside this one, cell by cell: test MSE and success
/// of both, the measured Wilson interval, and whether the paper's rate lies
/// inside it ("agrees") or not ("differs").
std::string RenderPaperComparison(const std::vector<Table1Row>& rows, Format f,
                                  const std::string& context = {});
/// Table I's cells over their model seeds: MSE and success rate, mean +-
/// sample standard deviation and range per demo count and representation.
std::string RenderSeedSummary(const std::vector<SeedRow>& rows, Format f,
                              const std::string& context = {});
/// How the scored trials moved, per demo count, placement and representation:
/// time to centre, base path, largest step, overshoots, and at intermediate
/// placements where the arm ended between the demonstrated configurations.
std::string RenderBehaviour(const std::vector<BehaviourRow>& rows, Format f,
                            const std::string& context = {});
/// Why the trials at the demonstrated placements failed, per demo count,
/// representation and placement, with what the rule measured at the
/// closures: the plant's offset (median px) and the largest joint move in the
/// settle window (median and largest rad; how often it was the base's).
std::string RenderReasons(const std::vector<ReasonRow>& rows, Format f,
                          const std::string& context = {});
/// Success re-scored under other tolerances (BuildRuleSensitivity): rows per
/// demo count, representation and centring tolerance, a column per settle
/// threshold; the stored rule's cell is marked with *.
std::string RenderRuleSensitivity(const std::vector<RuleRow>& rows,
                                  const std::vector<SuccessRule>& stored, Format f,
                                  const std::string& context = {});
/// One line per trial: model, rep, demos, placement, closures, closure times,
/// outcome, reason, scorer, seed.
std::string RenderTrials(const ReportData& data, Format f);

/// The whole report (or one section) in one format. CSV with kAll gives
/// Table I only (a CSV file holds one table); ask for the others by section.
/// The ablation: per sweep and representation, success at the demonstrated
/// placements per demo count with its interval over runs and trials, and the
/// test MSE; arms in experiment order.
std::string RenderAblation(const std::vector<AblationArm>& arms, Format f);

std::string RenderReport(const ReportData& data, Format f, Section s = Section::kAll);

}  // namespace bc::reports
