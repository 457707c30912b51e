// Shallow concavities filled: a bite into a section is closed by its hull's chord, a deep
// concavity (a deep bite, a branch's waist), straight runs, holes and the parts around them
// stay, and no fill reaches another contour of the slice.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "recon/contour_ops.hpp"
#include "recon/segment_concavity.hpp"

using namespace contessa::recon;

namespace {

// A disc of `radius` mm about `centre` (128 points, counter-clockwise unless `cw`) whose
// radius dips by `biteDepth` mm over the rays within `biteHalfAngle` radians of -y (the
// bottom), as a cosine bump.
Polygon bitten(Vec2 centre, double radius, double biteDepth, double biteHalfAngle,
               bool cw = false) {
  Polygon p;
  for (int k = 0; k < 128; ++k) {
    const double t = 2.0 * std::numbers::pi * (cw ? -k : k) / 128.0;
    double off = std::remainder(t + std::numbers::pi / 2.0, 2.0 * std::numbers::pi);
    double r = radius;
    if (std::abs(off) < biteHalfAngle)
      r -= biteDepth * 0.5 * (1.0 + std::cos(std::numbers::pi * off / biteHalfAngle));
    p.points.push_back(centre + Vec2{std::cos(t), std::sin(t)} * r);
  }
  return p;
}

// Two discs of `radius` joined by a waist: the union's radius about the middle, per ray.
Polygon peanut(double radius, double apart) {
  Polygon p;
  for (int k = 0; k < 256; ++k) {
    const double t = 2.0 * std::numbers::pi * k / 256.0;
    const Vec2 u{std::cos(t), std::sin(t)};
    // farthest point of either disc along u from the origin
    double r = 0.0;
    for (const double cx : {-apart / 2.0, apart / 2.0}) {
      const double b = u.x * cx, c = cx * cx - radius * radius;
      const double disc = b * b - c;
      if (disc >= 0.0) r = std::max(r, b + std::sqrt(disc));
    }
    p.points.push_back(u * r);
  }
  return p;
}

double area(const Polygon& p) { return std::abs(signedArea(p.points)); }

bool isConvexEitherWay(std::vector<Vec2> pts) {
  if (signedArea(pts) < 0.0) std::reverse(pts.begin(), pts.end());
  return isConvex(pts);
}

}  // namespace

TEST_SUITE("segment concavity") {
  TEST_CASE("a shallow bite is filled by the chord; points on the hull and orientation stay") {
    for (const bool cw : {false, true}) {
      CAPTURE(cw);
      std::vector<SliceContours> slices(1);
      slices[0].zMm = 3.0;
      const Polygon before = bitten({10.0, -4.0}, 4.0, 1.2, 0.6, cw);
      slices[0].contours = {before};
      fillShallowConcavities(slices, 0.05);
      const Polygon& after = slices[0].contours[0];
      MESSAGE("area ", area(before), " -> ", area(after));
      CHECK(area(after) > area(before) * 1.01);
      CHECK(area(after) <= area(before) * 1.05);
      CHECK((signedArea(after.points) > 0.0) == !cw);
      CHECK(isConvexEitherWay(after.points));
      CHECK(!findSelfCrossing(after.points).has_value());
      CHECK(slices[0].zMm == 3.0);
      // The upper part of the disc (no bite) keeps its own points.
      std::size_t upper = 0, kept = 0;
      for (const Vec2 q : before.points) {
        if (q.y > -4.0 + 1.0) {
          ++upper;
          for (const Vec2 r : after.points) kept += (r.x == q.x && r.y == q.y) ? 1 : 0;
        }
      }
      CHECK(upper >= 50);
      CHECK(kept == upper);
      // The chord is sampled about as finely as the contour (128 points, 0.2 mm apart).
      CHECK(after.points.size() >= before.points.size() - 10);
    }
  }

  TEST_CASE("a bite deeper than the share, a branch's waist and share 0 are left alone") {
    std::vector<SliceContours> slices(1);
    const Polygon deep = bitten({0.0, 0.0}, 4.0, 3.5, 0.8);
    const Polygon waist = peanut(3.0, 5.6);
    for (const Polygon* p : {&deep, &waist}) {
      std::vector<SliceContours> alone(1);
      alone[0].contours = {*p};
      fillShallowConcavities(alone, 1.0);  // any share: the hull itself
      MESSAGE("hull over area ", area(alone[0].contours[0]) / area(*p));
      CHECK(area(alone[0].contours[0]) > 1.08 * area(*p));
    }
    slices[0].contours = {deep};
    fillShallowConcavities(slices, 0.05);
    CHECK(slices[0].contours[0] == deep);
    slices[0].contours = {waist};
    fillShallowConcavities(slices, 0.05);
    CHECK(slices[0].contours[0] == waist);
    const Polygon shallow = bitten({0.0, 0.0}, 4.0, 1.2, 0.6);
    slices[0].contours = {shallow};
    fillShallowConcavities(slices, 0.0);
    CHECK(slices[0].contours[0] == shallow);
    fillShallowConcavities(slices, std::nan(""));
    CHECK(slices[0].contours[0] == shallow);
  }

  TEST_CASE("holes, the parts around them, and fills that would reach another part stay") {
    const Polygon outer = bitten({0.0, 0.0}, 6.0, 1.0, 0.5);
    const Polygon hole = bitten({0.0, 1.0}, 2.0, 0.5, 0.6, true);
    std::vector<SliceContours> slices(2);
    slices[0].contours = {outer, hole};
    // A small part sitting in the bite's pocket, between the hull's chord (tangent to the
    // disc beyond the bite, about y = -5.4 at x = 0) and the bitten boundary (y = -5 there).
    Polygon speck;
    for (const Vec2 q : {Vec2{-0.1, -5.2}, Vec2{0.1, -5.2}, Vec2{0.1, -5.06}, Vec2{-0.1, -5.06}})
      speck.points.push_back(q);
    slices[1].contours = {outer, speck};
    fillShallowConcavities(slices, 0.05);
    CHECK(slices[0].contours[0] == outer);
    CHECK(slices[0].contours[1] == hole);
    CHECK(slices[1].contours[0] == outer);
    CHECK(slices[1].contours[1] == speck);
    // Alone, the same outer contour is filled.
    std::vector<SliceContours> alone(1);
    alone[0].contours = {outer};
    fillShallowConcavities(alone, 0.05);
    CHECK(area(alone[0].contours[0]) > area(outer));
  }

  TEST_CASE("straight runs stay as they are; two parts of one slice are filled each") {
    // A 4 x 2 mm rectangle sampled every 0.5 mm along its sides: its own hull, nothing moves.
    Polygon box;
    for (int k = 0; k < 8; ++k) box.points.push_back({0.5 * k, 0.0});
    for (int k = 0; k < 4; ++k) box.points.push_back({4.0, 0.5 * k});
    for (int k = 8; k > 0; --k) box.points.push_back({0.5 * k, 2.0});
    for (int k = 4; k > 0; --k) box.points.push_back({0.0, 0.5 * k});
    std::vector<SliceContours> slices(1);
    slices[0].contours = {box};
    fillShallowConcavities(slices, 0.05);
    CHECK(slices[0].contours[0] == box);
    // Two bitten discs side by side, one clockwise: both filled, neither reaching the other.
    const Polygon left = bitten({-6.0, 0.0}, 4.0, 1.2, 0.6);
    const Polygon right = bitten({6.0, 0.0}, 4.0, 1.2, 0.6, true);
    slices[0].contours = {left, right};
    fillShallowConcavities(slices, 0.05);
    CHECK(area(slices[0].contours[0]) > area(left) * 1.01);
    CHECK(area(slices[0].contours[1]) > area(right) * 1.01);
    CHECK(signedArea(slices[0].contours[1].points) < 0.0);
  }

  TEST_CASE("degenerate contours pass through") {
    std::vector<SliceContours> slices(1);
    slices[0].contours = {Polygon{{{0.0, 0.0}, {1.0, 0.0}}}, Polygon{},
                          Polygon{{{0.0, 0.0}, {1.0, 1.0}, {2.0, 2.0}}}};
    const auto before = slices[0].contours;
    fillShallowConcavities(slices, 0.05);
    CHECK(slices[0].contours == before);
  }
}
