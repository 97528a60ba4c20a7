#pragma once
// The bench: what a real work cell keeps fixed from one trial to the next.
// One plant (its pot, stem and every leaf) standing in a fixed world
// orientation, one room light, a table whose side edges are not symmetric
// about the arm's base, and the faint asymmetries of a real room (the light's
// falloff across the table and backdrop, the arm's soft shadow on the table).
// A bench is drawn once from its seed and can be stored as JSON; an episode
// on it adds only what varies between real trials (MakeScene in scene.hpp:
// placement jitter, exposure, white balance, noise).
//
// Domain randomisation (every episode a new plant, light and table shade) is
// the other mode: Bench::Randomised() carries no asset, and MakeScene then
// draws everything from the episode seed, as the simulator always did.
//
// Frames: world, mm, x forward from the base axis, y left, z up (geometry.hpp).
#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/nn/rng.hpp"

namespace bc::sim {

inline constexpr std::uint64_t kDefaultBenchSeed = 1;

enum class BenchMode {
  kFixed,       ///< one bench from `seed`, the same in every episode
  kRandomised,  ///< domain randomisation: everything drawn per episode
};

/// The plant's shape parameters (stored in the config).
struct PlantParams {
  double pot_bottom_radius = 0.0, pot_top_radius = 0.0, pot_height = 0.0;  ///< mm
  double stem_height = 0.0;                                                ///< mm above the pot rim
  int leaf_count = 0;
  std::array<double, 3> green{};  ///< base leaf colour, RGB 0..1
  bool operator==(const PlantParams&) const = default;
};

/// One leaf, relative to the plant's own axis. `azimuth` is in the world
/// frame for a plant at rotation 0 (an episode adds its small rotation).
struct LeafShape {
  double azimuth = 0.0;    ///< radians about the stem, from world +x toward +y
  double elevation = 0.0;  ///< radians above horizontal
  double length = 0.0;     ///< mm, root to tip
  double width = 0.0;      ///< mm, widest
  double twist = 0.0;      ///< radians about the leaf's axis
  double shade = 1.0;      ///< brightness factor of this leaf's green
  bool operator==(const LeafShape&) const = default;
};

/// Everything DrawPlant draws: the pot, stem and leaves of one plant.
struct PlantAsset {
  PlantParams params;
  std::array<double, 3> terracotta{};  ///< pot colour, RGB 0..1
  std::vector<LeafShape> leaves;       ///< params.leaf_count of them, bottom to top
  bool operator==(const PlantAsset&) const = default;
};

/// The room's one key light: a lamp at `distance` from the base axis, in the
/// direction (azimuth, elevation) seen from the base. Plants are shaded by
/// its direction; the table and backdrop also by its distance falloff.
struct RoomLight {
  double azimuth = 0.0;    ///< radians; 0 = behind the base (-x), + toward -y (world)
  double elevation = 0.0;  ///< radians above the table
  double distance = 0.0;   ///< mm from the base to the lamp
  double ambient = 0.0;    ///< share of the table's light that is diffuse room fill, 0..1
  std::array<double, 3> colour{1.0, 1.0, 1.0};  ///< per-channel gain of the lamp's colour
  bool operator==(const RoomLight&) const = default;
};

/// The table and backdrop of this bench. The base is not on the table's
/// centre line: the side edges are at y = +left_half_width and
/// y = -right_half_width.
struct BenchTable {
  double left_half_width = 700.0;   ///< mm from the base axis to the left (+y) edge
  double right_half_width = 700.0;  ///< mm to the right (-y) edge
  double wall_grey = 0.92;          ///< backdrop reflectance, 0..1
  double table_grey = 0.86;         ///< table top reflectance, 0..1
  bool operator==(const BenchTable&) const = default;
};

/// The arm's own soft shadow on the table, cast away from the lamp: the
/// shadow of the arm from the base's foot up to the wrist camera, a capsule
/// on the table. Fixed for the bench: it is drawn for the arm at its start
/// pose (base straight ahead), where the camera sees the table near the base.
struct ArmShadow {
  double reach = 0.0;     ///< mm, the wrist camera forward of the base axis (+x)
  double height = 0.0;    ///< mm, the wrist camera above the table
  double width = 0.0;     ///< mm, of the umbra
  double darkness = 0.0;  ///< fraction of light lost in the umbra, 0..1
  bool operator==(const ArmShadow&) const = default;
};

struct Bench {
  BenchMode mode = BenchMode::kFixed;
  std::uint64_t seed = kDefaultBenchSeed;
  PlantAsset plant;
  RoomLight light;
  BenchTable table;
  ArmShadow arm_shadow;
  double vignette = 0.12;  ///< the lens's brightness loss at the image corners, 0..1

  /// "bench:<seed>" or "randomised".
  std::string Id() const;
  bool operator==(const Bench&) const = default;

  /// The bench drawn from `seed` (the same on every standard library).
  static Bench FromSeed(std::uint64_t seed);
  /// Domain randomisation: no fixed asset; every episode draws its own.
  static Bench Randomised();
};

/// Draws a plant (shape, colours, every leaf) from the next values of `rng`:
/// the bench draws its one plant so, the randomised mode one per episode.
PlantAsset DrawPlantAsset(nn::Rng& rng);

/// JSON form of a bench (every value, so a stored bench rebuilds exactly).
/// from_json throws nlohmann::json::exception on a missing or mistyped key
/// and std::invalid_argument on an unknown mode.
void to_json(nlohmann::json& j, const Bench& b);
void from_json(const nlohmann::json& j, Bench& b);

}  // namespace bc::sim
