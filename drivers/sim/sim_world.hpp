#pragma once
// One simulated episode: the scene for (bench, offset, seed), the servo arm at the
// start pose and the wrist camera rendering it, plus the ground truth the
// trial rule scores. Owns everything; the clock is the caller's.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "drivers/sim/kinematics.hpp"
#include "drivers/sim/renderer.hpp"
#include "drivers/sim/scene.hpp"
#include "drivers/sim/sim_arm.hpp"
#include "engine/camera.hpp"
#include "engine/records.hpp"

namespace bc::sim {

/// Start pose (radians, base..gripper): base straight ahead, humerus leaning
/// back, ulna raised, gripper pitched down; gripper open. The plants at
/// offset +-1 are then cut by the image's side edge (docs/simulator.md).
inline constexpr Joints kStartPose = {0.0, -0.25, -0.25, 1.0, 0.0, 0.0};

struct SimOptions {
  ArmGeometry geometry;
  SceneLayout layout;
  /// The bench every episode runs on: by default the fixed bench:1, as the
  /// station records demos; Bench::Randomised() (a new plant, light and
  /// table shade per episode) is asked for by name, and every demo and trial
  /// stores the bench it ran on.
  Bench bench = Bench::FromSeed(kDefaultBenchSeed);
  double fov_rad = kDefaultFovRad;  ///< horizontal field of view
  RenderOptions render;
  Joints start_pose = kStartPose;
  /// Where the horns are at the start. Empty: within half a deadband of
  /// start_pose, drawn from the seed (where a homed servo stops). Given: an
  /// arm that stays where the last episode left it (drivers/rehearsal), each
  /// horn within half a deadband of its start_pose pulse.
  std::optional<Joints> horns_start;
  ServoModel servo;  ///< the board's moves and the horns' lag, overshoot and deadband
  /// A frame shows the arm this long before it is grabbed: 0, or up to one
  /// tick (100) for a webcam's exposure and USB transfer (docs/simulator.md).
  int camera_latency_ms = 0;
};

/// Renders the world's scene from the arm's current camera pose.
class SimCamera final : public Camera {
 public:
  SimCamera(const SimArm& arm, const ArmGeometry& geometry, Renderer& renderer, const Clock& clock,
            int latency_ms)
      : arm_(arm),
        geometry_(geometry),
        renderer_(renderer),
        clock_(clock),
        latency_ms_(latency_ms) {}
  /// Never allocates.
  Status Grab(Frame& out) override;
  std::string Describe() const override { return "sim wrist camera 64x64"; }

 private:
  const SimArm& arm_;
  const ArmGeometry& geometry_;
  Renderer& renderer_;
  const Clock& clock_;
  int latency_ms_;
};

/// Ground truth plus what the scorer does not need but the expert and tests use.
struct SimTruth {
  GroundTruth truth;
  Joints speeds{};  ///< servo speeds now, rad/s
};

class SimWorld {
 public:
  /// offset in [-1, 1] (-1 left, +1 right); throws std::invalid_argument
  /// outside, or for a camera latency outside 0..100 ms.
  SimWorld(double offset, std::uint64_t seed, const Clock& clock, const SimOptions& opt = {});
  SimWorld(const SimWorld&) = delete;
  SimWorld& operator=(const SimWorld&) = delete;

  SimArm& arm() { return arm_; }
  const SimArm& arm() const { return arm_; }
  Camera& camera() { return camera_; }
  const Scene& scene() const { return scene_; }
  const Intrinsics& intrinsics() const { return intrinsics_; }
  const SimOptions& options() const { return opt_; }

  /// The plant's projected centre (pixels, x right, y down, image centre
  /// (32, 32)) and visible fraction at the arm's current pose. Does not allocate.
  GroundTruth Truth() const { return TruthAt(arm_.Current()); }
  GroundTruth TruthAt(const Joints& q) const;
  SimTruth FullTruth() const { return {Truth(), arm_.Speeds()}; }
  Joints StartPose() const { return opt_.start_pose; }
  double offset() const { return scene_.offset; }
  std::uint64_t seed() const { return scene_.seed; }
  /// Everything needed to rebuild this episode (geometry, layout, camera,
  /// bench, plant, placement, lighting, seed), as JSON text.
  std::string ConfigJson() const;

 private:
  SimOptions opt_;
  Scene scene_;
  Intrinsics intrinsics_;
  SimArm arm_;
  Renderer renderer_;
  SimCamera camera_;
};

}  // namespace bc::sim
