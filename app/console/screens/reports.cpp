// The Reports screen (5): Table I, its charts and the export.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "app/console/screens/screen_text.hpp"

namespace bc::app::console {

namespace {
constexpr reports::Format kFormats[] = {reports::Format::kCsv, reports::Format::kLatex,
                                        reports::Format::kMarkdown};
constexpr const char* kFormatNames[] = {"CSV", "LaTeX", "Markdown"};
constexpr const char* kExtensions[] = {"csv", "tex", "md"};
}  // namespace

std::vector<std::string> WrapWords(const std::string& text, int width) {
  std::vector<std::string> lines;
  std::string line;
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t end = std::min(text.find(' ', at), text.size());
    const std::string word = text.substr(at, end - at);
    at = end + 1;
    if (word.empty()) continue;
    if (!line.empty() && DisplayWidth(line) + 1 + DisplayWidth(word) > width) {
      lines.push_back(line);
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

std::vector<Line> Table1Preview(const std::vector<reports::Table1Row>& rows, int width) {
  std::vector<Line> out;
  if (rows.empty()) {
    out.emplace_back("no models yet: Table I has a row per demo count trained", Style::kDim);
    return out;
  }
  const auto mse = [](const std::optional<double>& v) { return v ? Fmt("%.2f", *v * 1e3) : "-"; };
  const auto kn = [](const reports::SuccessCount& c) {
    return c.trials > 0 ? std::to_string(c.successes) + "/" + std::to_string(c.trials) : "-";
  };
  const auto row = [](const std::string& a, const std::string& b, const std::string& c,
                      const std::string& d, const std::string& e, const std::string& f,
                      const std::string& g) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%5s  %7s %7s %8s   %7s %7s %8s", a.c_str(), b.c_str(),
                  c.c_str(), d.c_str(), e.c_str(), f.c_str(), g.c_str());
    return std::string(buf);
  };
  out.emplace_back("       -------- delta ---------   ------- position -------", Style::kBold);
  out.emplace_back(row("demos", "train", "test", "success", "train", "test", "success"),
                   Style::kBold);
  for (const reports::Table1Row& r : rows) {
    out.emplace_back(row(std::to_string(r.demo_count), mse(r.delta.train_mse),
                         mse(r.delta.test_mse), kn(r.delta.success), mse(r.position.train_mse),
                         mse(r.position.test_mse), kn(r.position.success)));
  }
  out.emplace_back("MSE x1e-3 (rad^2); success k/n at the demonstrated placements", Style::kDim);
  for (const std::string& l : WrapWords(reports::NotCountedNote(rows), width)) {
    out.emplace_back(l, Style::kWarn);
  }
  return out;
}

namespace {

/// A braille canvas: `cols` x `rows` cells of 2x4 dots, each dot owned by
/// series 0 (delta), 1 (position) or both.
class BrailleCanvas {
 public:
  BrailleCanvas(int cols, int rows) : cols_(cols), rows_(rows), dots_(cols * 2 * rows * 4, 0) {}
  int width() const { return cols_ * 2; }
  int height() const { return rows_ * 4; }
  void Dot(int x, int y, int series) {
    if (x < 0 || y < 0 || x >= width() || y >= height()) return;
    dots_[y * width() + x] |= static_cast<unsigned char>(1 << series);
  }
  /// A straight run of dots from (x0, y0) to (x1, y1).
  void Segment(int x0, int y0, int x1, int y1, int series) {
    const int steps = std::max(std::abs(x1 - x0), std::abs(y1 - y0));
    for (int i = 0; i <= steps; ++i) {
      const double t = steps == 0 ? 0.0 : static_cast<double>(i) / steps;
      Dot(static_cast<int>(std::lround(x0 + t * (x1 - x0))),
          static_cast<int>(std::lround(y0 + t * (y1 - y0))), series);
    }
  }
  /// Row `r` of cells as spans: braille characters in the owning series' style.
  void AddRow(Line& line, int r, const Style styles[2]) const {
    static constexpr int kBit[4][2] = {{0x01, 0x08}, {0x02, 0x10}, {0x04, 0x20}, {0x40, 0x80}};
    for (int c = 0; c < cols_; ++c) {
      int bits = 0, owners = 0;
      for (int dy = 0; dy < 4; ++dy) {
        for (int dx = 0; dx < 2; ++dx) {
          const unsigned char d = dots_[(r * 4 + dy) * width() + c * 2 + dx];
          if (d != 0) bits |= kBit[dy][dx];
          owners |= d;
        }
      }
      const int code = 0x2800 + bits;  // U+2800..U+28FF, three UTF-8 bytes
      std::string glyph = {static_cast<char>(0xE0 | (code >> 12)),
                           static_cast<char>(0x80 | ((code >> 6) & 0x3F)),
                           static_cast<char>(0x80 | (code & 0x3F))};
      const Style style = owners == 1 ? styles[0] : owners == 2 ? styles[1] : Style::kNormal;
      line.AddEscaped(std::move(glyph), style);
    }
  }

 private:
  int cols_, rows_;
  std::vector<unsigned char> dots_;
};

constexpr int kChartCols = 24, kChartRows = 5;

/// The dot column of row `i` of `n` for `series`: the row's log2 slot, the
/// position series one cell (two dots) right of delta's, so equal values
/// never share a cell (one cell shows one colour) and a single demo count
/// shows both, side by side about the middle.
int SlotX(const BrailleCanvas& canvas, int i, int n, int series) {
  const int x = n == 1 ? canvas.width() / 2 - 2 : 1 + i * (canvas.width() - 5) / (n - 1);
  return x + 2 * series;
}

/// Draws one series (values per row, absent skipped) on `canvas`: x at the
/// row's slot (SlotX), y from `level` (0 bottom .. 1 top).
template <typename Value, typename Level>
void Plot(BrailleCanvas& canvas, const std::vector<reports::Table1Row>& rows, Value value,
          Level level, int series) {
  const int n = static_cast<int>(rows.size());
  int px = -1, py = -1;
  for (int i = 0; i < n; ++i) {
    const std::optional<double> v = value(rows[i]);
    if (!v) continue;
    const int x = SlotX(canvas, i, n, series);
    const int y = static_cast<int>(
        std::lround((1.0 - std::clamp(level(*v), 0.0, 1.0)) * (canvas.height() - 1)));
    if (px >= 0) canvas.Segment(px, py, x, y, series);
    canvas.Dot(x, y, series);
    px = x;
    py = y;
  }
}

}  // namespace

std::vector<Line> Table1Charts(const std::vector<reports::Table1Row>& rows) {
  std::vector<Line> out;
  const auto rate = [](const reports::SuccessCount& c) -> std::optional<double> {
    if (c.trials == 0) return std::nullopt;
    return static_cast<double>(c.successes) / c.trials;
  };
  double lo = 1e9, hi = 0.0;
  bool any_rate = false;
  for (const reports::Table1Row& r : rows) {
    for (const auto* cell : {&r.delta, &r.position}) {
      if (cell->test_mse && *cell->test_mse > 0) {
        lo = std::min(lo, *cell->test_mse * 1e3);
        hi = std::max(hi, *cell->test_mse * 1e3);
      }
      any_rate |= cell->success.trials > 0;
    }
  }
  if (!any_rate && hi <= 0.0) return out;
  if (hi <= 0.0) lo = 1.0, hi = 10.0;  // no MSE yet: an empty log axis
  if (hi <= lo) hi = lo * 10.0;
  const double llo = std::log10(lo), lhi = std::log10(hi);
  BrailleCanvas success(kChartCols, kChartRows), mse(kChartCols, kChartRows);
  Plot(
      success, rows, [&](const reports::Table1Row& r) { return rate(r.delta.success); },
      [](double v) { return v; }, 0);
  Plot(
      success, rows, [&](const reports::Table1Row& r) { return rate(r.position.success); },
      [](double v) { return v; }, 1);
  const auto mse_of = [](const std::optional<double>& v) -> std::optional<double> {
    if (!v || *v <= 0) return std::nullopt;
    return *v * 1e3;
  };
  const auto log_level = [&](double v) { return (std::log10(v) - llo) / (lhi - llo); };
  Plot(
      mse, rows, [&](const reports::Table1Row& r) { return mse_of(r.delta.test_mse); }, log_level,
      0);
  Plot(
      mse, rows, [&](const reports::Table1Row& r) { return mse_of(r.position.test_mse); },
      log_level, 1);
  const Style styles[2] = {Style::kGood, Style::kWarn};
  out.push_back(Line("success k/n                    test MSE x1e-3 (log)", Style::kBold));
  for (int r = 0; r < kChartRows; ++r) {
    Line line(r == 0 ? "  1 " : r == kChartRows - 1 ? "  0 " : "    ", Style::kDim);
    success.AddRow(line, r, styles);
    line.Add(r == 0                ? Fmt(" %6.2f ", hi)
             : r == kChartRows - 1 ? Fmt(" %6.2f ", lo)
                                   : "        ",
             Style::kDim);
    mse.AddRow(line, r, styles);
    out.push_back(std::move(line));
  }
  const std::string first = rows.empty() ? "" : std::to_string(rows.front().demo_count);
  const std::string last = rows.empty() ? "" : std::to_string(rows.back().demo_count);
  auto axis = [&] {
    if (first == last) {  // one demo count: it once, under its points
      const int at = std::max(0, kChartCols / 2 - static_cast<int>(first.size()) / 2);
      std::string a = std::string(at, ' ') + first;
      return a + std::string(std::max(0, kChartCols - static_cast<int>(a.size())), ' ');
    }
    std::string a = first;
    a += std::string(std::max<std::size_t>(1, kChartCols - first.size() - last.size()), ' ');
    return a + last;
  };
  out.push_back(Line("    " + axis() + "        " + axis() + "  demos (log2)", Style::kDim));
  out.push_back(
      Line("    ", Style::kDim).Add("delta", Style::kGood).Add("  ").Add("position", Style::kWarn));
  return out;
}

std::string ReportsScreen::path(const StationSnapshot& s) const {
  return ExportPaths(s.export_name)[format_];
}

std::vector<std::string> ReportsScreen::ExportPaths(const std::string& name) {
  std::vector<std::string> paths;
  const std::string stem = "exports/" + (name.empty() ? std::string() : name + "-") + "table1.";
  for (const char* ext : kExtensions) paths.push_back(stem + ext);
  return paths;
}

std::string ReportsScreen::Refusal(Action action, const StationSnapshot& s) const {
  // Table I has a row per trained model: with none it is empty.
  if (action == Action::kExport && s.models.empty()) {
    return "nothing to export: no models or trials yet";
  }
  return "";
}

KeyResult ReportsScreen::HandleKey(Action action, const StationSnapshot& s,
                                   std::vector<Command>& out) {
  if (!Refusal(action, s).empty()) return KeyResult::Unchanged();
  switch (action) {
    case Action::kValueUp:
    case Action::kValueDown:
      format_ = Step(format_, 3, action);
      return KeyResult::Changed();
    case Action::kExport:
      if (std::find(s.existing_exports.begin(), s.existing_exports.end(), path(s)) !=
          s.existing_exports.end()) {
        // The console asks (one question at a time, on its modal line): only
        // y replaces the file; a stop or any other key keeps it.
        out.push_back(cmd::Ask{{Question::Kind::kReplaceExport, "replace " + path(s) + "? y/n",
                                "export cancelled: kept " + path(s),
                                cmd::Export{kFormats[format_], path(s), true}}});
      } else {
        out.push_back(cmd::Export{kFormats[format_], path(s)});
      }
      return KeyResult::Changed();
    default:
      return KeyResult::Unchanged();
  }
}

View ReportsScreen::Draw(const StationSnapshot& s) const {
  View v;
  v.lines.emplace_back("Reports: Table I (MSE x1e-3, success k/n)", Style::kHeading);
  AddField(v, true, "export as", kFormatNames[format_]);
  v.lines.push_back(Line("  to             ", Style::kDim).Add(path(s)));
  if (s.question.kind == Question::Kind::kReplaceExport) {
    // The question itself is on the modal line: not twice.
    v.lines.emplace_back("it exists: y replaces it, any other key keeps it", Style::kWarn);
  } else if (s.models.empty()) {
    v.lines.emplace_back("nothing to export: no models or trials yet", Style::kDim);
  } else {
    v.lines.emplace_back("Enter writes it (the folder is made if missing)", Style::kDim);
  }
  v.lines.emplace_back("");
  for (Line& l : Table1Preview(s.table1, kPreviewWidth)) v.lines.push_back(std::move(l));
  const std::vector<Line> charts = Table1Charts(s.table1);
  if (!charts.empty()) v.lines.emplace_back("");
  for (const Line& l : charts) v.lines.push_back(l);
  AddFault(v, s);
  return v;
}

}  // namespace bc::app::console
