// Region overlap: Dice and boundary distances of known polygons.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "recon/region_overlap.hpp"

using namespace contessa::recon;

namespace {
Polygon square(double x0, double y0, double side, bool cw = false) {
  Polygon p{{{x0, y0}, {x0 + side, y0}, {x0 + side, y0 + side}, {x0, y0 + side}}};
  if (cw) std::reverse(p.points.begin(), p.points.end());
  return p;
}
}  // namespace

TEST_SUITE("recon") {
  TEST_CASE(
      "two squares overlapping by half have Dice 0.5 and boundaries up to half a side apart") {
    const SliceContours a{0.0, {square(0, 0, 10)}}, b{0.0, {square(5, 0, 10)}};
    const RegionOverlap r = regionOverlap(a, b);
    CHECK(r.areaAMm2 == doctest::Approx(100.0));
    CHECK(r.intersectionMm2 == doctest::Approx(50.0));
    CHECK(r.dice == doctest::Approx(0.5));
    CHECK(r.maxBoundaryMm == doctest::Approx(5.0));
  }

  TEST_CASE("holes are empty whatever the orientation of the contours") {
    const SliceContours ring{0.0, {square(0, 0, 10), square(2, 2, 6)}};  // same orientation
    const SliceContours full{0.0, {square(0, 0, 10)}};
    const RegionOverlap r = regionOverlap(ring, full);
    CHECK(r.areaAMm2 == doctest::Approx(64.0));
    CHECK(r.dice == doctest::Approx(2.0 * 64.0 / 164.0));
    CHECK(regionOverlap(ring, SliceContours{0.0, {square(0, 0, 10, true), square(2, 2, 6)}}).dice ==
          doctest::Approx(1.0));
  }

  TEST_CASE("empty against empty agrees fully; empty against something is infinitely far") {
    CHECK(regionOverlap(SliceContours{}, SliceContours{}).dice == doctest::Approx(1.0));
    const RegionOverlap r = regionOverlap(SliceContours{0.0, {square(0, 0, 1)}}, SliceContours{});
    CHECK(r.dice == doctest::Approx(0.0));
    CHECK(std::isinf(r.maxBoundaryMm));
  }
}
