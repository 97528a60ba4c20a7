#include "drivers/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "engine/nn/rng.hpp"

namespace bc::sim {
namespace {

constexpr int kPotFacets = 14;
constexpr int kRimPoints = 20;

// Keeps the scene's stream apart from the expert's and the renderer's, which
// are seeded from the same episode seed.
constexpr std::uint64_t kSceneSalt = 0x5ce9e5eedULL;

Rgb ToRgb(const std::array<double, 3>& c, double shade) {
  Rgb out{};
  for (int i = 0; i < 3; ++i) {
    out[i] = static_cast<std::uint8_t>(std::clamp(c[i] * shade * 255.0, 0.0, 255.0));
  }
  return out;
}

// HSV (h degrees, s, v in 0..1) -> RGB 0..1.
std::array<double, 3> Hsv(double h, double s, double v) {
  const double c = v * s;
  const double hp = std::fmod(h / 60.0, 6.0);
  const double x = c * (1 - std::abs(std::fmod(hp, 2.0) - 1));
  std::array<double, 3> rgb{};
  const int sector = static_cast<int>(hp);
  const std::array<std::array<double, 3>, 6> table = {
      {{c, x, 0}, {x, c, 0}, {0, c, x}, {0, x, c}, {x, 0, c}, {c, 0, x}}};
  rgb = table[std::clamp(sector, 0, 5)];
  for (double& ch : rgb) ch += v - c;
  return rgb;
}

class SceneBuilder {
 public:
  explicit SceneBuilder(Scene& scene) : scene_(scene) {}

  void Polygon(const std::vector<Vec3>& pts, Rgb rgb, Vec3 normal, double bias) {
    ScenePolygon poly;
    poly.first = static_cast<int>(scene_.vertices.size());
    poly.count = static_cast<int>(pts.size());
    poly.rgb = rgb;
    poly.normal = normal;
    poly.depth_bias = bias;
    scene_.vertices.insert(scene_.vertices.end(), pts.begin(), pts.end());
    scene_.polygons.push_back(poly);
  }

  // Lambert shading with an ambient floor; two-sided surfaces use |n.l|.
  double Shade(const Vec3& n, bool two_sided) const {
    double d = Dot(Normalised(n), scene_.lighting.light_dir);
    if (two_sided) d = std::abs(d);
    return 0.55 + 0.5 * std::max(0.0, d);
  }

 private:
  Scene& scene_;
};

// Every Draw* below takes the next values of one stream, so the order of the
// calls in MakeScene is part of what a seed means.

// A key light above and in front of the cell, jittered per episode. Returns
// its elevation (radians), which also throws the pot's contact shadow.
double DrawKeyLight(nn::Rng& rng, Lighting& light) {
  const double azimuth = rng.Uniform(-0.8, 0.8);
  const double elevation = rng.Uniform(0.7, 1.2);
  light.light_dir = Vec3{-std::cos(elevation) * std::cos(azimuth),
                         -std::cos(elevation) * std::sin(azimuth), std::sin(elevation)};
  return elevation;
}

// The camera's per-episode nuisances: exposure, white balance, sensor noise
// and vignetting.
void DrawNuisances(nn::Rng& rng, Lighting& light) {
  light.exposure = rng.Uniform(0.93, 1.04);
  for (double& t : light.tint) t = rng.Uniform(0.97, 1.03);
  light.noise_sigma = rng.Uniform(1.5, 3.5);
  light.vignette = rng.Uniform(0.08, 0.18);
}

// The bench: off-white wall and table shades, and the table top's corners.
void DrawBench(nn::Rng& rng, Scene& scene) {
  const double wall = rng.Uniform(0.90, 0.95);
  scene.wall_rgb = ToRgb({wall, wall, wall * 0.99}, 1.0);
  const double table = rng.Uniform(0.84, 0.89);
  scene.table_rgb = ToRgb({table, table * 0.995, table * 0.975}, 1.0);
  const SceneLayout& l = scene.layout;
  scene.table_outline = {{l.table_near, -l.table_half_width, 0.0},
                         {l.table_far, -l.table_half_width, 0.0},
                         {l.table_far, l.table_half_width, 0.0},
                         {l.table_near, l.table_half_width, 0.0}};
}

// Where the pot stands: on the arc, at the azimuth of the lateral offset.
Vec3 PlantBase(double offset, const SceneLayout& layout) {
  const double azimuth = -offset * layout.arc_half_angle;
  return {layout.arc_radius * std::cos(azimuth), layout.arc_radius * std::sin(azimuth), 0.0};
}

// The plant's shape and leaf colour; returns the pot's terracotta (RGB 0..1).
std::array<double, 3> DrawPlantParams(nn::Rng& rng, PlantParams& p) {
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
  return {r, g, b};
}

// Contact shadow: a soft-edged dark ellipse pushed away from the light.
void AddContactShadow(SceneBuilder& b, const Scene& scene, double light_elevation) {
  const Vec3& dir = scene.lighting.light_dir;
  const Vec3 away{-dir.x, -dir.y, 0.0};
  const Vec3 c = scene.plant_base + away * (18.0 / std::max(0.3, std::tan(light_elevation)));
  std::vector<Vec3> pts;
  for (int i = 0; i < kRimPoints; ++i) {
    const double a = 2 * std::numbers::pi * i / kRimPoints;
    const double r = scene.plant.pot_top_radius * 1.35;
    pts.push_back(c + Vec3{r * std::cos(a), r * std::sin(a), 0.2});
  }
  Rgb shadow = scene.table_rgb;
  for (auto& ch : shadow) ch = static_cast<std::uint8_t>(ch * 0.86);
  b.Polygon(pts, shadow, {}, 1e6);  // always first: it lies on the table
}

// Pot: facets of a truncated cone, culled when facing away, then the rim
// (top of the pot wall) and the soil inside it, both seen from above.
void AddPot(SceneBuilder& b, const Scene& scene, const std::array<double, 3>& terracotta) {
  const PlantParams& p = scene.plant;
  const Vec3 o = scene.plant_base;
  const double top_z = p.pot_height;
  for (int i = 0; i < kPotFacets; ++i) {
    const double a0 = 2 * std::numbers::pi * i / kPotFacets;
    const double a1 = 2 * std::numbers::pi * (i + 1) / kPotFacets;
    auto at = [&](double a, double r, double z) {
      return o + Vec3{r * std::cos(a), r * std::sin(a), z};
    };
    const double am = 0.5 * (a0 + a1);
    const double slope = (p.pot_top_radius - p.pot_bottom_radius) / p.pot_height;
    const Vec3 n = Normalised({std::cos(am), std::sin(am), -slope});
    b.Polygon({at(a0, p.pot_bottom_radius, 0), at(a1, p.pot_bottom_radius, 0),
               at(a1, p.pot_top_radius, top_z), at(a0, p.pot_top_radius, top_z)},
              ToRgb(terracotta, b.Shade(n, false)), n, 0.0);
  }
  std::vector<Vec3> rim, soil;
  for (int i = 0; i < kRimPoints; ++i) {
    const double a = 2 * std::numbers::pi * i / kRimPoints;
    rim.push_back(o + Vec3{p.pot_top_radius * std::cos(a), p.pot_top_radius * std::sin(a), top_z});
    const double rs = p.pot_top_radius - 4.5;
    soil.push_back(o + Vec3{rs * std::cos(a), rs * std::sin(a), top_z});
  }
  b.Polygon(rim, ToRgb(terracotta, 1.05), {0, 0, 1}, -1.0);
  b.Polygon(soil, ToRgb({0.30, 0.21, 0.15}, 1.0), {0, 0, 1}, -2.0);
}

// Stem: two crossed thin quads so it has width from every side.
void AddStem(SceneBuilder& b, Scene& scene) {
  const PlantParams& p = scene.plant;
  const Vec3 o = scene.plant_base;
  const double top_z = p.pot_height;
  const std::array<double, 3> stem_rgb{p.green[0] * 0.8, p.green[1] * 0.85, p.green[2] * 0.7};
  const double stem_top = top_z + p.stem_height;
  for (int k = 0; k < 2; ++k) {
    const double a = k * std::numbers::pi / 2;
    const Vec3 side{4.0 * std::cos(a), 4.0 * std::sin(a), 0};
    b.Polygon({o + Vec3{0, 0, top_z} - side, o + Vec3{0, 0, top_z} + side,
               o + Vec3{0, 0, stem_top} + side * 0.6, o + Vec3{0, 0, stem_top} - side * 0.6},
              ToRgb(stem_rgb, 0.9), {}, -3.0);
    for (int t = 1; t <= 3; ++t) {
      scene.samples.push_back(o + Vec3{0, 0, top_z + p.stem_height * t / 4.0});
    }
  }
}

// Leaves: flat, pointed ellipses spiralling up the stem (golden angle with
// jitter), each tilted upward and shaded by its own normal.
void DrawLeaves(nn::Rng& rng, SceneBuilder& b, Scene& scene) {
  const PlantParams& p = scene.plant;
  const double top_z = p.pot_height;
  double az = rng.Uniform(0, 2 * std::numbers::pi);
  for (int i = 0; i < p.leaf_count; ++i) {
    az += 2.39996 + rng.Uniform(-0.35, 0.35);
    const double frac = p.leaf_count == 1 ? 1.0 : static_cast<double>(i) / (p.leaf_count - 1);
    const double h = top_z + p.stem_height * (0.35 + 0.65 * frac);
    const double elev = rng.Uniform(0.15, 0.75) + 0.35 * frac;
    const double len = rng.Uniform(72, 100) * (1.0 - 0.25 * frac);
    const double width = len * rng.Uniform(0.34, 0.46);
    const Vec3 axis{std::cos(elev) * std::cos(az), std::cos(elev) * std::sin(az), std::sin(elev)};
    const double twist = rng.Uniform(-0.5, 0.5);
    const Vec3 flat_side{-std::sin(az), std::cos(az), 0.0};
    const Vec3 side =
        Normalised(flat_side * std::cos(twist) + Cross(axis, flat_side) * std::sin(twist));
    const Vec3 root = scene.plant_base + Vec3{0, 0, h};
    std::vector<Vec3> outline;
    constexpr int kHalf = 7;
    for (int s = 0; s <= kHalf; ++s) {  // one edge from root to tip
      const double t = static_cast<double>(s) / kHalf;
      const double w = 0.5 * width * std::pow(std::sin(std::numbers::pi * t), 0.8);
      outline.push_back(root + axis * (len * t) + side * w);
    }
    for (int s = kHalf - 1; s >= 1; --s) {  // and back along the other edge
      const double t = static_cast<double>(s) / kHalf;
      const double w = 0.5 * width * std::pow(std::sin(std::numbers::pi * t), 0.8);
      outline.push_back(root + axis * (len * t) - side * w);
    }
    const Vec3 n = Cross(axis, side);
    const double vary = rng.Uniform(0.85, 1.12);
    b.Polygon(outline, ToRgb(p.green, b.Shade(n, true) * vary), {}, 0.0);
    for (double t : {0.25, 0.5, 0.75}) {
      for (double w : {-0.25, 0.0, 0.25})
        scene.samples.push_back(root + axis * (len * t) + side * (w * width));
    }
  }
}

// Pot samples: three rings on the wall.
void AddPotSamples(Scene& scene) {
  const PlantParams& p = scene.plant;
  for (int ring = 0; ring < 3; ++ring) {
    const double z = p.pot_height * (0.15 + 0.35 * ring);
    const double r =
        p.pot_bottom_radius + (p.pot_top_radius - p.pot_bottom_radius) * z / p.pot_height;
    for (int i = 0; i < 10; ++i) {
      const double a = 2 * std::numbers::pi * i / 10;
      scene.samples.push_back(scene.plant_base + Vec3{r * std::cos(a), r * std::sin(a), z});
    }
  }
}

// The plant: pot on the arc, shadow, pot, stem and leaves (in painter's
// tie-break order), and the surface samples that score visibility.
void DrawPlant(nn::Rng& rng, Scene& scene, double light_elevation) {
  scene.plant_base = PlantBase(scene.offset, scene.layout);
  const std::array<double, 3> terracotta = DrawPlantParams(rng, scene.plant);
  SceneBuilder b(scene);
  AddContactShadow(b, scene, light_elevation);
  AddPot(b, scene, terracotta);
  AddStem(b, scene);
  DrawLeaves(rng, b, scene);
  AddPotSamples(scene);
  Vec3 sum;
  for (const Vec3& s : scene.samples) sum = sum + s;
  scene.centre = sum * (1.0 / static_cast<double>(scene.samples.size()));
}

}  // namespace

Scene MakeScene(double offset, std::uint64_t seed, const SceneLayout& layout) {
  if (!(offset >= -1.0 && offset <= 1.0)) {
    throw std::invalid_argument("plant offset must be in [-1, 1]");
  }
  Scene scene;
  scene.offset = offset;
  scene.seed = seed;
  scene.layout = layout;
  nn::Rng rng(seed ^ kSceneSalt);
  const double light_elevation = DrawKeyLight(rng, scene.lighting);
  DrawNuisances(rng, scene.lighting);
  DrawBench(rng, scene);
  DrawPlant(rng, scene, light_elevation);
  return scene;
}

nlohmann::json SceneJson(const Scene& s) {
  const Lighting& l = s.lighting;
  return {
      {"offset", s.offset},
      {"seed", s.seed},
      {"layout",
       {{"arc_radius_mm", s.layout.arc_radius},
        {"arc_half_angle_rad", s.layout.arc_half_angle},
        {"table_near_mm", s.layout.table_near},
        {"table_far_mm", s.layout.table_far},
        {"table_half_width_mm", s.layout.table_half_width}}},
      {"plant",
       {{"base_mm", {s.plant_base.x, s.plant_base.y, s.plant_base.z}},
        {"centre_mm", {s.centre.x, s.centre.y, s.centre.z}},
        {"pot_bottom_radius_mm", s.plant.pot_bottom_radius},
        {"pot_top_radius_mm", s.plant.pot_top_radius},
        {"pot_height_mm", s.plant.pot_height},
        {"stem_height_mm", s.plant.stem_height},
        {"leaf_count", s.plant.leaf_count},
        {"green_rgb", s.plant.green}}},
      {"lighting",
       {{"light_dir", {l.light_dir.x, l.light_dir.y, l.light_dir.z}},
        {"exposure", l.exposure},
        {"tint", l.tint},
        {"noise_sigma", l.noise_sigma},
        {"vignette", l.vignette}}},
  };
}

}  // namespace bc::sim
