// The staircase (recon/staircase.hpp) and SurfaceBuilder's use of it: a band step whose
// tiling crosses itself, tiled as walls to mid-height and a flat terrace there.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "recon/contour_ops.hpp"
#include "recon/correspond.hpp"
#include "recon/metrics.hpp"
#include "recon/reslice.hpp"
#include "recon/rtstruct_io.hpp"
#include "recon/self_intersection.hpp"
#include "recon/staircase.hpp"
#include "recon/surface_builder.hpp"
#include "support/paths.hpp"
#include "support/surface_checks.hpp"

using namespace contessa;
using namespace contessa::recon;

namespace {

std::vector<Vec2> square(double x0, double y0, double side) {
  return {{x0, y0}, {x0 + side, y0}, {x0 + side, y0 + side}, {x0, y0 + side}};
}

std::vector<Vec2> regular(Vec2 c, double r, int n, bool clockwise = false) {
  std::vector<Vec2> p;
  for (int k = 0; k < n; ++k) {
    const double t = (clockwise ? -2.0 : 2.0) * M_PI * k / n;
    p.push_back({c.x + r * std::cos(t), c.y + r * std::sin(t)});
  }
  return p;
}

// Contours as the staircase functions read them (borrowed).
std::vector<std::span<const Vec2>> spans(const std::vector<std::vector<Vec2>>& contours) {
  return {contours.begin(), contours.end()};
}

double triangleArea(const Staircase& s, const std::array<std::uint32_t, 3>& t) {
  const Vec2 a = s.points[t[0]], b = s.points[t[1]], c = s.points[t[2]];
  return 0.5 * ((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y));
}

bool inAny(const std::vector<std::vector<Vec2>>& contours, Vec2 q) {
  bool in = false;
  for (const auto& c : contours) in = in != containsPoint(c, q);
  return in;
}

// The lung's contours of dicompyler's structure set between z0 and z1 (mm).
ContourStack lungBetween(double z0, double z1) {
  auto lung =
      readRtStructRoi(test::sharedDataDir() / "dicompyler-rtss" / "rtss.dcm", "Lt Lung", nullptr);
  REQUIRE(lung.has_value());
  ContourStack part;
  for (const SliceContours& s : lung->slices)
    if (s.zMm >= z0 && s.zMm <= z1) part.slices.push_back(s);
  return part;
}

StripMesh build(const ContourStack& stack, SurfaceBuilder& b) {
  for (const SliceContours& s : stack.slices) REQUIRE(b.addSlice(s).has_value());
  return compact(b.mesh());
}

}  // namespace

TEST_SUITE("recon") {
  TEST_CASE(
      "the staircase of two crossing squares shares their crossings and covers what one holds") {
    const std::vector<std::vector<Vec2>> lower{square(0, 0, 2)}, upper{square(1, 1, 2)};
    const auto s = staircase(spans(lower), spans(upper));
    REQUIRE(s.has_value());
    CHECK(s->points.size() == 10);  // 4 + 4 corners and the two crossings
    REQUIRE(s->rings.size() == 2);
    CHECK(s->rings[0].size() == 6);
    CHECK(s->rings[1].size() == 6);
    for (std::size_t k = 0; k < 2; ++k) {
      REQUIRE(s->corners[k].size() == 4);
      for (std::size_t i = 1; i < 4; ++i) CHECK(s->corners[k][i] > s->corners[k][i - 1]);
      const std::vector<Vec2>& c = k == 0 ? lower[0] : upper[0];
      for (std::size_t i = 0; i < 4; ++i) {
        const Vec2 p = s->points[s->rings[k][s->corners[k][i]]];
        CHECK(p.x == doctest::Approx(c[i].x));
        CHECK(p.y == doctest::Approx(c[i].y));
      }
    }
    // The crossings (2, 1) and (1, 2) are on both rings, as the same points.
    std::size_t shared = 0;
    for (std::uint32_t a : s->rings[0])
      for (std::uint32_t b : s->rings[1]) shared += a == b ? 1 : 0;
    CHECK(shared == 2);
    // Facing up over the lower square alone (3 mm²), down over the upper alone (3 mm²).
    double up = 0.0, down = 0.0;
    for (const auto& t : s->terrace) {
      const double a = triangleArea(*s, t);
      const Vec2 g{(s->points[t[0]].x + s->points[t[1]].x + s->points[t[2]].x) / 3.0,
                   (s->points[t[0]].y + s->points[t[1]].y + s->points[t[2]].y) / 3.0};
      CHECK(inAny(lower, g) != inAny(upper, g));
      CHECK((a > 0.0) == inAny(lower, g));
      (a > 0.0 ? up : down) += a;
    }
    CHECK(up == doctest::Approx(3.0));
    CHECK(down == doctest::Approx(-3.0));
  }

  TEST_CASE("a staircase leaves no terrace where both slices' outlines are the same") {
    // The same outer circle on both slices, a hole in the upper one: the terrace is the hole's
    // floor alone (material below, none above: facing up), and the outlines share their points.
    const std::vector<std::vector<Vec2>> lower{regular({0, 0}, 5.0, 48)};
    const std::vector<std::vector<Vec2>> upper{regular({0, 0}, 5.0, 48),
                                               regular({0.5, 0}, 2.0, 24, true)};
    const auto s = staircase(spans(lower), spans(upper));
    REQUIRE(s.has_value());
    CHECK(s->points.size() == 48 + 24);
    CHECK(s->rings[0] == s->rings[1]);
    double up = 0.0;
    for (const auto& t : s->terrace) {
      CHECK(triangleArea(*s, t) > 0.0);
      up += triangleArea(*s, t);
    }
    CHECK(up == doctest::Approx(std::abs(signedArea(upper[1]))));
  }

  TEST_CASE("outlines along one line in both slices share their vertices there: walls meet") {
    // As pixel-traced label outlines do: the lower triangle's long edge runs along the line
    // y = 0.8 x; the upper quadrilateral has two vertices on that line as rounded (within
    // 1e-12 mm of it) and leaves it elsewhere. Each outline's ring gets the other's vertices on
    // the shared run, so the walls meet at mid-height on common edges, the terrace has no
    // sliver there, and the step surface neither cracks nor touches itself.
    const double s = 0.617188;  // a voxel, as CGAL's liver
    const std::vector<std::vector<Vec2>> lower{{{0, 0}, {25 * s, 20 * s}, {0, 20 * s}}};
    const Vec2 p1{5 * s, 4 * s + 1e-12}, p2{15 * s, 12 * s - 1e-12};
    const std::vector<std::vector<Vec2>> upper{{p1, p2, {12 * s, 18 * s}, {3 * s, 10 * s}}};
    const auto st = staircase(spans(lower), spans(upper));
    REQUIRE(st.has_value());
    CHECK(st->rings[0].size() == 5);  // the triangle's 3 and the upper's 2 on its edge
    CHECK(st->points.size() == 7);    // the two outlines' 3 + 4 vertices, no new point
    ContourStack stack;
    stack.slices.push_back({0.0, {Polygon{lower[0]}}});
    stack.slices.push_back({1.3333, {Polygon{upper[0]}}});
    SurfaceOptions every;
    every.staircaseEveryStep = true;
    SurfaceBuilder b(every);
    const StripMesh mesh = build(stack, b);
    CHECK(b.staircaseSteps() == 1);
    const MeshStats ms = computeMeshStats(mesh);
    CHECK(ms.isWatertight);
    CHECK(ms.isConsistentlyOriented);
    CHECK(countSelfIntersections(mesh, 0, nullptr) == 0);
  }

  TEST_CASE("random star-shaped outlines: the terrace is exactly what one slice holds alone") {
    // Seeded random stars of 5-40 vertices around nearby centres, a second outer contour on
    // each slice: the terrace's facing-up area minus its facing-down area is the lower
    // material's area minus the upper's, and its whole area their symmetric difference (the
    // two regions' areas less twice their overlap, by Clipper), whatever the crossings.
    std::uint32_t state = 12345;
    auto uniform = [&](double lo, double hi) {
      state = state * 1664525U + 1013904223U;
      return lo + (hi - lo) * static_cast<double>(state >> 8) / 16777216.0;
    };
    auto star = [&](Vec2 c) {
      const int n = 5 + static_cast<int>(uniform(0, 36));
      std::vector<Vec2> p;
      for (int k = 0; k < n; ++k) {
        const double t = 2.0 * M_PI * k / n, r = uniform(2.0, 6.0);
        p.push_back({c.x + r * std::cos(t), c.y + r * std::sin(t)});
      }
      return p;
    };
    for (int trial = 0; trial < 60; ++trial) {
      CAPTURE(trial);
      const std::vector<std::vector<Vec2>> lower{star({uniform(-2, 2), uniform(-2, 2)}),
                                                 star({20, 0})};
      const std::vector<std::vector<Vec2>> upper{star({uniform(-2, 2), uniform(-2, 2)}),
                                                 star({20 + uniform(-3, 3), uniform(-3, 3)})};
      const auto s = staircase(spans(lower), spans(upper));
      REQUIRE(s.has_value());
      double up = 0.0, down = 0.0;
      for (const auto& t : s->terrace)
        (triangleArea(*s, t) > 0.0 ? up : down) += triangleArea(*s, t);
      double areaLower = 0.0, areaUpper = 0.0;
      for (const auto& c : lower) areaLower += signedArea(c);
      for (const auto& c : upper) areaUpper += signedArea(c);
      CHECK(up + down == doctest::Approx(areaLower - areaUpper).epsilon(1e-9).scale(1.0));
      double overlap = 0.0;  // the stars of one slice are 12 mm apart at least: disjoint
      for (const auto& a : lower)
        for (const auto& b : upper) overlap += overlapAreaMm2(a, b);
      // Within 0.01 mm²: Clipper's 0.1 µm grid and the 1e-4 mm merge, times ~100 mm of outline.
      CHECK(std::abs((up - down) - (areaLower + areaUpper - 2.0 * overlap)) < 0.01);
      // Every ring point lies on its own contour.
      for (std::size_t k = 0; k < s->rings.size(); ++k) {
        const std::vector<Vec2>& c = k < lower.size() ? lower[k] : upper[k - lower.size()];
        for (const std::uint32_t id : s->rings[k]) {
          double nearest = 1e9;
          for (std::size_t i = 0; i < c.size(); ++i)
            nearest =
                std::min(nearest, distanceToSegment(s->points[id], c[i], c[(i + 1) % c.size()]));
          CHECK(nearest < 1e-6);
        }
      }
    }
  }

  TEST_CASE("outlines are apart when a vertex of one is further than the limit from the other") {
    // Concentric circles of radius 10 and 4: every vertex of the large one is 6 mm from the
    // small one, every vertex of the small one 6 mm from the large one (either way round).
    const std::vector<Vec2> big = regular({0, 0}, 10.0, 64), small = regular({0, 0}, 4.0, 32);
    const std::vector<std::span<const Vec2>> a{big}, b{small}, both{big, small};
    CHECK(outlinesApart(a, b, 5.0));
    CHECK(outlinesApart(b, a, 5.0));
    CHECK_FALSE(outlinesApart(a, b, 6.1));
    CHECK_FALSE(outlinesApart(both, a, 6.1));
    CHECK_FALSE(outlinesApart(a, a, 0.01));  // the same outline
    // Far apart in the plane (a slice with nothing near): any limit below the distance.
    const std::vector<Vec2> away = regular({500, 0}, 4.0, 32);
    const std::vector<std::span<const Vec2>> c{away};
    CHECK(outlinesApart(c, b, 100.0));
    CHECK_FALSE(outlinesApart(c, b, 1000.0));
  }

  TEST_CASE("a staircase is refused for a contour of two points or with a repeated vertex") {
    const std::vector<std::vector<Vec2>> ok{square(0, 0, 1)};
    const std::vector<std::vector<Vec2>> two{{{0, 0}, {1, 0}}};
    const std::vector<std::vector<Vec2>> repeated{{{0, 0}, {1, 0}, {1, 0}, {0, 1}}};
    CHECK_FALSE(staircase(spans(ok), spans(two)).has_value());
    CHECK_FALSE(staircase(spans(repeated), spans(ok)).has_value());
    CHECK(staircase(spans(ok), spans(ok)).has_value());
  }

  TEST_CASE("a band step whose tiling crosses itself is tiled as a staircase, which does not") {
    // dicompyler's left lung at its base: a crescent (z -77.44) closing into a ring around
    // the diaphragm's dome (z -74.44), its hole over the crescent's bay. The canyon split of
    // the crescent between the ring's outer contour and its hole crossed itself (94 pairs of
    // triangles); so did the 3 -> 1 merge at z -86.44 -> -83.44 (55 pairs) and the step below
    // it (3 pairs).
    struct Window {
      double z0, z1;
      std::size_t steps;
    };
    for (const auto& [z0, z1, steps] : {Window{-80.5, -71.4, 1}, Window{-89.5, -80.4, 2}}) {
      CAPTURE(z0);
      const ContourStack part = lungBetween(z0, z1);
      REQUIRE(part.slices.size() == 4);
      // Only the crossing rule: steps whose sections lie far apart, or whose tiling strays
      // from the staircase, are not staircases here.
      SurfaceOptions on;
      on.staircaseGapPerSpacing = 0.0;
      on.staircaseDeviationPerSpacing = 0.0;
      SurfaceOptions off = on;
      off.staircaseWhereCrossing = false;
      SurfaceBuilder plain(off), stair(on);
      const StripMesh before = build(part, plain);
      const StripMesh after = build(part, stair);
      CHECK(countSelfIntersections(before, 0, nullptr) > 0);
      CHECK(plain.staircaseSteps() == 0);
      CHECK(stair.staircaseSteps() == steps);
      const MeshStats st = computeMeshStats(after);
      CHECK(st.isWatertight);
      CHECK(st.isConsistentlyOriented);
      CHECK(countSelfIntersections(after, 0, nullptr) == 0);
      CHECK(resliceError(after, part).maxMm <= 0.3 + 1e-4);
      // Volume: each section held half a spacing up and down, as the contours' own estimate.
      CHECK(st.volumeMl == doctest::Approx(computeMeshStats(before).volumeMl).epsilon(0.03));
    }
  }

  TEST_CASE("a staircase step is made again when a slice next to it is replaced") {
    const ContourStack part = lungBetween(-80.5, -71.4);
    REQUIRE(part.slices.size() == 4);
    SurfaceOptions crossingOnly;  // the gap rule would make the ring's step a staircase too
    crossingOnly.staircaseGapPerSpacing = 0.0;
    crossingOnly.staircaseDeviationPerSpacing = 0.0;  // and so would the deviation rule
    SurfaceBuilder builder(crossingOnly);
    StripMesh mirror;
    for (const SliceContours& s : part.slices)
      test::checkDeltaMirrors(mirror, builder.addSlice(s), builder.mesh());
    const std::size_t steps = builder.staircaseSteps();
    CHECK(steps == 1);
    // The crescent replaced by itself: the same staircase again, mirrored by the delta.
    test::checkDeltaMirrors(mirror, builder.replaceSlice(1, part.slices[1]), builder.mesh());
    CHECK(builder.staircaseSteps() == steps);
    // The ring replaced by the crescent's twin: the step is one band between alike sections.
    SliceContours twin = part.slices[1];
    twin.zMm = part.slices[2].zMm;
    test::checkDeltaMirrors(mirror, builder.replaceSlice(2, twin), builder.mesh());
    CHECK(builder.staircaseSteps() == 0);
    const MeshStats st = computeMeshStats(builder.mesh());
    CHECK(st.isWatertight);
    CHECK(st.isConsistentlyOriented);
    CHECK(countSelfIntersections(builder.mesh(), 0, nullptr) == 0);
  }
}
