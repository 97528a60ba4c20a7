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

int PanelSide(int cols, int rows, int count) {
  if (count <= 0) return 0;
  int side = std::min({kFrameSide, (cols - (count - 1)) / count, 2 * (rows - 1)});
  side -= side % 2;
  return side >= 8 ? side : 0;
}

}  // namespace bc::app::console
