#include "reports/format.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>
#include <vector>

#include "engine/trial_rules.hpp"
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

/// "40/60 [0.00, 1.00]": k/n with the interval over training runs and trials.
std::string KnRuns(const Table1Cell& c) {
  if (c.success.trials == 0 || !c.low) return "-";
  return Kn(c.success) + " [" + Fixed(*c.low, 2) + ", " + Fixed(*c.high, 2) + "]";
}

std::string Px(const std::optional<double>& v) { return v ? Fixed(*v, 1) : "-"; }

/// The trials left out of the k/n cells: "8 demos delta: 2 aborted, 1
/// e-stopped; 16 demos position: 1 aborted". Empty when none were.
std::string NotCounted(const std::vector<std::pair<std::string, const SuccessCount*>>& cells) {
  std::string out;
  for (const auto& [label, count] : cells) {
    const std::string excluded = count->Excluded();
    if (excluded.empty()) continue;
    out += (out.empty() ? "" : "; ") + label + ": " + excluded;
  }
  return out;
}

std::string NotCounted(const std::vector<Table1Row>& rows) {
  std::vector<std::pair<std::string, const SuccessCount*>> cells;
  for (const Table1Row& r : rows) {
    const std::string demos =
        std::to_string(r.demo_count) + (r.demo_count == 1 ? " demo " : " demos ");
    cells.emplace_back(demos + "delta", &r.delta.success);
    cells.emplace_back(demos + "position", &r.position.success);
  }
  return NotCounted(cells);
}

std::string NotCounted(const std::vector<GeneralisationRow>& rows) {
  std::vector<std::pair<std::string, const SuccessCount*>> cells;
  for (const GeneralisationRow& r : rows) {
    const std::string at = std::to_string(r.demo_count) + (r.demo_count == 1 ? " demo" : " demos") +
                           " at " + PlacementLabel(r.offset);
    cells.emplace_back(at + " delta", &r.delta.success);
    cells.emplace_back(at + " position", &r.position.success);
  }
  return NotCounted(cells);
}

/// The sentence a table carries about the trials it left out (plain text;
/// the caller escapes it for its format).
std::string NotCountedSentence(const std::string& not_counted) {
  if (not_counted.empty()) return "";
  return "Aborted and e-stopped trials are not counted in k/n (" + not_counted + ").";
}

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

/// " " + the text, LaTeX-escaped, or nothing.
std::string Sentence(const std::string& plain) {
  return plain.empty() ? std::string() : " " + LatexText(plain);
}

std::string LatexTable1(const std::vector<Table1Row>& rows, const std::string& context) {
  const std::string not_counted = NotCountedNote(rows);
  std::ostringstream o;
  o << "\\begin{table}[t]\n\\centering\n"
    << "\\caption{Joint delta against absolute joint-position prediction by the number of "
       "training demos (Demo Count): mean squared error of the predicted joint targets on the "
       "training demos and on held-out test demos, in joint-position space (rad$^2$, "
       "$\\times 10^{-3}$), and task success $k/n$ at the demonstrated left and right "
       "placements."
    << Sentence(context) << Sentence(not_counted) << "}\n"
    << "\\label{tab:delta_vs_position}\n"
    << "\\footnotesize\n\\setlength{\\tabcolsep}{4pt}\n"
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
  Grid g{{"Demo Count", "Delta Models", "Delta Wilson 95%", "Delta over runs 95%",
          "Position Models", "Position Wilson 95%", "Position over runs 95%"},
         {}};
  for (const Table1Row& r : rows) {
    g.rows.push_back({std::to_string(r.demo_count), std::to_string(r.delta.models),
                      KnWilson(r.delta.success), KnRuns(r.delta), std::to_string(r.position.models),
                      KnWilson(r.position.success), KnRuns(r.position)});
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

std::string Opt(const std::optional<double>& v, int digits) { return v ? Fixed(*v, digits) : "-"; }

Grid BehaviourGrid(const std::vector<BehaviourRow>& rows) {
  Grid g{{"Demo Count", "Placement", "Rep", "Trials", "Centred", "Time to centre s",
          "Base path rad", "Max step rad", "Overshoots", "End (0 L, 1 R)", "Near a demo"},
         {}};
  for (const BehaviourRow& r : rows) {
    const std::pair<const char*, const BehaviourCell*> reps[] = {{"delta", &r.delta},
                                                                 {"position", &r.position}};
    for (const auto& [rep, c] : reps) {
      if (c->trials == 0) continue;
      g.rows.push_back({std::to_string(r.demo_count),
                        r.offset ? PlacementLabel(*r.offset) : "left/right", rep,
                        std::to_string(c->trials), std::to_string(c->centred),
                        Opt(c->time_to_centre_s, 1), Opt(c->base_path_rad, 3),
                        Opt(c->max_base_step_rad, 3), Opt(c->overshoots, 1), Opt(c->between, 2),
                        c->near_demonstrated ? Fixed(100 * *c->near_demonstrated, 0) + "%" : "-"});
    }
  }
  return g;
}

/// "6.22 +- 0.10" (x1e-3 for MSE), "0.50 +- 0.12"; a lone value without sd.
std::string MeanSd(const Spread& s, double scale, int digits) {
  if (!s.mean) return "-";
  return Fixed(*s.mean * scale, digits) + (s.sd ? " +- " + Fixed(*s.sd * scale, digits) : "");
}
std::string Range(const Spread& s, double scale, int digits) {
  if (!s.min) return "-";
  return Fixed(*s.min * scale, digits) + ".." + Fixed(*s.max * scale, digits);
}

Grid SeedGrid(const std::vector<SeedRow>& rows) {
  Grid g{{"Demo Count", "Rep", "Seeds", "Train MSE", "Test MSE", "Test MSE range", "Success rate",
          "Success range", "Pooled k/n", "95% over runs and trials", "Still improving"},
         {}};
  for (const SeedRow& r : rows) {
    const std::pair<const char*, const SeedCell*> reps[] = {{"delta", &r.delta},
                                                            {"position", &r.position}};
    for (const auto& [rep, c] : reps) {
      if (c->seeds == 0) continue;
      g.rows.push_back({std::to_string(r.demo_count), rep, std::to_string(c->seeds),
                        MeanSd(c->train_mse, 1e3, 2), MeanSd(c->test_mse, 1e3, 2),
                        Range(c->test_mse, 1e3, 2), MeanSd(c->success_rate, 1.0, 2),
                        Range(c->success_rate, 1.0, 2), Kn(c->pooled),
                        c->low ? Fixed(*c->low, 2) + ".." + Fixed(*c->high, 2) : "-",
                        std::to_string(c->still_improving)});
    }
  }
  return g;
}

Grid PaperGrid(const std::vector<Table1Row>& rows) {
  Grid g{{"Demo Count", "Delta Test paper", "Delta Test here", "Delta paper", "Delta here (95%)",
          "Delta p", "Delta resolves", "Position Test paper", "Position Test here",
          "Position paper", "Position here (95%)", "Position p", "Position resolves"},
         {}};
  const auto p_text = [](const std::optional<double>& p) -> std::string {
    if (!p) return "-";
    return *p < 0.001 ? "<0.001" : Fixed(*p, 3);
  };
  const auto resolves = [](const SuccessCount& c, const PaperRow* p) -> std::string {
    if (p == nullptr || c.trials == 0) return "-";
    const auto d = SmallestRejectedDifference(c, p->trials);
    return d ? ">=" + Fixed(*d, 2) : "nothing";
  };
  // Every demo count of either table, ascending.
  std::map<int, const Table1Row*> counts;
  for (const PaperRow& p : kPaperTable1) counts[p.demo_count] = nullptr;
  for (const Table1Row& r : rows) counts[r.demo_count] = &r;
  const Table1Cell none;
  for (const auto& [count, row] : counts) {
    const PaperRow* p = PaperRowFor(count);
    const Table1Cell& d = row ? row->delta : none;
    const Table1Cell& q = row ? row->position : none;
    const auto kn = [&](int k) {
      return p ? std::to_string(k) + "/" + std::to_string(p->trials) : std::string("-");
    };
    g.rows.push_back(
        {std::to_string(count), p ? Fixed(p->delta_test, 2) : "-", Mse(d.test_mse),
         kn(p ? p->delta_successes : 0), KnRuns(d),
         p_text(p ? PaperP(d.success, p->delta_successes, p->trials) : std::nullopt),
         resolves(d.success, p), p ? Fixed(p->position_test, 2) : "-", Mse(q.test_mse),
         kn(p ? p->position_successes : 0), KnRuns(q),
         p_text(p ? PaperP(q.success, p->position_successes, p->trials) : std::nullopt),
         resolves(q.success, p)});
  }
  return g;
}

/// The two halves of a header that names its representation first ("Delta
/// Test" -> {"Delta", "Test"}); {"", header} otherwise.
std::pair<std::string, std::string> HeaderGroup(const std::string& h) {
  for (const char* group : {"Delta ", "Position "}) {
    if (h.rfind(group, 0) == 0) {
      return {std::string(group, std::strlen(group) - 1), h.substr(std::strlen(group))};
    }
  }
  return {"", h};
}

/// A booktabs table sized for a two-column paper at \footnotesize: in one
/// column (3.5 in) when its widest cells fit there, else across the page
/// (table*, 7.16 in), scaled down to the page's width only when even that
/// is too narrow. Headers that name their representation first get one
/// spanning "Delta" / "Position" row above them.
std::string LatexGrid(const Grid& g, const std::string& caption, const std::string& label) {
  const std::size_t n = g.header.size();
  std::vector<std::pair<std::string, std::string>> heads;
  for (const std::string& h : g.header) heads.push_back(HeaderGroup(h));
  // Width at \footnotesize (8 pt): about 4.4 pt a character, 4 pt of
  // column separation each side.
  double width_pt = 0.0;
  for (std::size_t c = 0; c < n; ++c) {
    std::size_t chars = heads[c].second.size();
    for (const auto& r : g.rows) chars = std::max(chars, c < r.size() ? r[c].size() : 0);
    width_pt += 4.4 * static_cast<double>(chars) + 8.0;
  }
  const bool column = width_pt <= 245.0;
  const bool scaled = width_pt > 510.0;
  const std::string env = column ? "table" : "table*";
  std::ostringstream o;
  o << "\\begin{" << env << "}[t]\n\\centering\n\\footnotesize\n\\setlength{\\tabcolsep}{4pt}\n"
    << "\\caption{" << caption << "}\n\\label{" << label << "}\n";
  if (scaled) o << "\\resizebox{\\textwidth}{!}{%\n";
  o << "\\begin{tabular}{" << std::string(n, 'c') << "}\n\\toprule\n";
  bool grouped = false;
  for (const auto& h : heads) grouped = grouped || !h.first.empty();
  if (grouped) {
    std::string rules;
    for (std::size_t c = 0; c < n;) {
      std::size_t e = c + 1;
      while (e < n && heads[e].first == heads[c].first) ++e;
      o << (c ? " & " : "");
      if (heads[c].first.empty()) {
        for (std::size_t k = c + 1; k < e; ++k) o << " & ";
      } else {
        o << "\\multicolumn{" << e - c << "}{c}{" << LatexText(heads[c].first) << "}";
        rules += "\\cmidrule(lr){" + std::to_string(c + 1) + "-" + std::to_string(e) + "}";
      }
      c = e;
    }
    o << " \\\\\n" << rules << "\n";
  }
  for (std::size_t i = 0; i < n; ++i) o << (i ? " & " : "") << LatexText(heads[i].second);
  o << " \\\\\n\\midrule\n";
  for (const auto& r : g.rows) {
    for (std::size_t i = 0; i < r.size(); ++i) o << (i ? " & " : "") << LatexText(r[i]);
    o << " \\\\\n";
  }
  o << "\\bottomrule\n\\end{tabular}\n" << (scaled ? "}\n" : "") << "\\end{" << env << "}\n";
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

/// A table's closing note (plain text) after it, escaped for `f`. CSV
/// carries none: a CSV file holds one table, and the trials section lists
/// every outcome.
std::string WithNote(std::string table, const std::string& note, Format f) {
  if (note.empty()) return table;
  switch (f) {
    case Format::kTable:
      return table + TerminalText(note) + "\n";
    case Format::kMarkdown:
      return table + "\n" + MarkdownText(note) + "\n";
    default:
      return table;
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

std::string NotCountedNote(const std::vector<Table1Row>& rows) {
  return NotCountedSentence(NotCounted(rows));
}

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
  if (s == "behaviour" || s == "behavior") return Section::kBehaviour;
  if (s == "paper") return Section::kPaper;
  if (s == "seeds") return Section::kSeeds;
  if (s == "reasons") return Section::kReasons;
  if (s == "rule") return Section::kRule;
  return std::nullopt;
}

std::string TrialContext(const ReportData& data) {
  std::map<std::int64_t, int> per_model;
  std::set<std::string> benches, scorers;
  for (const TrialInfo& t : data.trials) {
    if (!IsScored(t.outcome)) continue;
    if (std::abs(t.offset) >= 1.0) ++per_model[t.model_id];
    benches.insert(t.bench.empty() ? "an unnamed bench" : t.bench);
    scorers.insert(t.scorer);
  }
  if (per_model.empty()) return {};
  int lo = per_model.begin()->second, hi = lo;
  for (const auto& [id, n] : per_model) {
    lo = std::min(lo, n);
    hi = std::max(hi, n);
  }
  std::map<std::pair<int, int>, int> seeds;  // (demo count, rep) -> models
  for (const ModelRecord& m : data.models) {
    if (per_model.count(m.id)) ++seeds[{DemoCount(m), static_cast<int>(m.rep)}];
  }
  int s_lo = seeds.empty() ? 0 : seeds.begin()->second, s_hi = s_lo;
  for (const auto& [cell, n] : seeds) {
    s_lo = std::min(s_lo, n);
    s_hi = std::max(s_hi, n);
  }
  auto range = [](int a, int b) {
    return a == b ? std::to_string(a) : std::to_string(a) + "-" + std::to_string(b);
  };
  std::string bench_list;
  for (const std::string& b : benches) bench_list += (bench_list.empty() ? "" : ", ") + b;
  const bool by_truth = scorers.size() == 1 && *scorers.begin() == "auto";
  const std::string rules = RulesText(RulesOf(data));
  return "Each model ran " + range(lo, hi) + " trials of 10 s at the demonstrated placements (" +
         range(s_lo, s_hi) + " model seed" + (s_hi == 1 ? "" : "s") + " per cell), on " +
         bench_list + ". A trial succeeds with exactly one gripper closure, made while " +
         (rules.empty() ? std::string("the operator judged the arm settled on the plant") : rules) +
         ", scored " +
         (by_truth ? "from the simulator's ground truth" : "by the operator or from ground truth") +
         ".";
}

std::string RulesText(const std::vector<SuccessRule>& rules) {
  std::string out;
  for (std::size_t i = 0; i < rules.size(); ++i) {
    out += (i == 0                  ? ""
            : i + 1 == rules.size() ? " (or, for some trials, "
                                    : "; or ") +
           RuleText(rules[i]);
  }
  if (rules.size() > 1) out += ")";
  return out;
}

std::string RuleText(const SuccessRule& rule) {
  return "the plant is centred within " + Fixed(rule.centre_tolerance_px, 1) +
         " px with at least " + Fixed(100 * rule.min_visible, 0) +
         "% of it in view, and no joint of base..wrist_rotate moved more than " +
         Fixed(rule.settle_step_rad, 3) + " rad in a tick over the " +
         std::to_string(rule.settle_ticks) + " ticks before it (" +
         (rule.settle_on == SettleOn::kHorns ? "on the servo horns: the arm an observer sees"
                                             : "on the commanded angles") +
         ")";
}

std::string RenderTable1(const std::vector<Table1Row>& rows, Format f, const std::string& context) {
  if (f == Format::kLatex) return LatexTable1(rows, context);
  std::string out = RenderGrid(Table1Grid(rows), f);
  if (f == Format::kTable)
    out +=
        "MSE x1e-3 in joint-position space (rad^2); success k/n at the demonstrated placements\n";
  return WithNote(std::move(out), NotCountedNote(rows), f);
}

std::string RenderWilson(const std::vector<Table1Row>& rows, Format f, const std::string& context) {
  const std::string note = NotCountedNote(rows);
  if (f == Format::kLatex) {
    return LatexGrid(WilsonGrid(rows),
                     "Task success $k/n$ at the demonstrated placements, per demo count and "
                     "representation, with two 95\\% intervals: Wilson's over the pooled trials, "
                     "and a two-stage bootstrap over training runs (models) and their trials, "
                     "never narrower than Wilson's." +
                         Sentence(context) + Sentence(note),
                     "tab:success_wilson");
  }
  std::string out = RenderGrid(WilsonGrid(rows), f);
  if (f == Format::kTable) {
    out +=
        "Success k/n at the demonstrated placements with two 95% intervals: Wilson's, the pooled "
        "trials as one binomial; over runs, a two-stage bootstrap over the cell's models and "
        "their trials (never narrower than Wilson's), which widens when training runs disagree.\n";
  }
  return WithNote(std::move(out), note, f);
}

std::string RenderGeneralisation(const std::vector<GeneralisationRow>& rows, Format f,
                                 const std::string& context) {
  const std::string note = NotCountedSentence(NotCounted(rows));
  if (f == Format::kLatex) {
    return LatexGrid(GeneralisationGrid(rows),
                     "Success at plant placements between the demonstrated left ($-1$) and right "
                     "($+1$) positions; $|dx|$: mean final horizontal distance of the plant from "
                     "the image centre (pixels)." +
                         Sentence(context) + Sentence(note),
                     "tab:generalisation");
  }
  return WithNote(RenderGrid(GeneralisationGrid(rows), f), note, f);
}

std::string RenderPaperComparison(const std::vector<Table1Row>& rows, Format f,
                                  const std::string& context) {
  const std::string what =
      "The paper's Table I beside this station's: test MSE x1e-3 (rad^2) and success at the "
      "demonstrated placements, this station's with a 95% interval over its training runs and "
      "trials (two-stage bootstrap, at least the pooled Wilson interval); p: Fisher's exact test "
      "of one common success rate (the station's trials pooled, the paper's 5); resolves: the "
      "smallest difference from this station's rate that a paper result of k/5 could show at "
      "the 5% level (nothing: no k/5 would). A large p is not agreement: with 5 paper trials only "
      "differences that large can be seen.";
  if (f == Format::kLatex) {
    return LatexGrid(PaperGrid(rows), LatexText(what) + Sentence(context), "tab:paper_comparison");
  }
  std::string out = RenderGrid(PaperGrid(rows), f);
  if (f == Format::kTable) out += what + "\n";
  return out;
}

std::string RenderSeedSummary(const std::vector<SeedRow>& rows, Format f,
                              const std::string& context) {
  const std::string what =
      "Over the model seeds of each cell: MSE x1e-3 (rad^2) and each seed's success rate at the "
      "demonstrated placements, mean +- sample standard deviation, and their range; the "
      "seeds' trials pooled, with a 95% interval from a two-stage bootstrap (training runs "
      "with replacement, then each run's trials; at least the pooled Wilson interval), which "
      "widens when the runs disagree; still "
      "improving: models whose best epoch was the last they ran (stopped at the budget while "
      "the validation MSE was still falling).";
  if (f == Format::kLatex) {
    return LatexGrid(SeedGrid(rows), LatexText(what) + Sentence(context), "tab:seeds");
  }
  std::string out = RenderGrid(SeedGrid(rows), f);
  if (f == Format::kTable) out += what + "\n";
  return out;
}

std::string RenderBehaviour(const std::vector<BehaviourRow>& rows, Format f,
                            const std::string& context) {
  if (f == Format::kLatex) {
    return LatexGrid(BehaviourGrid(rows),
                     "How the scored trials moved: seconds until the plant was first centred "
                     "(over the trials that centred it), the base joint's path and largest "
                     "single-tick move (rad), changes of direction of the base, and at "
                     "intermediate placements where the base ended between the model's "
                     "demonstrated end configurations (0 left, 1 right) and the share of trials "
                     "ending within 0.2 of one of them." +
                         Sentence(context),
                     "tab:behaviour");
  }
  return RenderGrid(BehaviourGrid(rows), f);
}

namespace {
std::string Signed(const std::optional<double>& px) {
  return px ? (*px >= 0 ? "+" : "") + Fixed(*px, 1) : "-";
}

Grid ReasonsGrid(const std::vector<ReasonRow>& rows) {
  Grid g{{"Demo Count", "Rep", "Placement", "Success", "Not centred", "Not settled", "No closure",
          "Repeated", "Fault", "Closure dx px", "Closure dy px", "Settle step rad",
          "Largest settle rad", "Base largest"},
         {}};
  for (const ReasonRow& r : rows) {
    const ReasonCell& c = r.cell;
    std::string not_centred = std::to_string(c.not_centred);
    if (c.early_closure > 0) not_centred += " (+" + std::to_string(c.early_closure) + " early)";
    const int settled = c.median_settle_rad ? c.measured : 0;
    g.rows.push_back(
        {std::to_string(r.demo_count), std::string(ToString(r.rep)), PlacementLabel(r.offset),
         Kn(c.success), not_centred, std::to_string(c.not_settled), std::to_string(c.no_closure),
         std::to_string(c.repeated), std::to_string(c.fault), Signed(c.median_dx_px),
         Signed(c.median_dy_px), Opt(c.median_settle_rad, 3), Opt(c.max_settle_rad, 3),
         settled > 0 ? std::to_string(c.base_largest) + "/" + std::to_string(settled) : "-"});
  }
  return g;
}
}  // namespace

std::string RenderReasons(const std::vector<ReasonRow>& rows, Format f,
                          const std::string& context) {
  const std::string what =
      "Why the trials at the demonstrated placements failed: not centred (the closure came "
      "with the plant off centre or not enough in view, whether or not the arm was still), not "
      "settled (centred, but the arm moved in the ticks before it), no closure, a repeated "
      "closure, a fault. Over the trials that closed: the plant's offset from the image centre "
      "at the first closure (medians, px, + right, + down), the largest single-tick joint "
      "move in the settle window (median, and the largest, rad), and how often that move was "
      "the base's.";
  if (f == Format::kLatex) {
    return LatexGrid(ReasonsGrid(rows), LatexText(what) + Sentence(context), "tab:reasons");
  }
  std::string out = RenderGrid(ReasonsGrid(rows), f);
  if (f == Format::kTable) out += what + "\n" + (context.empty() ? "" : context + "\n");
  return out;
}

namespace {
Grid RuleGrid(const std::vector<RuleRow>& rows, const std::vector<SuccessRule>& stored) {
  Grid g{{"Demo Count", "Rep", "Centred within px"}, {}};
  for (const double rad : kSensitivitySettleRad) g.header.push_back("settle " + Fixed(rad, 2));
  g.header.push_back("any motion");
  const auto is_stored = [&](double centre, double settle) {
    for (const SuccessRule& r : stored) {
      if (r.centre_tolerance_px == centre && r.settle_step_rad == settle) return true;
    }
    return false;
  };
  for (const RuleRow& r : rows) {
    std::vector<std::string> row = {std::to_string(r.demo_count), std::string(ToString(r.rep)),
                                    Fixed(r.centre_px, 0)};
    for (std::size_t k = 0; k < r.by_settle.size(); ++k) {
      const bool mark =
          k < std::size(kSensitivitySettleRad) && is_stored(r.centre_px, kSensitivitySettleRad[k]);
      row.push_back(Kn(r.by_settle[k]) + (mark ? "*" : ""));
    }
    g.rows.push_back(std::move(row));
  }
  return g;
}
}  // namespace

std::string RenderRuleSensitivity(const std::vector<RuleRow>& rows,
                                  const std::vector<SuccessRule>& stored, Format f,
                                  const std::string& context) {
  const std::string what =
      "Success at the demonstrated placements with the stored trials scored again by the same "
      "rule under other tolerances: the plant centred within 3-10 px, and no joint moving more "
      "than 0.01-0.15 rad in a tick over the settle window (any motion: no settle requirement). "
      "* marks the tolerances the trials were scored with.";
  if (f == Format::kLatex) {
    return LatexGrid(RuleGrid(rows, stored), LatexText(what) + Sentence(context), "tab:rule");
  }
  std::string out = RenderGrid(RuleGrid(rows, stored), f);
  if (f == Format::kTable) out += what + "\n";
  return out;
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

std::string RenderAblation(const std::vector<AblationArm>& arms, Format f) {
  std::set<int> counts;
  for (const AblationArm& a : arms) {
    for (const Table1Row& r : a.rows) counts.insert(r.demo_count);
  }
  Grid g{{"Experiment", "Bench", "Operator", "Seeds", "Rep"}, {}};
  for (int n : counts) g.header.push_back(std::to_string(n) + " demos");
  g.header.push_back("Test MSE range");
  for (const AblationArm& a : arms) {
    for (int rep = 0; rep < 2; ++rep) {
      std::vector<std::string> row{
          std::to_string(a.experiment_id) + (a.status == "complete" ? "" : " (" + a.status + ")"),
          a.bench, a.op, std::to_string(a.seeds), rep == 0 ? "delta" : "position"};
      std::optional<double> lo, hi;
      bool any = false;
      for (int n : counts) {
        const Table1Row* found = nullptr;
        for (const Table1Row& r : a.rows) found = r.demo_count == n ? &r : found;
        const Table1Cell* c = found ? (rep == 0 ? &found->delta : &found->position) : nullptr;
        row.push_back(c ? KnRuns(*c) : "-");
        if (c && c->models > 0) any = true;
        if (c && c->test_mse) {
          lo = std::min(lo.value_or(*c->test_mse), *c->test_mse);
          hi = std::max(hi.value_or(*c->test_mse), *c->test_mse);
        }
      }
      if (!any) continue;
      row.push_back(lo ? Mse(lo) + ".." + Mse(hi) : "-");
      g.rows.push_back(std::move(row));
    }
  }
  const std::string what =
      "The bench and the operator, one at a time: each sweep's success k/n at the demonstrated "
      "placements per demo count, with a 95% interval over its training runs and trials, and "
      "the range of its cells' mean test MSE x1e-3 (rad^2) over the demo counts. Bench: one "
      "fixed scene (bench:SEED) or a new plant, light and table per episode (randomised); "
      "operator: who recorded the pool (the human-like operator, or the earlier scripted "
      "expert). Every sweep is in the store, with its own tables under report --experiment ID.";
  if (f == Format::kLatex) return LatexGrid(g, LatexText(what), "tab:ablation");
  std::string out = RenderGrid(g, f);
  if (f == Format::kTable) out += what + "\n";
  return out;
}

std::string RenderReport(const ReportData& data, Format f, Section s) {
  const auto table1 = BuildTable1(data);
  const std::string context = TrialContext(data);
  switch (s) {
    case Section::kTable1:
      return RenderTable1(table1, f, context);
    case Section::kWilson:
      return RenderWilson(table1, f, context);
    case Section::kGeneralisation:
      return RenderGeneralisation(BuildGeneralisation(data), f, context);
    case Section::kBehaviour:
      return RenderBehaviour(BuildBehaviour(data), f, context);
    case Section::kPaper:
      return RenderPaperComparison(table1, f, context);
    case Section::kSeeds:
      return RenderSeedSummary(BuildSeedSummary(data), f, context);
    case Section::kTrials:
      return RenderTrials(data, f);
    case Section::kReasons:
      return RenderReasons(BuildReasons(data), f, context);
    case Section::kRule:
      return RenderRuleSensitivity(BuildRuleSensitivity(data), RulesOf(data), f, context);
    case Section::kAll:
      break;
  }
  if (f == Format::kCsv) return RenderTable1(table1, f, context);
  std::string out;
  if (!data.title.empty()) {
    out += Heading(Escaped(data.title, f), f) + (f == Format::kTable ? "\n" : "");
  }
  out += Heading("Table I: delta vs position", f) + RenderTable1(table1, f, context) + "\n";
  out += Heading("Success with 95% intervals", f) + RenderWilson(table1, f, context) + "\n";
  const auto gen = BuildGeneralisation(data);
  if (!gen.empty()) {
    out += Heading("Generalisation: placements never demonstrated", f) +
           RenderGeneralisation(gen, f, context);
  }
  const auto behaviour = BuildBehaviour(data);
  if (!behaviour.empty()) {
    out += "\n" + Heading("Behaviour of the scored trials", f) +
           RenderBehaviour(behaviour, f, context);
  }
  return out;
}

}  // namespace bc::reports
