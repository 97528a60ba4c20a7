#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>

#include "drivers/sim/frame_images.hpp"
#include "drivers/sim/sim_world.hpp"
#include "engine/trial_rules.hpp"
#include "tests/drivers/sim/centring.hpp"

namespace bc::sim {
namespace {

using testing::CentringPose;

struct Centroid {
  double x = 0, y = 0;
  int count = 0;
};

// Centroid of plant-coloured pixels (leaves: green dominant; pot: red
// dominant, saturated), ignoring the gripper fingers at the bottom.
Centroid PlantPixels(const Frame& f) {
  Centroid c;
  for (int r = 0; r < kFrameSide; ++r) {
    for (int col = 0; col < kFrameSide; ++col) {
      const std::uint8_t* p = f.Pixel(r, col);
      const bool green = p[1] > p[0] + 20 && p[1] > p[2] + 20;
      const bool pot = p[0] > p[1] + 40 && p[0] > p[2] + 50;
      if (green || pot) {
        c.x += col + 0.5;
        c.y += r + 0.5;
        ++c.count;
      }
    }
  }
  if (c.count > 0) {
    c.x /= c.count;
    c.y /= c.count;
  }
  return c;
}

/// Geometry tests: no sensor noise, and horns that land exactly on their pulse.
SimOptions NoNoise() {
  SimOptions o;
  o.render.noise = false;
  o.servo = ServoModel::Ideal();
  return o;
}

TEST(SimScene, PlantProjectsToImageCentreWhenCameraLooksAtIt) {
  // The plants of randomised seed 11: how far the pixel centroid may sit
  // from the samples' centre depends on the plant's shape (a tall stem pulls
  // the samples up, a wide pot the pixels down).
  SimOptions opt = NoNoise();
  opt.bench = Bench::Randomised();
  for (double offset : {-1.0, 0.0, 1.0}) {
    VirtualClock clock;
    SimWorld w(offset, 11, clock, opt);
    const Joints q = CentringPose(w);
    const GroundTruth g = w.TruthAt(q);
    EXPECT_NEAR(g.centre_x, kImageCentrePx, 0.3) << offset;
    EXPECT_NEAR(g.centre_y, kImageCentrePx, 0.3) << offset;
    EXPECT_DOUBLE_EQ(g.visible, 1.0);
    // Centring is mainly a base turn toward the plant's side of the arc.
    EXPECT_NEAR(q[0], -offset * w.scene().layout.arc_half_angle, 0.06) << offset;

    w.arm().Write(q);
    clock.Advance(2000);
    EXPECT_EQ(w.Truth(), g);
    Frame f;
    ASSERT_TRUE(w.camera().Grab(f));
    const Centroid c = PlantPixels(f);
    EXPECT_GT(c.count, 120) << "plant should fill a good part of the view";
    EXPECT_NEAR(c.x, kImageCentrePx, 3.0) << offset;
    EXPECT_NEAR(c.y, kImageCentrePx, 3.0) << offset;
  }
}

TEST(SimScene, AtStartPosePlantIsPartlyVisibleAtTheSideEdge) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    for (double offset : {-1.0, 1.0}) {
      VirtualClock clock;
      SimWorld w(offset, seed, clock, NoNoise());
      const GroundTruth g = w.Truth();
      EXPECT_GE(g.visible, 0.15) << seed << " " << offset;
      EXPECT_LE(g.visible, 0.50) << seed << " " << offset;
      // Left plants are cut by the left edge, right ones by the right edge.
      if (offset < 0) {
        EXPECT_LT(g.centre_x, 0.0);
      } else {
        EXPECT_GT(g.centre_x, kFrameSide);
      }
      Frame f;
      w.camera().Grab(f);
      const Centroid c = PlantPixels(f);
      EXPECT_GT(c.count, 10);
      if (offset < 0) {
        EXPECT_LT(c.x, 12.0);
      } else {
        EXPECT_GT(c.x, kFrameSide - 12.0);
      }
    }
  }
}

TEST(SimScene, IntermediatePlacementIsVisibleAtStart) {
  VirtualClock clock;
  SimWorld w(0.5, 3, clock);
  EXPECT_GT(w.Truth().visible, 0.9);
  EXPECT_GT(w.Truth().centre_x, kImageCentrePx);
}

TEST(SimScene, OffsetOutsideRangeIsRejected) {
  VirtualClock clock;
  EXPECT_THROW(SimWorld(1.5, 1, clock), std::invalid_argument);
  EXPECT_THROW(SimWorld(std::nan(""), 1, clock), std::invalid_argument);
}

TEST(SimScene, SeedChangesPlantAndLighting) {
  const Scene a = MakeScene(-1, 1);
  const Scene b = MakeScene(-1, 2);
  const Scene a2 = MakeScene(-1, 1);
  EXPECT_NE(a.plant.green, b.plant.green);
  EXPECT_NE(a.lighting.exposure, b.lighting.exposure);
  EXPECT_EQ(a.vertices, a2.vertices);
}

// A seed names one scene: these values come from the project's own
// distributions (engine/nn/rng.hpp), so they hold on every standard library.
// They change only if the scene's draws or their order change.
TEST(SimScene, GoldenDrawsForSeedOne) {
  const Scene s = MakeScene(0.0, 1);
  EXPECT_DOUBLE_EQ(s.lighting.exposure, 1.0354471128117053);
  EXPECT_DOUBLE_EQ(s.lighting.tint[0], 1.0101573799047188);
  EXPECT_DOUBLE_EQ(s.lighting.noise_sigma, 2.9863911757470509);
  EXPECT_DOUBLE_EQ(s.lighting.vignette, 0.11326207986645914);
  EXPECT_EQ(s.wall_rgb, (Rgb{234, 234, 232}));
  EXPECT_EQ(s.table_rgb, (Rgb{216, 214, 210}));
  EXPECT_DOUBLE_EQ(s.plant.pot_bottom_radius, 36.336830685228819);
  EXPECT_DOUBLE_EQ(s.plant.pot_top_radius, 47.975950544050349);
  EXPECT_DOUBLE_EQ(s.plant.pot_height, 73.874546373847039);
  EXPECT_DOUBLE_EQ(s.plant.stem_height, 111.11171737023527);
  EXPECT_EQ(s.plant.leaf_count, 9);
  // Shadow, 14 pot facets, rim, soil, 2 stem quads, one polygon per leaf.
  EXPECT_EQ(s.polygons.size(), 1u + 14 + 2 + 2 + 9);
}

TEST(SimScene, LeafCountCoversItsWholeRange) {
  std::set<int> counts;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const int n = MakeScene(0.0, seed).plant.leaf_count;
    ASSERT_GE(n, 7);
    ASSERT_LE(n, 11);
    counts.insert(n);
  }
  EXPECT_EQ(counts, (std::set<int>{7, 8, 9, 10, 11}));
}

TEST(SimRender, GripperFingersCloseTowardTheImageCentre) {
  VirtualClock clock;
  SimWorld w(0.0, 5, clock, NoNoise());
  auto dark_columns = [](const Frame& f) {
    // Dark finger pixels in the bottom row, as a mean distance from the centre.
    double sum = 0;
    int n = 0;
    for (int col = 0; col < kFrameSide; ++col) {
      const std::uint8_t* p = f.Pixel(kFrameSide - 2, col);
      if (p[0] < 110 && p[1] < 110 && p[2] < 110) {
        sum += std::abs(col + 0.5 - kImageCentrePx);
        ++n;
      }
    }
    return n > 0 ? sum / n : -1.0;
  };
  Frame open, closed;
  w.camera().Grab(open);
  Joints q = w.StartPose();
  q[kGripper] = kGripperClosed;
  w.arm().Write(q);
  clock.Advance(1000);
  w.camera().Grab(closed);
  const double d_open = dark_columns(open);
  const double d_closed = dark_columns(closed);
  ASSERT_GT(d_open, 0);
  ASSERT_GT(d_closed, 0);
  EXPECT_GT(d_open, d_closed + 6.0);
}

TEST(SimRender, SameSeedSameFramesDifferentSeedDifferentNoise) {
  VirtualClock c1, c2, c3;
  SimWorld a(0.2, 9, c1), b(0.2, 9, c2), d(0.2, 10, c3);
  Frame fa, fb, fd;
  for (int i = 0; i < 3; ++i) {
    a.camera().Grab(fa);
    b.camera().Grab(fb);
    d.camera().Grab(fd);
    EXPECT_EQ(fa, fb);
    EXPECT_NE(fa, fd);
  }
}

// Two worlds built from one seed render byte-identical frames along the same
// joint path, sensor noise included; nothing is shared between them.
TEST(SimRender, OneSeedRendersIdenticalFramesAlongAJointPath) {
  for (double offset : {-1.0, 0.3}) {
    VirtualClock c1, c2;
    SimWorld a(offset, 1234, c1), b(offset, 1234, c2);
    Joints q = a.StartPose();
    for (int i = 0; i < 20; ++i) {
      q[0] += 0.01 * offset;
      q[kGripper] = i > 10 ? kGripperClosed : 0.0;
      a.arm().Write(q);
      b.arm().Write(q);
      c1.Advance(100);
      c2.Advance(100);
      Frame fa, fb;
      a.camera().Grab(fa);
      b.camera().Grab(fb);
      ASSERT_EQ(fa, fb) << "offset " << offset << " frame " << i;
    }
  }
}

TEST(SimRender, ConsecutiveFramesHaveFreshNoise) {
  VirtualClock clock;
  SimWorld w(0.0, 4, clock);
  Frame f1, f2;
  w.camera().Grab(f1);
  w.camera().Grab(f2);
  EXPECT_NE(f1, f2);
  int diff = 0;
  for (int i = 0; i < kFrameBytes; ++i) diff += std::abs(f1.rgb[i] - f2.rgb[i]);
  EXPECT_LT(diff / static_cast<double>(kFrameBytes), 6.0);  // noise, not a new scene
}

TEST(SimWorld, ConfigJsonReproducesTheEpisode) {
  VirtualClock clock;
  SimWorld w(-0.25, 77, clock);
  const auto j = nlohmann::json::parse(w.ConfigJson());
  EXPECT_EQ(j["scene"]["seed"].get<std::uint64_t>(), 77u);
  EXPECT_DOUBLE_EQ(j["scene"]["offset"].get<double>(), -0.25);
  EXPECT_EQ(j["start_pose"].get<std::vector<double>>().size(), 6u);
  EXPECT_DOUBLE_EQ(j["arm"]["humerus_mm"].get<double>(), 146.0);
  EXPECT_DOUBLE_EQ(j["servo"]["natural_hz"].get<double>(), ServoModel{}.natural_hz);
  EXPECT_EQ(j["servo"]["frame_ms"].get<int>(), ServoModel{}.frame_ms);
  EXPECT_EQ(j["camera"]["latency_ms"].get<int>(), 0);
}

// The station homes to one pulse; where each horn settles within its
// deadband differs per episode, so the first frames differ a little.
TEST(SimWorld, StartPoseJittersWithinTheDeadbandPerEpisode) {
  VirtualClock clock;
  SimWorld a(-1.0, 5, clock), b(-1.0, 6, clock);
  Joints pa{}, pb{};
  a.arm().Read(pa);
  b.arm().Read(pb);
  EXPECT_EQ(pa, kStartPose);  // the board holds exactly the start pulse
  EXPECT_EQ(pb, kStartPose);
  const double half = ServoModel{}.deadband_rad / 2.0;
  bool differs = false;
  for (int j = 0; j < kJointCount; ++j) {
    EXPECT_LE(std::abs(a.arm().Current()[j] - kStartPose[j]), half);
    differs |= a.arm().Current()[j] != b.arm().Current()[j];
  }
  EXPECT_TRUE(differs);
}

TEST(SimWorld, CameraLatencyShowsTheArmOneTickLate) {
  SimOptions late = NoNoise(), now = NoNoise();
  late.camera_latency_ms = 100;
  VirtualClock c1, c2;
  SimWorld w_late(1.0, 9, c1, late), w_now(1.0, 9, c2, now);
  Frame before, after, lagged;
  for (SimWorld* w : {&w_late, &w_now}) w->arm().Write({-0.15, 0, 0, 0, 0, 0});
  c1.Advance(100);
  c2.Advance(100);
  w_now.camera().Grab(before);  // where the arm was a tick after the command
  for (SimWorld* w : {&w_late, &w_now}) w->arm().Write({-0.30, 0, 0, 0, 0, 0});
  c1.Advance(100);
  c2.Advance(100);
  w_now.camera().Grab(after);
  w_late.camera().Grab(lagged);
  EXPECT_EQ(lagged.rgb, before.rgb);
  EXPECT_NE(lagged.rgb, after.rgb);
  late.camera_latency_ms = 101;
  EXPECT_THROW(SimWorld(1.0, 9, c1, late), std::invalid_argument);
}

TEST(FrameImages, WritesPngAndContactSheet) {
  VirtualClock clock;
  SimWorld w(1.0, 2, clock);
  std::vector<Frame> frames(10);
  for (Frame& f : frames) w.camera().Grab(f);
  const auto dir = std::filesystem::temp_directory_path() / "bc_sim_frame_images";
  std::filesystem::create_directories(dir);
  WriteFramePng(frames[0], (dir / "f.png").string(), 4);
  WriteContactSheet(frames, 3, (dir / "sheet.png").string());
  EXPECT_GT(std::filesystem::file_size(dir / "f.png"), 100u);
  EXPECT_GT(std::filesystem::file_size(dir / "sheet.png"), 100u);
  EXPECT_THROW(WriteFramePng(frames[0], (dir / "missing" / "x.png").string(), 1),
               std::runtime_error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace bc::sim
