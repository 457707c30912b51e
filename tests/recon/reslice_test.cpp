#include <doctest/doctest.h>

#include <algorithm>
#include <limits>
#include <vector>

#include "recon/reslice.hpp"
#include "support/test_meshes.hpp"

using namespace contessa::recon;
using contessa::test::prism;

namespace {

const Polygon kSquare{{{0, 0}, {10, 0}, {10, 10}, {0, 10}}};  // counter-clockwise

Polygon shifted(const Polygon& p, Vec2 d) {
  Polygon q = p;
  for (Vec2& x : q.points) x = x + d;
  return q;
}

// a and b are the same closed point sequence up to the starting point.
bool isSameCycle(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t s = 0; s < a.size(); ++s) {
    bool isSame = true;
    for (std::size_t i = 0; i < a.size() && isSame; ++i) isSame = a[(s + i) % a.size()] == b[i];
    if (isSame) return true;
  }
  return a.empty();
}

double signedArea(const std::vector<Vec2>& p) {
  double a = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) a += cross(p[i], p[(i + 1) % p.size()]);
  return a / 2.0;
}

}  // namespace

TEST_SUITE("recon") {
  TEST_CASE("a plane through a ring of vertices gives that ring back exactly") {
    const StripMesh m = prism(kSquare, {-10.0F, 0.0F, 10.0F});
    const std::vector<CutPolyline> cut = cutMeshPolylinesAtZ(m, 0.0);
    REQUIRE(cut.size() == 1);
    CHECK(cut[0].isClosed);
    CHECK(isSameCycle(cut[0].points, kSquare.points));
    const ResliceError e = resliceError(m, SliceContours{0.0, {kSquare}});
    CHECK(e.maxMm == 0.0);
    CHECK(e.points == 8);
    // One segment per band triangle below the plane that has an edge in it.
    CHECK(cutMeshAtZ(m, 0.0).size() == 4);
  }

  TEST_CASE("a vertex on the plane counts as above it") {
    // Flat caps at z = 0 and z = 10: at the top the side triangles reach the plane from
    // below; at the bottom the whole mesh is above the plane.
    const StripMesh m = prism(kSquare, {0.0F, 10.0F});
    const std::vector<CutPolyline> top = cutMeshPolylinesAtZ(m, 10.0);
    REQUIRE(top.size() == 1);
    CHECK(isSameCycle(top[0].points, kSquare.points));
    CHECK(cutMeshPolylinesAtZ(m, 0.0).empty());
    CHECK(cutMeshAtZ(m, 0.0).empty());
  }

  TEST_CASE("a cut between slices of a straight prism matches the slice polygon") {
    const StripMesh m = prism(kSquare, {0.0F, 10.0F});
    const ResliceError e = resliceError(m, SliceContours{5.0, {kSquare}});
    // Crossings at t = 0.5 of vertical and diagonal edges: exact in binary.
    CHECK(e.maxMm == 0.0);
    CHECK(e.points == 4 + 8);  // the cut has the corners and the diagonals' midpoints
    const std::vector<CutPolyline> cut = cutMeshPolylinesAtZ(m, 5.0);
    REQUIRE(cut.size() == 1);
    CHECK(cut[0].isClosed);
    CHECK(signedArea(cut[0].points) == doctest::Approx(100.0));  // outer: counter-clockwise
  }

  TEST_CASE("the reslice error of a shifted contour is the shift") {
    const StripMesh m = prism(kSquare, {0.0F, 10.0F});
    const ResliceError e = resliceError(m, SliceContours{5.0, {shifted(kSquare, {0.2, 0})}});
    // 0.2 off: input corners (10.2, *), cut corners (0, *), cut edge midpoints (0, 5) and
    // (10, 5); the other 6 of the 12 points lie on the other set.
    CHECK(e.maxMm == doctest::Approx(0.2).epsilon(1e-6));
    CHECK(e.p95Mm == doctest::Approx(0.2).epsilon(1e-6));  // rank ceil(0.95 * 12) = 12
    CHECK(e.meanMm == doctest::Approx(6 * 0.2 / 12.0).epsilon(1e-6));
    CHECK(e.points == 12);
  }

  TEST_CASE("the stack reslice error pools the points of all slices") {
    const StripMesh m = prism(kSquare, {0.0F, 10.0F});
    ContourStack stack;
    stack.slices = {SliceContours{2.5, {kSquare}}, SliceContours{5.0, {kSquare}}};
    const ResliceError exact = resliceError(m, stack);
    CHECK(exact.maxMm == 0.0);
    CHECK(exact.points == 24);
    stack.slices[1].contours[0] = shifted(kSquare, {0.2, 0});
    const ResliceError off = resliceError(m, stack);
    CHECK(off.maxMm == doctest::Approx(0.2).epsilon(1e-6));
    CHECK(off.meanMm == doctest::Approx(6 * 0.2 / 24.0).epsilon(1e-6));
    CHECK(off.p95Mm == doctest::Approx(0.2).epsilon(1e-6));  // rank ceil(0.95 * 24) = 23
  }

  TEST_CASE("a hole in the mesh gives an open polyline") {
    StripMesh m = prism(kSquare, {0.0F, 10.0F});
    m.triangles.resize(m.triangles.size() - 6);  // drop the side quad of the last edge
    const std::vector<CutPolyline> cut = cutMeshPolylinesAtZ(m, 5.0);
    REQUIRE(cut.size() == 1);
    CHECK_FALSE(cut[0].isClosed);
    CHECK(cut[0].points.size() == 7);  // 3 sides: 4 corners and 3 edge midpoints
  }

  TEST_CASE("a slice the mesh does not reach is infinitely far") {
    const StripMesh m = prism(kSquare, {0.0F, 10.0F});
    const ResliceError e = resliceError(m, SliceContours{20.0, {kSquare}});
    CHECK(e.maxMm == std::numeric_limits<double>::infinity());
    CHECK(resliceError(m, SliceContours{20.0, {}}).points == 0);
  }
}
