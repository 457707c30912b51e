#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "recon/metrics.hpp"
#include "support/test_meshes.hpp"

using namespace contessa::recon;
using contessa::test::cube;
using contessa::test::torus;

namespace {

StripMesh merged(const StripMesh& a, const StripMesh& b) {
  StripMesh m = a;
  const auto base = static_cast<std::uint32_t>(a.vertices.size());
  m.vertices.insert(m.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (std::uint32_t i : b.triangles) m.triangles.push_back(i + base);
  return m;
}

}  // namespace

TEST_SUITE("recon") {
  TEST_CASE("a cube of loose triangles is closed, oriented and has the exact volume and area") {
    const MeshStats s = computeMeshStats(cube(100.0));
    CHECK(s.triangles == 12);
    CHECK(s.vertices == 8);
    CHECK(s.edges == 18);
    CHECK(s.looseTriangles == 12);
    CHECK(s.strips == 0);
    CHECK(s.fans == 0);
    CHECK(s.indicesPerTriangle == 3.0);
    CHECK(s.boundaryEdges == 0);
    CHECK(s.nonManifoldEdges == 0);
    CHECK(s.isWatertight);
    CHECK(s.isConsistentlyOriented);
    CHECK(s.components == 1);
    CHECK(s.euler == 2);
    // 100 mm cube: 1e6 mm^3 = 1000 mL; integer coordinates, so exact up to rounding.
    CHECK(s.volumeMl == doctest::Approx(1000.0).epsilon(1e-12));
    CHECK(s.areaMm2 == doctest::Approx(60000.0).epsilon(1e-12));
    CHECK(s.minAngleDegMin == doctest::Approx(45.0).epsilon(1e-12));
    CHECK(s.minAngleDegP5 == doctest::Approx(45.0).epsilon(1e-12));
    CHECK(s.minAngleDegP50 == doctest::Approx(45.0).epsilon(1e-12));
    CHECK(s.boundsMinMm == Vec3{0, 0, 0});
    CHECK(s.boundsMaxMm == Vec3{100, 100, 100});
  }

  TEST_CASE("a flipped triangle breaks the orientation and subtracts twice its volume share") {
    StripMesh m = cube(100.0);
    // Last triangle: (1, 7, 5) on the face x = 100; flipping it turns its contribution
    // a . (b x c) / 6 = 100 * 5000 / 3 mm^3 negative.
    std::swap(m.triangles[m.triangles.size() - 1], m.triangles[m.triangles.size() - 2]);
    const MeshStats s = computeMeshStats(m);
    CHECK_FALSE(s.isConsistentlyOriented);
    CHECK(s.isWatertight);
    CHECK(s.euler == 2);
    CHECK(s.volumeMl ==
          doctest::Approx((1e6 - 2.0 * 100.0 * 5000.0 / 3.0) / 1000.0).epsilon(1e-12));
  }

  TEST_CASE("a cube missing one triangle has three boundary edges") {
    StripMesh m = cube(100.0);
    m.triangles.resize(m.triangles.size() - 3);
    const MeshStats s = computeMeshStats(m);
    CHECK(s.triangles == 11);
    CHECK(s.boundaryEdges == 3);
    CHECK(s.nonManifoldEdges == 0);
    CHECK_FALSE(s.isWatertight);
    CHECK(s.isConsistentlyOriented);
    CHECK(s.euler == 1);
    CHECK(s.components == 1);
  }

  TEST_CASE("two disjoint cubes are two components") {
    const MeshStats s = computeMeshStats(merged(cube(10.0), cube(10.0, {20, 0, 0})));
    CHECK(s.components == 2);
    CHECK(s.euler == 4);
    CHECK(s.isWatertight);
    CHECK(s.volumeMl == doctest::Approx(2.0).epsilon(1e-12));
    CHECK(s.boundsMinMm == Vec3{0, 0, 0});
    CHECK(s.boundsMaxMm == Vec3{30, 10, 10});
  }

  TEST_CASE("a torus has Euler characteristic 0 and about the analytic volume") {
    const std::uint32_t n = 64, m = 32;
    const MeshStats s = computeMeshStats(torus(n, m, 20.0, 5.0));
    CHECK(s.vertices == n * m);
    CHECK(s.edges == 3 * n * m);
    CHECK(s.triangles == 2 * n * m);
    CHECK(s.euler == 0);
    CHECK(s.isWatertight);
    CHECK(s.isConsistentlyOriented);
    CHECK(s.components == 1);
    // Inscribed polyhedron: smaller than 2 pi^2 R r^2 by O(1/m^2); 1% covers 64 x 32.
    const double analyticMl = 2.0 * std::numbers::pi * std::numbers::pi * 20.0 * 25.0 / 1000.0;
    CHECK(s.volumeMl < analyticMl);
    CHECK(s.volumeMl == doctest::Approx(analyticMl).epsilon(0.01));
  }

  TEST_CASE("a prism of one strip with a swap, a fan and a loose triangle counts its primitives") {
    // 10 mm cube: bottom b0..b3 = 0..3 (counter-clockwise from above), top t0..t3 = 4..7.
    std::vector<Vec3f> v;
    for (float z : {0.0F, 10.0F}) {
      v.insert(v.end(), {{0, 0, z}, {10, 0, z}, {10, 10, z}, {0, 10, z}});
    }
    StripMesh m;
    m.vertices = v;
    // An empty strip first (a cleared range), then the sides (8 triangles), a repeated b0
    // (two degenerates keep the parity) and the bottom cap (2 triangles).
    m.strips = {kRestart, 4, 0, 5, 1, 6, 2, 7, 3, 4, 0, 0, 3, 1, 2, kRestart};
    m.fans = {4, 5, 6, kRestart};
    m.triangles = {4, 6, 7};
    const MeshStats s = computeMeshStats(m);
    CHECK(s.triangles == 12);
    CHECK(s.strips == 1);
    CHECK(s.fans == 1);
    CHECK(s.trianglesInStrips == 10);
    CHECK(s.trianglesInFans == 1);
    CHECK(s.looseTriangles == 1);
    CHECK(s.stripIndexCount == 16);
    CHECK(s.fanIndexCount == 4);
    CHECK(s.meanStripLength == 10.0);
    CHECK(s.indicesPerTriangle == 23.0 / 12.0);
    CHECK(s.isWatertight);
    CHECK(s.isConsistentlyOriented);
    CHECK(s.euler == 2);
    CHECK(s.volumeMl == doctest::Approx(1.0).epsilon(1e-12));
    CHECK(s.areaMm2 == doctest::Approx(600.0).epsilon(1e-12));
  }

  TEST_CASE("unreferenced vertices and degenerate triangles are ignored") {
    StripMesh m = cube(100.0);
    m.vertices.push_back({1000, 1000, 1000});
    m.triangles.insert(m.triangles.end(), {0, 0, 1});
    const MeshStats s = computeMeshStats(m);
    CHECK(s.vertices == 8);
    CHECK(s.triangles == 12);
    CHECK(s.looseTriangles == 12);
    CHECK(s.boundsMaxMm == Vec3{100, 100, 100});
    CHECK(s.indicesPerTriangle == 3.0);
  }

  TEST_CASE("an edge shared by three triangles is non-manifold") {
    const std::vector<Vec3f> v = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
    const std::vector<Triangle> t = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
    const MeshStats s = computeMeshStats(meshFromTriangles(v, t));
    CHECK(s.nonManifoldEdges == 1);
    CHECK(s.boundaryEdges == 6);
    CHECK_FALSE(s.isWatertight);
    CHECK_FALSE(s.isConsistentlyOriented);
    CHECK(s.components == 1);
  }

  TEST_CASE("minimum-angle percentiles are nearest-rank over triangles") {
    // Minimum angles 30 (30-60-90), 45 (right isosceles) and 60 (equilateral) degrees.
    const auto h = static_cast<float>(std::sqrt(3.0));
    const std::vector<Vec3f> v = {{0, 0, 0},  {h, 0, 0},  {0, 1, 0},  {10, 0, 0}, {11, 0, 0},
                                  {10, 1, 0}, {20, 0, 0}, {22, 0, 0}, {21, h, 0}};
    const std::vector<Triangle> t = {{0, 1, 2}, {3, 4, 5}, {6, 7, 8}};
    const MeshStats s = computeMeshStats(meshFromTriangles(v, t));
    // Float vertices: angles within 1e-5 degrees.
    CHECK(s.minAngleDegMin == doctest::Approx(30.0).epsilon(1e-6));
    CHECK(s.minAngleDegP5 == doctest::Approx(30.0).epsilon(1e-6));   // rank ceil(0.15) = 1
    CHECK(s.minAngleDegP50 == doctest::Approx(45.0).epsilon(1e-6));  // rank ceil(1.5) = 2
    CHECK(s.components == 3);
  }

  TEST_CASE("an empty mesh gives zeros") {
    const MeshStats s = computeMeshStats(StripMesh{});
    CHECK(s.triangles == 0);
    CHECK(s.vertices == 0);
    CHECK(s.components == 0);
    CHECK(s.euler == 0);
    CHECK(s.volumeMl == 0.0);
    CHECK(s.indicesPerTriangle == 0.0);
    CHECK(s.boundsMinMm == Vec3{});
  }
}
