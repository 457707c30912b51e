// contessa::recon — geometry value types. Plain data: copyable, comparable, no virtuals.
// All coordinates are millimetres in the scanner's reference frame.
#pragma once

#include <cmath>
#include <vector>

namespace contessa::recon {

/// A point or vector in a slice plane, mm.
struct Vec2 {
  double x = 0.0;
  double y = 0.0;
  friend constexpr bool operator==(const Vec2&, const Vec2&) = default;
};

constexpr Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
constexpr Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
constexpr Vec2 operator*(Vec2 a, double s) { return {a.x * s, a.y * s}; }
constexpr double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
/// z component of the 3D cross product: > 0 when b is counter-clockwise from a.
constexpr double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
inline double length(Vec2 a) { return std::sqrt(a.x * a.x + a.y * a.y); }

/// A point or vector in space, mm (double: for computation).
struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  friend constexpr bool operator==(const Vec3&, const Vec3&) = default;
};

constexpr Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
constexpr Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
constexpr Vec3 operator*(Vec3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
constexpr double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double length(Vec3 a) { return std::sqrt(dot(a, a)); }

/// A mesh vertex, mm, stored as float (GL-ready, 12 bytes).
struct Vec3f {
  float x = 0.0F;
  float y = 0.0F;
  float z = 0.0F;
  friend constexpr bool operator==(const Vec3f&, const Vec3f&) = default;
};

constexpr Vec3 toVec3(Vec3f v) { return {v.x, v.y, v.z}; }
constexpr Vec3f toVec3f(Vec3 v) {
  return {static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z)};
}

/// A closed contour in one slice plane: the last point is NOT repeated; any orientation
/// (nesting decides outer vs hole, see contour_ops.hpp).
struct Polygon {
  std::vector<Vec2> points;
  friend bool operator==(const Polygon&, const Polygon&) = default;
};

/// All contours of one slice, in the plane z = zMm.
struct SliceContours {
  double zMm = 0.0;
  std::vector<Polygon> contours;
  friend bool operator==(const SliceContours&, const SliceContours&) = default;
};

/// A stack of parallel slices, sorted by strictly increasing z; spacing may vary.
struct ContourStack {
  std::vector<SliceContours> slices;
  friend bool operator==(const ContourStack&, const ContourStack&) = default;
};

}  // namespace contessa::recon
