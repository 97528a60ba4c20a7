#pragma once
// The report figures: test MSE and success against the demo count, the
// behaviour metrics of the trials, and the models' training curves. Built
// once from the records as a Figure (panels of series), then rendered as
// pgfplots text (deterministic, golden-file tested) or drawn by PLplot as
// SVG or PNG. Stored text never reaches the figure: labels are the
// station's own (model ids, representations, demo counts).
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "reports/table1.hpp"

namespace bc::reports {

enum class FigureKind { kMse, kSuccess, kBehaviour, kCurves };
std::optional<FigureKind> ParseFigureKind(std::string_view s);

enum class FigureFormat { kPgfplots, kSvg, kPng };
std::optional<FigureFormat> ParseFigureFormat(std::string_view s);

/// A paper's two figure widths (IEEE two-column): one column, 3.5 in, panels
/// stacked; the full text width, 7.16 in, panels side by side. Text is 8 pt
/// at that size either way (pgfplots: \footnotesize of a 10 pt document;
/// PNG at 300 dpi; SVG at 72 units an inch), and no figure draws a title:
/// the caption says what it shows.
enum class FigureSize { kColumn, kPage };
std::optional<FigureSize> ParseFigureSize(std::string_view s);
inline constexpr double kColumnInches = 3.5;
inline constexpr double kPageInches = 7.16;

/// A figure that cannot be made (no data, an unknown model, a missing
/// PLplot driver): one line naming why.
struct FigureError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct FigureOptions {
  bool paper = false;                ///< mse, success: the paper's values as dashed references
  std::vector<std::int64_t> models;  ///< curves: these models (empty: every model)
  FigureSize size = FigureSize::kColumn;
};

/// One line (or set of marks) of a panel.
struct Series {
  std::string label;
  std::vector<double> x, y;
  /// Error bars as absolute bounds (empty: none); same length as y.
  std::vector<double> y_low, y_high;
  bool dashed = false;
  bool marks_only = false;  ///< no connecting line
  bool open_marks = false;  ///< hollow markers (references)
  int colour = 0;           ///< index into the station's palette
  /// Horizontal offset, in log2 units of a log2 axis, so two series' error
  /// bars at one demo count do not hide each other.
  double dodge = 0.0;
  bool in_legend = true;  ///< false: drawn like an earlier series of the same label
};

struct Panel {
  std::string x_label, y_label;  ///< with units
  bool log2_x = false;
  bool log_y = false;
  std::optional<double> y_min, y_max;
  bool marks = true;  ///< marks on series of few points; false: lines only (curves)
  std::vector<Series> series;
};

struct Figure {
  std::string caption;  ///< what is shown, how many models and trials, what the bars are
  std::vector<Panel> panels;
  FigureSize size = FigureSize::kColumn;
};

/// Throws FigureError when the records hold nothing to draw.
Figure BuildFigure(const ReportData& data, FigureKind kind, const FigureOptions& options = {});

/// `\begin{tikzpicture}...\end{tikzpicture}` with one axis per panel, after
/// a `%` caption line; fixed number formatting, so the same figure always
/// gives the same bytes.
std::string RenderPgfplots(const Figure& figure);

/// Draws the figure with PLplot into `path` (svg or pngcairo driver).
/// Throws FigureError when the driver is missing or the file is not written.
void PlotFigure(const Figure& figure, FigureFormat format, const std::string& path);

}  // namespace bc::reports
