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

// Keeps the episode's nuisance stream on a fixed bench apart from the
// randomised mode's stream of the same seed.
constexpr std::uint64_t kEpisodeSalt = 0xe915de5eedULL;

constexpr std::array<double, 3> kWhite{1.0, 1.0, 1.0};

// `light` is the lamp's colour (white in the randomised mode).
Rgb ToRgb(const std::array<double, 3>& c, double shade,
          const std::array<double, 3>& light = kWhite) {
  Rgb out{};
  for (int i = 0; i < 3; ++i) {
    out[i] = static_cast<std::uint8_t>(std::clamp(c[i] * shade * light[i] * 255.0, 0.0, 255.0));
  }
  return out;
}

class SceneBuilder {
 public:
  SceneBuilder(Scene& scene, const std::array<double, 3>& light_colour)
      : scene_(scene), light_colour_(light_colour) {}

  Rgb Colour(const std::array<double, 3>& c, double shade) const {
    return ToRgb(c, shade, light_colour_);
  }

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
  std::array<double, 3> light_colour_;
};

Vec3 LightDirection(double azimuth, double elevation) {
  return {-std::cos(elevation) * std::cos(azimuth), -std::cos(elevation) * std::sin(azimuth),
          std::sin(elevation)};
}

// Randomised mode: every Draw* below takes the next values of one stream, so
// the order of the calls in MakeRandomisedScene is part of what a seed means.

// A key light above and in front of the cell, jittered per episode. Returns
// its elevation (radians), which also throws the pot's contact shadow.
double DrawKeyLight(nn::Rng& rng, Lighting& light) {
  const double azimuth = rng.Uniform(-0.8, 0.8);
  const double elevation = rng.Uniform(0.7, 1.2);
  light.light_dir = LightDirection(azimuth, elevation);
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

// The table top's corners: y from -right to +left.
void SetTableOutline(Scene& scene, double left, double right) {
  const SceneLayout& l = scene.layout;
  scene.table_outline = {{l.table_near, -right, 0.0},
                         {l.table_far, -right, 0.0},
                         {l.table_far, left, 0.0},
                         {l.table_near, left, 0.0}};
}

// A randomised bench: off-white wall and table shades, a symmetric table.
void DrawBenchShades(nn::Rng& rng, Scene& scene) {
  const double wall = rng.Uniform(0.90, 0.95);
  scene.wall_rgb = ToRgb({wall, wall, wall * 0.99}, 1.0);
  const double table = rng.Uniform(0.84, 0.89);
  scene.table_rgb = ToRgb({table, table * 0.995, table * 0.975}, 1.0);
  SetTableOutline(scene, scene.layout.table_half_width, scene.layout.table_half_width);
}

// Where the pot stands: on the arc, at the azimuth of the lateral offset,
// moved by the episode's placement jitter.
Vec3 PlantBase(double offset, const SceneLayout& layout, const Placement& placement) {
  const double azimuth = -offset * layout.arc_half_angle;
  const Vec3 radial{std::cos(azimuth), std::sin(azimuth), 0.0};
  const Vec3 tangential{-std::sin(azimuth), std::cos(azimuth), 0.0};
  return radial * (layout.arc_radius + placement.radial) + tangential * placement.tangential;
}

// Contact shadow: a soft-edged dark ellipse pushed away from the light.
// `table_shade` is the room's light on the table where the pot stands.
void AddContactShadow(SceneBuilder& b, const Scene& scene, double light_elevation,
                      double table_shade) {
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
  for (auto& ch : shadow) ch = static_cast<std::uint8_t>(std::min(255.0, ch * 0.86 * table_shade));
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
              b.Colour(terracotta, b.Shade(n, false)), n, 0.0);
  }
  std::vector<Vec3> rim, soil;
  for (int i = 0; i < kRimPoints; ++i) {
    const double a = 2 * std::numbers::pi * i / kRimPoints;
    rim.push_back(o + Vec3{p.pot_top_radius * std::cos(a), p.pot_top_radius * std::sin(a), top_z});
    const double rs = p.pot_top_radius - 4.5;
    soil.push_back(o + Vec3{rs * std::cos(a), rs * std::sin(a), top_z});
  }
  b.Polygon(rim, b.Colour(terracotta, 1.05), {0, 0, 1}, -1.0);
  b.Polygon(soil, b.Colour({0.30, 0.21, 0.15}, 1.0), {0, 0, 1}, -2.0);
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
              b.Colour(stem_rgb, 0.9), {}, -3.0);
    for (int t = 1; t <= 3; ++t) {
      scene.samples.push_back(o + Vec3{0, 0, top_z + p.stem_height * t / 4.0});
    }
  }
}

// Leaves: flat, pointed ellipses spiralling up the stem, each tilted upward
// and shaded by its own normal; the plant's rotation turns them all.
void AddLeaves(SceneBuilder& b, Scene& scene, const std::vector<LeafShape>& leaves) {
  const PlantParams& p = scene.plant;
  const double top_z = p.pot_height;
  const int count = static_cast<int>(leaves.size());
  for (int i = 0; i < count; ++i) {
    const LeafShape& leaf = leaves[i];
    const double az = leaf.azimuth + scene.placement.rotation;
    const double elev = leaf.elevation;
    const double len = leaf.length;
    const double width = leaf.width;
    const double frac = count == 1 ? 1.0 : static_cast<double>(i) / (count - 1);
    const double h = top_z + p.stem_height * (0.35 + 0.65 * frac);
    const Vec3 axis{std::cos(elev) * std::cos(az), std::cos(elev) * std::sin(az), std::sin(elev)};
    const Vec3 flat_side{-std::sin(az), std::cos(az), 0.0};
    const Vec3 side = Normalised(flat_side * std::cos(leaf.twist) +
                                 Cross(axis, flat_side) * std::sin(leaf.twist));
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
    b.Polygon(outline, b.Colour(p.green, b.Shade(n, true) * leaf.shade), {}, 0.0);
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
void AddPlant(Scene& scene, const PlantAsset& asset, double light_elevation,
              const std::array<double, 3>& light_colour) {
  scene.plant_base = PlantBase(scene.offset, scene.layout, scene.placement);
  scene.plant = asset.params;
  SceneBuilder b(scene, light_colour);
  const double table_shade =
      scene.room.enabled ? scene.room.At(scene.plant_base, {0, 0, 1}, true) : 1.0;
  AddContactShadow(b, scene, light_elevation, table_shade);
  AddPot(b, scene, asset.terracotta);
  AddStem(b, scene);
  AddLeaves(b, scene, asset.leaves);
  AddPotSamples(scene);
  Vec3 sum;
  for (const Vec3& s : scene.samples) sum = sum + s;
  scene.centre = sum * (1.0 / static_cast<double>(scene.samples.size()));
}

Scene MakeRandomisedScene(Scene scene) {
  nn::Rng rng(scene.seed ^ kSceneSalt);
  const double light_elevation = DrawKeyLight(rng, scene.lighting);
  DrawNuisances(rng, scene.lighting);
  DrawBenchShades(rng, scene);
  const PlantAsset plant = DrawPlantAsset(rng);
  AddPlant(scene, plant, light_elevation, kWhite);
  return scene;
}

// Fixed bench, per episode: a person puts the same pot back on its mark
// (a few mm, a few degrees), and the webcam's auto exposure and white
// balance settle a little differently each time.
void DrawEpisodeNuisances(nn::Rng& rng, const Bench& bench, Scene& scene) {
  scene.placement.radial = rng.Uniform(-5.0, 5.0);
  scene.placement.tangential = rng.Uniform(-5.0, 5.0);
  scene.placement.rotation = rng.Uniform(-0.087, 0.087);
  Lighting& l = scene.lighting;
  l.exposure = rng.Uniform(0.96, 1.03);
  for (double& t : l.tint) t = rng.Uniform(0.98, 1.02);
  l.noise_sigma = rng.Uniform(1.8, 2.8);
  l.vignette = bench.vignette + rng.Uniform(-0.01, 0.01);
}

// The bench's room: the lamp, its falloff over table and backdrop, the arm's
// shadow, the off-centre table and the lamp-tinted wall and table shades.
void SetRoom(const Bench& bench, Scene& scene) {
  const RoomLight& light = bench.light;
  scene.lighting.light_dir = LightDirection(light.azimuth, light.elevation);
  RoomField& room = scene.room;
  room.enabled = true;
  room.lamp = scene.lighting.light_dir * light.distance;
  room.ambient = light.ambient;
  // The lamp's irradiance on the table under the middle of the arc (n = up).
  const Vec3 to_lamp = room.lamp - Vec3{scene.layout.arc_radius, 0.0, 0.0};
  const double r2 = Dot(to_lamp, to_lamp);
  room.reference = (to_lamp.z / std::sqrt(r2)) / r2;
  const Vec3& dir = scene.lighting.light_dir;
  const Vec3 away = Normalised({-dir.x, -dir.y, 0.0});
  // From the base's foot to where the light puts the wrist camera's shadow.
  const ArmShadow& arm = bench.arm_shadow;
  room.shadow_from = {};
  room.shadow_to = Vec3{arm.reach, 0.0, 0.0} + away * (arm.height / std::tan(light.elevation));
  room.shadow_half_width = 0.5 * bench.arm_shadow.width;
  // The lamp's size and the room's fill soften the edge over about half
  // the arm's width.
  room.shadow_penumbra = 0.5 * bench.arm_shadow.width;
  room.shadow_darkness = bench.arm_shadow.darkness;
  const BenchTable& t = bench.table;
  scene.wall_rgb = ToRgb({t.wall_grey, t.wall_grey, t.wall_grey * 0.99}, 1.0, light.colour);
  scene.table_rgb =
      ToRgb({t.table_grey, t.table_grey * 0.995, t.table_grey * 0.975}, 1.0, light.colour);
  SetTableOutline(scene, t.left_half_width, t.right_half_width);
}

}  // namespace

double RoomField::At(const Vec3& p, const Vec3& n, bool on_table) const {
  if (!enabled) return 1.0;
  const Vec3 d = lamp - p;
  const double r2 = Dot(d, d);
  const double cosine = std::max(0.0, Dot(n, d) / std::sqrt(r2));
  double shade = ambient + (1.0 - ambient) * (cosine / r2) / reference;
  if (on_table && shadow_darkness > 0.0) {
    // Distance from p to the shadow's axis on the table.
    const Vec3 axis = shadow_to - shadow_from;
    const Vec3 rel{p.x - shadow_from.x, p.y - shadow_from.y, 0.0};
    const double len2 = Dot(axis, axis);
    const double t = len2 > 0 ? std::clamp(Dot(rel, axis) / len2, 0.0, 1.0) : 0.0;
    const Vec3 off = rel - axis * t;
    const double dist = std::sqrt(off.x * off.x + off.y * off.y);
    const double x =
        std::clamp((dist - shadow_half_width) / std::max(1.0, shadow_penumbra), 0.0, 1.0);
    const double umbra = 1.0 - x * x * (3.0 - 2.0 * x);  // smoothstep from 1 to 0
    shade *= 1.0 - shadow_darkness * umbra;
  }
  return shade;
}

Scene MakeScene(const Bench& bench, double offset, std::uint64_t seed, const SceneLayout& layout) {
  if (!(offset >= -1.0 && offset <= 1.0)) {
    throw std::invalid_argument("plant offset must be in [-1, 1]");
  }
  Scene scene;
  scene.offset = offset;
  scene.seed = seed;
  scene.bench_id = bench.Id();
  scene.layout = layout;
  if (bench.mode == BenchMode::kRandomised) return MakeRandomisedScene(std::move(scene));
  nn::Rng rng(seed ^ kEpisodeSalt);
  DrawEpisodeNuisances(rng, bench, scene);
  SetRoom(bench, scene);
  AddPlant(scene, bench.plant, bench.light.elevation, bench.light.colour);
  return scene;
}

Scene MakeScene(double offset, std::uint64_t seed, const SceneLayout& layout) {
  return MakeScene(Bench::Randomised(), offset, seed, layout);
}

nlohmann::json SceneJson(const Scene& s) {
  const Lighting& l = s.lighting;
  return {
      {"offset", s.offset},
      {"seed", s.seed},
      {"bench", s.bench_id},
      {"placement",
       {{"radial_mm", s.placement.radial},
        {"tangential_mm", s.placement.tangential},
        {"rotation_rad", s.placement.rotation}}},
      {"layout",
       {{"arc_radius_mm", s.layout.arc_radius},
        {"arc_half_angle_rad", s.layout.arc_half_angle},
        {"table_near_mm", s.layout.table_near},
        {"table_far_mm", s.layout.table_far},
        {"table_half_width_mm", s.layout.table_half_width},
        {"table_outline_mm",
         {{s.table_outline[0].x, s.table_outline[0].y},
          {s.table_outline[2].x, s.table_outline[2].y}}}}},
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
