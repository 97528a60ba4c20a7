#pragma once
// The simulated work cell: a white table and backdrop and one potted plant
// (terracotta pot, stem, leaves) standing on an arc around the arm's base.
// Everything is built once per episode from (offset, seed); the renderer only
// transforms and fills the precomputed, pre-shaded polygons.
#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "drivers/sim/geometry.hpp"

namespace bc::sim {

using Rgb = std::array<std::uint8_t, 3>;

/// Where plants stand. The plant for lateral offset `o` (-1 = the
/// demonstrated left placement, +1 = right) stands at base azimuth
/// -o * arc_half_angle on a circle of `arc_radius` around the base axis, so
/// centring it is a base turn of that angle (plus a little pitch).
struct SceneLayout {
  double arc_radius = 460.0;     ///< mm from the base axis to the pot's axis
  double arc_half_angle = 0.42;  ///< radians (24.1 deg) at offset +-1
  /// The bench: a rectangular table top (x forward, y left, mm) whose far
  /// edge meets a flat white backdrop board standing across the table, as on
  /// a real lab bench. Not rotationally symmetric round the base on purpose:
  /// the seam's tilt and the table's side edges tell where the camera points.
  double table_near = -300.0;       ///< x of the table's near edge (behind the base)
  double table_far = 1000.0;        ///< x of the far edge, where the backdrop stands
  double table_half_width = 700.0;  ///< |y| of the side edges
};

/// One flat, convex, pre-shaded polygon of the scene (world frame, mm).
struct ScenePolygon {
  int first = 0;  ///< index of the first vertex in Scene::vertices
  int count = 0;  ///< vertices, at most kMaxPolygonVertices
  Rgb rgb{};
  /// Outward normal for back-face culling; zero = two-sided.
  Vec3 normal;
  /// Added to the mean depth when sorting (mm): lets a decal such as the soil
  /// sort after the surface it lies on.
  double depth_bias = 0.0;
};

inline constexpr int kMaxPolygonVertices = 40;

/// Per-episode lighting and sensor parameters drawn from the seed.
struct Lighting {
  Vec3 light_dir;                             ///< unit vector towards the light, world frame
  double exposure = 1.0;                      ///< global gain
  std::array<double, 3> tint{1.0, 1.0, 1.0};  ///< per-channel white balance
  double noise_sigma = 2.0;                   ///< sensor noise, grey levels (0..255)
  double vignette = 0.12;                     ///< brightness loss at the image corners, 0..1
};

/// The plant's shape parameters drawn from the seed (stored in the config).
struct PlantParams {
  double pot_bottom_radius = 0.0, pot_top_radius = 0.0, pot_height = 0.0;  ///< mm
  double stem_height = 0.0;                                                ///< mm above the pot rim
  int leaf_count = 0;
  std::array<double, 3> green{};  ///< base leaf colour, RGB 0..1
};

struct Scene {
  double offset = 0.0;  ///< lateral placement, -1 left .. +1 right
  std::uint64_t seed = 0;
  SceneLayout layout;
  PlantParams plant;
  Lighting lighting;
  Vec3 plant_base;  ///< centre of the pot's bottom on the table, mm
  Rgb wall_rgb{}, table_rgb{};
  /// The table top's corners (its visible extent against the backdrop), world mm.
  std::vector<Vec3> table_outline;
  std::vector<Vec3> vertices;          ///< shared by `polygons`
  std::vector<ScenePolygon> polygons;  ///< shadow, pot, soil, stem, leaves
  /// Fixed points spread over the plant's surface: the visible fraction is
  /// the share of them that project inside the image, in front of the camera.
  std::vector<Vec3> samples;
  Vec3 centre;  ///< mean of `samples`: the plant's centre for scoring, mm
};

/// Builds the scene for a lateral offset in [-1, 1] and a seed (throws
/// std::invalid_argument outside that range). Allocates.
Scene MakeScene(double offset, std::uint64_t seed, const SceneLayout& layout = {});

nlohmann::json SceneJson(const Scene& scene);

}  // namespace bc::sim
