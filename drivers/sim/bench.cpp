#include "drivers/sim/bench.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace bc::sim {
namespace {

// Keeps the bench's stream apart from the episode streams of the same number.
constexpr std::uint64_t kBenchSalt = 0xbe9c4a55e7ULL;

// Where the wrist camera is at the start pose (CameraPose(kStartPose) with
// the AL5D's default geometry: 169 mm forward, 313 mm up): the top of what
// throws the arm's shadow, mm.
constexpr double kArmReachMm = 169.0;
constexpr double kArmHeightMm = 313.0;

// HSV (h degrees, s, v in 0..1) -> RGB 0..1.
std::array<double, 3> Hsv(double h, double s, double v) {
  const double c = v * s;
  const double hp = std::fmod(h / 60.0, 6.0);
  const double x = c * (1 - std::abs(std::fmod(hp, 2.0) - 1));
  const int sector = static_cast<int>(hp);
  const std::array<std::array<double, 3>, 6> table = {
      {{c, x, 0}, {x, c, 0}, {0, c, x}, {0, x, c}, {x, 0, c}, {c, 0, x}}};
  std::array<double, 3> rgb = table[std::clamp(sector, 0, 5)];
  for (double& ch : rgb) ch += v - c;
  return rgb;
}

double Sign(nn::Rng& rng) { return rng.Uniform() < 0.5 ? -1.0 : 1.0; }

}  // namespace

// Every value below is the next draw of one stream: the order is part of
// what a seed means (the randomised mode's golden values depend on it).
PlantAsset DrawPlantAsset(nn::Rng& rng) {
  PlantAsset a;
  PlantParams& p = a.params;
  p.pot_bottom_radius = rng.Uniform(36, 42);
  p.pot_top_radius = p.pot_bottom_radius + rng.Uniform(9, 14);
  p.pot_height = rng.Uniform(68, 84);
  p.stem_height = rng.Uniform(100, 140);
  p.leaf_count = static_cast<int>(rng.UniformInt(7, 11));
  // Named draws: the order of a call's arguments is unspecified in C++.
  const double hue = rng.Uniform(85, 135);
  const double saturation = rng.Uniform(0.55, 0.8);
  const double value = rng.Uniform(0.42, 0.62);
  p.green = Hsv(hue, saturation, value);
  const double r = rng.Uniform(0.68, 0.78);
  const double g = rng.Uniform(0.36, 0.44);
  const double b = rng.Uniform(0.22, 0.28);
  a.terracotta = {r, g, b};
  // Leaves spiral up the stem by the golden angle with jitter.
  double az = rng.Uniform(0, 2 * std::numbers::pi);
  for (int i = 0; i < p.leaf_count; ++i) {
    LeafShape leaf;
    az += 2.39996 + rng.Uniform(-0.35, 0.35);
    leaf.azimuth = az;
    const double frac = p.leaf_count == 1 ? 1.0 : static_cast<double>(i) / (p.leaf_count - 1);
    leaf.elevation = rng.Uniform(0.15, 0.75) + 0.35 * frac;
    leaf.length = rng.Uniform(72, 100) * (1.0 - 0.25 * frac);
    leaf.width = leaf.length * rng.Uniform(0.34, 0.46);
    leaf.twist = rng.Uniform(-0.5, 0.5);
    leaf.shade = rng.Uniform(0.85, 1.12);
    a.leaves.push_back(leaf);
  }
  return a;
}

std::string Bench::Id() const {
  return mode == BenchMode::kRandomised ? "randomised" : "bench:" + std::to_string(seed);
}

Bench Bench::FromSeed(std::uint64_t seed) {
  Bench b;
  b.mode = BenchMode::kFixed;
  b.seed = seed;
  nn::Rng rng(seed ^ kBenchSalt);
  b.plant = DrawPlantAsset(rng);
  // A ceiling lamp to one side of the operator: never straight behind the
  // base, so its shading and falloff differ between the two sides.
  const double light_side = Sign(rng);
  b.light.azimuth = light_side * rng.Uniform(0.3, 0.8);
  b.light.elevation = rng.Uniform(0.7, 1.2);
  b.light.distance = rng.Uniform(2500, 3500);
  b.light.ambient = rng.Uniform(0.65, 0.8);
  const double warmth = rng.Uniform(-0.03, 0.05);  // + warm (tungsten-ish), - cool
  b.light.colour = {1.0 + warmth, 1.0, 1.0 - warmth};
  // The arm is bolted off the table's centre line.
  const double narrow_side = Sign(rng);
  const double narrow = rng.Uniform(460, 600);
  const double wide = rng.Uniform(780, 950);
  b.table.left_half_width = narrow_side > 0 ? narrow : wide;
  b.table.right_half_width = narrow_side > 0 ? wide : narrow;
  b.table.wall_grey = rng.Uniform(0.90, 0.95);
  b.table.table_grey = rng.Uniform(0.84, 0.89);
  b.arm_shadow.reach = kArmReachMm;
  b.arm_shadow.height = kArmHeightMm;
  b.arm_shadow.width = rng.Uniform(50, 70);
  b.arm_shadow.darkness = rng.Uniform(0.10, 0.16);
  b.vignette = rng.Uniform(0.10, 0.15);
  return b;
}

Bench Bench::Randomised() {
  Bench b;
  b.mode = BenchMode::kRandomised;
  b.seed = 0;
  return b;
}

void to_json(nlohmann::json& j, const Bench& b) {
  if (b.mode == BenchMode::kRandomised) {
    j = {{"id", b.Id()}, {"mode", "randomised"}};
    return;
  }
  nlohmann::json leaves = nlohmann::json::array();
  for (const LeafShape& l : b.plant.leaves) {
    leaves.push_back({{"azimuth_rad", l.azimuth},
                      {"elevation_rad", l.elevation},
                      {"length_mm", l.length},
                      {"width_mm", l.width},
                      {"twist_rad", l.twist},
                      {"shade", l.shade}});
  }
  const PlantParams& p = b.plant.params;
  j = {{"id", b.Id()},
       {"mode", "fixed"},
       {"seed", b.seed},
       {"plant",
        {{"pot_bottom_radius_mm", p.pot_bottom_radius},
         {"pot_top_radius_mm", p.pot_top_radius},
         {"pot_height_mm", p.pot_height},
         {"stem_height_mm", p.stem_height},
         {"leaf_count", p.leaf_count},
         {"green_rgb", p.green},
         {"terracotta_rgb", b.plant.terracotta},
         {"leaves", leaves}}},
       {"light",
        {{"azimuth_rad", b.light.azimuth},
         {"elevation_rad", b.light.elevation},
         {"distance_mm", b.light.distance},
         {"ambient", b.light.ambient},
         {"colour", b.light.colour}}},
       {"table",
        {{"left_half_width_mm", b.table.left_half_width},
         {"right_half_width_mm", b.table.right_half_width},
         {"wall_grey", b.table.wall_grey},
         {"table_grey", b.table.table_grey}}},
       {"arm_shadow",
        {{"reach_mm", b.arm_shadow.reach},
         {"height_mm", b.arm_shadow.height},
         {"width_mm", b.arm_shadow.width},
         {"darkness", b.arm_shadow.darkness}}},
       {"vignette", b.vignette}};
}

void from_json(const nlohmann::json& j, Bench& b) {
  const std::string mode = j.at("mode").get<std::string>();
  if (mode == "randomised") {
    b = Bench::Randomised();
    return;
  }
  if (mode != "fixed") throw std::invalid_argument("unknown bench mode '" + mode + "'");
  b = Bench{};
  b.mode = BenchMode::kFixed;
  b.seed = j.at("seed").get<std::uint64_t>();
  const nlohmann::json& plant = j.at("plant");
  PlantParams& p = b.plant.params;
  p.pot_bottom_radius = plant.at("pot_bottom_radius_mm").get<double>();
  p.pot_top_radius = plant.at("pot_top_radius_mm").get<double>();
  p.pot_height = plant.at("pot_height_mm").get<double>();
  p.stem_height = plant.at("stem_height_mm").get<double>();
  p.leaf_count = plant.at("leaf_count").get<int>();
  p.green = plant.at("green_rgb").get<std::array<double, 3>>();
  b.plant.terracotta = plant.at("terracotta_rgb").get<std::array<double, 3>>();
  for (const nlohmann::json& l : plant.at("leaves")) {
    b.plant.leaves.push_back({l.at("azimuth_rad").get<double>(),
                              l.at("elevation_rad").get<double>(), l.at("length_mm").get<double>(),
                              l.at("width_mm").get<double>(), l.at("twist_rad").get<double>(),
                              l.at("shade").get<double>()});
  }
  if (static_cast<int>(b.plant.leaves.size()) != p.leaf_count) {
    throw std::invalid_argument("bench plant: leaf_count does not match its leaves");
  }
  const nlohmann::json& light = j.at("light");
  b.light.azimuth = light.at("azimuth_rad").get<double>();
  b.light.elevation = light.at("elevation_rad").get<double>();
  b.light.distance = light.at("distance_mm").get<double>();
  b.light.ambient = light.at("ambient").get<double>();
  b.light.colour = light.at("colour").get<std::array<double, 3>>();
  const nlohmann::json& table = j.at("table");
  b.table.left_half_width = table.at("left_half_width_mm").get<double>();
  b.table.right_half_width = table.at("right_half_width_mm").get<double>();
  b.table.wall_grey = table.at("wall_grey").get<double>();
  b.table.table_grey = table.at("table_grey").get<double>();
  const nlohmann::json& shadow = j.at("arm_shadow");
  b.arm_shadow.reach = shadow.at("reach_mm").get<double>();
  b.arm_shadow.height = shadow.at("height_mm").get<double>();
  b.arm_shadow.width = shadow.at("width_mm").get<double>();
  b.arm_shadow.darkness = shadow.at("darkness").get<double>();
  b.vignette = j.at("vignette").get<double>();
}

}  // namespace bc::sim
