#include "drivers/sim/sim_world.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>

namespace bc::sim {

Status SimCamera::Grab(Frame& out) {
  const Joints q = arm_.Current();
  renderer_.Render(CameraPose(q, geometry_), q[kGripper], out);
  return Status::Ok();
}

SimWorld::SimWorld(double offset, std::uint64_t seed, const Clock& clock, const SimOptions& opt)
    : opt_(opt),
      scene_(MakeScene(opt.bench, offset, seed, opt.layout)),
      intrinsics_(Intrinsics::FromFov(opt.fov_rad)),
      arm_(clock, opt.start_pose),
      renderer_(scene_, intrinsics_, opt.render, seed ^ 0xc0ffee5eedULL),
      camera_(arm_, opt_.geometry, renderer_) {}

GroundTruth SimWorld::TruthAt(const Joints& q) const {
  const Pose cam = CameraPose(q, opt_.geometry);
  GroundTruth t;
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
        {"camera_up_mm", g.camera_up},
        {"servo_rate_rad_per_s", kServoRateRadPerS}}},
      {"camera",
       {{"fov_rad", opt_.fov_rad},
        {"focal_px", intrinsics_.focal_px},
        {"supersample", opt_.render.supersample},
        {"noise", opt_.render.noise}}},
      {"start_pose", opt_.start_pose},
      {"bench", opt_.bench},
      {"scene", SceneJson(scene_)},
  };
  return j.dump();
}

}  // namespace bc::sim
