// The half-way section of a band whose two contours differ much in shape (detail/mid_section),
// and the surface tiled through it.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "recon/contour_ops.hpp"
#include "recon/detail/mid_section.hpp"
#include "recon/detail/segment_grid.hpp"
#include "recon/metrics.hpp"
#include "recon/reslice.hpp"
#include "recon/surface_builder.hpp"
#include "support/surface_checks.hpp"

using namespace contessa;
using namespace contessa::recon;

namespace {

std::vector<Vec2> circle(Vec2 c, double r, int n = 96) {
  std::vector<Vec2> p;
  for (int k = 0; k < n; ++k) {
    const double t = 2.0 * M_PI * k / n;
    p.push_back({c.x + r * std::cos(t), c.y + r * std::sin(t)});
  }
  return p;
}

// A disc of radius 10 with a finger 2 mm wide reaching to x = 16 (a lobe that ends between two
// slices), counter-clockwise.
std::vector<Vec2> discWithFinger() {
  std::vector<Vec2> p;
  const int n = 96;
  for (int k = 0; k < n; ++k) {
    const double t = 2.0 * M_PI * k / n;
    if (k == 1) {  // the finger, y from 0.1 to 2.1, in place of the circle's points there
      p.push_back({9.99, 0.1});
      p.push_back({16.0, 0.1});
      p.push_back({16.0, 2.1});
      p.push_back({9.9, 2.1});
      continue;
    }
    if (k > 1 && std::sin(t) > 0.0 && 10.0 * std::sin(t) < 2.2 && std::cos(t) > 0.0) {
      continue;  // under the finger
    }
    p.push_back({10.0 * std::cos(t), 10.0 * std::sin(t)});
  }
  return p;
}

// A five-pointed star (reflex and convex corners), counter-clockwise.
std::vector<Vec2> star() {
  std::vector<Vec2> p;
  for (int k = 0; k < 10; ++k) {
    const double t = 2.0 * M_PI * k / 10.0, r = k % 2 == 0 ? 12.0 : 5.0;
    p.push_back({r * std::cos(t), r * std::sin(t)});
  }
  return p;
}

double nearestOnBoundary(Vec2 q, std::span<const Vec2> poly) {
  double best = INFINITY;
  for (std::size_t i = 0; i < poly.size(); ++i)
    best = std::min(best, distanceToSegment(q, poly[i], poly[(i + 1) % poly.size()]));
  return best;
}

double maxX(std::span<const Vec2> p) {
  double m = -INFINITY;
  for (const Vec2& q : p) m = std::max(m, q.x);
  return m;
}

}  // namespace

TEST_SUITE("recon") {
  TEST_CASE("the half-way section of two discs is the disc half-way between them") {
    const auto a = circle({0, 0}, 10.0), b = circle({3, 0}, 6.0);
    CHECK_FALSE(detail::shapesDiffer(a, b, 0.05));  // same shape, moved and scaled
    std::vector<Vec2> mid;
    REQUIRE(detail::midSection(a, b, 0.3, mid, true));
    CHECK(signedArea(mid) > 0.0);
    for (const Vec2& q : mid)
      CHECK(length(q - Vec2{1.5, 0.0}) == doctest::Approx(8.0).epsilon(0.01));
    // Holes (clockwise) give a clockwise section.
    std::vector<Vec2> ha(a.rbegin(), a.rend()), hb(b.rbegin(), b.rend());
    REQUIRE(detail::midSection(ha, hb, 0.3, mid, true));
    CHECK(signedArea(mid) < 0.0);
    // In place (no alignment): the zero set of the mean of the two distances as they lie.
    // On the line through the centres it runs from -6.5 to 9.5 (|x| - 10 = -(|x - 3| - 6)).
    REQUIRE(detail::midSection(a, b, 0.3, mid, false));
    double lo = INFINITY, hi = -INFINITY;
    for (const Vec2& q : mid) lo = std::min(lo, q.x), hi = std::max(hi, q.x);
    CHECK(lo == doctest::Approx(-6.5).epsilon(0.01));
    CHECK(hi == doctest::Approx(9.5).epsilon(0.01));
  }

  TEST_CASE("the half-way section of a contour and itself is that contour, corners and all") {
    // The signed distances come from the nearest edge or corner (the grid's nearest segment);
    // a wrong sign at a convex or a reflex corner would show as a loop or a bulge there.
    // A repeated point (a zero-length edge at a tip and at a notch) takes the winding-number
    // fallback where it is the nearest corner.
    for (const bool isHole : {false, true}) {
      for (const bool hasRepeat : {false, true}) {
        CAPTURE(isHole);
        CAPTURE(hasRepeat);
        auto s = star();
        if (hasRepeat) {
          const Vec2 notch = s[3], tip = s[0];
          s.insert(s.begin() + 3, notch);
          s.insert(s.begin(), tip);
        }
        if (isHole) std::reverse(s.begin(), s.end());
        std::vector<Vec2> mid;
        REQUIRE(detail::midSection(s, s, 0.1, mid, false));
        CHECK((signedArea(mid) > 0.0) == !isHole);
        CHECK(std::abs(signedArea(mid)) == doctest::Approx(std::abs(signedArea(s))).epsilon(0.01));
        for (const Vec2& q : mid) CHECK(nearestOnBoundary(q, s) < 0.1);
        for (const Vec2& q : s) CHECK(nearestOnBoundary(q, mid) < 0.1);
      }
    }
  }

  TEST_CASE("the segment grid names the nearest segment") {
    const auto s = star();
    std::vector<Segment2> segs;
    for (std::size_t i = 0; i < s.size(); ++i) segs.push_back({s[i], s[(i + 1) % s.size()]});
    const detail::SegmentGrid grid(segs);
    for (int i = -40; i <= 40; ++i) {
      for (int j = -40; j <= 40; ++j) {
        const Vec2 q{0.7 * i, 0.7 * j};
        const auto n = grid.nearestSegment(q);
        REQUIRE(n.index < segs.size());
        CHECK(n.distance == doctest::Approx(nearestOnBoundary(q, s)).epsilon(1e-12));
        CHECK(distanceToSegment(q, segs[n.index].a, segs[n.index].b) == n.distance);
      }
    }
    CHECK(std::isinf(detail::SegmentGrid({}).nearestSegment({0, 0}).distance));
  }

  TEST_CASE("a finger that ends between two slices is half as long half-way") {
    const auto a = discWithFinger(), b = circle({0, 0}, 10.0);
    CHECK(detail::shapesDiffer(a, b, 5.0));
    CHECK_FALSE(detail::shapesDiffer(a, b, 6.5));  // the finger reaches 6 mm beyond the disc
    std::vector<Vec2> mid;
    REQUIRE(detail::midSection(a, b, 0.3, mid, false));
    // Inside the finger (half-width 1) the mean of the distances -1 and (x - 10) is 0 at x = 11.
    CHECK(maxX(mid) == doctest::Approx(11.0).epsilon(0.01));
    // Two thin bars crossing: half-way there is next to nothing (no loop of 4 pixels), so no
    // section (the caller tiles the band directly).
    const std::vector<Vec2> across{{-10, -0.2}, {10, -0.2}, {10, 0.2}, {-10, 0.2}},
        along{{-0.2, -10}, {0.2, -10}, {0.2, 10}, {-0.2, 10}};
    CHECK_FALSE(detail::midSection(across, along, 0.3, mid, false));
  }

  TEST_CASE("a lobe that ends between the slices: the section in place keeps what both share") {
    // A square with a slot in its top (x from -1 to 1, down to y = 4) in both slices, and a
    // lobe on its right (x from 10 to 20, |y| < 4) in the lower one only. The lobe moves the
    // lower contour's centroid about 2.6 mm to the right: aligning the centroids would move the
    // slot of one slice off the other's, and the mean of the distances fills it in (its floor
    // at y = 9.8 half-way). In place the slot stays whole and the lobe ends at x = 14, where
    // its half-width (4) equals the distance from the square (x - 10).
    const std::vector<Vec2> b{{-10, -10}, {10, -10}, {10, 10}, {1, 10},
                              {1, 4},     {-1, 4},   {-1, 10}, {-10, 10}};
    std::vector<Vec2> a = b;
    a.insert(a.begin() + 2, {{10, -4}, {20, -4}, {20, 4}, {10, 4}});
    CHECK(detail::shapesDiffer(a, b, 3.0));
    auto slotFloor = [](std::span<const Vec2> mid) {
      double y = INFINITY;
      for (const Vec2& q : mid)
        if (std::abs(q.x) < 0.5 && q.y > 0.0) y = std::min(y, q.y);
      return y;
    };
    std::vector<Vec2> mid;
    REQUIRE(detail::midSection(a, b, 0.1, mid, false));
    CHECK(slotFloor(mid) == doctest::Approx(4.0).epsilon(0.01));
    CHECK_FALSE(containsPoint(mid, Vec2{0.0, 7.0}));
    CHECK(maxX(mid) == doctest::Approx(14.0).epsilon(0.01));
    REQUIRE(detail::midSection(a, b, 0.1, mid, true));
    CHECK(slotFloor(mid) > 9.0);  // measured 9.78
    CHECK(containsPoint(mid, Vec2{0.0, 7.0}));
  }

  TEST_CASE(
      "a band whose lobe ends between the slices keeps the slot both share half-way; where they "
      "hold a hole, the centroids are aligned") {
    // The square with its slot, and the lobe on the lower slice only (the test above), one
    // spacing apart; then the same with a small hole in both squares (a hole band of its own).
    const std::vector<Vec2> b{{-10, -10}, {10, -10}, {10, 10}, {1, 10},
                              {1, 4},     {-1, 4},   {-1, 10}, {-10, 10}};
    std::vector<Vec2> a = b;
    a.insert(a.begin() + 2, {{10, -4}, {20, -4}, {20, 4}, {10, 4}});
    const std::vector<Vec2> hole{{-6, -6}, {-6, -4}, {-4, -4}, {-4, -6}};  // clockwise
    for (const bool withHole : {false, true}) {
      CAPTURE(withHole);
      ContourStack stack;
      stack.slices.push_back({0.0, {Polygon{a}}});
      stack.slices.push_back({1.0, {Polygon{b}}});
      if (withHole)
        for (SliceContours& s : stack.slices) s.contours.push_back(Polygon{hole});
      SurfaceOptions options;
      options.staircaseGapPerSpacing = 0.0;  // the lobe reaches 10 spacings beyond the square
      SurfaceBuilder builder(options);
      for (const auto& s : stack.slices) REQUIRE(builder.addSlice(s).has_value());
      // With the hole: a ring whose end lids keep it open, genus 1.
      test::checkSurfaceGuarantees(builder.mesh(), stack, 0.3,
                                   withHole ? test::Topology{0, 1} : test::Topology{});
      // Half-way up, the outer cut: the slot open in place (the slot's floor at y = 4), filled
      // in with the centroids aligned (the hole's case); the lobe ends near x = 14 or 15.
      std::vector<Vec2> outer;
      for (const CutPolyline& c : cutMeshPolylinesAtZ(builder.mesh(), 0.5))
        if (std::abs(signedArea(c.points)) > std::abs(signedArea(outer))) outer = c.points;
      REQUIRE(outer.size() >= 3);
      CHECK(containsPoint(outer, Vec2{0.0, 7.0}) == withHole);
      CHECK(containsPoint(outer, Vec2{0.0, 2.0}));
      CHECK(maxX(outer) > 13.5);
      CHECK(maxX(outer) < 15.5);
    }
  }

  TEST_CASE("a band whose contours differ much is tiled through its half-way section") {
    ContourStack stack;
    for (int k = 0; k < 3; ++k) {
      SliceContours s{1.0 * k, {}};
      s.contours.push_back(Polygon{k == 1 ? discWithFinger() : circle({0, 0}, 10.0)});
      stack.slices.push_back(s);
    }
    // The half-way section itself: the finger's tip lies 6 spacings from the disc, so the
    // gap staircase (staircaseGapPerSpacing) is turned off here.
    SurfaceOptions options;
    options.staircaseGapPerSpacing = 0.0;
    SurfaceBuilder builder(options);
    for (const auto& s : stack.slices) REQUIRE(builder.addSlice(s).has_value());
    test::checkSurfaceGuarantees(builder.mesh(), stack, 0.3);
    // The cut half-way up each band is the half-way section: the finger reaches x = 11 there
    // (tiled directly, the triangles from its tip at x = 16 to the disc would reach x = 13).
    // The section's tip is a right-angled corner (x = 11 - |y - 1.1|), traced on the
    // tolerance's 0.3 mm grid and tessellated within it: 10.60 measured (within 0.33 of 11
    // when the centroids were aligned).
    for (const double z : {0.5, 1.5}) {
      CAPTURE(z);
      double reach = -INFINITY;
      for (const CutPolyline& c : cutMeshPolylinesAtZ(builder.mesh(), z))
        reach = std::max(reach, maxX(c.points));
      CHECK(reach > 11.0 - 2.0 * options.toleranceMm);
      CHECK(reach < 11.0 + options.toleranceMm);
    }
    // Still incremental: replacing the finger's slice touches only its bands and equals
    // rebuilding.
    SliceContours moved = stack.slices[1];
    for (Vec2& p : moved.contours[0].points) p = p + Vec2{0.5, 0.0};
    StripMesh mirror = builder.mesh();
    test::checkDeltaMirrors(mirror, builder.replaceSlice(1, moved), builder.mesh());
    ContourStack edited = stack;
    edited.slices[1] = moved;
    test::checkSurfaceGuarantees(builder.mesh(), edited, 0.3);
    SurfaceBuilder rebuilt(options);
    for (const auto& s : edited.slices) REQUIRE(rebuilt.addSlice(s).has_value());
    CHECK(computeMeshStats(builder.mesh()).triangles == computeMeshStats(rebuilt.mesh()).triangles);
    CHECK(computeMeshStats(builder.mesh()).volumeMl ==
          doctest::Approx(computeMeshStats(rebuilt.mesh()).volumeMl).epsilon(1e-9));
  }
}
