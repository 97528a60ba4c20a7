#include "reports/format.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <unordered_map>
#include <vector>

#include "reports/escape.hpp"

namespace bc::reports {
namespace {

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string Mse(const std::optional<double>& v) { return v ? Fixed(*v * 1e3, 2) : "-"; }

std::string Kn(const SuccessCount& s) {
  return s.trials > 0 ? std::to_string(s.successes) + "/" + std::to_string(s.trials) : "-";
}

std::string KnWilson(const SuccessCount& s) {
  if (s.trials == 0) return "-";
  return Kn(s) + " [" + Fixed(s.WilsonLow(), 2) + ", " + Fixed(s.WilsonHigh(), 2) + "]";
}

std::string Px(const std::optional<double>& v) { return v ? Fixed(*v, 1) : "-"; }

/// A plain table: a header row and body rows, rendered in one of the formats.
/// Cells hold the raw text (stored strings among them); the renderers escape
/// every cell for their format.
struct Grid {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

std::string RenderGrid(const Grid& g, Format f) {
  std::ostringstream out;
  const std::size_t n = g.header.size();
  switch (f) {
    case Format::kCsv: {
      for (std::size_t i = 0; i < n; ++i) out << (i ? "," : "") << CsvCell(g.header[i]);
      out << "\n";
      for (const auto& r : g.rows) {
        for (std::size_t i = 0; i < n; ++i) out << (i ? "," : "") << CsvCell(r[i]);
        out << "\n";
      }
      break;
    }
    case Format::kMarkdown: {
      out << "|";
      for (const auto& h : g.header) out << " " << MarkdownText(h) << " |";
      out << "\n|";
      for (std::size_t i = 0; i < n; ++i) out << (i == 0 ? ":---|" : "---:|");
      out << "\n";
      for (const auto& r : g.rows) {
        out << "|";
        for (const auto& c : r) out << " " << MarkdownText(c) << " |";
        out << "\n";
      }
      break;
    }
    default: {  // terminal table, right-aligned columns
      Grid shown;
      shown.header.resize(n);
      std::transform(g.header.begin(), g.header.end(), shown.header.begin(), TerminalText);
      for (const auto& r : g.rows) {
        shown.rows.emplace_back(r.size());
        std::transform(r.begin(), r.end(), shown.rows.back().begin(), TerminalText);
      }
      std::vector<std::size_t> w(n);
      for (std::size_t i = 0; i < n; ++i) w[i] = shown.header[i].size();
      for (const auto& r : shown.rows) {
        for (std::size_t i = 0; i < n; ++i) w[i] = std::max(w[i], r[i].size());
      }
      auto line = [&](const std::vector<std::string>& cells) {
        for (std::size_t i = 0; i < n; ++i) {
          out << (i ? "  " : "") << std::string(w[i] - cells[i].size(), ' ') << cells[i];
        }
        out << "\n";
      };
      line(shown.header);
      std::size_t total = 0;
      for (std::size_t i = 0; i < n; ++i) total += w[i] + (i ? 2 : 0);
      out << std::string(total, '-') << "\n";
      for (const auto& r : shown.rows) line(r);
      break;
    }
  }
  return out.str();
}

std::string LatexTable1(const std::vector<Table1Row>& rows) {
  std::ostringstream o;
  o << "\\begin{table}[t]\n\\centering\n"
    << "\\caption{Mean squared error (MSE) of joint predictions (in joint position space) for "
       "joint delta and absolute position prediction across different training set sizes (Demo "
       "Count). MSE values are scaled by $10^{-3}$.}\n"
    << "\\label{tab:delta_vs_position}\n"
    << "\\begin{tabular}{c rr c rr c}\n\\toprule\n"
    << "& \\multicolumn{3}{c}{Delta} & \\multicolumn{3}{c}{Position} \\\\\n"
    << "\\cmidrule(lr){2-4} \\cmidrule(lr){5-7}\n"
    << "Demo Count & Train & Test & Success & Train & Test & Success \\\\\n\\midrule\n";
  for (const Table1Row& r : rows) {
    o << r.demo_count << " & " << Mse(r.delta.train_mse) << " & " << Mse(r.delta.test_mse) << " & "
      << Kn(r.delta.success) << " & " << Mse(r.position.train_mse) << " & "
      << Mse(r.position.test_mse) << " & " << Kn(r.position.success) << " \\\\\n";
  }
  o << "\\bottomrule\n\\end{tabular}\n\\end{table}\n";
  return o.str();
}

Grid Table1Grid(const std::vector<Table1Row>& rows) {
  Grid g{{"Demo Count", "Delta Train", "Delta Test", "Delta Success", "Position Train",
          "Position Test", "Position Success"},
         {}};
  for (const Table1Row& r : rows) {
    g.rows.push_back({std::to_string(r.demo_count), Mse(r.delta.train_mse), Mse(r.delta.test_mse),
                      Kn(r.delta.success), Mse(r.position.train_mse), Mse(r.position.test_mse),
                      Kn(r.position.success)});
  }
  return g;
}

Grid WilsonGrid(const std::vector<Table1Row>& rows) {
  Grid g{{"Demo Count", "Delta Success (95% CI)", "Position Success (95% CI)"}, {}};
  for (const Table1Row& r : rows) {
    g.rows.push_back(
        {std::to_string(r.demo_count), KnWilson(r.delta.success), KnWilson(r.position.success)});
  }
  return g;
}

Grid GeneralisationGrid(const std::vector<GeneralisationRow>& rows) {
  Grid g{{"Demo Count", "Offset", "Delta Success", "Delta |dx| px", "Position Success",
          "Position |dx| px"},
         {}};
  for (const GeneralisationRow& r : rows) {
    g.rows.push_back({std::to_string(r.demo_count), PlacementLabel(r.offset), Kn(r.delta.success),
                      Px(r.delta.mean_abs_final_dx), Kn(r.position.success),
                      Px(r.position.mean_abs_final_dx)});
  }
  return g;
}

std::string LatexGrid(const Grid& g, const std::string& caption, const std::string& label) {
  std::ostringstream o;
  o << "\\begin{table}[t]\n\\centering\n\\caption{" << caption << "}\n\\label{" << label
    << "}\n\\begin{tabular}{" << std::string(g.header.size(), 'c') << "}\n\\toprule\n";
  for (std::size_t i = 0; i < g.header.size(); ++i) {
    o << (i ? " & " : "") << LatexText(g.header[i]);
  }
  o << " \\\\\n\\midrule\n";
  for (const auto& r : g.rows) {
    for (std::size_t i = 0; i < r.size(); ++i) o << (i ? " & " : "") << LatexText(r[i]);
    o << " \\\\\n";
  }
  o << "\\bottomrule\n\\end{tabular}\n\\end{table}\n";
  return o.str();
}

/// `text` as it may appear in format `f` outside a table (a heading).
std::string Escaped(const std::string& text, Format f) {
  switch (f) {
    case Format::kMarkdown:
      return MarkdownText(text);
    case Format::kLatex:
      return LatexText(text);
    case Format::kCsv:
      return CsvCell(text);
    default:
      return TerminalText(text);
  }
}

/// `text` is already escaped for `f` (see Escaped).
std::string Heading(const std::string& text, Format f) {
  switch (f) {
    case Format::kMarkdown:
      return "### " + text + "\n\n";
    case Format::kLatex:
      return "% " + text + "\n";
    case Format::kCsv:
      return "";
    default:
      return text + "\n";
  }
}

}  // namespace

std::optional<Format> ParseFormat(std::string_view s) {
  if (s == "table") return Format::kTable;
  if (s == "markdown" || s == "md") return Format::kMarkdown;
  if (s == "csv") return Format::kCsv;
  if (s == "latex" || s == "tex") return Format::kLatex;
  return std::nullopt;
}

std::optional<Section> ParseSection(std::string_view s) {
  if (s == "all") return Section::kAll;
  if (s == "table1") return Section::kTable1;
  if (s == "wilson") return Section::kWilson;
  if (s == "generalisation" || s == "generalization") return Section::kGeneralisation;
  if (s == "trials") return Section::kTrials;
  return std::nullopt;
}

std::string RenderTable1(const std::vector<Table1Row>& rows, Format f) {
  if (f == Format::kLatex) return LatexTable1(rows);
  std::string out = RenderGrid(Table1Grid(rows), f);
  if (f == Format::kTable)
    out +=
        "MSE x1e-3 in joint-position space (rad^2); success k/n at the demonstrated placements\n";
  return out;
}

std::string RenderWilson(const std::vector<Table1Row>& rows, Format f) {
  if (f == Format::kLatex) {
    return LatexGrid(WilsonGrid(rows),
                     "Task success with Wilson 95\\% intervals at the demonstrated placements.",
                     "tab:success_wilson");
  }
  return RenderGrid(WilsonGrid(rows), f);
}

std::string RenderGeneralisation(const std::vector<GeneralisationRow>& rows, Format f) {
  if (f == Format::kLatex) {
    return LatexGrid(GeneralisationGrid(rows),
                     "Success at plant placements between the demonstrated left ($-1$) and right "
                     "($+1$) positions; $|dx|$: mean final horizontal distance of the plant from "
                     "the image centre (pixels).",
                     "tab:generalisation");
  }
  return RenderGrid(GeneralisationGrid(rows), f);
}

std::string RenderTrials(const ReportData& data, Format f) {
  std::unordered_map<std::int64_t, const ModelRecord*> by_id;
  for (const ModelRecord& m : data.models) by_id[m.id] = &m;
  Grid g{{"trial", "model", "rep", "demos", "placement", "closures", "closure_times_s", "outcome",
          "reason", "scorer", "seed"},
         {}};
  for (const TrialInfo& t : data.trials) {
    const auto it = by_id.find(t.model_id);
    std::string times;
    for (const ClosureEvent& c : t.closures) {
      if (!times.empty()) times += ';';
      times += Fixed(c.t_ms / 1000.0, 1);
    }
    g.rows.push_back({std::to_string(t.id), std::to_string(t.model_id),
                      it != by_id.end() ? std::string(ToString(it->second->rep)) : "?",
                      it != by_id.end() ? std::to_string(DemoCount(*it->second)) : "?", t.placement,
                      std::to_string(t.closures.size()), times, std::string(ToString(t.outcome)),
                      std::string(ToString(t.reason)), t.scorer, std::to_string(t.seed)});
  }
  if (f == Format::kLatex) {
    return LatexGrid(g,
                     "Every trial: model, representation, training demos, placement, gripper "
                     "closures and their times (s), outcome, reason, scorer and scene seed.",
                     "tab:trials");
  }
  return RenderGrid(g, f);
}

std::string RenderReport(const ReportData& data, Format f, Section s) {
  const auto table1 = BuildTable1(data);
  switch (s) {
    case Section::kTable1:
      return RenderTable1(table1, f);
    case Section::kWilson:
      return RenderWilson(table1, f);
    case Section::kGeneralisation:
      return RenderGeneralisation(BuildGeneralisation(data), f);
    case Section::kTrials:
      return RenderTrials(data, f);
    case Section::kAll:
      break;
  }
  if (f == Format::kCsv) return RenderTable1(table1, f);
  std::string out;
  if (!data.title.empty()) {
    out += Heading(Escaped(data.title, f), f) + (f == Format::kTable ? "\n" : "");
  }
  out += Heading("Table I: delta vs position", f) + RenderTable1(table1, f) + "\n";
  out += Heading("Success with Wilson 95% intervals", f) + RenderWilson(table1, f) + "\n";
  const auto gen = BuildGeneralisation(data);
  if (!gen.empty()) {
    out +=
        Heading("Generalisation: placements never demonstrated", f) + RenderGeneralisation(gen, f);
  }
  return out;
}

}  // namespace bc::reports
