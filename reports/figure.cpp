#include "reports/figure.hpp"

#include <plplot.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <utility>

#include "reports/escape.hpp"

namespace bc::reports {
namespace {

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  std::string s = buf;
  if (s == "-0" || s.find_first_not_of("-0.") == std::string::npos) {
    s.erase(0, s[0] == '-' ? 1 : 0);  // no "-0.0000"
  }
  return s;
}

/// An x value: integers (demo counts, epochs) without decimals.
std::string X(double v) { return v == std::floor(v) ? Fixed(v, 0) : Fixed(v, 4); }

/// Series with more points are drawn without marks.
constexpr std::size_t kMarkedPoints = 16;
constexpr double kDodge = 0.06;  ///< log2 units between two series at one demo count

struct Colour {
  const char* pgf;
  int r, g, b;
};
// Okabe-Ito's colour-blind safe set, its yellow (unreadable on white)
// replaced by a violet; black last.
constexpr std::array<Colour, 8> kPalette{{{"{rgb,255:red,0;green,114;blue,178}", 0, 114, 178},
                                          {"{rgb,255:red,213;green,94;blue,0}", 213, 94, 0},
                                          {"{rgb,255:red,0;green,158;blue,115}", 0, 158, 115},
                                          {"{rgb,255:red,204;green,121;blue,167}", 204, 121, 167},
                                          {"{rgb,255:red,230;green,159;blue,0}", 230, 159, 0},
                                          {"{rgb,255:red,86;green,180;blue,233}", 86, 180, 233},
                                          {"{rgb,255:red,117;green,112;blue,179}", 117, 112, 179},
                                          {"{rgb,255:red,0;green,0;blue,0}", 0, 0, 0}}};

bool Marked(const Panel& p, const Series& s) { return p.marks && s.x.size() <= kMarkedPoints; }

const Colour& PaletteAt(int i) { return kPalette[static_cast<std::size_t>(i) % kPalette.size()]; }

std::string RepName(ActionRep r) { return std::string(ToString(r)); }

/// Per demo count and representation, each counted model's value of `f`.
template <typename F>
std::map<int, std::array<std::vector<double>, 2>> PerModel(const ReportData& data, F&& f) {
  std::map<int, std::array<std::vector<double>, 2>> out;
  for (const ModelRecord& m : data.models) {
    if (const std::optional<double> v = f(m)) {
      out[DemoCount(m)][static_cast<int>(m.rep)].push_back(*v);
    }
  }
  return out;
}

/// "3 models per point" or "1-3 models per point".
std::string PerPoint(int fewest, int most, const char* what) {
  const std::string n =
      fewest == most ? std::to_string(most) : std::to_string(fewest) + "-" + std::to_string(most);
  return n + " " + what + (most == 1 ? "" : "s") + " per point";
}

Figure MseFigure(const ReportData& data, const FigureOptions& o) {
  const auto per_model = PerModel(
      data, [](const ModelRecord& m) -> std::optional<double> { return m.test_mse.overall * 1e3; });
  Panel p;
  p.x_label = "Demo count";
  p.y_label = "Test MSE (x1e-3 rad^2)";
  p.log2_x = true;
  p.log_y = true;
  int fewest = 1 << 30, most = 0;
  for (int rep = 0; rep < 2; ++rep) {
    Series s;
    s.label = rep == 0 ? "delta" : "position";
    s.colour = rep;
    for (const auto& [count, reps] : per_model) {
      const std::vector<double>& v = reps[static_cast<std::size_t>(rep)];
      if (v.empty()) continue;
      double sum = 0.0;
      for (double x : v) sum += x;
      s.x.push_back(count);
      s.y.push_back(sum / static_cast<double>(v.size()));
      s.y_low.push_back(*std::min_element(v.begin(), v.end()));
      s.y_high.push_back(*std::max_element(v.begin(), v.end()));
      fewest = std::min(fewest, static_cast<int>(v.size()));
      most = std::max(most, static_cast<int>(v.size()));
    }
    if (!s.x.empty()) p.series.push_back(std::move(s));
  }
  if (p.series.empty()) throw FigureError("no model with a test MSE in the records");
  if (o.paper) {
    for (int rep = 0; rep < 2; ++rep) {
      Series s;
      s.label = std::string("paper ") + (rep == 0 ? "delta" : "position");
      s.colour = rep;
      s.dashed = true;
      s.open_marks = true;
      s.dodge = kDodge;  // beside ours, never behind them
      for (const PaperRow& r : kPaperTable1) {
        s.x.push_back(r.demo_count);
        s.y.push_back(rep == 0 ? r.delta_test : r.position_test);
      }
      p.series.push_back(std::move(s));
    }
  }
  Figure f;
  f.caption =
      "Test MSE (x1e-3 rad^2, joint-position space) against demo count: each point the "
      "mean over the cell's models (training seeds), " +
      PerPoint(fewest, most, "model") + ", bars their range" +
      (o.paper ? "; dashed, hollow: the paper's Table I (one model a cell)." : ".");
  f.panels.push_back(std::move(p));
  return f;
}

Figure SuccessFigure(const ReportData& data, const FigureOptions& o) {
  const std::vector<Table1Row> rows = BuildTable1(data);
  Panel p;
  p.x_label = "Demo count";
  p.y_label = "Success rate (k/n)";
  p.log2_x = true;
  p.y_min = -0.05;
  p.y_max = 1.05;
  SuccessCount all;
  int fewest = 1 << 30, most = 0, fewest_models = 1 << 30, most_models = 0;
  for (int rep = 0; rep < 2; ++rep) {
    Series s;
    s.label = rep == 0 ? "delta" : "position";
    s.colour = rep;
    s.dodge = rep == 0 ? -kDodge : kDodge;
    for (const Table1Row& r : rows) {
      const Table1Cell& cell = rep == 0 ? r.delta : r.position;
      const SuccessCount& c = cell.success;
      all.trials += c.trials;
      all.successes += c.successes;
      all.aborted += c.aborted;
      all.estopped += c.estopped;
      if (c.trials == 0 || !cell.low) continue;
      s.x.push_back(r.demo_count);
      s.y.push_back(static_cast<double>(c.successes) / c.trials);
      s.y_low.push_back(*cell.low);
      s.y_high.push_back(*cell.high);
      fewest = std::min(fewest, c.trials);
      most = std::max(most, c.trials);
      fewest_models = std::min(fewest_models, cell.models);
      most_models = std::max(most_models, cell.models);
    }
    if (!s.x.empty()) p.series.push_back(std::move(s));
  }
  if (p.series.empty()) throw FigureError("no scored trial at the demonstrated placements");
  if (o.paper) {
    for (int rep = 0; rep < 2; ++rep) {
      Series s;
      s.label = std::string("paper ") + (rep == 0 ? "delta" : "position") + " (k/5)";
      s.colour = rep;
      s.dashed = true;
      s.open_marks = true;
      s.dodge = rep == 0 ? -3 * kDodge : 3 * kDodge;  // outside ours: never hidden
      for (const PaperRow& r : kPaperTable1) {
        const SuccessCount k{rep == 0 ? r.delta_successes : r.position_successes, r.trials};
        s.x.push_back(r.demo_count);
        s.y.push_back(static_cast<double>(k.successes) / k.trials);
        s.y_low.push_back(k.WilsonLow());
        s.y_high.push_back(k.WilsonHigh());
      }
      p.series.push_back(std::move(s));
    }
  }
  Figure f;
  const std::string excluded = all.Excluded();
  f.caption = "Success rate at the demonstrated placements (left, right) against demo count, " +
              std::to_string(all.trials) + " scored trials" +
              (excluded.empty() ? "" : " (" + excluded + ", not counted)") + ", " +
              PerPoint(fewest, most, "trial") + " from " +
              PerPoint(fewest_models, most_models, "model") +
              "; bars: 95% intervals over training runs and trials (two-stage bootstrap, at least "
              "Wilson's)" +
              (o.paper ? "; dashed, hollow: the paper's k/5 with Wilson 95% intervals." : ".");
  f.panels.push_back(std::move(p));
  return f;
}

Figure BehaviourFigure(const ReportData& data) {
  // Each model's own means at the demonstrated placements, for the bars.
  std::map<std::int64_t, std::vector<const TrialInfo*>> by_model;
  for (const TrialInfo& t : data.trials) by_model[t.model_id].push_back(&t);
  std::map<int, std::array<std::vector<BehaviourCell>, 2>> per_model;
  for (const ModelRecord& m : data.models) {
    ReportData one;
    one.models = {m};
    one.demo_ends = data.demo_ends;
    for (const TrialInfo* t : by_model[m.id]) one.trials.push_back(*t);
    for (const BehaviourRow& r : BuildBehaviour(one)) {
      if (r.offset) continue;
      per_model[r.demo_count][static_cast<int>(m.rep)].push_back(
          m.rep == ActionRep::kDelta ? r.delta : r.position);
    }
  }
  const auto range = [](const std::vector<BehaviourCell>& cells, auto field) {
    std::pair<double, double> lo_hi{std::numeric_limits<double>::infinity(),
                                    -std::numeric_limits<double>::infinity()};
    for (const BehaviourCell& c : cells) {
      if (const std::optional<double>& v = c.*field) {
        lo_hi.first = std::min(lo_hi.first, *v);
        lo_hi.second = std::max(lo_hi.second, *v);
      }
    }
    return lo_hi;
  };
  Panel over, step;
  over.x_label = step.x_label = "Demo count";
  over.log2_x = step.log2_x = true;
  over.y_label = "Overshoots per trial";
  step.y_label = "Largest base step per tick (rad)";
  over.y_min = step.y_min = 0.0;
  int trials = 0;
  for (int rep = 0; rep < 2; ++rep) {
    Series so, ss;
    so.label = ss.label = rep == 0 ? "delta" : "position";
    so.colour = ss.colour = rep;
    so.dodge = ss.dodge = rep == 0 ? -kDodge : kDodge;
    for (const BehaviourRow& r : BuildBehaviour(data)) {
      if (r.offset) continue;  // the demonstrated placements only
      const BehaviourCell& c = rep == 0 ? r.delta : r.position;
      const std::vector<BehaviourCell>& models = per_model[r.demo_count][rep];
      trials += c.trials;
      if (c.overshoots) {
        const auto [lo, hi] = range(models, &BehaviourCell::overshoots);
        so.x.push_back(r.demo_count);
        so.y.push_back(*c.overshoots);
        so.y_low.push_back(std::min(lo, *c.overshoots));
        so.y_high.push_back(std::max(hi, *c.overshoots));
      }
      if (c.max_base_step_rad) {
        const auto [lo, hi] = range(models, &BehaviourCell::max_base_step_rad);
        ss.x.push_back(r.demo_count);
        ss.y.push_back(*c.max_base_step_rad);
        ss.y_low.push_back(std::min(lo, *c.max_base_step_rad));
        ss.y_high.push_back(std::max(hi, *c.max_base_step_rad));
      }
    }
    if (!so.x.empty()) over.series.push_back(std::move(so));
    if (!ss.x.empty()) step.series.push_back(std::move(ss));
  }
  if (over.series.empty() && step.series.empty()) {
    throw FigureError("no scored trial with behaviour metrics at the demonstrated placements");
  }
  Figure f;
  f.caption =
      "Behaviour of the scored trials at the demonstrated placements (left, right) against demo "
      "count, " +
      std::to_string(trials) +
      " trials: overshoots of the base per trial and its largest single-tick step, each point "
      "the mean over the cell's trials, bars the range of its models' own means.";
  f.panels.push_back(std::move(over));
  f.panels.push_back(std::move(step));
  return f;
}

Figure CurvesFigure(const ReportData& data, const FigureOptions& o) {
  std::vector<const ModelRecord*> chosen;
  if (o.models.empty()) {
    for (const ModelRecord& m : data.models) chosen.push_back(&m);
  } else {
    for (const std::int64_t id : o.models) {
      const auto it = std::find_if(data.models.begin(), data.models.end(),
                                   [id](const ModelRecord& m) { return m.id == id; });
      if (it == data.models.end()) {
        throw FigureError("model " + std::to_string(id) + " is not among the report's models");
      }
      chosen.push_back(&*it);
    }
  }
  if (chosen.empty()) throw FigureError("no model in the records");
  if (o.models.empty()) {  // the legend by representation, then demo count
    std::stable_sort(chosen.begin(), chosen.end(), [](const ModelRecord* a, const ModelRecord* b) {
      return std::pair(static_cast<int>(a->rep), DemoCount(*a)) <
             std::pair(static_cast<int>(b->rep), DemoCount(*b));
    });
  }
  // One colour per demo count, solid for delta and dashed for position; a
  // cell's seeds share its style and its one legend entry.
  std::set<int> counts;
  for (const ModelRecord* m : chosen) counts.insert(DemoCount(*m));
  Panel loss, val;
  loss.x_label = val.x_label = "Epoch";
  loss.y_label = "Training loss";
  loss.marks = val.marks = false;  // a curve's epochs, however few, are a line
  val.y_label = "Validation MSE (x1e-3 rad^2)";
  loss.log_y = val.log_y = true;
  std::vector<std::string> without;
  std::set<std::pair<int, int>> labelled;
  int drawn = 0;
  for (const ModelRecord* m : chosen) {
    if (m->curve.empty()) {
      without.push_back(std::to_string(m->id));
      continue;
    }
    const int count = DemoCount(*m);
    Series sl, sv;
    sl.label = sv.label = RepName(m->rep) + ", " + std::to_string(count) + " demos";
    sl.colour = sv.colour = static_cast<int>(std::distance(counts.begin(), counts.find(count)));
    sl.dashed = sv.dashed = m->rep == ActionRep::kPosition;
    sl.in_legend = sv.in_legend = labelled.insert({count, static_cast<int>(m->rep)}).second;
    ++drawn;
    for (const EpochPoint& e : m->curve) {
      if (e.train_loss > 0.0) {
        sl.x.push_back(e.epoch);
        sl.y.push_back(e.train_loss);
      }
      if (e.val_mse > 0.0) {
        sv.x.push_back(e.epoch);
        sv.y.push_back(e.val_mse * 1e3);
      }
    }
    loss.series.push_back(std::move(sl));
    val.series.push_back(std::move(sv));
  }
  if (loss.series.empty()) {
    throw FigureError("the store keeps no training curve for the chosen models");
  }
  Figure f;
  f.caption = "Training curves of " + std::to_string(drawn) +
              " model(s), one line each (a cell's seeds share its colour and line): training loss "
              "(standardised targets) and validation MSE (x1e-3 rad^2, joint-position space) per "
              "epoch" +
              (without.empty() ? "." : "; no curve stored for model(s) " + [&] {
                std::string s;
                for (const std::string& w : without) s += (s.empty() ? "" : ", ") + w;
                return s;
              }() + ".");
  f.panels.push_back(std::move(loss));
  f.panels.push_back(std::move(val));
  return f;
}

// --- pgfplots ---------------------------------------------------------------

/// Panels that draw the same series (behaviour, curves) share one legend,
/// under the last panel.
bool SharedLegend(const Figure& figure) {
  bool shared = figure.panels.size() > 1;
  for (const Panel& p : figure.panels) {
    shared = shared && p.series.size() == figure.panels[0].series.size();
    for (std::size_t k = 0; shared && k < p.series.size(); ++k) {
      shared = p.series[k].label == figure.panels[0].series[k].label;
    }
  }
  return shared;
}

/// A label for LaTeX: the station's own words, with its few specials typeset.
std::string PgfLabel(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.compare(i, 6, "x1e-3 ") == 0) {
      out += "$\\times 10^{-3}$ ";
      i += 5;
    } else if (s.compare(i, 5, "rad^2") == 0) {
      out += "rad$^2$";
      i += 4;
    } else {
      out += LatexText(std::string(1, s[i]));
    }
  }
  return out;
}

/// Circles for one representation, squares for the other; hollow for references.
std::string PgfMark(const Series& s) {
  if (s.colour % 2 == 0) return s.open_marks ? "o" : "*";
  return s.open_marks ? "square" : "square*";
}

std::set<double> XTicks(const Panel& p) {
  std::set<double> ticks;
  for (const Series& s : p.series) ticks.insert(s.x.begin(), s.x.end());
  return ticks;
}

}  // namespace

std::optional<FigureKind> ParseFigureKind(std::string_view s) {
  if (s == "mse") return FigureKind::kMse;
  if (s == "success") return FigureKind::kSuccess;
  if (s == "behaviour") return FigureKind::kBehaviour;
  if (s == "curves") return FigureKind::kCurves;
  return std::nullopt;
}

std::optional<FigureSize> ParseFigureSize(std::string_view s) {
  if (s == "column") return FigureSize::kColumn;
  if (s == "page") return FigureSize::kPage;
  return std::nullopt;
}

std::optional<FigureFormat> ParseFigureFormat(std::string_view s) {
  if (s == "pgfplots") return FigureFormat::kPgfplots;
  if (s == "svg") return FigureFormat::kSvg;
  if (s == "png") return FigureFormat::kPng;
  return std::nullopt;
}

Figure BuildFigure(const ReportData& data, FigureKind kind, const FigureOptions& options) {
  Figure f;
  switch (kind) {
    case FigureKind::kMse:
      f = MseFigure(data, options);
      break;
    case FigureKind::kSuccess:
      f = SuccessFigure(data, options);
      break;
    case FigureKind::kBehaviour:
      f = BehaviourFigure(data);
      break;
    case FigureKind::kCurves:
      f = CurvesFigure(data, options);
      break;
  }
  f.caption += " Source: " + data.title + ".";
  f.size = options.size;
  return f;
}

std::string RenderPgfplots(const Figure& figure) {
  const bool page = figure.size == FigureSize::kPage;
  const std::size_t panels = std::max<std::size_t>(1, figure.panels.size());
  // Column: panels stacked, each the column's width; page: side by side.
  // pgfplots' width counts the labels only roughly: leave 0.2 in spare.
  const double width_in = page ? (kPageInches - 0.2 - 0.15 * static_cast<double>(panels - 1)) /
                                     static_cast<double>(panels)
                               : kColumnInches - 0.2;
  const bool shared = SharedLegend(figure);
  std::string out = "% " + PgfLabel(figure.caption) + "\n";
  out += "% Needs \\usepackage{pgfplots} (compat 1.16 or later). " +
         std::string(page ? "Full text width (7.16 in)" : "One column (3.5 in)") +
         ", \\footnotesize text.\n";
  out += "\\begin{tikzpicture}[font=\\footnotesize]\n";
  for (std::size_t i = 0; i < figure.panels.size(); ++i) {
    const Panel& p = figure.panels[i];
    const std::string name = "panel" + std::to_string(i + 1);
    const std::string before = "panel" + std::to_string(i);
    out += "\\begin{axis}[\n  name=" + name + ",\n";
    if (i > 0) {
      out += page ? "  at={(" + before + ".outer north east)}, anchor=outer north west,\n"
                  : "  at={(" + before + ".outer south west)}, anchor=outer north west,\n";
    }
    out += "  width=" + Fixed(width_in, 2) + "in, height=" + (page ? "2.4in" : "2.2in") + ",\n";
    out += "  tick label style={font=\\footnotesize}, label style={font=\\footnotesize},\n";
    if (p.log2_x) {
      out += "  xmode=log, log basis x=2, log ticks with fixed point,\n  xtick={";
      bool first = true;
      for (double t : XTicks(p)) {
        out += (first ? "" : ",") + X(t);
        first = false;
      }
      out += "},\n";
    }
    // Linear axes keep plain numbers (0.05, never 5*10^-2).
    out += p.log_y ? "  ymode=log, log ticks with fixed point,\n"
                   : "  scaled y ticks=false, y tick label style={/pgf/number format/fixed},\n";
    if (p.y_min) out += "  ymin=" + Fixed(*p.y_min, 2) + ",\n";
    if (p.y_max) out += "  ymax=" + Fixed(*p.y_max, 2) + ",\n";
    out += "  xlabel={" + PgfLabel(p.x_label) + "},\n  ylabel={" + PgfLabel(p.y_label) + "},\n";
    const bool legend = !shared || i + 1 == figure.panels.size();
    // Below the axis, two columns, the width of the panel.
    out += legend ? "  legend style={font=\\scriptsize, at={(0.5,-0.22)}, anchor=north, "
                    "legend columns=2, /tikz/every even column/.append style={column sep=4pt}},\n"
                    "  legend cell align=left,\n"
                  : "";
    out += "]\n";
    for (const Series& s : p.series) {
      const Colour& c = PaletteAt(s.colour);
      const bool errors = !s.y_low.empty();
      const bool entry = legend && s.in_legend;
      out += "\\addplot+[color=" + std::string(c.pgf) + ", " +
             (s.marks_only ? "only marks" : (s.dashed ? "dashed" : "solid")) +
             ", mark=" + (Marked(p, s) ? PgfMark(s) : "none") +
             ", mark options={solid}, mark size=1.5pt";
      if (!entry) out += ", forget plot";
      if (s.dodge != 0.0) out += ", xshift=" + Fixed(s.dodge * 40.0, 1) + "pt";
      if (errors) out += ", error bars/.cd, y dir=both, y explicit";
      out += "] coordinates {\n";
      for (std::size_t k = 0; k < s.x.size(); ++k) {
        out += "  (" + X(s.x[k]) + "," + Fixed(s.y[k], 4) + ")";
        if (errors) {
          out += " += (0," + Fixed(s.y_high[k] - s.y[k], 4) + ") -= (0," +
                 Fixed(s.y[k] - s.y_low[k], 4) + ")";
        }
        out += "\n";
      }
      out += "};\n";
      if (entry) out += "\\addlegendentry{" + PgfLabel(s.label) + "}\n";
    }
    out += "\\end{axis}\n";
  }
  out += "\\end{tikzpicture}\n";
  return out;
}

// --- PLplot -----------------------------------------------------------------

namespace {

bool HasDevice(const char* name) {
  std::array<const char*, 128> menus{}, names{};
  const char** m = menus.data();
  const char** n = names.data();
  int count = static_cast<int>(names.size());
  plgDevs(&m, &n, &count);
  for (int i = 0; i < count; ++i) {
    if (std::string_view(names[static_cast<std::size_t>(i)]) == name) return true;
  }
  return false;
}

/// PLplot text: '#' starts an escape; the station's units get their
/// superscripts.
std::string PlText(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.compare(i, 5, "x1e-3") == 0) {
      out +=
          "\xc3\x97"
          "10#u-3#d";  // U+00D7 multiplication sign
      i += 4;
    } else if (s.compare(i, 5, "rad^2") == 0) {
      out += "rad#u2#d";
      i += 4;
    } else if (s[i] == '#') {
      out += "##";
    } else {
      out += s[i];
    }
  }
  return out;
}

struct AxisLabels {
  bool log2_x = false;
  bool log_y = false;
};

void LabelTick(PLINT axis, PLFLT value, char* label, PLINT length, PLPointer data) {
  const AxisLabels& a = *static_cast<const AxisLabels*>(data);
  double v = value;
  if (axis == PL_X_AXIS && a.log2_x) v = std::exp2(value);
  if (axis == PL_Y_AXIS && a.log_y) v = std::pow(10.0, value);
  if (std::fabs(v - std::round(v)) < 1e-9 * std::max(1.0, std::fabs(v))) {
    std::snprintf(label, static_cast<std::size_t>(length), "%.0f", std::round(v));
  } else {
    std::snprintf(label, static_cast<std::size_t>(length), "%g", v);
  }
}

constexpr double kTextMm = 2.3;  ///< PLplot's character height for 8 pt type, real mm
/// Device mm per real mm: PLplot's drivers keep their own notion of a mm
/// (pngcairo about 90 dpi), so sizes are scaled to the page set in inches.
double g_mm = 1.0;
constexpr PLINT kWhite = 14;  ///< cmap0 entries set in PlotFigure
constexpr PLINT kBlack = 15;

double Tx(const Panel& p, double x) { return p.log2_x ? std::log2(x) : x; }
double Ty(const Panel& p, double y) {
  return p.log_y ? std::log10(std::max(y, std::numeric_limits<double>::min())) : y;
}

const char* Mark(const Series& s) {
  if (s.colour % 2 == 0) return s.open_marks ? "#[0x25cb]" : "#[0x25cf]";  // circles
  return s.open_marks ? "#[0x25a1]" : "#[0x25a0]";                         // squares
}

/// Circles or squares centred exactly on the points (a font's glyphs sit a
/// little off their anchor), hollow ones white inside; about 5 mm across.
void DrawMarks(const Series& s, PLINT colour, const std::vector<PLFLT>& x,
               const std::vector<PLFLT>& y) {
  PLFLT sx0 = 0, sx1 = 0, sy0 = 0, sy1 = 0, dx0 = 0, dx1 = 0, dy0 = 0, dy1 = 0;
  PLFLT wx0 = 0, wx1 = 0, wy0 = 0, wy1 = 0;
  plgspa(&sx0, &sx1, &sy0, &sy1);  // subpage, mm
  plgvpd(&dx0, &dx1, &dy0, &dy1);  // viewport, fraction of the subpage
  plgvpw(&wx0, &wx1, &wy0, &wy1);  // world window
  const double radius_mm = 0.7 * g_mm;
  const double rx = radius_mm * (wx1 - wx0) / ((sx1 - sx0) * (dx1 - dx0));
  const double ry = radius_mm * (wy1 - wy0) / ((sy1 - sy0) * (dy1 - dy0));
  const bool circle = s.colour % 2 == 0;
  const double pi = std::acos(-1.0);
  for (std::size_t k = 0; k < x.size(); ++k) {
    std::vector<PLFLT> px, py;
    const int sides = circle ? 24 : 4;
    for (int j = 0; j <= sides; ++j) {
      const double angle = circle ? 2.0 * pi * j / sides : pi / 4 + pi / 2 * j;
      const double f = circle ? 1.0 : 0.9 * std::sqrt(2.0);
      px.push_back(x[k] + f * rx * std::cos(angle));
      py.push_back(y[k] + f * ry * std::sin(angle));
    }
    const PLINT n = static_cast<PLINT>(px.size());
    plcol0(s.open_marks ? kWhite : colour);
    plfill(n, px.data(), py.data());
    plcol0(colour);
    plline(n, px.data(), py.data());
  }
}

/// Lines and bars: about 0.3 mm.
double LineWidth() { return 1.2 * g_mm; }

/// A panel's series each get their own cmap0 entry (1..13), set before it is drawn.
PLINT ColourIndex(std::size_t series) { return static_cast<PLINT>(1 + series % 13); }

/// Draws one panel (axes, bars, lines, marks) in the viewport [x0, x1] x [y0, y1].
void DrawPanel(const Panel& p, double x0, double x1, double y0, double y1) {
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin;
  double ymin = xmin, ymax = -xmin;
  for (const Series& s : p.series) {
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      const double x = Tx(p, s.x[k]) + s.dodge;
      xmin = std::min(xmin, x);
      xmax = std::max(xmax, x);
      ymin = std::min(ymin, Ty(p, s.y_low.empty() ? s.y[k] : s.y_low[k]));
      ymax = std::max(ymax, Ty(p, s.y_high.empty() ? s.y[k] : s.y_high[k]));
    }
  }
  if (!std::isfinite(xmin)) xmin = 0, xmax = 1, ymin = 0, ymax = 1;
  const double xpad = p.log2_x ? 0.4 : std::max(0.5, 0.03 * (xmax - xmin));
  xmin -= xpad;
  xmax += xpad;
  if (p.y_min) ymin = p.log_y ? ymin : std::min(ymin, *p.y_min);
  if (p.y_max) ymax = p.log_y ? ymax : std::max(ymax, *p.y_max);
  if (ymax - ymin < 1e-9) ymin -= 0.5, ymax += 0.5;
  const double ypad = (ymax - ymin) * 0.08;
  if (!p.y_min) ymin -= ypad;
  if (!p.y_max) ymax += ypad;

  plvpor(x0, x1, y0, y1);
  plwind(xmin, xmax, ymin, ymax);
  plcol0(kBlack);
  plwidth(0.6 * g_mm);
  pllsty(1);
  AxisLabels labels{p.log2_x, p.log_y};
  plslabelfunc(LabelTick, &labels);
  // Every tick labelled by LabelTick ("o"): plain numbers, never PLplot's
  // separate "x10^n" factor, which would collide with the panel above.
  plbox(p.log2_x ? "bcnost" : "bcnost", p.log2_x ? 1.0 : 0.0, 0, p.log_y ? "bcnostvl" : "bcnostv",
        0.0, 0);
  plslabelfunc(nullptr, nullptr);
  if (p.log_y && ymax - ymin < 1.5) {
    // Under a decade and a half PLplot labels one or two decades only: label
    // the 2 and 5 ticks between them too.
    for (int decade = static_cast<int>(std::floor(ymin)); decade <= std::ceil(ymax); ++decade) {
      for (const double m : {2.0, 5.0}) {
        const double v = m * std::pow(10.0, decade);
        const double at = (std::log10(v) - ymin) / (ymax - ymin);
        if (at < 0.02 || at > 0.98) continue;
        char label[32];
        std::snprintf(label, sizeof label, "%g", v);
        plmtex("lv", 0.7, at, 1.0, label);
      }
    }
  }
  plmtex("b", 3.0, 0.5, 0.5, PlText(p.x_label).c_str());
  plmtex("l", 4.6, 0.5, 0.5, PlText(p.y_label).c_str());

  // Drawn last to first, so the measured series (listed first) lie on top
  // of the references.
  for (std::size_t si = p.series.size(); si-- > 0;) {
    const Series& s = p.series[si];
    const PLINT index = ColourIndex(si);
    const Colour& c = PaletteAt(s.colour);
    plscol0(index, c.r, c.g, c.b);  // set here: a later series may reuse the entry
    plcol0(index);
    std::vector<PLFLT> x, y, lo, hi;
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      x.push_back(Tx(p, s.x[k]) + s.dodge);
      y.push_back(Ty(p, s.y[k]));
      if (!s.y_low.empty()) {
        lo.push_back(Ty(p, s.y_low[k]));
        hi.push_back(Ty(p, s.y_high[k]));
      }
    }
    const PLINT n = static_cast<PLINT>(x.size());
    plwidth(LineWidth());
    if (!lo.empty()) {
      pllsty(1);
      plerry(n, x.data(), lo.data(), hi.data());
    }
    if (!s.marks_only && n > 1) {
      pllsty(s.dashed ? 3 : 1);
      plline(n, x.data(), y.data());
      pllsty(1);
    }
    // Markers only where a series has few points (a curve's epochs would blot).
    if (Marked(p, s)) DrawMarks(s, index, x, y);
  }
}

/// The legend of `p`'s series (those in_legend), two columns, in the
/// viewport band [x0, x1] x [y0, y1] under the panels.
void DrawLegend(const Panel& p, double x0, double x1, double y0, double y1) {
  std::vector<std::string> texts, marks;
  std::vector<PLINT> opts, colours, styles, numbers;
  std::vector<PLFLT> widths, scales;
  for (std::size_t si = 0; si < p.series.size(); ++si) {
    const Series& s = p.series[si];
    if (!s.in_legend) continue;
    const bool marked = Marked(p, s);
    const PLINT index = ColourIndex(texts.size());  // one entry each (at most 13)
    const Colour& c = PaletteAt(s.colour);
    plscol0(index, c.r, c.g, c.b);
    texts.push_back(PlText(s.label));
    opts.push_back((s.marks_only ? 0 : PL_LEGEND_LINE) | (marked ? PL_LEGEND_SYMBOL : 0));
    colours.push_back(index);
    styles.push_back(s.dashed ? 3 : 1);
    widths.push_back(LineWidth());
    scales.push_back(0.8);
    numbers.push_back(1);
    marks.push_back(Mark(s));
  }
  if (texts.empty()) return;
  plvpor(x0, x1, y0, y1);
  plwind(0.0, 1.0, 0.0, 1.0);
  std::vector<const char*> text_ptrs, mark_ptrs;
  for (const std::string& t : texts) text_ptrs.push_back(t.c_str());
  for (const std::string& m : marks) mark_ptrs.push_back(m.c_str());
  std::vector<PLINT> text_colours(texts.size(), kBlack);
  const PLINT count = static_cast<PLINT>(texts.size());
  const PLINT rows = (count + 1) / 2;
  PLFLT legend_w = 0, legend_h = 0;
  plcol0(kBlack);
  pllegend(&legend_w, &legend_h, PL_LEGEND_BACKGROUND | PL_LEGEND_ROW_MAJOR,
           PL_POSITION_INSIDE | PL_POSITION_TOP, 0.0, 0.0, 0.06, kWhite, kBlack, 1, rows,
           count > 1 ? 2 : 1, count, opts.data(), 0.5, 1.0, 1.4, 0.0, text_colours.data(),
           text_ptrs.data(), nullptr, nullptr, nullptr, nullptr, colours.data(), styles.data(),
           widths.data(), colours.data(), scales.data(), numbers.data(), mark_ptrs.data());
}

}  // namespace

void PlotFigure(const Figure& figure, FigureFormat format, const std::string& path) {
  if (format == FigureFormat::kPgfplots) {
    throw FigureError("pgfplots is text: render it with RenderPgfplots");
  }
  const char* device = format == FigureFormat::kSvg ? "svg" : "pngcairo";
  if (!HasDevice(device)) {
    throw FigureError(std::string("PLplot has no '") + device + "' driver" +
                      (format == FigureFormat::kPng ? " (install plplot-driver-cairo)" : ""));
  }
  if (std::FILE* probe = std::fopen(path.c_str(), "ab")) {
    std::fclose(probe);
  } else {
    throw FigureError("cannot write " + path);
  }
  // The figure's size in inches, the panels in a grid (column: stacked;
  // page: side by side) and the legend in a band under them; PNG at 300
  // dpi, SVG at 72 units an inch, text 8 pt at that size.
  const bool page = figure.size == FigureSize::kPage;
  const int panels = static_cast<int>(std::max<std::size_t>(1, figure.panels.size()));
  const int columns = page ? panels : 1;
  const int rows = page ? 1 : panels;
  const Panel& keyed = figure.panels.back();
  int entries = 0;
  for (const Series& s : keyed.series) entries += s.in_legend ? 1 : 0;
  const double width_in = page ? kPageInches : kColumnInches;
  const double panel_in = page ? 2.3 : 2.0;
  const double legend_in = 0.1 + 0.16 * ((entries + 1) / 2);
  const double height_in = rows * panel_in + legend_in;
  const double dpi = format == FigureFormat::kPng ? 300.0 : 72.0;
  PLINT stream = 0;
  plmkstrm(&stream);
  plsdev(device);
  plsfnam(path.c_str());
  plspage(dpi, dpi, static_cast<PLINT>(std::lround(width_in * dpi)),
          static_cast<PLINT>(std::lround(height_in * dpi)), 0, 0);
  plscolbg(255, 255, 255);
  plscol0(kWhite, 255, 255, 255);
  plscol0(kBlack, 0, 0, 0);
  plinit();
  pladv(0);
  PLFLT mm_x0 = 0, mm_x1 = 0, mm_y0 = 0, mm_y1 = 0;
  plgspa(&mm_x0, &mm_x1, &mm_y0, &mm_y1);
  g_mm = (mm_x1 - mm_x0) / (width_in * 25.4);
  plschr(kTextMm * g_mm, 1.0);
  // Margins in inches: the y label and tick labels on the left, the x label
  // and its ticks below each panel.
  const double left = 0.55, right = 0.08, top = 0.08, below = 0.42, gap = 0.12;
  const double cell_w = width_in / columns;
  for (int i = 0; i < static_cast<int>(figure.panels.size()); ++i) {
    const int col = page ? i : 0, row = page ? 0 : i;
    const double x0 = (col * cell_w + left) / width_in;
    const double x1 = ((col + 1) * cell_w - right - (col + 1 < columns ? gap : 0.0)) / width_in;
    const double y1 = 1.0 - (row * panel_in + top) / height_in;
    const double y0 = 1.0 - ((row + 1) * panel_in - below) / height_in;
    DrawPanel(figure.panels[static_cast<std::size_t>(i)], x0, x1, y0, y1);
  }
  // One legend: the last panel's (every multi-panel figure shares its series).
  DrawLegend(keyed, 0.05 / width_in, 1.0 - 0.05 / width_in, 0.02 / height_in,
             (legend_in - 0.02) / height_in);
  plend1();
}

}  // namespace bc::reports
