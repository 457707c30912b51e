#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "recon/contour_ops.hpp"
#include "recon/nesting.hpp"
#include "support/test_polygons.hpp"

using namespace contessa;
using namespace contessa::recon;
using test::circle;
using test::reversed;
using test::square;

namespace {

bool isCcw(const NestedContour& c) { return signedArea(c.points) > 0.0; }

bool mentions(const Error& e, const std::string& text) {
  return e.message.find(text) != std::string::npos;
}

}  // namespace

TEST_SUITE("recon") {
  TEST_CASE("an annulus given with both contours counter-clockwise gets a clockwise hole") {
    const SliceContours slice{1.0, {square(0, 0, 10), square(3, 3, 4)}};
    const auto r = nestContours(slice, "annulus");
    REQUIRE(r.has_value());
    REQUIRE(r->size() == 2);
    const NestedContour& outer = (*r)[0];
    const NestedContour& hole = (*r)[1];
    CHECK(outer.depth == 0);
    CHECK(outer.parent == -1);
    CHECK(isCcw(outer));
    CHECK_FALSE(isHole(outer));
    CHECK(outer.areaMm2 == doctest::Approx(100.0));
    CHECK(outer.points == slice.contours[0].points);  // already right: untouched
    CHECK(hole.depth == 1);
    CHECK(hole.parent == 0);
    CHECK_FALSE(isCcw(hole));
    CHECK(isHole(hole));
    CHECK(hole.areaMm2 == doctest::Approx(16.0));
    CHECK(hole.points[0] == slice.contours[1].points[0]);  // reversed keeping point 0 first
    CHECK(hole.points == reversed(slice.contours[1]).points);
  }

  TEST_CASE("an island inside a hole alternates orientation with depth") {
    SUBCASE("all given counter-clockwise") {
      const SliceContours slice{0.0, {square(0, 0, 10), square(2, 2, 6), square(4, 4, 2)}};
      const auto r = nestContours(slice, "s");
      REQUIRE(r.has_value());
      CHECK((*r)[0].depth == 0);
      CHECK((*r)[1].depth == 1);
      CHECK((*r)[2].depth == 2);
      CHECK((*r)[0].parent == -1);
      CHECK((*r)[1].parent == 0);
      CHECK((*r)[2].parent == 1);
      CHECK(isCcw((*r)[0]));
      CHECK_FALSE(isCcw((*r)[1]));
      CHECK(isCcw((*r)[2]));
    }
    SUBCASE("all given clockwise, smallest first") {
      const SliceContours slice{
          0.0, {reversed(square(4, 4, 2)), reversed(square(2, 2, 6)), reversed(square(0, 0, 10))}};
      const auto r = nestContours(slice, "s");
      REQUIRE(r.has_value());
      CHECK((*r)[0].depth == 2);
      CHECK((*r)[1].depth == 1);
      CHECK((*r)[2].depth == 0);
      CHECK((*r)[0].parent == 1);
      CHECK((*r)[1].parent == 2);
      CHECK((*r)[2].parent == -1);
      CHECK(isCcw((*r)[0]));
      CHECK_FALSE(isCcw((*r)[1]));
      CHECK(isCcw((*r)[2]));
    }
  }

  TEST_CASE("two separate bodies are both outer boundaries") {
    const SliceContours slice{0.0, {square(0, 0, 4), reversed(square(10, 0, 4))}};
    const auto r = nestContours(slice, "s");
    REQUIRE(r.has_value());
    for (const NestedContour& c : *r) {
      CHECK(c.depth == 0);
      CHECK(c.parent == -1);
      CHECK(isCcw(c));
    }
  }

  TEST_CASE("the output keeps the input order of the contours") {
    // Sizes deliberately out of order: a small body, the big outer one, a hole, a far body.
    const SliceContours slice{
        0.0, {square(50, 50, 1), square(0, 0, 30), square(5, 5, 10), circle({100, 0}, 3, 40)}};
    const auto r = nestContours(slice, "s");
    REQUIRE(r.has_value());
    REQUIRE(r->size() == 4);
    CHECK((*r)[0].areaMm2 == doctest::Approx(1.0));
    CHECK((*r)[1].areaMm2 == doctest::Approx(900.0));
    CHECK((*r)[2].areaMm2 == doctest::Approx(100.0));
    CHECK((*r)[3].areaMm2 == doctest::Approx(std::abs(signedArea(slice.contours[3].points))));
    CHECK((*r)[0].parent == -1);
    CHECK((*r)[1].parent == -1);
    CHECK((*r)[2].parent == 1);
    CHECK((*r)[3].parent == -1);
  }

  TEST_CASE("an empty slice nests to nothing") {
    const auto r = nestContours(SliceContours{}, "s");
    REQUIRE(r.has_value());
    CHECK(r->empty());
  }

  TEST_CASE("two overlapping squares are rejected naming both contours") {
    const SliceContours slice{0.0, {square(0, 0, 4), square(2, 2, 4)}};
    const auto r = nestContours(slice, "stack.json: slice 4");
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().code == ErrorCode::BadInput);
    CHECK(mentions(r.error(), "stack.json: slice 4"));
    CHECK(mentions(r.error(), "contour 0"));
    CHECK(mentions(r.error(), "contour 1"));
    CHECK(mentions(r.error(), "edge"));
  }

  TEST_CASE("contours that touch are rejected") {
    SUBCASE("two squares sharing part of an edge") {
      const SliceContours slice{0.0, {square(0, 0, 4), square(4, 1, 2)}};
      const auto r = nestContours(slice, "s");
      REQUIRE_FALSE(r.has_value());
      CHECK(r.error().code == ErrorCode::BadInput);
      CHECK(mentions(r.error(), "contour 0"));
      CHECK(mentions(r.error(), "contour 1"));
    }
    SUBCASE("two squares sharing one corner") {
      const SliceContours slice{0.0, {square(0, 0, 4), square(4, 4, 4)}};
      CHECK_FALSE(nestContours(slice, "s").has_value());
    }
    SUBCASE("a hole touching its outer boundary from inside") {
      const SliceContours slice{0.0, {square(0, 0, 10), square(0, 3, 4)}};
      CHECK_FALSE(nestContours(slice, "s").has_value());
    }
    SUBCASE("a long diagonal edge passing through a fine contour") {
      // The triangle's hypotenuse cuts through the small circle; bucketing by rows must
      // still put both in a shared cell.
      const Polygon tri{{{0, 0}, {100, 0}, {0, 100}}};
      const SliceContours slice{0.0, {tri, circle({50, 50}, 1.0, 200)}};
      const auto r = nestContours(slice, "s");
      REQUIRE_FALSE(r.has_value());
      CHECK(mentions(r.error(), "contour 0 (edge 1)"));
    }
  }

  TEST_CASE("contours the method cannot use are rejected with their index") {
    SUBCASE("fewer than 3 points") {
      const SliceContours slice{0.0, {square(0, 0, 4), Polygon{{{10, 10}, {11, 10}}}}};
      const auto r = nestContours(slice, "s");
      REQUIRE_FALSE(r.has_value());
      CHECK(mentions(r.error(), "s, contour 1"));
      CHECK(mentions(r.error(), "at least 3"));
    }
    SUBCASE("a non-finite coordinate") {
      Polygon bad = square(10, 10, 1);
      bad.points[2].y = std::nan("");
      const SliceContours slice{0.0, {square(0, 0, 4), bad}};
      const auto r = nestContours(slice, "s");
      REQUIRE_FALSE(r.has_value());
      CHECK(mentions(r.error(), "contour 1, point 2"));
    }
    SUBCASE("zero area") {
      const SliceContours slice{0.0, {Polygon{{{0, 0}, {1, 1}, {2, 2}}}}};
      CHECK_FALSE(nestContours(slice, "s").has_value());
    }
  }

  TEST_CASE("150 small circles inside a big one are all holes of it") {
    // Performance sanity (no timing asserted): 151 contours, ~150k points, one grid pass.
    SliceContours slice{0.0, {circle({0, 0}, 200.0, 4000)}};
    for (int i = 0; i < 15; ++i) {
      for (int j = 0; j < 10; ++j) {
        slice.contours.push_back(circle({-140.0 + 20.0 * i, -90.0 + 20.0 * j}, 8.0, 1000));
      }
    }
    const auto r = nestContours(slice, "s");
    REQUIRE(r.has_value());
    REQUIRE(r->size() == 151);
    CHECK((*r)[0].depth == 0);
    CHECK(isCcw((*r)[0]));
    int holes = 0;
    for (std::size_t c = 1; c < r->size(); ++c) {
      const NestedContour& h = (*r)[c];
      holes += (h.depth == 1 && h.parent == 0 && !isCcw(h)) ? 1 : 0;
    }
    CHECK(holes == 150);

    // One circle nudged onto its neighbour: the grid finds the pair among all the others.
    slice.contours[75] = circle({-140.0 + 20.0 * 7 + 6.0, -90.0 + 20.0 * 4}, 8.0, 1000);
    const auto bad = nestContours(slice, "s");
    REQUIRE_FALSE(bad.has_value());
    CHECK(mentions(bad.error(), "contour 75"));
  }
}
