// Colour quantisation, the pair cache, frame sampling and keyboard teleop.
#include <gtest/gtest.h>

#include "app/console/colour.hpp"
#include "app/console/frame_view.hpp"
#include "app/console/keyboard_teleop.hpp"

namespace bc::app::console {
namespace {

// The panels were what the text's longest line left (about 10 columns at
// 80x24, captions cut: "policy vie"): now they are sized from the terminal,
// and an optional panel (the reference while recording) gives way.
TEST(FrameView, PanelsAreSizedFromTheTerminalAndAnOptionalOneGivesWay) {
  std::vector<ImagePanel> two(2);
  EXPECT_EQ(PanelLayout(two, 80, 21).count, 2);
  EXPECT_EQ(PanelLayout(two, 80, 21).side, 16);
  two[1].optional = true;  // too small for both: live alone, twice as wide
  EXPECT_EQ(PanelLayout(two, 80, 21).count, 1);
  EXPECT_EQ(PanelLayout(two, 80, 21).side, 32);
  EXPECT_EQ(PanelLayout(two, 120, 37).count, 2);  // room for both
  EXPECT_EQ(PanelLayout(two, 120, 37).side, 36);
  EXPECT_EQ(PanelLayout({}, 80, 21).count, 0);
}

TEST(View, WrapLineBreaksAtSpacesUnderTheValueAndKeepsStyles) {
  Line l("joints  ", Style::kDim);
  l.Add("commanded, not measured: a stalled servo reads as arrived", Style::kBold);
  const std::vector<Line> rows = WrapLine(l, 30);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].Text(), "joints  commanded, not");
  EXPECT_EQ(rows[1].Text(), "        measured: a stalled");
  EXPECT_EQ(rows[2].Text(), "        servo reads as arrived");
  EXPECT_EQ(rows[1].spans.back().style, Style::kBold);
  for (const Line& r : rows) EXPECT_LE(r.Text().size(), 30u);
  EXPECT_EQ(WrapLine(Line("short"), 30).size(), 1u);
  EXPECT_EQ(WrapLine(Line("abcdefghij"), 4).front().Text(), "abcd");  // a long word is cut
}

TEST(Colour, NearestXterm256) {
  EXPECT_EQ(NearestXterm256({255, 0, 0}), 196);
  EXPECT_EQ(NearestXterm256({255, 255, 255}), 231);
  EXPECT_EQ(NearestXterm256({0, 0, 0}), 16);
  EXPECT_EQ(NearestXterm256({128, 128, 128}), 244);  // grey ramp beats the cube's 102
  EXPECT_EQ(NearestXterm256({0, 135, 0}), 28);
  for (int i = 16; i < 256; ++i) EXPECT_EQ(NearestXterm256(Xterm256Rgb(i)), i) << i;
}

TEST(Colour, PairCacheReusesAndStartsOverWhenFull) {
  PairCache cache(16, 3);
  EXPECT_EQ(cache.Get(1, 2).pair, 16);
  EXPECT_TRUE(cache.Get(1, 3).fresh);
  const PairCache::Slot again = cache.Get(1, 2);
  EXPECT_EQ(again.pair, 16);
  EXPECT_FALSE(again.fresh);
  cache.Get(4, 4);
  EXPECT_EQ(cache.generation(), 0);
  const PairCache::Slot over = cache.Get(5, 5);
  EXPECT_EQ(cache.generation(), 1);
  EXPECT_EQ(over.pair, 16);
  EXPECT_TRUE(over.fresh);
  EXPECT_EQ(cache.size(), 1);
}

Frame Gradient() {
  Frame f;
  for (int y = 0; y < kFrameSide; ++y) {
    for (int x = 0; x < kFrameSide; ++x) {
      std::uint8_t* p = f.Pixel(y, x);
      p[0] = static_cast<std::uint8_t>(x * 4);
      p[1] = static_cast<std::uint8_t>(y * 4);
      p[2] = 7;
    }
  }
  return f;
}

TEST(FrameView, FullSizeShowsEveryPixelAsHalfBlocks) {
  const Frame f = Gradient();
  const auto cells = SampleFrame(f, 64, 32);
  ASSERT_EQ(cells.size(), 64u * 32u);
  EXPECT_EQ(cells[5 * 64 + 9].upper, (Rgb{36, 40, 7}));  // pixel (10, 9)
  EXPECT_EQ(cells[5 * 64 + 9].lower, (Rgb{36, 44, 7}));  // pixel (11, 9)
}

TEST(FrameView, SmallPanelsSampleTheFrame) {
  const auto cells = SampleFrame(Gradient(), 16, 8);
  ASSERT_EQ(cells.size(), 16u * 8u);
  EXPECT_EQ(cells[1 * 16 + 3].upper, (Rgb{48, 32, 7}));  // pixel (8, 12)
  EXPECT_EQ(cells[1 * 16 + 3].lower, (Rgb{48, 48, 7}));  // pixel (12, 12)
}

TEST(FrameView, PanelSideFitsTheSpace) {
  EXPECT_EQ(PanelSide(200, 60, 1), 64);
  EXPECT_EQ(PanelSide(54, 30, 1), 54);
  EXPECT_EQ(PanelSide(54, 30, 2), 26);
  EXPECT_EQ(PanelSide(34, 22, 1), 34);
  EXPECT_EQ(PanelSide(10, 3, 1), 0);
}

TEST(KeyboardTeleop, PressMovesForAFewTicksThenStops) {
  KeyboardTeleop k;
  k.Nudge(0, +1);
  TeleopCommand c;
  for (int i = 0; i < KeyboardTeleop::kTicksPerPress; ++i) {
    ASSERT_TRUE(k.Poll(c));
    EXPECT_DOUBLE_EQ(c.velocity[0], KeyboardTeleop::kSpeed[0]);
  }
  k.Poll(c);
  EXPECT_EQ(c.velocity[0], 0.0);
}

TEST(KeyboardTeleop, BacklogIsCappedAndReversalCancels) {
  KeyboardTeleop k;
  for (int i = 0; i < 20; ++i) k.Nudge(3, -1);
  TeleopCommand c;
  int moving = 0;
  for (int i = 0; i < 20; ++i) {
    k.Poll(c);
    moving += c.velocity[3] < 0;
  }
  EXPECT_EQ(moving, KeyboardTeleop::kMaxBacklog);
  k.Nudge(3, -1);
  k.Nudge(3, +1);
  k.Poll(c);
  EXPECT_GT(c.velocity[3], 0.0);
}

TEST(KeyboardTeleop, GripperRunsFullyAndButtonsComeOnce) {
  KeyboardTeleop k;
  k.Nudge(kGripper, +1);
  k.Press(kButtonStop);
  TeleopCommand c;
  double travel = 0.0;
  k.Poll(c);
  EXPECT_TRUE(c.Has(kButtonStop));
  travel += c.velocity[kGripper] * kTickSeconds;
  for (int i = 0; i < 10; ++i) {
    k.Poll(c);
    EXPECT_FALSE(c.Has(kButtonStop));
    travel += c.velocity[kGripper] * kTickSeconds;
  }
  EXPECT_GT(travel, kGripperCloseAbove);
  k.Halt();
  k.Nudge(1, +1);
  k.Reset();
  k.Poll(c);
  EXPECT_EQ(c, TeleopCommand{});
}

}  // namespace
}  // namespace bc::app::console

namespace bc::app::console {
namespace {

TEST(FrameView, CrosshairMarksTheCentreAndLeavesItVisible) {
  const int cols = 32, rows = 16;
  std::vector<HalfBlock> cells(cols * rows, HalfBlock{{9, 9, 9}, {9, 9, 9}});
  MarkCrosshair(cells, cols, rows);
  const Rgb red{255, 0, 0};
  const auto pixel = [&](int x, int py) {
    const HalfBlock& c = cells[(py / 2) * cols + x];
    return py % 2 == 0 ? c.upper : c.lower;
  };
  EXPECT_EQ(pixel(16, 16), (Rgb{9, 9, 9}));  // the centre itself stays visible
  EXPECT_EQ(pixel(16 + 3, 16), red);         // arms left, right, up and down
  EXPECT_EQ(pixel(16 - 3, 16), red);
  EXPECT_EQ(pixel(16, 16 - 3), red);
  EXPECT_EQ(pixel(16, 16 + 3), red);
  EXPECT_EQ(pixel(2, 2), (Rgb{9, 9, 9}));  // the rest is the frame
}

}  // namespace
}  // namespace bc::app::console
