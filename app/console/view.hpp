#pragma once
// What a screen draws, as plain values: styled text lines and camera panels.
// The curses layer lays them out; screens never see the terminal.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/types.hpp"

namespace bc::app::console {

enum class Style { kNormal, kDim, kBold, kGood, kBad, kWarn, kSelected, kHeading };

struct Span {
  std::string text;
  Style style = Style::kNormal;
};

/// Every span's text is escaped for the terminal as it is added
/// (reports::TerminalText): stored text (placements, faults, notes, names)
/// reaches the screen through here, so a stored escape sequence or control
/// character shows as `\x1b` and never acts on the terminal. The console's
/// own text has no control characters or backslashes and passes unchanged.
struct Line {
  std::vector<Span> spans;
  Line() = default;
  Line(std::string_view text, Style style = Style::kNormal) { Add(text, style); }
  Line& Add(std::string_view text, Style style = Style::kNormal);
  /// Text a reports renderer has already escaped for a terminal (Format::kTable):
  /// escaping it again would double its backslashes.
  Line& AddEscaped(std::string text, Style style = Style::kNormal) {
    spans.push_back({std::move(text), style});
    return *this;
  }
  /// The line's characters without styles (tests, width checks).
  std::string Text() const;
};

/// A camera frame to show. `version` changes whenever the pixels do, so the
/// terminal layer redraws a panel only when it changed.
struct ImagePanel {
  std::string caption;
  std::optional<Frame> frame;  ///< absent: "no frame" placeholder
  std::uint64_t version = 0;
  bool crosshair = false;  ///< mark the image centre (where the plant should be)
  /// Dropped (with the panels after it) when keeping it would leave the
  /// panels too small to use: Collect's reference while recording at 80x24.
  bool optional = false;
};

/// `line` in rows of at most `width` columns: broken at spaces (a word longer
/// than a row is cut), each row after the first indented like the line's
/// value (past its first run of two or more spaces, "joints  ...") or by 2.
/// Styles stay with their characters; the line itself when it fits.
std::vector<Line> WrapLine(const Line& line, int width);

struct View {
  std::vector<Line> lines;         ///< the screen's text, top to bottom
  std::vector<ImagePanel> images;  ///< 0..2 panels, beside the text
  /// Lines after `lines` that are never pushed off: when the text runs past
  /// its window, the terminal cuts `lines` to make room for these.
  std::vector<Line> pinned;
  /// All text of the view (tests).
  std::string Text() const;
};

}  // namespace bc::app::console
