// Sweep alignment (see sweep_alignment.hpp): an orthonormal frame from the first image's
// axes (Gram-Schmidt on the pose's first two columns).
#include "acquire/sweep_alignment.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace contessa::acquire {
namespace {

struct V3 {
  double x, y, z;
};
V3 column(const Mat4& m, int c) { return {m.at(0, c), m.at(1, c), m.at(2, c)}; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 cross(V3 a, V3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
V3 scaled(V3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
V3 minus(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }

}  // namespace

Mat4 sweepAlignment(const Mat4& firstPose, const double sweepDirection[3]) {
  V3 u = column(firstPose, 0), v = column(firstPose, 1);
  const double nu = std::sqrt(dot(u, u));
  if (!(nu > 0.0)) return Mat4::identity();
  u = scaled(u, 1.0 / nu);
  v = minus(v, scaled(u, dot(u, v)));
  const double nv = std::sqrt(dot(v, v));
  if (!(nv > 0.0)) return Mat4::identity();
  v = scaled(v, 1.0 / nv);
  V3 n = cross(u, v);
  if (sweepDirection != nullptr) {
    const V3 d{sweepDirection[0], sweepDirection[1], sweepDirection[2]};
    if (dot(d, n) < 0.0) {  // keep a right-handed frame: flip y with the normal
      n = scaled(n, -1.0);
      v = scaled(v, -1.0);
    }
  }
  Mat4 r;
  r.m = {u.x, u.y, u.z, 0, v.x, v.y, v.z, 0, n.x, n.y, n.z, 0, 0, 0, 0, 1};
  return r;
}

double tiltFromAxialDeg(const Mat4& p) {
  const V3 n = cross(column(p, 0), column(p, 1));
  const double len = std::sqrt(dot(n, n));
  if (!(len > 0.0)) return 90.0;
  return std::acos(std::clamp(std::abs(n.z) / len, 0.0, 1.0)) * 180.0 / std::numbers::pi;
}

}  // namespace contessa::acquire
