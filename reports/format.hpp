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
enum class Section { kAll, kTable1, kWilson, kGeneralisation, kTrials };
std::optional<Section> ParseSection(std::string_view s);

/// Table I: Demo Count | Delta Train, Test, Success | Position Train, Test,
/// Success; MSE x1e-3 (radians^2 scaled by 1e3), success k/n.
std::string RenderTable1(const std::vector<Table1Row>& rows, Format f);
/// Success k/n with Wilson 95% intervals per cell.
std::string RenderWilson(const std::vector<Table1Row>& rows, Format f);
/// Success at never-demonstrated placements, per demo count and offset.
std::string RenderGeneralisation(const std::vector<GeneralisationRow>& rows, Format f);
/// One line per trial: model, rep, demos, placement, closures, closure times,
/// outcome, reason, scorer, seed.
std::string RenderTrials(const ReportData& data, Format f);

/// The whole report (or one section) in one format. CSV with kAll gives
/// Table I only (a CSV file holds one table); ask for the others by section.
std::string RenderReport(const ReportData& data, Format f, Section s = Section::kAll);

}  // namespace bc::reports
