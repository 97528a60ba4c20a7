#include "drivers/sim/sim_world.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "engine/nn/rng.hpp"

namespace bc::sim {
namespace {

constexpr std::uint64_t kRestSalt = 0x4e57a11edULL;  // where each horn settled after homing

/// Each horn at the start rests somewhere within half its deadband of the
/// start pulse, uniformly: where a homed servo stops.
Joints RestOffsets(std::uint64_t seed, const ServoModel& servo) {
  nn::Rng rng(seed ^ kRestSalt);
  const double half = servo.deadband_rad / 2.0;
  Joints out{};
  for (double& o : out) o = half > 0.0 ? rng.Uniform(-half, half) : 0.0;
  return out;
}

Joints HornOffsets(const SimOptions& opt, std::uint64_t seed) {
  if (!opt.horns_start) return RestOffsets(seed, opt.servo);
  Joints out{};
  for (int j = 0; j < kJointCount; ++j) out[j] = (*opt.horns_start)[j] - opt.start_pose[j];
  return out;  // SimArm keeps each within half the deadband
}

const SimOptions& Checked(const SimOptions& opt) {
  if (opt.camera_latency_ms < 0 || opt.camera_latency_ms > static_cast<int>(kTickMs)) {
    throw std::invalid_argument("sim camera latency must be 0..100 ms, got " +
                                std::to_string(opt.camera_latency_ms));
  }
  return opt;
}

}  // namespace

Status SimCamera::Grab(Frame& out) {
  const Joints q = arm_.CurrentAt(clock_.NowMs() - latency_ms_);
  renderer_.Render(CameraPose(q, geometry_), q[kGripper], out);
  return Status::Ok();
}

SimWorld::SimWorld(double offset, std::uint64_t seed, const Clock& clock, const SimOptions& opt)
    : opt_(Checked(opt)),
      scene_(MakeScene(opt.bench, offset, seed, opt.layout)),
      intrinsics_(Intrinsics::FromFov(opt.fov_rad)),
      arm_(clock, opt.start_pose, kAl5dLimits, opt.servo, HornOffsets(opt, seed)),
      renderer_(scene_, intrinsics_, opt.render, seed ^ 0xc0ffee5eedULL),
      camera_(arm_, opt_.geometry, renderer_, clock, opt.camera_latency_ms) {}

GroundTruth SimWorld::TruthAt(const Joints& q) const {
  const Pose cam = CameraPose(q, opt_.geometry);
  GroundTruth t;
  t.horns = q;
  double u = 0, v = 0;
  if (Project(intrinsics_, cam.ToLocal(scene_.centre), u, v)) {
    // Far outside the image the value only has to say "not centred".
    t.centre_x = std::clamp(u, -1000.0, 1000.0);
    t.centre_y = std::clamp(v, -1000.0, 1000.0);
  } else {
    t.centre_x = t.centre_y = -1000.0;
  }
  int inside = 0;
  for (const Vec3& s : scene_.samples) {
    if (Project(intrinsics_, cam.ToLocal(s), u, v) && u >= 0 && u < kFrameSide && v >= 0 &&
        v < kFrameSide) {
      ++inside;
    }
  }
  t.visible = static_cast<double>(inside) / static_cast<double>(scene_.samples.size());
  return t;
}

std::string SimWorld::ConfigJson() const {
  const ArmGeometry& g = opt_.geometry;
  nlohmann::json j = {
      {"driver", "sim"},
      {"arm",
       {{"base_height_mm", g.base_height},
        {"humerus_mm", g.humerus},
        {"ulna_mm", g.ulna},
        {"wrist_to_gripper_mm", g.wrist_to_gripper},
        {"camera_forward_mm", g.camera_forward},
        {"camera_up_mm", g.camera_up}}},
      {"servo",
       {{"rate_rad_per_s", opt_.servo.rate_rad_per_s},
        {"natural_hz", opt_.servo.natural_hz},
        {"damping", opt_.servo.damping},
        {"deadband_rad", opt_.servo.deadband_rad},
        {"frame_ms", opt_.servo.frame_ms},
        {"move_ms", opt_.servo.move_ms}}},
      {"camera",
       {{"fov_rad", opt_.fov_rad},
        {"focal_px", intrinsics_.focal_px},
        {"supersample", opt_.render.supersample},
        {"noise", opt_.render.noise},
        {"latency_ms", opt_.camera_latency_ms}}},
      {"start_pose", opt_.start_pose},
      {"bench", opt_.bench},
      {"scene", SceneJson(scene_)},
  };
  return j.dump();
}

}  // namespace bc::sim
