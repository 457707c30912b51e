#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "recon/contour_ops.hpp"
#include "recon/implicit_shapes.hpp"
#include "recon/metrics.hpp"

using namespace contessa::recon;

namespace {

constexpr double kPi = std::numbers::pi;

struct Preset {
  const char* name;
  ImplicitShape shape;
  std::vector<std::pair<double, std::size_t>> contoursAtZ;  // (z, expected contour count)
  std::int64_t euler;
  std::size_t components;
};

// Heights chosen well inside the ranges documented in implicit_shapes.hpp, at least 1 mm
// from every topological event, so a 0.5 mm grid cannot blur them.
std::vector<Preset> presets() {
  return {
      {"tubeSplit2", tubeSplit2(), {{-2.0, 1}, {8.0, 1}, {19.0, 1}, {26.0, 2}, {31.0, 2}}, 2, 1},
      {"tubeSplit3", tubeSplit3(), {{8.0, 1}, {19.0, 1}, {26.0, 3}, {31.0, 3}}, 2, 1},
      {"torusLying", torusLying(), {{2.0, 1}, {6.0, 1}, {16.0, 2}, {20.0, 2}, {30.0, 1}}, 0, 1},
      {"torusStanding", torusStanding(), {{1.0, 2}, {4.0, 2}, {7.0, 2}}, 0, 1},
      {"bowl", bowl(), {{2.0, 1}, {6.0, 2}, {14.0, 2}}, 2, 1},
      {"twoBodies", twoBodies(), {{1.0, 1}, {9.0, 2}, {17.0, 1}}, 4, 2},
      {"islandInHole", islandInHole(), {{2.0, 1}, {6.0, 2}, {15.0, 3}, {28.0, 2}}, 4, 2},
      {"cShapeToO", cShapeToO(), {{6.0, 1}, {18.0, 2}, {27.0, 1}}, 2, 1},
  };
}

// Nesting depth of contour k of a slice: how many other contours contain its first point
// (even-odd ray test; contours are disjoint, so one point decides).
std::size_t nestingDepth(const SliceContours& s, std::size_t k) {
  const Vec2 p = s.contours[k].points.front();
  std::size_t depth = 0;
  for (std::size_t c = 0; c < s.contours.size(); ++c) {
    if (c == k) continue;
    const std::vector<Vec2>& q = s.contours[c].points;
    bool isIn = false;
    for (std::size_t i = 0, j = q.size() - 1; i < q.size(); j = i++) {
      if ((q[i].y > p.y) != (q[j].y > p.y) &&
          p.x < q[j].x + (q[i].x - q[j].x) * (p.y - q[j].y) / (q[i].y - q[j].y)) {
        isIn = !isIn;
      }
    }
    if (isIn) ++depth;
  }
  return depth;
}

bool contoursMeet(const Polygon& a, const Polygon& b) {
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    const Vec2 a0 = a.points[i], a1 = a.points[(i + 1) % a.points.size()];
    for (std::size_t j = 0; j < b.points.size(); ++j) {
      if (segmentsMeet(a0, a1, b.points[j], b.points[(j + 1) % b.points.size()])) return true;
    }
  }
  return false;
}

}  // namespace

TEST_SUITE("recon") {
  TEST_CASE("signed distances of primitives and set operations have the right sign and size") {
    const ImplicitShape ball = implicitSphere({1.0, 2.0, 3.0}, 10.0);
    CHECK(signedDistance(ball, {1.0, 2.0, 3.0}) == doctest::Approx(-10.0));
    CHECK(signedDistance(ball, {1.0, 2.0, 18.0}) == doctest::Approx(5.0));
    const ImplicitShape box = implicitBox({0.0, 0.0, 0.0}, {2.0, 4.0, 6.0});
    CHECK(signedDistance(box, {1.0, 2.0, 3.0}) == doctest::Approx(-1.0));
    CHECK(signedDistance(box, {5.0, 8.0, 3.0}) == doctest::Approx(5.0));  // 3-4-5 from the edge
    const ImplicitShape tube = implicitCapsule({0.0, 0.0, 0.0}, {0.0, 0.0, 10.0}, 2.0);
    CHECK(signedDistance(tube, {3.0, 0.0, 5.0}) == doctest::Approx(1.0));
    CHECK(signedDistance(tube, {0.0, 0.0, 13.0}) == doctest::Approx(1.0));
    const ImplicitShape can = implicitCylinder({0.0, 0.0, 0.0}, {0.0, 0.0, 10.0}, 2.0);
    CHECK(signedDistance(can, {0.0, 0.0, 13.0}) == doctest::Approx(3.0));
    CHECK(signedDistance(can, {1.0, 0.0, 9.5}) == doctest::Approx(-0.5));
    const ImplicitShape ring = torusStanding();
    CHECK(signedDistance(ring, {12.0, 0.0, 4.0}) == doctest::Approx(-4.0));
    CHECK(signedDistance(ring, {0.0, 0.0, 4.0}) == doctest::Approx(8.0));
    CHECK(signedDistance(implicitDifference(ball, implicitSphere({1.0, 2.0, 3.0}, 5.0)),
                         {1.0, 2.0, 3.0}) > 0.0);
    CHECK(signedDistance(implicitIntersection(ball, box), {1.0, 2.0, 3.0}) < 0.0);
    CHECK(signedDistance(implicitUnion(ball, box), {1.0, 2.0, 12.5}) < 0.0);
    CHECK(std::isinf(signedDistance(ImplicitShape{}, {0.0, 0.0, 0.0})));
  }

  TEST_CASE("set operations combine the bounding boxes") {
    const ImplicitShape a = implicitBox({0.0, 0.0, 0.0}, {10.0, 10.0, 10.0});
    const ImplicitShape b = implicitSphere({10.0, 10.0, 10.0}, 5.0);
    const ImplicitShape u = implicitUnion(a, b);
    CHECK(u.boundsMinMm == Vec3{0.0, 0.0, 0.0});
    CHECK(u.boundsMaxMm == Vec3{15.0, 15.0, 15.0});
    const ImplicitShape i = implicitIntersection(a, b);
    CHECK(i.boundsMinMm == Vec3{5.0, 5.0, 5.0});
    CHECK(i.boundsMaxMm == Vec3{10.0, 10.0, 10.0});
    CHECK(implicitDifference(a, b).boundsMaxMm == a.boundsMaxMm);
    const ImplicitShape lying = torusLying();  // axis y: thin along y, wide along x and z
    CHECK(lying.boundsMinMm.y == doctest::Approx(-4.0));
    CHECK(lying.boundsMaxMm.x == doctest::Approx(16.0));
    CHECK(lying.boundsMinMm.z == doctest::Approx(0.0));
  }

  TEST_CASE("each preset's slices have the documented number of contours") {
    for (const Preset& p : presets()) {
      std::vector<double> zs;
      for (const auto& [z, n] : p.contoursAtZ) zs.push_back(z);
      const ContourStack stack = sliceImplicit(p.shape, zs, 0.5);
      REQUIRE(stack.slices.size() == zs.size());
      for (std::size_t s = 0; s < zs.size(); ++s) {
        INFO(p.name << " at z " << zs[s]);
        CHECK(stack.slices[s].zMm == zs[s]);
        CHECK(stack.slices[s].contours.size() == p.contoursAtZ[s].second);
      }
    }
  }

  TEST_CASE("sliced contours are closed, simple, disjoint and oriented by their nesting") {
    for (const Preset& p : presets()) {
      const std::vector<double> zs = slabCentresOf(p.shape, 12);
      const ContourStack stack = sliceImplicit(p.shape, zs, 0.5);
      for (const SliceContours& s : stack.slices) {
        INFO(p.name << " at z " << s.zMm);
        CHECK_FALSE(s.contours.empty());
        std::vector<Vec2> all;
        for (std::size_t k = 0; k < s.contours.size(); ++k) {
          const std::vector<Vec2>& pts = s.contours[k].points;
          REQUIRE(pts.size() >= 3);
          CHECK_FALSE(findSelfCrossing(pts).has_value());
          // Outer contours counter-clockwise, holes clockwise, islands in holes again CCW.
          CHECK((signedArea(pts) > 0.0) == (nestingDepth(s, k) % 2 == 0));
          for (std::size_t m = k + 1; m < s.contours.size(); ++m) {
            CHECK_FALSE(contoursMeet(s.contours[k], s.contours[m]));
          }
          all.insert(all.end(), pts.begin(), pts.end());
        }
        // No point repeats, within a contour (closed: the last is not the first) or across.
        std::sort(all.begin(), all.end(),
                  [](Vec2 a, Vec2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
        CHECK(std::adjacent_find(all.begin(), all.end()) == all.end());
      }
    }
  }

  TEST_CASE("a sphere's contours have the area of its circles within 1 %") {
    const double r = 10.0;
    const ImplicitShape ball = implicitSphere({0.3, -0.2, 0.0}, r);
    const std::vector<double> zs = {-8.0, -5.0, -1.3, 0.0, 2.2, 6.0, 8.5};
    const ContourStack stack = sliceImplicit(ball, zs, 0.5);
    for (const SliceContours& s : stack.slices) {
      REQUIRE(s.contours.size() == 1);
      const double exact = kPi * (r * r - s.zMm * s.zMm);
      // Vertices lie on the circle to O(pixel^2 / r); the chords lose about (2 pi^2 / 3) / n^2.
      CHECK(std::abs(signedArea(s.contours[0].points) - exact) < 0.01 * exact);
    }
  }

  TEST_CASE("a plane that misses the solid gives an empty slice") {
    const std::vector<double> zs = {-20.0, 0.0, 20.0};
    const ContourStack stack = sliceImplicit(implicitSphere({}, 5.0), zs, 0.5);
    REQUIRE(stack.slices.size() == 3);
    CHECK(stack.slices[0].contours.empty());
    CHECK(stack.slices[1].contours.size() == 1);
    CHECK(stack.slices[2].contours.empty());
  }

  TEST_CASE("loops smaller than 4 pixels are dropped") {
    // 0.01 mm below the ball's top the cut is a disc of radius 0.32 mm around the grid point
    // (0, 0): a loop of about 0.3 mm^2 < 4 pixel^2 = 1 mm^2.
    const std::vector<double> zs = {4.99};
    CHECK(sliceImplicit(implicitSphere({}, 5.0), zs, 0.5).slices[0].contours.empty());
  }

  TEST_CASE("slab centres split the z bounds into equal slabs") {
    const std::vector<double> zs = slabCentresOf(torusStanding(), 4);  // z 0..8
    REQUIRE(zs.size() == 4);
    CHECK(zs[0] == doctest::Approx(1.0));
    CHECK(zs[3] == doctest::Approx(7.0));
    CHECK(slabCentresOf(torusStanding(), 0).empty());
  }

  TEST_CASE("the voxel volume of a ball is within 0.5 % and of a torus within 1 %") {
    // Fractional occupancy overestimates by voxel^2 / (4 r^2) for a ball: 0.06 % here.
    const double r = 10.0;
    const double ball = implicitVolumeMl(implicitSphere({0.1, 0.2, 0.3}, r), 0.5);
    CHECK(std::abs(ball - 4.0 / 3.0 * kPi * r * r * r / 1000.0) <
          0.005 * (4.0 / 3.0 * kPi * r * r * r / 1000.0));
    const double torus = implicitVolumeMl(torusLying(), 0.5);
    const double exact = 2.0 * kPi * kPi * 12.0 * 4.0 * 4.0 / 1000.0;
    CHECK(std::abs(torus - exact) < 0.01 * exact);
    CHECK(implicitVolumeMl(ImplicitShape{}, 1.0) == 0.0);
  }

  TEST_CASE(
      "the marching-tetrahedra surface of a ball is closed, outward and within 1 % in volume") {
    const double r = 10.0;
    const MeshStats st =
        computeMeshStats(implicitSurfaceMesh(implicitSphere({0.1, 0.2, 0.3}, r), 0.5));
    CHECK(st.triangles > 1000);
    CHECK(st.isWatertight);
    CHECK(st.isConsistentlyOriented);
    CHECK(st.euler == 2);
    CHECK(st.components == 1);
    const double exact = 4.0 / 3.0 * kPi * r * r * r / 1000.0;
    CHECK(st.volumeMl > 0.0);
    CHECK(std::abs(st.volumeMl - exact) < 0.01 * exact);
  }

  TEST_CASE("the marching-tetrahedra surface of a torus has Euler characteristic 0") {
    const MeshStats st = computeMeshStats(implicitSurfaceMesh(torusStanding(), 0.5));
    CHECK(st.isWatertight);
    CHECK(st.isConsistentlyOriented);
    CHECK(st.euler == 0);
    const double exact = 2.0 * kPi * kPi * 12.0 * 4.0 * 4.0 / 1000.0;
    CHECK(std::abs(st.volumeMl - exact) < 0.01 * exact);
  }

  TEST_CASE("each preset's true surface has the documented topology") {
    for (const Preset& p : presets()) {
      INFO(p.name);
      const MeshStats st = computeMeshStats(implicitSurfaceMesh(p.shape, 0.5));
      CHECK(st.isWatertight);
      CHECK(st.isConsistentlyOriented);
      CHECK(st.volumeMl > 0.0);
      CHECK(st.euler == p.euler);
      CHECK(st.components == p.components);
      // The mesh and the voxel count measure the same solid.
      CHECK(st.volumeMl == doctest::Approx(implicitVolumeMl(p.shape, 0.5)).epsilon(0.02));
    }
  }

  TEST_CASE("an empty shape gives an empty mesh and empty slices") {
    CHECK(implicitSurfaceMesh(ImplicitShape{}, 1.0).vertices.empty());
    const std::vector<double> zs = {0.0, 1.0};
    const ContourStack stack = sliceImplicit(ImplicitShape{}, zs, 1.0);
    REQUIRE(stack.slices.size() == 2);
    CHECK(stack.slices[1].contours.empty());
  }
}
