#include "app/console/frame_view.hpp"

#include <algorithm>

namespace bc::app::console {

std::vector<HalfBlock> SampleFrame(const Frame& frame, int cols, int rows) {
  std::vector<HalfBlock> out(static_cast<std::size_t>(std::max(0, cols * rows)));
  const auto px = [&](int y, int x) {
    const std::uint8_t* p = frame.Pixel(std::min(kFrameSide - 1, y * kFrameSide / (2 * rows)),
                                        std::min(kFrameSide - 1, x * kFrameSide / cols));
    return Rgb{p[0], p[1], p[2]};
  };
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) out[r * cols + c] = {px(2 * r, c), px(2 * r + 1, c)};
  }
  return out;
}

void MarkCrosshair(std::vector<HalfBlock>& cells, int cols, int rows) {
  if (cols < 8 || rows < 4 || static_cast<int>(cells.size()) < cols * rows) return;
  const Rgb red{255, 0, 0};
  const auto set = [&](int x, int py) {  // py: pixel row, two per cell
    if (x < 0 || x >= cols || py < 0 || py >= 2 * rows) return;
    HalfBlock& c = cells[(py / 2) * cols + x];
    (py % 2 == 0 ? c.upper : c.lower) = red;
  };
  const int cx = cols / 2, cy = rows;  // the centre pixel of cols x 2*rows
  const int arm = std::max(2, cols / 10), gap = std::max(1, cols / 32);
  for (int d = gap + 1; d <= gap + arm; ++d) {
    set(cx - d, cy);
    set(cx + d, cy);
    set(cx, cy - d);
    set(cx, cy + d);
  }
}

int PanelSide(int cols, int rows, int count) {
  if (count <= 0) return 0;
  int side = std::min({kFrameSide, (cols - (count - 1)) / count, 2 * (rows - 1)});
  side -= side % 2;
  return side >= 8 ? side : 0;
}

PanelFit PanelLayout(const std::vector<ImagePanel>& panels, int cols, int body_rows) {
  int count = static_cast<int>(panels.size());
  while (count > 0) {
    const int side = PanelSide(cols - kMinTextCols - 1, body_rows, count);
    const bool droppable = count > 1 && panels[count - 1].optional;
    if (side > 0 && !(droppable && side < kUsefulPanelSide)) return {count, side};
    --count;
  }
  return {};
}

}  // namespace bc::app::console
