#include "support/test_meshes.hpp"

#include <cmath>
#include <numbers>

namespace contessa::test {

using recon::StripMesh;
using recon::Triangle;
using recon::Vec3;
using recon::Vec3f;

StripMesh cube(double sideMm, Vec3 offset) {
  std::vector<Vec3f> v;
  for (int i = 0; i < 8; ++i) {
    v.push_back(recon::toVec3f(
        offset + Vec3{(i & 1) * sideMm, ((i >> 1) & 1) * sideMm, ((i >> 2) & 1) * sideMm}));
  }
  const std::uint32_t quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                     {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  std::vector<Triangle> tris;
  for (const auto& q : quads) {
    tris.push_back({q[0], q[1], q[2]});
    tris.push_back({q[0], q[2], q[3]});
  }
  return recon::meshFromTriangles(std::move(v), tris);
}

StripMesh torus(std::uint32_t n, std::uint32_t m, double majorMm, double minorMm, double dzMm) {
  const double R = majorMm, r = minorMm;
  std::vector<Vec3f> v;
  for (std::uint32_t i = 0; i < n; ++i) {
    for (std::uint32_t j = 0; j < m; ++j) {
      const double u = 2.0 * std::numbers::pi * i / n, w = 2.0 * std::numbers::pi * j / m;
      v.push_back(recon::toVec3f({(R + r * std::cos(w)) * std::cos(u),
                                  (R + r * std::cos(w)) * std::sin(u), r * std::sin(w) + dzMm}));
    }
  }
  auto at = [&](std::uint32_t i, std::uint32_t j) { return (i % n) * m + (j % m); };
  std::vector<Triangle> tris;
  for (std::uint32_t i = 0; i < n; ++i) {
    for (std::uint32_t j = 0; j < m; ++j) {
      tris.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      tris.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  }
  return recon::meshFromTriangles(std::move(v), tris);
}

StripMesh prism(const recon::Polygon& ring, const std::vector<float>& levelsMm) {
  StripMesh m;
  const auto n = static_cast<std::uint32_t>(ring.points.size());
  for (float z : levelsMm) {
    for (recon::Vec2 p : ring.points) m.vertices.push_back(recon::toVec3f({p.x, p.y, z}));
  }
  for (std::uint32_t k = 0; k + 1 < levelsMm.size(); ++k) {
    for (std::uint32_t i = 0; i < n; ++i) {
      const std::uint32_t b0 = k * n + i, b1 = k * n + (i + 1) % n;
      const std::uint32_t t0 = b0 + n, t1 = b1 + n;
      m.triangles.insert(m.triangles.end(), {b0, b1, t1, b0, t1, t0});
    }
  }
  // Bottom cap: clockwise seen from above; top cap: counter-clockwise.
  m.fans.push_back(0);
  for (std::uint32_t i = n - 1; i >= 1; --i) m.fans.push_back(i);
  m.fans.push_back(recon::kRestart);
  const auto top = static_cast<std::uint32_t>((levelsMm.size() - 1) * n);
  for (std::uint32_t i = 0; i < n; ++i) m.fans.push_back(top + i);
  m.fans.push_back(recon::kRestart);
  return m;
}

}  // namespace contessa::test
