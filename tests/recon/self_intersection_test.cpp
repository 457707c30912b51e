#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <vector>

#include "recon/self_intersection.hpp"
#include "support/test_meshes.hpp"

using namespace contessa::recon;
using contessa::test::cube;
using contessa::test::torus;

namespace {

// The cube [0, k]^3 with each face split into a k x k grid of unit squares (two triangles
// each), vertices shared by integer position; outward.
StripMesh gridCube(int k) {
  StripMesh m;
  std::map<std::array<int, 3>, std::uint32_t> index;
  auto vertex = [&](std::array<int, 3> p) {
    auto [it, isNew] = index.try_emplace(p, static_cast<std::uint32_t>(m.vertices.size()));
    if (isNew)
      m.vertices.push_back(
          {static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])});
    return it->second;
  };
  // Face: fixed axis a at value (0 or k); u, v span it with (u x v) along the outward normal.
  for (int a = 0; a < 3; ++a) {
    for (int side = 0; side < 2; ++side) {
      int u = (a + 1) % 3, v = (a + 2) % 3;
      if (side == 0) std::swap(u, v);
      for (int i = 0; i < k; ++i) {
        for (int j = 0; j < k; ++j) {
          auto at = [&](int di, int dj) {
            std::array<int, 3> p{};
            p[a] = side * k;
            p[u] = i + di;
            p[v] = j + dj;
            return vertex(p);
          };
          m.triangles.insert(m.triangles.end(),
                             {at(0, 0), at(1, 0), at(1, 1), at(0, 0), at(1, 1), at(0, 1)});
        }
      }
    }
  }
  return m;
}

// A fan of 12 triangles around a hub at height hubZ over a ring of radius 10 in z = 0.
StripMesh fan(float hubZ) {
  StripMesh m;
  m.vertices.push_back({0, 0, hubZ});
  for (int k = 0; k < 12; ++k) {
    const double a = 2.0 * std::numbers::pi * k / 12.0;
    m.vertices.push_back(toVec3f({10.0 * std::cos(a), 10.0 * std::sin(a), 0.0}));
  }
  m.fans = {0};
  for (std::uint32_t k = 1; k <= 12; ++k) m.fans.push_back(k);
  m.fans.push_back(1);
  m.fans.push_back(kRestart);
  return m;
}

std::size_t count(const std::vector<Vec3f>& v, const std::vector<Triangle>& t) {
  return countSelfIntersections(meshFromTriangles(v, t), 0, nullptr);
}

}  // namespace

TEST_SUITE("recon") {
  TEST_CASE("two crossing triangles are one intersecting pair") {
    const std::vector<Vec3f> v = {{0, 0, 0},  {10, 0, 0}, {0, 10, 0},
                                  {2, 1, -5}, {2, 1, 5},  {2, 6, 0}};
    const std::vector<Triangle> t = {{0, 1, 2}, {3, 4, 5}};
    std::vector<std::pair<Triangle, Triangle>> pairs;
    CHECK(countSelfIntersections(meshFromTriangles(v, t), 10, &pairs) == 1);
    REQUIRE(pairs.size() == 1);
    CHECK(pairs[0].first == t[0]);
    CHECK(pairs[0].second == t[1]);
  }

  TEST_CASE("closed surfaces without defects have no self-intersection") {
    SUBCASE("cube") { CHECK(countSelfIntersections(cube(100.0), 0, nullptr) == 0); }
    SUBCASE("cube with gridded, coplanar faces") {
      CHECK(countSelfIntersections(gridCube(8), 0, nullptr) == 0);
    }
    SUBCASE("torus") { CHECK(countSelfIntersections(torus(64, 24, 20.0, 4.0), 0, nullptr) == 0); }
  }

  TEST_CASE("a cube with a vertex pushed through the opposite face intersects itself") {
    StripMesh m = cube(100.0);
    m.vertices[7] = {50, 50, -50};
    std::vector<std::pair<Triangle, Triangle>> pairs;
    const std::size_t n = countSelfIntersections(m, 1, &pairs);
    CHECK(n > 1);
    CHECK(pairs.size() == 1);  // maxReport limits the list, not the count
    CHECK(countSelfIntersections(m, 100, nullptr) == n);
  }

  TEST_CASE("coplanar triangles intersect when they overlap or touch") {
    const std::vector<Triangle> t = {{0, 1, 2}, {3, 4, 5}};
    SUBCASE("overlapping") {
      CHECK(count({{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {1, 1, 0}, {11, 1, 0}, {1, 11, 0}}, t) == 1);
    }
    SUBCASE("apart") {
      CHECK(count({{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {20, 0, 0}, {30, 0, 0}, {20, 10, 0}}, t) ==
            0);
    }
    SUBCASE("touching at a point (distinct vertex indices)") {
      CHECK(count({{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {10, 0, 0}, {20, 0, 0}, {15, -5, 0}}, t) ==
            1);
    }
  }

  TEST_CASE("triangles sharing one vertex intersect only when they meet beyond it") {
    SUBCASE("a planar fan does not") { CHECK(countSelfIntersections(fan(0.0F), 0, nullptr) == 0); }
    SUBCASE("a nearly planar fan does not") {
      CHECK(countSelfIntersections(fan(1e-3F), 0, nullptr) == 0);
      CHECK(countSelfIntersections(fan(-1e-6F), 0, nullptr) == 0);
      CHECK(countSelfIntersections(fan(3.0F), 0, nullptr) == 0);
    }
    SUBCASE("the opposite edge of one piercing the other does") {
      CHECK(count({{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {2, 2, -5}, {2, 2, 5}},
                  {{0, 1, 2}, {0, 3, 4}}) == 1);
    }
    SUBCASE("coplanar with overlapping corners does") {
      CHECK(count({{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {10, 5, 0}, {5, 10, 0}},
                  {{0, 1, 2}, {0, 3, 4}}) == 1);
    }
    SUBCASE("coplanar corners meeting along a ray do not") {
      CHECK(count({{0, 0, 0}, {10, 0, 0}, {10, 10, 0}, {5, 5, 0}, {0, 10, 0}},
                  {{0, 1, 2}, {0, 3, 4}}) == 0);
    }
    SUBCASE("two nearly coplanar slivers of a fan, apart in angle, do not at any tolerance") {
      // Two triangles of a fan from a slice vertex to a straight run of a half-way section
      // (the lying torus at 40 slices), as the builder made them: the line where their planes
      // meet is ill-conditioned, and before the sector test this pair counted at a 60 mm
      // extent but not at 30 or 100.
      const std::vector<Vec3f> v = {{-7.25F, -3.85003448F, 24.1599998F},
                                    {-6.19999981F, -3.20294619F, 23.7600002F},
                                    {-5.5999999F, -2.94276094F, 23.7600002F},
                                    {-5.10872889F, -2.72972512F, 23.7600002F},
                                    {-4.41691446F, -2.42972517F, 23.7600002F}};
      const StripMesh m = meshFromTriangles(v, std::vector<Triangle>{{0, 1, 2}, {0, 3, 4}});
      for (const double extent : {0.0, 10.0, 30.0, 60.0, 100.0, 1000.0}) {
        CAPTURE(extent);
        CHECK(countSelfIntersections(m, 0, nullptr, extent) == 0);
      }
    }
    SUBCASE("nearly coplanar triangles whose sectors overlap and that cross do") {
      // q's plane (z = 0.01 y) meets p's (z = 0) along p's edge from the shared vertex.
      CHECK(count({{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {10, 10, 0.1F}, {10, -10, -0.1F}},
                  {{0, 1, 2}, {0, 3, 4}}) == 1);
      CHECK(count({{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {10, 10, 0.1F}, {10, 1, -0.1F}},
                  {{0, 1, 2}, {0, 3, 4}}) == 1);
    }
  }

  TEST_CASE("neighbours across an edge are never counted, even folded onto each other") {
    CHECK(count({{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {5, 5, 0}}, {{0, 1, 2}, {1, 0, 3}}) == 0);
  }

  TEST_CASE(
      "nearly parallel triangles are judged by a separating axis, not by where their planes meet") {
    // Two band triangles of neighbouring steps of the femur cut every 3 mm, sharing no vertex:
    // they touch the slice between them (z 74.5) at points 6 mm apart, yet at the femur's
    // extent (400 mm: the distance tolerance) the line where their nearly parallel planes meet
    // put them in one interval.
    const std::vector<Vec3f> femur{
        {-42.6235771F, 20.6952534F, 71.5F}, {-42.4224281F, 21.2909393F, 74.5F},
        {-43.7879448F, 27.0663147F, 71.5F}, {-43.5406494F, 27.4095001F, 74.5F},
        {-42.2212791F, 21.8866234F, 77.5F}, {-42.6709213F, 24.3469257F, 77.5F}};
    const StripMesh pair = meshFromTriangles(femur, std::vector<Triangle>{{0, 1, 2}, {3, 4, 5}});
    CHECK(countSelfIntersections(pair, 0, nullptr, 400.0) == 0);
    // Planes z = 0.01 x and z = 0.1 - 0.01 x, 1.1 degrees apart, meeting at x = 5 inside both.
    CHECK(count({{0, 0, 0}, {10, 0, 0.1F}, {0, 10, 0}, {0, 1, 0.1F}, {10, 1, 0}, {0, 9, 0.1F}},
                {{0, 1, 2}, {3, 4, 5}}) == 1);
  }

  TEST_CASE("a zero-area triangle is tested as its longest edge") {
    CHECK(count({{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {2, 2, -5}, {2, 2, 5}, {2, 2, 0}},
                {{0, 1, 2}, {3, 4, 5}}) == 1);
    CHECK(count({{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {20, 2, -5}, {20, 2, 5}, {20, 2, 0}},
                {{0, 1, 2}, {3, 4, 5}}) == 0);
  }
}
