#pragma once
// The simulated work cell: a white table and backdrop and one potted plant
// (terracotta pot, stem, leaves) standing on an arc around the arm's base.
// An episode's scene is built once from a bench (bench.hpp), the placement
// offset and the episode seed; the renderer only transforms and fills the
// precomputed, pre-shaded polygons and applies the room's light field.
#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "drivers/sim/bench.hpp"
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
  double table_near = -300.0;  ///< x of the table's near edge (behind the base)
  double table_far = 1000.0;   ///< x of the far edge, where the backdrop stands
  /// |y| of the side edges in the randomised mode; a fixed bench has its
  /// own, unequal half-widths (BenchTable).
  double table_half_width = 700.0;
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

/// Per-episode lighting and sensor parameters: the light from the bench (or
/// drawn per episode when randomised), the camera's drift from the episode seed.
struct Lighting {
  Vec3 light_dir;                             ///< unit vector towards the light, world frame
  double exposure = 1.0;                      ///< global gain
  std::array<double, 3> tint{1.0, 1.0, 1.0};  ///< per-channel white balance
  double noise_sigma = 2.0;                   ///< sensor noise, grey levels (0..255)
  double vignette = 0.12;                     ///< brightness loss at the image corners, 0..1
};

/// The room's light on the table and backdrop, evaluated by the renderer per
/// ray: diffuse fill plus a lamp whose irradiance falls with distance and
/// angle, normalised to 1 on the table under the middle of the arc, and the
/// arm's soft shadow. Disabled (uniform 1) in the randomised mode.
struct RoomField {
  bool enabled = false;
  Vec3 lamp;                       ///< lamp position, world mm
  double ambient = 1.0;            ///< diffuse share, 0..1
  double reference = 1.0;          ///< lamp irradiance at the reference point (normaliser)
  Vec3 shadow_from, shadow_to;     ///< the arm shadow's axis on the table, world mm
  double shadow_half_width = 0.0;  ///< mm, umbra
  double shadow_penumbra = 0.0;    ///< mm, soft edge beyond the umbra
  double shadow_darkness = 0.0;    ///< fraction of light lost in the umbra
  /// Relative brightness of a lit surface point `p` with unit normal `n`
  /// (1 at the reference point); `on_table` applies the arm's shadow.
  double At(const Vec3& p, const Vec3& n, bool on_table) const;
};

/// This episode's placement of the bench's plant (mm, radians): small
/// offsets a person putting the pot back on its mark makes.
struct Placement {
  double radial = 0.0;      ///< mm, outward along the arc's radius
  double tangential = 0.0;  ///< mm, along the arc toward +azimuth
  double rotation = 0.0;    ///< radians about the plant's own axis
};

struct Scene {
  double offset = 0.0;  ///< lateral placement, -1 left .. +1 right
  std::uint64_t seed = 0;
  std::string bench_id;  ///< Bench::Id() of the bench it was built on
  SceneLayout layout;
  PlantParams plant;
  Placement placement;
  Lighting lighting;
  RoomField room;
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

/// Builds the scene of one episode on `bench` for a lateral offset in
/// [-1, 1] (throws std::invalid_argument outside that range) and the episode
/// seed, which draws only the per-episode nuisances (placement jitter,
/// exposure, white balance, noise, vignetting drift). A randomised bench
/// draws everything from the episode seed instead. Allocates.
Scene MakeScene(const Bench& bench, double offset, std::uint64_t seed,
                const SceneLayout& layout = {});

/// Domain randomisation: MakeScene(Bench::Randomised(), offset, seed, layout).
Scene MakeScene(double offset, std::uint64_t seed, const SceneLayout& layout = {});

nlohmann::json SceneJson(const Scene& scene);

}  // namespace bc::sim
