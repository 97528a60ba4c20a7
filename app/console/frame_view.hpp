#pragma once
// The 64x64 camera frame as terminal cells: each cell is U+2580 (upper half
// block) with the upper pixel as foreground and the lower as background, so
// 64 columns x 32 rows show every pixel. Smaller panels sample the frame
// (nearest pixel) rather than break the layout. Pure logic.
#include <vector>

#include "app/console/colour.hpp"
#include "app/console/view.hpp"
#include "engine/types.hpp"

namespace bc::app::console {

struct HalfBlock {
  Rgb upper, lower;
};

/// `cols` x `rows` cells (row-major) showing `frame` scaled to cols x 2*rows
/// pixels. Allocates the result.
std::vector<HalfBlock> SampleFrame(const Frame& frame, int cols, int rows);

/// Marks the centre of `cells` (cols x rows, as SampleFrame gives) with a red
/// cross, open in the middle so the pixels at the centre stay visible: where
/// the plant must be for a trial to count (within 5 px of the centre).
void MarkCrosshair(std::vector<HalfBlock>& cells, int cols, int rows);

/// Side (columns; rows are half) of `count` square panels laid side by side
/// with one blank column between them, at most 64, fitting `cols` x `rows`
/// (one row of each panel is its caption). 0 when not even 8 fits.
int PanelSide(int cols, int rows, int count);

/// The text column never narrows below this; a panel narrower than the
/// useful side is too small to centre the plant by hand.
inline constexpr int kMinTextCols = 46;
inline constexpr int kUsefulPanelSide = 24;

struct PanelFit {
  int count = 0;  ///< the first `count` panels are shown
  int side = 0;   ///< each `side` columns (side / 2 rows and a caption row)
};

/// The camera panels beside the text of a `cols` x `body_rows` body, from the
/// terminal alone, never from the text (whose long lines wrap instead): the
/// largest side (PanelSide) that leaves the text kMinTextCols. An optional
/// panel, with those after it, is dropped when keeping it would make the
/// panels narrower than kUsefulPanelSide; any panel when none would fit.
PanelFit PanelLayout(const std::vector<ImagePanel>& panels, int cols, int body_rows);

}  // namespace bc::app::console
