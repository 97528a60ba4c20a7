#include "drivers/sim/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace bc::sim {
namespace {

constexpr int kShift = 3;  // fixed-point sub-pixel bits for cv::fillConvexPoly
constexpr int kNoiseBank = 1 << 16;
// Rays per image side for the room's light field: it varies over hundreds of
// mm (the lamp's falloff) or tens (the arm shadow's 25-35 mm penumbra, seen
// from 300-500 mm), so a coarse grid bilinearly smoothed up is close enough
// and costs little per frame.
constexpr int kRoomGrid = 16;

// Clips a polygon to z >= kNearMm (Sutherland-Hodgman, one plane).
int ClipNear(const Vec3* in, int n, Vec3* out) {
  int m = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3& a = in[i];
    const Vec3& b = in[(i + 1) % n];
    const bool a_in = a.z >= kNearMm;
    const bool b_in = b.z >= kNearMm;
    if (a_in) out[m++] = a;
    if (a_in != b_in) {
      const double t = (kNearMm - a.z) / (b.z - a.z);
      out[m++] = a + (b - a) * t;
    }
  }
  return m;
}

}  // namespace

Intrinsics Intrinsics::FromFov(double horizontal_fov_rad) {
  Intrinsics k;
  k.focal_px = (kFrameSide / 2.0) / std::tan(horizontal_fov_rad / 2.0);
  return k;
}

bool Project(const Intrinsics& k, const Vec3& c, double& u, double& v) {
  if (c.z < kNearMm) return false;
  u = k.cx + k.focal_px * c.x / c.z;
  v = k.cy + k.focal_px * c.y / c.z;
  return true;
}

Renderer::Renderer(const Scene& scene, const Intrinsics& k, const RenderOptions& opt,
                   std::uint64_t noise_seed)
    : scene_(scene),
      k_(k),
      opt_(opt),
      scale_(std::max(1, opt.supersample)),
      hi_(kFrameSide * std::max(1, opt.supersample), kFrameSide * std::max(1, opt.supersample),
          CV_8UC3),
      lo_(kFrameSide, kFrameSide, CV_8UC3),
      cam_vertices_(scene.vertices.size()),
      depth_(scene.polygons.size()),
      order_(scene.polygons.size()),
      room_lo_(kRoomGrid, kRoomGrid, CV_16UC3),
      room_hi_(kFrameSide * std::max(1, opt.supersample), kFrameSide * std::max(1, opt.supersample),
               CV_16UC3),
      gain_(kFrameBytes),
      noise_bank_(kNoiseBank),
      rng_(noise_seed) {
  if (!scene.table_outline.empty()) {
    table_x0_ = table_x1_ = scene.table_outline[0].x;
    table_y0_ = table_y1_ = scene.table_outline[0].y;
    for (const Vec3& p : scene.table_outline) {
      table_x0_ = std::min(table_x0_, p.x);
      table_x1_ = std::max(table_x1_, p.x);
      table_y0_ = std::min(table_y0_, p.y);
      table_y1_ = std::max(table_y1_, p.y);
    }
  }
  const Lighting& l = scene.lighting;
  for (int r = 0; r < kFrameSide; ++r) {
    for (int c = 0; c < kFrameSide; ++c) {
      const double dx = (c + 0.5 - k.cx) / (kFrameSide / 2.0);
      const double dy = (r + 0.5 - k.cy) / (kFrameSide / 2.0);
      const double vig = 1.0 - l.vignette * 0.5 * (dx * dx + dy * dy);
      for (int ch = 0; ch < 3; ++ch) {
        gain_[(r * kFrameSide + c) * 3 + ch] = static_cast<float>(vig * l.exposure * l.tint[ch]);
      }
    }
  }
  nn::Rng bank_rng(noise_seed ^ 0x9e3779b97f4a7c15ULL);
  for (float& n : noise_bank_) {
    n = opt.noise ? static_cast<float>(bank_rng.Normal(0.0, l.noise_sigma)) : 0.0f;
  }
}

void Renderer::FillPolygon(const Vec3* cam_pts, int n, const Rgb& rgb) {
  const int m = ClipNear(cam_pts, n, clip_a_.data());
  if (m < 3) return;
  const double s = scale_ * (1 << kShift);
  const double half = 0.5 * (1 << kShift);
  for (int i = 0; i < m; ++i) {
    const Vec3& c = clip_a_[i];
    const double u = k_.cx + k_.focal_px * c.x / c.z;
    const double v = k_.cy + k_.focal_px * c.y / c.z;
    // Continuous output coordinates -> supersampled pixel-centre coordinates.
    const double x = std::clamp(u * s - half, -1e6, 1e6);
    const double y = std::clamp(v * s - half, -1e6, 1e6);
    points_[i] = cv::Point(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y)));
  }
  cv::fillConvexPoly(hi_, points_.data(), m, cv::Scalar(rgb[0], rgb[1], rgb[2]), cv::LINE_8,
                     kShift);
}

void Renderer::DrawFingers(const Pose& camera, double gripper) {
  // The AL5D's two jaws, rigid with the wrist camera (mm, camera frame): they
  // sit camera_up below the optical axis and open sideways; only their tips
  // reach into view. They are lit by the room's lamp like everything else:
  // each face's normal is taken to the world, so turning the arm toward or
  // away from the lamp brightens or darkens them.
  const double closed = std::clamp(gripper / kGripperClosed, 0.0, 1.0);
  const double spread = 27.0 - 20.0 * closed;
  constexpr double kTop = 22.0, kBottom = 36.0, kNear = 38.0, kFar = 72.0;
  constexpr double kMidShade = 0.8;  // the colours below are the jaws' at a mid shade
  auto lit = [&](const Vec3& n_cam, const Rgb& rgb) {
    const Vec3 n = camera.axis_x * n_cam.x + camera.axis_y * n_cam.y + camera.axis_z * n_cam.z;
    const double shade =
        (0.55 + 0.5 * std::max(0.0, Dot(n, scene_.lighting.light_dir))) / kMidShade;
    Rgb out{};
    for (int c = 0; c < 3; ++c) {
      out[c] = static_cast<std::uint8_t>(std::clamp(std::lround(rgb[c] * shade), 0L, 255L));
    }
    return out;
  };
  for (int side = -1; side <= 1; side += 2) {
    const double inner = side * spread;
    const double outer = side * (spread + 7.0);
    const std::array<Vec3, 4> top = {Vec3{inner, kTop, kNear}, Vec3{outer, kTop, kNear},
                                     Vec3{outer, kTop, kFar}, Vec3{inner, kTop, kFar}};
    const std::array<Vec3, 4> face = {Vec3{inner, kTop, kNear}, Vec3{inner, kTop, kFar},
                                      Vec3{inner, kBottom, kFar}, Vec3{inner, kBottom, kNear}};
    const std::array<Vec3, 4> tip = {Vec3{inner, kTop, kFar}, Vec3{outer, kTop, kFar},
                                     Vec3{outer, kBottom, kFar}, Vec3{inner, kBottom, kFar}};
    FillPolygon(face.data(), 4, lit({-1.0 * side, 0, 0}, {38, 38, 42}));
    FillPolygon(top.data(), 4, lit({0, -1, 0}, {72, 73, 78}));
    FillPolygon(tip.data(), 4, lit({0, 0, 1}, {52, 52, 57}));
  }
}

void Renderer::ShadeRoom(const Pose& camera) {
  // Each grid ray meets the table top or, past it, the backdrop's plane at
  // the table's far edge (beyond the table's sides the room is the same white).
  const RoomField& room = scene_.room;
  const Vec3& o = camera.position;
  const double cell = static_cast<double>(kFrameSide) / kRoomGrid;
  for (int gy = 0; gy < kRoomGrid; ++gy) {
    std::uint16_t* row = room_lo_.ptr<std::uint16_t>(gy);
    for (int gx = 0; gx < kRoomGrid; ++gx) {
      const double u = (gx + 0.5) * cell, v = (gy + 0.5) * cell;
      const Vec3 d = camera.axis_x * ((u - k_.cx) / k_.focal_px) +
                     camera.axis_y * ((v - k_.cy) / k_.focal_px) + camera.axis_z;
      double shade = 1.0;
      bool on_table = false;
      if (d.z < 0) {
        const Vec3 p = o + d * (-o.z / d.z);
        if (p.x >= table_x0_ && p.x <= table_x1_ && p.y >= table_y0_ && p.y <= table_y1_) {
          shade = room.At(p, {0, 0, 1}, true);
          on_table = true;
        }
      }
      if (!on_table && d.x > 0) {
        shade = room.At(o + d * ((table_x1_ - o.x) / d.x), {-1, 0, 0}, false);
      }
      // Fixed point, 8 fractional bits: the gain stays within about 0.7..1.3.
      const auto gain =
          static_cast<std::uint16_t>(std::lround(std::clamp(shade, 0.0, 2.0) * 256.0));
      row[3 * gx] = row[3 * gx + 1] = row[3 * gx + 2] = gain;
    }
  }
  cv::resize(room_lo_, room_hi_, room_hi_.size(), 0, 0, cv::INTER_LINEAR);
  // One flat loop over every byte (both buffers are continuous): vectorises.
  std::uint8_t* px = hi_.ptr<std::uint8_t>(0);
  const std::uint16_t* g = room_hi_.ptr<std::uint16_t>(0);
  const int n = hi_.rows * hi_.cols * 3;
  for (int i = 0; i < n; ++i) {
    const unsigned v = (px[i] * static_cast<unsigned>(g[i]) + 128u) >> 8;
    px[i] = static_cast<std::uint8_t>(v < 255u ? v : 255u);
  }
}

void Renderer::FinishFrame(Frame& out) {
  cv::resize(hi_, lo_, lo_.size(), 0, 0, cv::INTER_AREA);
  const std::uint8_t* src = lo_.ptr<std::uint8_t>(0);
  const auto offset = static_cast<std::size_t>(rng_.UniformInt(0, kNoiseBank - kFrameBytes - 1));
  const float* noise = noise_bank_.data() + offset;
  const float* gain = gain_.data();
  std::uint8_t* dst = out.rgb.data();
  for (int i = 0; i < kFrameBytes; ++i) {
    const float v = static_cast<float>(src[i]) * gain[i] + noise[i] + 0.5f;
    dst[i] = static_cast<std::uint8_t>(std::clamp(v, 0.0f, 255.0f));
  }
}

void Renderer::Render(const Pose& camera, double gripper, Frame& out) {
  const Rgb& wall = scene_.wall_rgb;
  hi_.setTo(cv::Scalar(wall[0], wall[1], wall[2]));

  // Table top: the rectangle up to the backdrop's foot, clipped to the near plane.
  const auto& outline = scene_.table_outline;
  const int outline_n = static_cast<int>(outline.size());
  for (int i = 0; i < outline_n; ++i) clip_b_[i] = camera.ToLocal(outline[i]);
  FillPolygon(clip_b_.data(), outline_n, scene_.table_rgb);
  if (scene_.room.enabled) ShadeRoom(camera);

  const int nv = static_cast<int>(scene_.vertices.size());
  for (int i = 0; i < nv; ++i) cam_vertices_[i] = camera.ToLocal(scene_.vertices[i]);

  const int np = static_cast<int>(scene_.polygons.size());
  int visible = 0;
  for (int i = 0; i < np; ++i) {
    const ScenePolygon& poly = scene_.polygons[i];
    const Vec3& first = scene_.vertices[poly.first];
    if (Dot(poly.normal, poly.normal) > 0 && Dot(poly.normal, first - camera.position) >= 0) {
      continue;  // back face
    }
    double z = 0.0;
    bool any_front = false;
    for (int v = 0; v < poly.count; ++v) {
      z += cam_vertices_[poly.first + v].z;
      any_front = any_front || cam_vertices_[poly.first + v].z >= kNearMm;
    }
    if (!any_front) continue;  // wholly behind the camera
    depth_[i] = z / poly.count + poly.depth_bias;
    order_[visible++] = i;
  }
  std::sort(order_.begin(), order_.begin() + visible,
            [this](int a, int b) { return depth_[a] > depth_[b]; });
  for (int k = 0; k < visible; ++k) {
    const ScenePolygon& poly = scene_.polygons[order_[k]];
    FillPolygon(cam_vertices_.data() + poly.first, poly.count, poly.rgb);
  }
  DrawFingers(camera, gripper);
  FinishFrame(out);
}

}  // namespace bc::sim
