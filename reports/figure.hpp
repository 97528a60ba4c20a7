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

/// A figure that cannot be made (no data, an unknown model, a missing
/// PLplot driver): one line naming why.
struct FigureError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct FigureOptions {
  bool paper = false;                ///< mse, success: the paper's values as dashed references
  std::vector<std::int64_t> models;  ///< curves: these models (empty: every model)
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
};

struct Panel {
  std::string x_label, y_label;  ///< with units
  bool log2_x = false;
  bool log_y = false;
  std::optional<double> y_min, y_max;
  std::vector<Series> series;
};

struct Figure {
  std::string title;    ///< a few words, drawn above the SVG/PNG
  std::string caption;  ///< what is shown and how many trials
  std::vector<Panel> panels;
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
