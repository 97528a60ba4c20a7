#pragma once
// Renders the wrist camera's 64x64 RGB view of a Scene: polygons projected
// through a pinhole, filled in painter's order (far to near) into a
// supersampled buffer, area-downscaled (anti-aliasing), then vignetting,
// exposure, white balance and sensor noise. On a fixed bench the room's light
// field (falloff and the arm's shadow, Scene::room) is traced for a coarse
// grid of rays, smoothed up and multiplied into the table and backdrop before
// the plant is drawn. All buffers are allocated in the constructor; Render()
// does not allocate. Not thread-safe (one per thread).
#include <array>
#include <cstdint>
#include <numbers>
#include <opencv2/core.hpp>
#include <vector>

#include "drivers/sim/geometry.hpp"
#include "drivers/sim/scene.hpp"
#include "engine/nn/rng.hpp"
#include "engine/types.hpp"

namespace bc::sim {

/// Pinhole intrinsics of the 64x64 image: pixels, x right, y down, pixel
/// centres at +0.5 (the image centre is (32, 32)).
struct Intrinsics {
  double focal_px = 0.0;
  double cx = kFrameSide / 2.0, cy = kFrameSide / 2.0;
  /// Square pixels with the given horizontal field of view (radians).
  static Intrinsics FromFov(double horizontal_fov_rad);
};

inline constexpr double kDefaultFovRad = 60.0 * std::numbers::pi / 180.0;
inline constexpr double kNearMm = 15.0;  ///< points closer than this are behind the camera

/// Projects a camera-frame point (mm) to pixel coordinates; false if behind.
bool Project(const Intrinsics& k, const Vec3& cam, double& u, double& v);

struct RenderOptions {
  int supersample = 3;  ///< render at supersample x 64 pixels, then INTER_AREA
  bool noise = true;    ///< sensor noise (off for geometric tests)
};

class Renderer {
 public:
  /// `scene` must outlive the renderer. `noise_seed` seeds the per-frame noise offsets.
  Renderer(const Scene& scene, const Intrinsics& k, const RenderOptions& opt,
           std::uint64_t noise_seed);
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// `camera` is the camera pose in the world; `gripper` the gripper joint
  /// (radians, 0 open .. 1.1 closed) that places the fingers in view.
  void Render(const Pose& camera, double gripper, Frame& out);

 private:
  void FillPolygon(const Vec3* cam_pts, int n, const Rgb& rgb);
  void DrawFingers(const Pose& camera, double gripper);
  void ShadeRoom(const Pose& camera);
  void FinishFrame(Frame& out);

  const Scene& scene_;
  Intrinsics k_;
  RenderOptions opt_;
  double scale_;                    ///< supersampled pixels per output pixel
  cv::Mat hi_;                      ///< supersampled RGB buffer
  cv::Mat lo_;                      ///< 64x64 RGB after area downscaling
  std::vector<Vec3> cam_vertices_;  ///< scene vertices in the camera frame
  std::vector<double> depth_;       ///< sort key per polygon
  std::vector<int> order_;          ///< polygon indices, far to near
  std::array<Vec3, kMaxPolygonVertices * 2> clip_a_{}, clip_b_{};
  std::array<cv::Point, kMaxPolygonVertices * 2> points_{};
  cv::Mat room_lo_;  ///< room light per grid ray and channel, CV_16UC3, 1.0 = 256
  cv::Mat room_hi_;  ///< the same at the supersampled size
  double table_x0_ = 0, table_x1_ = 0, table_y0_ = 0, table_y1_ = 0;  ///< table extent, mm
  std::vector<float> gain_;        ///< per output byte: vignette x exposure x tint
  std::vector<float> noise_bank_;  ///< Gaussian noise, grey levels
  nn::Rng rng_;
};

}  // namespace bc::sim
