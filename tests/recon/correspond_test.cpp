#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "recon/correspond.hpp"

using namespace contessa::recon;

namespace {

using Class = CorrespondenceClass;

std::vector<Vec2> ellipse(Vec2 c, double ax, double ay, std::size_t n = 64) {
  std::vector<Vec2> p;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = 2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(n);
    p.push_back({c.x + ax * std::cos(t), c.y + ay * std::sin(t)});
  }
  return p;
}

std::vector<Vec2> circle(Vec2 c, double r) { return ellipse(c, r, r); }

// Counter-clockwise axis-aligned rectangle.
std::vector<Vec2> rect(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

std::vector<Vec2> reversed(std::vector<Vec2> p) {
  std::reverse(p.begin(), p.end());
  return p;
}

RegionRef outer(const std::vector<Vec2>& p) { return {p, false}; }
RegionRef hole(const std::vector<Vec2>& p) { return {p, true}; }

}  // namespace

TEST_SUITE("recon") {
  TEST_CASE("two unit squares offset by half a side overlap by half a square mm") {
    const auto a = rect(0, 0, 1, 1), b = rect(0.5, 0, 1.5, 1);
    CHECK(std::abs(overlapAreaMm2(a, b) - 0.5) < 1e-6);
    // Orientation does not matter, and the area is symmetric.
    CHECK(std::abs(overlapAreaMm2(reversed(a), b) - 0.5) < 1e-6);
    CHECK(std::abs(overlapAreaMm2(b, reversed(a)) - 0.5) < 1e-6);
    // Disjoint, touching along an edge, and degenerate inputs give zero.
    CHECK(overlapAreaMm2(a, rect(3, 3, 4, 4)) == 0.0);
    CHECK(overlapAreaMm2(a, rect(1, 0, 2, 1)) == 0.0);
    CHECK(overlapAreaMm2(a, std::vector<Vec2>{{0, 0}, {1, 1}}) == 0.0);
    CHECK(overlapAreaMm2(a, std::vector<Vec2>{{0, 0}, {NAN, 1}, {1, 0}}) == 0.0);
  }

  TEST_CASE("two overlapping squares form one class") {
    const auto a = rect(0, 0, 10, 10), b = reversed(rect(2, 1, 12, 11));
    const std::vector<RegionRef> lower{outer(a)}, upper{outer(b)};
    CHECK(correspond(lower, upper, {}) == std::vector<Class>{{{0}, {0}}});
  }

  TEST_CASE("a wide ellipse over two small circles inside its shadow is one 1 to 2 class") {
    const auto wide = ellipse({0, 0}, 20, 8);
    const auto left = circle({-10, 0}, 4), right = circle({10, 0}, 4);
    const std::vector<RegionRef> one{outer(wide)}, two{outer(left), outer(right)};
    SUBCASE("1 to 2") { CHECK(correspond(one, two, {}) == std::vector<Class>{{{0}, {0, 1}}}); }
    SUBCASE("2 to 1") { CHECK(correspond(two, one, {}) == std::vector<Class>{{{0, 1}, {0}}}); }
  }

  TEST_CASE("two separate columns form two classes") {
    const auto a0 = circle({0, 0}, 5), a1 = circle({30, 0}, 5);
    const auto b0 = circle({31, 1}, 5), b1 = circle({1, -1}, 5);  // upper listed the other way
    const std::vector<RegionRef> lower{outer(a0), outer(a1)}, upper{outer(b0), outer(b1)};
    CHECK(correspond(lower, upper, {}) == std::vector<Class>{{{0}, {1}}, {{1}, {0}}});
  }

  TEST_CASE("a part that ends or starts forms a class with one side empty") {
    const auto a0 = circle({0, 0}, 5), a1 = circle({30, 0}, 5), a2 = circle({60, 0}, 5);
    const auto b0 = circle({0.5, 0}, 5);
    SUBCASE("parts that end: lower only") {
      const std::vector<RegionRef> lower{outer(a0), outer(a1), outer(a2)}, upper{outer(b0)};
      CHECK(correspond(lower, upper, {}) == std::vector<Class>{{{0}, {0}}, {{1}, {}}, {{2}, {}}});
    }
    SUBCASE("parts that start: upper only, after the classes with a lower contour") {
      const std::vector<RegionRef> lower{outer(b0)}, upper{outer(a2), outer(a1), outer(a0)};
      CHECK(correspond(lower, upper, {}) == std::vector<Class>{{{0}, {2}}, {{}, {0}}, {{}, {1}}});
    }
    SUBCASE("nothing on one side") {
      const std::vector<RegionRef> lower{outer(a0), outer(a1)};
      CHECK(correspond(lower, {}, {}) == std::vector<Class>{{{0}, {}}, {{1}, {}}});
      CHECK(correspond({}, lower, {}) == std::vector<Class>{{{}, {0}}, {{}, {1}}});
      CHECK(correspond({}, {}, {}).empty());
    }
  }

  TEST_CASE("holes link only with holes, never with the outer contour around them") {
    // An annulus whose hole shrinks: the filled hole polygons lie inside the outer contours'
    // fills on both slices, so a rule blind to the kind would merge all four into one class.
    const auto outerLo = circle({0, 0}, 10), holeLo = reversed(circle({0, 0}, 5));
    const auto outerUp = circle({0.5, 0}, 10), holeUp = reversed(circle({0.5, 0}, 3));
    REQUIRE(overlapAreaMm2(holeLo, outerUp) > 50.0);
    REQUIRE(overlapAreaMm2(outerLo, holeUp) > 25.0);
    const std::vector<RegionRef> lower{outer(outerLo), hole(holeLo)};
    const std::vector<RegionRef> upper{hole(holeUp), outer(outerUp)};  // hole listed first
    CHECK(correspond(lower, upper, {}) == std::vector<Class>{{{0}, {1}}, {{1}, {0}}});

    SUBCASE("a hole that closes off between the slices ends; it does not join the outer") {
      const std::vector<RegionRef> solidUp{outer(outerUp)};
      CHECK(correspond(lower, solidUp, {}) == std::vector<Class>{{{0}, {0}}, {{1}, {}}});
    }
  }

  TEST_CASE("a thin oblique rod is linked only with the right drift") {
    // 2 mm wide, moving 3 mm along x per slice: consecutive sections do not overlap.
    const auto lo = rect(0, 0, 2, 20), up = rect(3, 0, 5, 20);
    const std::vector<RegionRef> lower{outer(lo)}, upper{outer(up)};
    const std::vector<Class> apart{{{0}, {}}, {{}, {0}}};
    CHECK(correspond(lower, upper, {}) == apart);
    SUBCASE("the right drift links it") {
      const std::vector<Vec2> drift{{3.0, 0.0}};
      CHECK(correspond(lower, upper, {}, drift) == std::vector<Class>{{{0}, {0}}});
    }
    SUBCASE("a wrong or unusable drift does not") {
      const std::vector<Vec2> backwards{{-3.0, 0.0}}, none{{NAN, 0.0}};
      CHECK(correspond(lower, upper, {}, backwards) == apart);
      CHECK(correspond(lower, upper, {}, none) == apart);
    }
    SUBCASE("the drift pass only pairs contours the overlap pass left alone") {
      // A second, straight column already linked by overlap keeps its upper contour to itself
      // even though the drifted rod would reach it too.
      const auto colLo = rect(10, 0, 14, 20), colUp = rect(10, 0, 14, 20);
      const std::vector<RegionRef> lower2{outer(lo), outer(colLo)};
      const std::vector<RegionRef> upper2{outer(up), outer(colUp)};
      const std::vector<Vec2> drift{{3.0, 0.0}, {0.0, 0.0}};
      CHECK(correspond(lower2, upper2, {}, drift) == std::vector<Class>{{{0}, {0}}, {{1}, {1}}});
      const std::vector<Vec2> tooFar{{9.0, 0.0}, {0.0, 0.0}};  // rod lands on the column
      CHECK(correspond(lower2, upper2, {}, tooFar) ==
            std::vector<Class>{{{0}, {}}, {{1}, {1}}, {{}, {0}}});
    }
  }

  TEST_CASE("the third chance links lone sections whose outlines come within the reach") {
    // The rod above, with no drift yet (its first step): 1 mm between the two outlines.
    const auto lo = rect(0, 0, 2, 20), up = rect(3, 0, 5, 20);
    const std::vector<RegionRef> lower{outer(lo)}, upper{outer(up)};
    CorrespondOptions near;
    near.nearReachMm = 1.5;
    CHECK(correspond(lower, upper, near) == std::vector<Class>{{{0}, {0}}});
    near.nearReachMm = 0.9;  // nearer than the gap: apart
    CHECK(correspond(lower, upper, near) == std::vector<Class>{{{0}, {}}, {{}, {0}}});
    near.nearReachMm = 1.5;
    SUBCASE("kinds never mix") {
      const std::vector<RegionRef> holeAbove{hole(up)};
      CHECK(correspond(lower, holeAbove, near) == std::vector<Class>{{{0}, {}}, {{}, {0}}});
      const std::vector<RegionRef> holeBelow{hole(lo)};
      CHECK(correspond(holeBelow, holeAbove, near) == std::vector<Class>{{{0}, {0}}});
    }
    SUBCASE("a section that overlaps something is never taken") {
      // A lobe's tip ending beside a column that continues stays an end: the column's upper
      // section is linked by overlap, so the tip has no lone partner.
      const auto colLo = rect(3, 0, 7, 20), colUp = rect(3.5, 0, 7, 20);
      const auto tip = rect(0, 0, 2, 20);
      const std::vector<RegionRef> lower2{outer(tip), outer(colLo)}, upper2{outer(colUp)};
      CHECK(correspond(lower2, upper2, near) == std::vector<Class>{{{0}, {}}, {{1}, {0}}});
    }
    SUBCASE("nearest pairs first, one link each") {
      // Two lone lower sections 1.0 and 0.5 mm from one lone upper section: the nearer wins.
      const auto a = rect(0, 0, 2, 20), b = rect(8.5, 0, 10, 20), mid = rect(3, 0, 8, 20);
      const std::vector<RegionRef> lower2{outer(a), outer(b)}, upper2{outer(mid)};
      CHECK(correspond(lower2, upper2, near) == std::vector<Class>{{{0}, {}}, {{1}, {0}}});
    }
    SUBCASE("the drift pass goes first") {
      // The drift brings the rod over the farther of two upper sections: that link stands,
      // and the nearer one, 0.5 mm away, stays an end of its own.
      const auto nearer = rect(2.5, 0, 4.5, 20), farther = rect(6, 0, 8, 20);
      const std::vector<RegionRef> upper2{outer(nearer), outer(farther)};
      const std::vector<Vec2> drift{{6.0, 0.0}};
      CHECK(correspond(lower, upper2, near, drift) == std::vector<Class>{{{0}, {1}}, {{}, {0}}});
      CHECK(correspond(lower, upper2, near) == std::vector<Class>{{{0}, {0}}, {{}, {1}}});
    }
  }

  TEST_CASE("a sliver overlap below the threshold does not link") {
    const auto a = rect(0, 0, 10, 10);
    const auto sliver1 = rect(9.9, 0, 19.9, 10);       // 1 mm² of 100: 1%
    const auto sliverHalf = rect(9.95, 0, 19.95, 10);  // 0.5%
    REQUIRE(std::abs(overlapAreaMm2(a, sliver1) - 1.0) < 1e-6);
    const std::vector<RegionRef> lower{outer(a)};
    const std::vector<Class> apart{{{0}, {}}, {{}, {0}}}, linked{{{0}, {0}}};
    SUBCASE("a 1% sliver under a 2% threshold") {
      const std::vector<RegionRef> upper{outer(sliver1)};
      CHECK(correspond(lower, upper, CorrespondOptions{.minOverlapFraction = 0.02}) == apart);
      CHECK(correspond(lower, upper, CorrespondOptions{.minOverlapFraction = 0.005}) == linked);
    }
    SUBCASE("a 0.5% sliver under the default 1% threshold") {
      const std::vector<RegionRef> upper{outer(sliverHalf)};
      CHECK(correspond(lower, upper, {}) == apart);
    }
    SUBCASE("the fraction is of the smaller contour: a small part inside a big one links") {
      const auto big = rect(-100, -100, 100, 100), small = rect(0, 0, 1, 1);
      const std::vector<RegionRef> bigLo{outer(big)}, smallUp{outer(small)};
      CHECK(correspond(bigLo, smallUp, {}) == linked);
    }
  }

  TEST_CASE("contours that touch only at a point or along an edge are not linked") {
    const auto a = rect(0, 0, 10, 10);
    const auto corner = rect(10, 10, 20, 20), edge = rect(10, 0, 20, 10);
    const std::vector<RegionRef> lower{outer(a)};
    const std::vector<Class> apart{{{0}, {}}, {{}, {0}}};
    const std::vector<RegionRef> atCorner{outer(corner)}, atEdge{outer(edge)};
    CHECK(correspond(lower, atCorner, CorrespondOptions{.minOverlapFraction = 0.0}) == apart);
    CHECK(correspond(lower, atEdge, CorrespondOptions{.minOverlapFraction = 0.0}) == apart);
  }

  TEST_CASE("N to M branching comes out as one class with every contour of the component") {
    // Lower: two blobs; upper: three; a chain of overlaps joins them all.
    const auto l0 = rect(0, 0, 10, 10), l1 = rect(20, 0, 30, 10);
    const auto u0 = rect(2, 0, 8, 10), u1 = rect(8, 0, 22, 10), u2 = rect(25, 0, 29, 10);
    const auto far = rect(100, 0, 110, 10);
    const std::vector<RegionRef> lower{outer(far), outer(l0), outer(l1)};
    const std::vector<RegionRef> upper{outer(u2), outer(u1), outer(u0)};
    CHECK(correspond(lower, upper, {}) == std::vector<Class>{{{0}, {}}, {{1, 2}, {0, 1, 2}}});
  }
}
