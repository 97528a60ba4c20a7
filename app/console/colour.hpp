#pragma once
// Colours for the camera view: nearest xterm-256 colour for terminals without
// direct colour, and the cache that maps (fg, bg) colour pairs onto the
// terminal's limited colour-pair slots. Pure logic; the curses layer applies it.
#include <cstdint>
#include <unordered_map>

namespace bc::app::console {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb&) const = default;
};

/// The nearest colour of the xterm 6x6x6 cube (16..231) or grey ramp
/// (232..255), by squared RGB distance. Never returns 0..15, whose RGB values
/// differ between terminals.
int NearestXterm256(Rgb c);
/// The RGB an xterm shows for palette index 16..255.
Rgb Xterm256Rgb(int index);
/// 0xRRGGBB, the colour number of a direct-colour terminal.
inline int DirectColour(Rgb c) { return (c.r << 16) | (c.g << 8) | c.b; }

/// Assigns colour-pair numbers first..first+capacity-1 to (fg, bg) colour
/// numbers. When every slot is taken the cache starts over (generation()
/// changes): what is on screen may then show stale pairs until redrawn, so
/// the caller redraws its images. Not thread-safe.
class PairCache {
 public:
  PairCache(int first, int capacity) : first_(first), capacity_(capacity) {}
  struct Slot {
    int pair;
    bool fresh;  ///< the caller must (re)define the pair
  };
  Slot Get(int fg, int bg);
  int generation() const { return generation_; }
  int size() const { return static_cast<int>(pairs_.size()); }

 private:
  int first_, capacity_;
  int generation_ = 0;
  std::unordered_map<std::uint64_t, int> pairs_;
};

}  // namespace bc::app::console
