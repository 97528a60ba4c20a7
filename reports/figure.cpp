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

/// Series with more points (a curve's epochs) are drawn without marks.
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

const Colour& PaletteAt(int i) { return kPalette[static_cast<std::size_t>(i) % kPalette.size()]; }

std::string RepName(ActionRep r) { return std::string(ToString(r)); }

Figure MseFigure(const ReportData& data, const FigureOptions& o) {
  const std::vector<Table1Row> rows = BuildTable1(data);
  Panel p;
  p.x_label = "Demo count";
  p.y_label = "Test MSE (x1e-3 rad^2)";
  p.log2_x = true;
  p.log_y = true;
  int models = 0;
  for (int rep = 0; rep < 2; ++rep) {
    Series s;
    s.label = rep == 0 ? "delta" : "position";
    s.colour = rep;
    for (const Table1Row& r : rows) {
      const Table1Cell& c = rep == 0 ? r.delta : r.position;
      if (!c.test_mse) continue;
      s.x.push_back(r.demo_count);
      s.y.push_back(*c.test_mse * 1e3);
      models += c.models;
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
      for (const PaperRow& r : kPaperTable1) {
        s.x.push_back(r.demo_count);
        s.y.push_back(rep == 0 ? r.delta_test : r.position_test);
      }
      p.series.push_back(std::move(s));
    }
  }
  Figure f;
  f.title = "Test MSE against demo count";
  f.caption = "Test MSE (x1e-3 rad^2, joint-position space) against demo count, mean over " +
              std::to_string(models) + " model" + (models == 1 ? "" : "s") + " (seeds)" +
              (o.paper ? "; dashed: the paper's Table I." : ".");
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
  for (int rep = 0; rep < 2; ++rep) {
    Series s;
    s.label = rep == 0 ? "delta" : "position";
    s.colour = rep;
    s.dodge = rep == 0 ? -kDodge : kDodge;
    for (const Table1Row& r : rows) {
      const SuccessCount& c = (rep == 0 ? r.delta : r.position).success;
      all.trials += c.trials;
      all.successes += c.successes;
      all.aborted += c.aborted;
      all.estopped += c.estopped;
      if (c.trials == 0) continue;
      s.x.push_back(r.demo_count);
      s.y.push_back(static_cast<double>(c.successes) / c.trials);
      s.y_low.push_back(c.WilsonLow());
      s.y_high.push_back(c.WilsonHigh());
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
      s.dodge = rep == 0 ? -kDodge : kDodge;
      for (const PaperRow& r : kPaperTable1) {
        s.x.push_back(r.demo_count);
        s.y.push_back(static_cast<double>(rep == 0 ? r.delta_successes : r.position_successes) /
                      r.trials);
      }
      p.series.push_back(std::move(s));
    }
  }
  Figure f;
  f.title = "Success at the demonstrated placements";
  const std::string excluded = all.Excluded();
  f.caption = "Success rate at the demonstrated placements (left, right) against demo count, " +
              std::to_string(all.trials) + " scored trials" +
              (excluded.empty() ? "" : " (" + excluded + ", not counted)") +
              "; error bars: Wilson 95% intervals" + (o.paper ? "; dashed: the paper's k/5." : ".");
  f.panels.push_back(std::move(p));
  return f;
}

Figure BehaviourFigure(const ReportData& data) {
  Panel over, step;
  over.x_label = step.x_label = "Demo count";
  over.log2_x = step.log2_x = true;
  over.y_label = "Overshoots per trial";
  step.y_label = "Largest base step (rad)";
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
      trials += c.trials;
      if (c.overshoots) {
        so.x.push_back(r.demo_count);
        so.y.push_back(*c.overshoots);
      }
      if (c.max_base_step_rad) {
        ss.x.push_back(r.demo_count);
        ss.y.push_back(*c.max_base_step_rad);
      }
    }
    if (!so.x.empty()) over.series.push_back(std::move(so));
    if (!ss.x.empty()) step.series.push_back(std::move(ss));
  }
  if (over.series.empty() && step.series.empty()) {
    throw FigureError("no scored trial with behaviour metrics at the demonstrated placements");
  }
  Figure f;
  f.title = "Behaviour at the demonstrated placements";
  f.caption =
      "Behaviour of the scored trials at the demonstrated placements (left, right) against demo "
      "count, mean over " +
      std::to_string(trials) + " trials: overshoots of the base and its largest single step.";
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
  Panel loss, val;
  loss.x_label = val.x_label = "Epoch";
  loss.y_label = "Training loss (standardised MSE)";
  val.y_label = "Validation MSE (x1e-3 rad^2)";
  loss.log_y = val.log_y = true;
  std::vector<std::string> without;
  int colour = 0;
  for (const ModelRecord* m : chosen) {
    if (m->curve.empty()) {
      without.push_back(std::to_string(m->id));
      continue;
    }
    Series sl, sv;
    sl.label = sv.label = "model " + std::to_string(m->id) + ": " + RepName(m->rep) + ", " +
                          std::to_string(DemoCount(*m)) + " demos";
    sl.colour = sv.colour = colour;
    sl.dashed = sv.dashed = (colour / static_cast<int>(kPalette.size())) % 2 == 1;
    ++colour;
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
  f.title = "Training curves";
  f.caption = "Training curves of " + std::to_string(loss.series.size()) +
              " model(s): training loss (standardised targets) and validation MSE (x1e-3 rad^2, "
              "joint-position space) per epoch" +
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
  return f;
}

std::string RenderPgfplots(const Figure& figure) {
  std::string out = "% " + PgfLabel(figure.caption) + "\n";
  out += "% Needs \\usepackage{pgfplots} (compat 1.16 or later).\n";
  out += "\\begin{tikzpicture}\n";
  for (std::size_t i = 0; i < figure.panels.size(); ++i) {
    const Panel& p = figure.panels[i];
    const std::string name = "panel" + std::to_string(i + 1);
    out += "\\begin{axis}[\n  name=" + name + ",\n";
    if (i > 0) {
      out += "  at={(panel" + std::to_string(i) +
             ".outer north east)}, anchor=outer north west, xshift=0.5cm,\n";
    }
    out += "  width=7.5cm, height=6cm,\n";
    if (p.log2_x) {
      out += "  xmode=log, log basis x=2, log ticks with fixed point,\n  xtick={";
      bool first = true;
      for (double t : XTicks(p)) {
        out += (first ? "" : ",") + X(t);
        first = false;
      }
      out += "},\n";
    }
    if (p.log_y) out += "  ymode=log, log ticks with fixed point,\n";
    if (p.y_min) out += "  ymin=" + Fixed(*p.y_min, 2) + ",\n";
    if (p.y_max) out += "  ymax=" + Fixed(*p.y_max, 2) + ",\n";
    out += "  xlabel={" + PgfLabel(p.x_label) + "},\n  ylabel={" + PgfLabel(p.y_label) + "},\n";
    out += "  legend pos=outer north east, legend cell align=left, legend style={font=\\small},\n";
    out += "]\n";
    for (const Series& s : p.series) {
      const Colour& c = PaletteAt(s.colour);
      const bool errors = !s.y_low.empty();
      out += "\\addplot+[color=" + std::string(c.pgf) + ", " +
             (s.marks_only ? "only marks" : (s.dashed ? "dashed" : "solid")) +
             ", mark=" + (s.x.size() > kMarkedPoints ? "none" : PgfMark(s)) +
             ", mark options={solid}";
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
      out += "};\n\\addlegendentry{" + PgfLabel(s.label) + "}\n";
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
  const double radius_mm = 2.4;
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

/// Draws one panel in the viewport band [y0, y1]. Its legend goes to the
/// right of the band, or with `legend_band` to the right of that band (one
/// legend for panels that share their series); none when `legend` is false.
void DrawPanel(const Panel& p, double y0, double y1, bool legend,
               std::optional<std::pair<double, double>> legend_band) {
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

  plvpor(0.11, 0.63, y0, y1);
  plwind(xmin, xmax, ymin, ymax);
  plcol0(kBlack);
  plwidth(1.0);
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

  std::vector<std::string> texts;
  std::vector<PLINT> opts, colours, styles;
  std::vector<PLFLT> widths, scales;
  std::vector<PLINT> numbers;
  std::vector<std::string> marks;
  // Drawn last to first, so the measured series (listed first) lie on top
  // of the references; the legend keeps the listed order.
  for (std::size_t si = p.series.size(); si-- > 0;) {
    const Series& s = p.series[si];
    const Colour& c = PaletteAt(s.colour);
    const PLINT index = static_cast<PLINT>(1 + si % 13);
    plscol0(index, c.r, c.g, c.b);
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
    plwidth(2.0);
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
    const bool marked = x.size() <= kMarkedPoints;
    if (marked) DrawMarks(s, index, x, y);
    texts.insert(texts.begin(), PlText(s.label));
    opts.insert(opts.begin(),
                (s.marks_only ? 0 : PL_LEGEND_LINE) | (marked ? PL_LEGEND_SYMBOL : 0));
    colours.insert(colours.begin(), index);
    styles.insert(styles.begin(), s.dashed ? 3 : 1);
    widths.insert(widths.begin(), 2.0);
    scales.insert(scales.begin(), 0.9);
    numbers.insert(numbers.begin(), 1);
    marks.insert(marks.begin(), Mark(s));
  }
  if (texts.empty() || !legend) return;
  if (legend_band) {
    plvpor(0.11, 0.63, legend_band->first, legend_band->second);
    plwind(0.0, 1.0, 0.0, 1.0);
  }
  std::vector<const char*> text_ptrs, mark_ptrs;
  for (const std::string& t : texts) text_ptrs.push_back(t.c_str());
  for (const std::string& m : marks) mark_ptrs.push_back(m.c_str());
  std::vector<PLINT> text_colours(texts.size(), kBlack);
  const PLINT count = static_cast<PLINT>(texts.size());
  PLFLT legend_w = 0, legend_h = 0;
  plcol0(kBlack);
  pllegend(&legend_w, &legend_h, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
           PL_POSITION_OUTSIDE | PL_POSITION_RIGHT, 0.03, 0.0, 0.06, 0, kBlack, 1, 0, 0, count,
           opts.data(), 0.8, texts.size() > 6 ? 0.7 : 0.75, texts.size() > 6 ? 1.6 : 1.8, 0.0,
           text_colours.data(), text_ptrs.data(), nullptr, nullptr, nullptr, nullptr,
           colours.data(), styles.data(), widths.data(), colours.data(), scales.data(),
           numbers.data(), mark_ptrs.data());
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
  const int panels = static_cast<int>(std::max<std::size_t>(1, figure.panels.size()));
  const int width = 1100;
  const int height = 120 + 440 * panels;
  PLINT stream = 0;
  plmkstrm(&stream);
  plsdev(device);
  plsfnam(path.c_str());
  const std::string geometry = std::to_string(width) + "x" + std::to_string(height);
  plsetopt("geometry", geometry.c_str());
  plscolbg(255, 255, 255);
  plscol0(kWhite, 255, 255, 255);
  plscol0(kBlack, 0, 0, 0);
  plinit();
  pladv(0);
  const double char_scale = 1.0;
  plschr(0, char_scale);
  // Title band at the top, then the panels stacked, each with room for its
  // x label below.
  const double top = 1.0 - 90.0 / height;
  const double slot = (top - 0.02) / panels;
  const double stack_bottom = top - slot * panels + 95.0 / height;
  // Panels with the same series (behaviour, curves) share one legend.
  bool shared = figure.panels.size() > 1;
  for (const Panel& p : figure.panels) {
    shared = shared && p.series.size() == figure.panels[0].series.size();
    for (std::size_t k = 0; shared && k < p.series.size(); ++k) {
      shared = p.series[k].label == figure.panels[0].series[k].label;
    }
  }
  for (int i = 0; i < panels && i < static_cast<int>(figure.panels.size()); ++i) {
    const double y1 = top - slot * i - 0.02;
    const double y0 = top - slot * (i + 1) + 95.0 / height;
    const bool last = i + 1 == static_cast<int>(figure.panels.size());
    DrawPanel(figure.panels[static_cast<std::size_t>(i)], y0, y1, !shared || last,
              shared ? std::optional<std::pair<double, double>>({stack_bottom, top - 0.02})
                     : std::nullopt);
    if (i == 0) {
      plcol0(kBlack);
      plschr(0, char_scale * 1.25);
      plmtex("t", 1.6, 0.5, 0.5, PlText(figure.title).c_str());
      plschr(0, char_scale);
    }
  }
  plend1();
}

}  // namespace bc::reports
