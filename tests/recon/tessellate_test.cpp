#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "recon/contour_ops.hpp"
#include "recon/tessellate.hpp"

using namespace contessa::recon;

namespace {

std::vector<Vec2> ellipse(double a, double b, std::size_t n, double phase = 0.0) {
  std::vector<Vec2> p;
  for (std::size_t k = 0; k < n; ++k) {
    const double t =
        phase + 2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(n);
    p.push_back({a * std::cos(t), b * std::sin(t)});
  }
  return p;
}

void checkWithinTolerance(const std::vector<Vec2>& input, const std::vector<std::uint32_t>& idx,
                          double tol) {
  std::vector<Vec2> chosen;
  for (std::size_t k = 0; k < idx.size(); ++k) {
    chosen.push_back(input[idx[k]]);
    if (k > 0) CHECK(idx[k] != idx[k - 1]);
  }
  double worst = 0.0;
  for (const Vec2& q : input) worst = std::max(worst, distanceToLoop(q, chosen));
  CHECK(worst <= tol * (1.0 + 1e-9));
  CHECK_FALSE(findSelfCrossing(chosen).has_value());
}

}  // namespace

TEST_SUITE("recon") {
  TEST_CASE("every input point stays within the tolerance of the tessellated contour") {
    for (const double tol : {0.05, 0.3, 1.0}) {
      CAPTURE(tol);
      SUBCASE("circle") {
        const auto c = ellipse(20.0, 20.0, 1000);
        std::vector<std::uint32_t> idx;
        tessellateIndices(c, tol, idx);
        checkWithinTolerance(c, idx, tol);
        // A chord of sagitta t spans 2·acos(1 − t/r): the greedy choice is near that optimum.
        const double optimum = std::numbers::pi / std::acos(1.0 - tol / 20.0);
        CHECK(static_cast<double>(idx.size()) <= std::ceil(optimum) + 2.0);
      }
      SUBCASE("lobed contour digitised with noise") {
        std::vector<Vec2> c;
        for (int k = 0; k < 720; ++k) {
          const double t = 2.0 * std::numbers::pi * k / 720.0;
          const double r = 15.0 * (1.0 + 0.2 * std::cos(3.0 * t)) + 0.05 * std::sin(37.0 * t);
          c.push_back({r * std::cos(t), r * std::sin(t)});
        }
        std::vector<std::uint32_t> idx;
        tessellateIndices(c, tol, idx);
        checkWithinTolerance(c, idx, tol);
      }
    }
  }

  TEST_CASE("a longest edge splits straight runs and keeps the tolerance") {
    // A rectangle 40 x 10 digitised every 0.1 mm with 0.2 mm of zigzag noise: four vertices
    // would do for the tolerance, the limit adds input points along the sides.
    std::vector<Vec2> c;
    auto side = [&](Vec2 from, Vec2 to, Vec2 normal) {
      const int steps = static_cast<int>(length(to - from) / 0.1);
      for (int k = 0; k < steps; ++k)
        c.push_back(from + (to - from) * (static_cast<double>(k) / steps) +
                    normal * (k % 2 == 0 ? 0.1 : -0.1));
    };
    side({0, 0}, {40, 0}, {0, 1});
    side({40, 0}, {40, 10}, {1, 0});
    side({40, 10}, {0, 10}, {0, 1});
    side({0, 10}, {0, 0}, {1, 0});
    for (const double maxEdge : {0.0, 5.0, 2.0, 0.5}) {
      CAPTURE(maxEdge);
      std::vector<std::uint32_t> idx;
      tessellateIndices(c, 0.3, idx, maxEdge);
      checkWithinTolerance(c, idx, 0.3);
      double longest = 0.0;
      for (std::size_t k = 0; k < idx.size(); ++k)
        longest = std::max(longest, length(c[idx[(k + 1) % idx.size()]] - c[idx[k]]));
      if (maxEdge > 0.0) {
        CHECK(longest <= maxEdge + 0.2);  // split at input points, 0.1 mm apart
        CHECK(idx.size() >= static_cast<std::size_t>(100.0 / maxEdge));
      } else {
        CHECK(longest > 30.0);
      }
    }
    // Absurdly short: every input point, no overflow.
    std::vector<std::uint32_t> all;
    tessellateIndices(c, 0.3, all, 1e-300);
    CHECK(all.size() == c.size());
  }

  TEST_CASE("vertices are input points and crowd where the contour bends") {
    const auto c = ellipse(30.0, 6.0, 2000);  // tight ends at +-x, flat sides at +-y
    const std::vector<Vec2> t = tessellate(c, 0.2);
    double endLen = 0.0, sideLen = 0.0;
    std::size_t endEdges = 0, sideEdges = 0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      const Vec2 p = t[k], q = t[(k + 1) % t.size()];
      bool isInput = false;
      for (const Vec2& r : c) isInput = isInput || (p == r);
      CHECK(isInput);
      const double midX = std::abs(0.5 * (p.x + q.x));
      if (midX > 26.0) {
        endLen += length(q - p);
        ++endEdges;
      } else if (midX < 15.0) {
        sideLen += length(q - p);
        ++sideEdges;
      }
    }
    REQUIRE(endEdges > 0);
    REQUIRE(sideEdges > 0);
    // Edges around the tight ends are much shorter than along the flat sides.
    CHECK(endLen / static_cast<double>(endEdges) * 3.0 < sideLen / static_cast<double>(sideEdges));
  }

  TEST_CASE("a feature thinner than the tolerance is kept rather than crossed") {
    // A narrow slot (0.2 mm wide, 10 mm deep) cut into a square: at 0.5 mm tolerance a naive
    // subset would cut across the slot's mouth and make its walls cross.
    std::vector<Vec2> c;
    for (int k = 0; k <= 40; ++k) c.push_back({-10.0 + 0.5 * k, -10.0});
    for (int k = 1; k <= 40; ++k) c.push_back({10.0, -10.0 + 0.5 * k});
    c.push_back({0.1, 10.0});
    for (int k = 1; k <= 20; ++k) c.push_back({0.1, 10.0 - 0.5 * k});
    for (int k = 20; k >= 0; --k) c.push_back({-0.1, 10.0 - 0.5 * k});
    for (int k = 1; k <= 40; ++k) c.push_back({-10.0, 10.0 - 0.5 * k});
    c.pop_back();
    REQUIRE_FALSE(findSelfCrossing(c).has_value());
    std::vector<std::uint32_t> idx;
    tessellateIndices(c, 0.5, idx);
    checkWithinTolerance(c, idx, 0.5);
  }

  TEST_CASE("tiny contours are returned whole") {
    const std::vector<Vec2> tri{{0, 0}, {1, 0}, {0, 1}};
    CHECK(tessellate(tri, 0.3).size() == 3);
  }
  TEST_CASE("area-keeping vertices give a small circle back its area, within the tolerance") {
    // r 4 mm at 0.3 mm: about 8 vertices, an inscribed polygon losing about 8% of the area.
    const std::vector<Vec2> circle = ellipse(4.0, 4.0, 400);
    std::vector<std::uint32_t> idx;
    tessellateIndices(circle, 0.3, idx);
    std::vector<Vec2> onContour, moved;
    for (std::uint32_t i : idx) onContour.push_back(circle[i]);
    const double full = signedArea(circle);
    CHECK(signedArea(onContour) < 0.97 * full);
    areaKeepingVertices(circle, idx, 0.3, 0.02, moved);
    REQUIRE(moved.size() == idx.size());
    CHECK(signedArea(moved) == doctest::Approx(full).epsilon(0.005));
    CHECK_FALSE(findSelfCrossing(moved).has_value());
    double worst = 0.0;
    for (const Vec2& q : circle) worst = std::max(worst, distanceToLoop(q, moved));
    for (const Vec2& q : moved) worst = std::max(worst, distanceToLoop(q, circle));
    CHECK(worst <= 0.3);
    // Each vertex moved outward, by about two thirds of the sagitta.
    for (std::size_t k = 0; k < moved.size(); ++k) CHECK(length(moved[k]) > 4.0);
    SUBCASE("a loss below the threshold leaves the vertices on the contour") {
      areaKeepingVertices(circle, idx, 0.3, 0.2, moved);
      CHECK(moved == onContour);
    }
    SUBCASE("a hole (clockwise) keeps its area too") {
      std::vector<Vec2> hole(circle.rbegin(), circle.rend());
      tessellateIndices(hole, 0.3, idx);
      areaKeepingVertices(hole, idx, 0.3, 0.02, moved);
      CHECK(signedArea(moved) == doctest::Approx(signedArea(hole)).epsilon(0.005));
    }
    SUBCASE("a square's corners stay where they are") {
      const std::vector<Vec2> square{{0, 0}, {1, 0}, {2, 0}, {2, 1},
                                     {2, 2}, {1, 2}, {0, 2}, {0, 1}};
      tessellateIndices(square, 0.3, idx);
      areaKeepingVertices(square, idx, 0.3, 0.0, moved);
      CHECK(signedArea(moved) == doctest::Approx(4.0));
      CHECK(moved.size() == 4);
    }
  }
}
