#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "recon/contour_ops.hpp"

using namespace contessa;
using namespace contessa::recon;

TEST_SUITE("recon") {
  TEST_CASE("area, orientation and centroid of a square") {
    std::vector<Vec2> sq{{1, 1}, {3, 1}, {3, 3}, {1, 3}};
    CHECK(signedArea(sq) == doctest::Approx(4.0));
    CHECK(perimeter(sq) == doctest::Approx(8.0));
    const Vec2 c = areaCentroid(sq);
    CHECK(c.x == doctest::Approx(2.0));
    CHECK(c.y == doctest::Approx(2.0));
    CHECK(isConvex(sq));
    CHECK(isStarShapedAround(sq, c));
    std::reverse(sq.begin(), sq.end());
    CHECK(signedArea(sq) == doctest::Approx(-4.0));
  }

  TEST_CASE("a figure eight and a spike are self-crossing, a comb is not") {
    const std::vector<Vec2> eight{{0, 0}, {2, 2}, {2, 0}, {0, 2}};
    CHECK(findSelfCrossing(eight).has_value());
    const std::vector<Vec2> spike{{0, 0}, {4, 0}, {4, 4}, {2, 4}, {2, 6}, {2, 4.5}, {0, 4}};
    CHECK(findSelfCrossing(spike).has_value());
    std::vector<Vec2> comb;  // 200 teeth: exercises the grid path
    for (int k = 0; k < 200; ++k) {
      comb.push_back({k * 1.0, 0.0});
      comb.push_back({k * 1.0, 5.0});
      comb.push_back({k * 1.0 + 0.5, 5.0});
      comb.push_back({k * 1.0 + 0.5, 0.0});
    }
    comb.push_back({200.0, 0.0});
    comb.push_back({200.0, -1.0});
    comb.push_back({0.0, -1.0});
    CHECK_FALSE(findSelfCrossing(comb).has_value());
    comb[401].y = -2.0;  // one tooth's top dips below the base: crosses it
    CHECK(findSelfCrossing(comb).has_value());
  }

  TEST_CASE("two disjoint pieces of one diagonal line do not meet, however they round") {
    // Points 64-68 of a contour `contessa segment --mode threshold` traced from CGAL's liver
    // (a staircase of 0.0015 mm steps along a diagonal): edges 65 and 67 lie on one line with
    // edge 66 between them, and rounding in the orientation tests once read them as crossing.
    const std::vector<Vec2> p{{55.54537703, 102.45320799999999},
                              {55.54691999999999, 102.45166503},
                              {56.162565029999996, 101.83601999999999},
                              {56.164108, 101.83447702999999},
                              {56.779753029999995, 101.21883199999999}};
    CHECK_FALSE(segmentsMeet(p[1], p[2], p[3], p[4]));
    CHECK_FALSE(segmentsMeet(p[0], p[1], p[2], p[3]));
    // Closed into a polygon by a point off the line, it is simple.
    std::vector<Vec2> poly = p;
    poly.push_back({50.0, 100.0});
    CHECK_FALSE(findSelfCrossing(poly).has_value());
    // Pieces of one line that do overlap or touch still meet.
    CHECK(segmentsMeet({0, 0}, {2, 2}, {1, 1}, {3, 3}));
    CHECK(segmentsMeet({0, 0}, {1, 1}, {1, 1}, {3, 3}));
  }

  TEST_CASE("checkContour cleans repeats and names what is wrong") {
    std::vector<std::string> warnings;
    SUBCASE("repeated points are dropped with a warning") {
      std::vector<Vec2> p{{0, 0}, {0, 0}, {1, 0}, {1, 1}, {0, 1}, {0, 0}};
      REQUIRE(checkContour(p, "s.json: slice 1, contour 0", &warnings).has_value());
      CHECK(p.size() == 4);
      REQUIRE(warnings.size() == 1);
      CHECK(warnings[0].find("slice 1, contour 0") != std::string::npos);
    }
    SUBCASE("too few points") {
      std::vector<Vec2> p{{0, 0}, {1, 0}, {1, 0}};
      auto r = checkContour(p, "here", &warnings);
      REQUIRE_FALSE(r.has_value());
      CHECK(r.error().message.find("at least 3") != std::string::npos);
    }
    SUBCASE("non-finite coordinate names the point") {
      std::vector<Vec2> p{{0, 0}, {1, 0}, {INFINITY, 1}};
      auto r = checkContour(p, "here", &warnings);
      REQUIRE_FALSE(r.has_value());
      CHECK(r.error().message.find("point 2") != std::string::npos);
    }
    SUBCASE("absurd coordinate") {
      std::vector<Vec2> p{{0, 0}, {1e7, 0}, {0, 1}};
      CHECK_FALSE(checkContour(p, "here", &warnings).has_value());
    }
    SUBCASE("zero area") {
      std::vector<Vec2> p{{0, 0}, {1, 0}, {2, 0}, {3, 0}};
      auto r = checkContour(p, "here", &warnings);
      REQUIRE_FALSE(r.has_value());
      CHECK(r.error().message.find("zero area") != std::string::npos);
    }
    SUBCASE("self-crossing names the edges") {
      std::vector<Vec2> p{{0, 0}, {2, 2}, {2, 0}, {0, 2}};
      auto r = checkContour(p, "here", &warnings);
      REQUIRE_FALSE(r.has_value());
      CHECK(r.error().message.find("crosses itself") != std::string::npos);
      CHECK(r.error().code == ErrorCode::BadInput);
    }
  }
}
