#pragma once
// Small fixed-size vector maths for the simulator (millimetres, radians).
// Kept local so the renderer's hot path stays free of allocation and of
// heavier dependencies.
#include <cmath>

namespace bc::sim {

struct Vec3 {
  double x = 0.0, y = 0.0, z = 0.0;
  Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  Vec3 operator*(double s) const { return {x * s, y * s, z * s}; }
  bool operator==(const Vec3&) const = default;
};

inline double Dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 Cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double Norm(const Vec3& a) { return std::sqrt(Dot(a, a)); }
inline Vec3 Normalised(const Vec3& a) { return a * (1.0 / Norm(a)); }

/// A rigid pose: `rotation` columns are the local frame's axes expressed in
/// the parent frame; `position` is its origin in the parent frame (mm).
struct Pose {
  Vec3 axis_x, axis_y, axis_z;  ///< columns of the rotation, unit vectors
  Vec3 position;
  /// Parent-frame point -> local frame.
  Vec3 ToLocal(const Vec3& p) const {
    const Vec3 d = p - position;
    return {Dot(d, axis_x), Dot(d, axis_y), Dot(d, axis_z)};
  }
  /// Local-frame point -> parent frame.
  Vec3 ToParent(const Vec3& p) const {
    return position + axis_x * p.x + axis_y * p.y + axis_z * p.z;
  }
};

}  // namespace bc::sim
