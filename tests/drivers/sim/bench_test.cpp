#include "drivers/sim/bench.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "drivers/sim/sim_world.hpp"
#include "engine/clock.hpp"
#include "engine/trial_rules.hpp"
#include "tests/drivers/sim/centring.hpp"

namespace bc::sim {
namespace {

using testing::CentringPose;

// The centred view of one episode, without sensor noise.
Frame CentredView(const Bench& bench, double offset, std::uint64_t seed) {
  SimOptions opt;
  opt.bench = bench;
  opt.render.noise = false;
  return testing::CentredFrame(opt, offset, seed);
}

// Plant pixels: saturated colour (leaves, stem, pot); the table, backdrop
// and the grey jaws are nearly neutral.
std::vector<bool> Silhouette(const Frame& f) {
  std::vector<bool> mask(kFrameSide * kFrameSide);
  for (int r = 0; r < kFrameSide; ++r) {
    for (int c = 0; c < kFrameSide; ++c) {
      const std::uint8_t* p = f.Pixel(r, c);
      const int hi = std::max({p[0], p[1], p[2]});
      const int lo = std::min({p[0], p[1], p[2]});
      mask[r * kFrameSide + c] = hi - lo > 40;
    }
  }
  return mask;
}

double Iou(const std::vector<bool>& a, const std::vector<bool>& b) {
  int both = 0, either = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    both += a[i] && b[i];
    either += a[i] || b[i];
  }
  return either > 0 ? static_cast<double>(both) / either : 0.0;
}

// Silhouette of the right-centred view mirrored left to right: a plant that
// looked the same from both sides (or were mirror-symmetric) would match it.
std::vector<bool> Mirrored(const std::vector<bool>& m) {
  std::vector<bool> out(m.size());
  for (int r = 0; r < kFrameSide; ++r) {
    for (int c = 0; c < kFrameSide; ++c)
      out[r * kFrameSide + c] = m[r * kFrameSide + kFrameSide - 1 - c];
  }
  return out;
}

TEST(Bench, IdNamesTheSeedOrTheMode) {
  EXPECT_EQ(Bench::FromSeed(1).Id(), "bench:1");
  EXPECT_EQ(Bench::FromSeed(42).Id(), "bench:42");
  EXPECT_EQ(Bench::Randomised().Id(), "randomised");
}

TEST(Bench, OneSeedOneBenchDifferentSeedsDifferentBenches) {
  EXPECT_EQ(Bench::FromSeed(3), Bench::FromSeed(3));
  EXPECT_NE(Bench::FromSeed(3).plant, Bench::FromSeed(4).plant);
  EXPECT_NE(Bench::FromSeed(3).light, Bench::FromSeed(4).light);
}

TEST(Bench, TableLightAndPlantAreNotMirrorSymmetric) {
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    const Bench b = Bench::FromSeed(seed);
    EXPECT_GT(std::abs(b.table.left_half_width - b.table.right_half_width), 150.0) << seed;
    EXPECT_GE(std::abs(b.light.azimuth), 0.3) << seed;
    ASSERT_EQ(static_cast<int>(b.plant.leaves.size()), b.plant.params.leaf_count);
  }
}

TEST(Bench, RoundTripsThroughJson) {
  for (const Bench& b : {Bench::FromSeed(1), Bench::FromSeed(977), Bench::Randomised()}) {
    const nlohmann::json j = b;
    const Bench back = nlohmann::json::parse(j.dump()).get<Bench>();
    EXPECT_EQ(back, b) << j.dump();
    EXPECT_EQ(j["id"].get<std::string>(), b.Id());
    // The stored bench rebuilds the same scene.
    EXPECT_EQ(MakeScene(back, 0.3, 5).vertices, MakeScene(b, 0.3, 5).vertices);
  }
}

TEST(Bench, FromJsonRejectsUnknownModesAndMissingKeys) {
  nlohmann::json j = Bench::FromSeed(2);
  j["mode"] = "haunted";
  EXPECT_THROW(j.get<Bench>(), std::invalid_argument);
  j = Bench::FromSeed(2);
  j["plant"].erase("leaves");
  EXPECT_THROW(j.get<Bench>(), nlohmann::json::exception);
}

TEST(Bench, EpisodesOnOneBenchVaryOnlyTheNuisances) {
  const Bench bench = Bench::FromSeed(1);
  const Scene a = MakeScene(bench, -1.0, 10);
  const Scene b = MakeScene(bench, -1.0, 11);
  EXPECT_EQ(a.bench_id, "bench:1");
  EXPECT_EQ(a.plant, b.plant);
  EXPECT_EQ(a.lighting.light_dir, b.lighting.light_dir);
  EXPECT_EQ(a.table_outline, b.table_outline);
  EXPECT_NE(a.lighting.exposure, b.lighting.exposure);
  EXPECT_NE(a.placement.rotation, b.placement.rotation);
  for (std::uint64_t seed = 0; seed < 100; ++seed) {
    const Scene s = MakeScene(bench, 1.0, seed);
    EXPECT_LE(std::abs(s.placement.radial), 5.0);
    EXPECT_LE(std::abs(s.placement.tangential), 5.0);
    EXPECT_LE(std::abs(s.placement.rotation), 0.0873);  // 5 degrees
    EXPECT_NEAR(s.lighting.vignette, bench.vignette, 0.0101);
  }
}

TEST(Bench, RandomisedModeDrawsANewPlantPerEpisode) {
  const Bench r = Bench::Randomised();
  const Scene a = MakeScene(r, -1.0, 1);
  const Scene b = MakeScene(r, -1.0, 2);
  EXPECT_NE(a.plant, b.plant);
  EXPECT_NE(a.lighting.light_dir, b.lighting.light_dir);
  EXPECT_EQ(a.bench_id, "randomised");
  // The two-argument MakeScene is this mode.
  EXPECT_EQ(MakeScene(-1.0, 1).vertices, a.vertices);
}

// The arm's shadow darkens the table on its axis and not far beside it.
TEST(Bench, ArmShadowDarkensTheTableAwayFromTheLamp) {
  const Scene s = MakeScene(Bench::FromSeed(1), 0.0, 1);
  const RoomField& room = s.room;
  ASSERT_TRUE(room.enabled);
  const Vec3 mid = (room.shadow_from + room.shadow_to) * 0.5;
  const Vec3 beside = mid + Vec3{0.0, 200.0, 0.0};
  const Vec3 up{0, 0, 1};
  EXPECT_LT(room.At(mid, up, true), 0.95 * room.At(mid, up, false));
  EXPECT_DOUBLE_EQ(room.At(beside, up, true), room.At(beside, up, false));
  // Normalised to 1 under the middle of the arc, and faint over the table.
  EXPECT_NEAR(room.At({s.layout.arc_radius, 0, 0}, up, false), 1.0, 1e-12);
  for (double y : {-500.0, 500.0}) {
    EXPECT_NEAR(room.At({700, y, 0}, up, false), 1.0, 0.15) << y;
  }
}

// Two episodes at one placement show the same face of the same plant.
TEST(Bench, OnePlacementShowsTheSameFaceInEveryEpisode) {
  const Bench bench = Bench::FromSeed(1);
  for (double offset : {-1.0, 1.0}) {
    const std::vector<bool> first = Silhouette(CentredView(bench, offset, 1));
    for (std::uint64_t seed : {2, 3, 4}) {
      const double iou = Iou(first, Silhouette(CentredView(bench, offset, seed)));
      EXPECT_GT(iou, 0.8) << "offset " << offset << " seed " << seed;
    }
  }
}

// Centred from the left, the camera sees another face of the plant than
// centred from the right (48 degrees round it): the silhouettes overlap less
// than two episodes at one side do, even after mirroring one of them.
TEST(Bench, LeftAndRightCentredViewsShowDifferentFaces) {
  for (std::uint64_t bench_seed : {1, 2, 3}) {
    const Bench bench = Bench::FromSeed(bench_seed);
    const std::vector<bool> left = Silhouette(CentredView(bench, -1.0, 1));
    const std::vector<bool> right = Silhouette(CentredView(bench, 1.0, 1));
    const double same_side = Iou(left, Silhouette(CentredView(bench, -1.0, 2)));
    EXPECT_LT(Iou(left, right), same_side - 0.1) << bench_seed;
    EXPECT_LT(Iou(left, Mirrored(right)), same_side - 0.1) << bench_seed;
  }
}

TEST(Bench, SimWorldRunsOnItsBenchAndStoresIt) {
  EXPECT_EQ(SimOptions{}.bench, Bench::FromSeed(kDefaultBenchSeed));
  VirtualClock clock;
  SimOptions options;
  options.bench = Bench::FromSeed(kDefaultBenchSeed);
  SimWorld w(-1.0, 3, clock, options);
  const auto j = nlohmann::json::parse(w.ConfigJson());
  EXPECT_EQ(j["bench"]["id"].get<std::string>(), "bench:1");
  EXPECT_EQ(j["bench"].get<Bench>(), Bench::FromSeed(1));
  EXPECT_EQ(j["scene"]["bench"].get<std::string>(), "bench:1");
}

}  // namespace
}  // namespace bc::sim
