#include <doctest/doctest.h>

#include <limits>
#include <vector>

#include "recon/hausdorff.hpp"
#include "support/test_meshes.hpp"

using namespace contessa::recon;
using contessa::test::cube;
using contessa::test::torus;

TEST_SUITE("recon") {
  TEST_CASE("identical meshes are at distance zero") {
    const StripMesh m = cube(100.0);
    const SurfaceDistance d = surfaceDistance(m, m, 5.0);
    // Samples lie on the triangles themselves: only rounding of the closest-point solve.
    CHECK(d.hausdorff < 1e-9);
    CHECK(d.meanAtoB < 1e-9);
    CHECK(d.meanBtoA < 1e-9);
  }

  TEST_CASE("a cube and the same cube shifted by 0.5 mm along x are 0.5 mm apart both ways") {
    const SurfaceDistance d = surfaceDistance(cube(100.0), cube(100.0, {0.5, 0, 0}), 5.0);
    // The farthest points (the x faces and the corners) are samples, and 0.5 is exact in
    // float: the maxima are exact up to double rounding.
    CHECK(d.maxAtoB == doctest::Approx(0.5).epsilon(1e-9));
    CHECK(d.maxBtoA == doctest::Approx(0.5).epsilon(1e-9));
    CHECK(d.hausdorff == doctest::Approx(0.5).epsilon(1e-9));
    // Only the x faces (1/3 of the area) are 0.5 away; the other faces are closer.
    CHECK(d.meanAtoB > 0.1);
    CHECK(d.meanAtoB < 0.5);
    CHECK(d.p95AtoB <= d.maxAtoB);
    CHECK(d.meanBtoA > 0.1);
    CHECK(d.meanBtoA < 0.5);
  }

  TEST_CASE("parallel triangles 1 mm apart have every sample at 1 mm") {
    const std::vector<Vec3f> va = {{0, 0, 0}, {40, 0, 0}, {0, 30, 0}};
    const std::vector<Vec3f> vb = {{0, 0, 1}, {40, 0, 1}, {0, 30, 1}};
    const std::vector<Triangle> t = {{0, 1, 2}};
    const SurfaceDistance d =
        surfaceDistance(meshFromTriangles(va, t), meshFromTriangles(vb, t), 1.0);
    CHECK(d.maxAtoB == doctest::Approx(1.0).epsilon(1e-9));
    CHECK(d.meanAtoB == doctest::Approx(1.0).epsilon(1e-9));
    CHECK(d.p95AtoB == doctest::Approx(1.0).epsilon(1e-9));
    CHECK(d.maxBtoA == doctest::Approx(1.0).epsilon(1e-9));
  }

  TEST_CASE("a sample off the far side of a triangle measures to its nearest edge") {
    // B is one triangle; A is a single point-like triangle far from B's corner (3, 4) away.
    const std::vector<Vec3f> vb = {{0, 0, 0}, {10, 0, 0}, {0, 10, 0}};
    const std::vector<Vec3f> va = {{-3, -4, 0}, {-3, -4.001F, 0}, {-3.001F, -4, 0}};
    const std::vector<Triangle> t = {{0, 1, 2}};
    const SurfaceDistance d =
        surfaceDistance(meshFromTriangles(va, t), meshFromTriangles(vb, t), 0.0);
    // Vertices only; the nearest point of B is its corner (0, 0, 0): distance 5.
    CHECK(d.maxAtoB == doctest::Approx(5.0).epsilon(1e-3));
  }

  TEST_CASE("a torus raised by 0.4 mm is at most 0.4 mm away, reached on the flat top") {
    const StripMesh a = torus(96, 48, 30.0, 8.0);
    const StripMesh b = torus(96, 48, 30.0, 8.0, 0.4);
    const SurfaceDistance d = surfaceDistance(a, b, 1.0);
    // Every point p of A has p + 0.4 z on B (up to float rounding of the vertices).
    CHECK(d.maxAtoB <= 0.4 + 1e-5);
    CHECK(d.maxBtoA <= 0.4 + 1e-5);
    // At the top and bottom rings the surface is horizontal: distance 0.4 minus a
    // curvature term far below 0.01 mm for an 8 mm tube.
    CHECK(d.maxAtoB > 0.39);
    CHECK(d.maxBtoA > 0.39);
    CHECK(d.meanAtoB < d.maxAtoB);
  }

  TEST_CASE("a mesh without triangles is infinitely far") {
    const SurfaceDistance d = surfaceDistance(cube(10.0), StripMesh{}, 1.0);
    CHECK(d.maxAtoB == std::numeric_limits<double>::infinity());
    CHECK(d.hausdorff == std::numeric_limits<double>::infinity());
    CHECK(d.maxBtoA == 0.0);  // no samples on the empty side
  }

  TEST_CASE("surfaceWithin agrees with surfaceDistance's one-sided maximum on either side of it") {
    // A torus and the same torus raised by 0.4 mm, and a cube and a shifted cube: within a
    // limit just above the measured maximum, not within one just below it.
    struct Pair {
      StripMesh a, b;
      double spacing;
    };
    const Pair pairs[] = {{torus(96, 48, 30.0, 8.0), torus(96, 48, 30.0, 8.0, 0.4), 1.0},
                          {cube(100.0), cube(100.0, {0.5, 0, 0}), 5.0},
                          {cube(20.0), torus(48, 24, 10.0, 3.0), 2.0}};
    for (const Pair& p : pairs) {
      const double max = surfaceDistance(p.a, p.b, p.spacing).maxAtoB;
      CAPTURE(max);
      CHECK(max > 0.1);
      CHECK(surfaceWithin(p.a, p.b, p.spacing, max * 1.001 + 1e-9));
      CHECK_FALSE(surfaceWithin(p.a, p.b, p.spacing, max * 0.999));
    }
    // Nothing to sample is within anything; nothing to reach holds nothing within.
    CHECK(surfaceWithin(StripMesh{}, cube(10.0), 1.0, 0.0));
    CHECK_FALSE(surfaceWithin(cube(10.0), StripMesh{}, 1.0, 1e9));
  }
}
