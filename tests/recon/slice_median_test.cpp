// The median across slices: spurs and notches of one or two slices go, steady change and
// drift stay, splits, merges and holes are left alone, results never overlap.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "recon/contour_ops.hpp"
#include "recon/region_overlap.hpp"
#include "recon/slice_median.hpp"

using namespace contessa::recon;

namespace {

// A disc of `radius` about `centre` (64 points, counter-clockwise unless `cw`).
Polygon disc(Vec2 centre, double radius, bool cw = false) {
  Polygon p;
  for (int k = 0; k < 64; ++k) {
    const double t = 2.0 * std::numbers::pi * (cw ? -k : k) / 64.0;
    p.points.push_back(centre + Vec2{std::cos(t), std::sin(t)} * radius);
  }
  return p;
}

// A disc with a spur: a 1 mm wide, `length` mm long finger sticking out along +x.
Polygon spurred(Vec2 centre, double radius, double length) {
  Polygon p;
  const double half = std::asin(0.5 / radius);
  p.points.push_back(centre + Vec2{radius + length, -0.5});
  p.points.push_back(centre + Vec2{radius + length, 0.5});
  for (int k = 0; k <= 60; ++k) {
    const double t = half + (2.0 * std::numbers::pi - 2.0 * half) * k / 60.0;
    p.points.push_back(centre + Vec2{std::cos(t), std::sin(t)} * radius);
  }
  return p;
}

std::vector<SliceContours> stackOf(std::size_t n, double spacing) {
  std::vector<SliceContours> s(n);
  for (std::size_t k = 0; k < n; ++k) s[k].zMm = spacing * static_cast<double>(k);
  return s;
}

double dice(const SliceContours& a, const SliceContours& b) {
  return regionOverlap(a, b, 0.1).dice;
}

}  // namespace

TEST_SUITE("recon") {
  TEST_CASE(
      "a spur on one slice and a notch on two are taken out; the other slices stay as they are") {
    auto s = stackOf(14, 1.0);
    for (auto& sl : s) sl.contours = {disc({0, 0}, 5.0)};
    s[4].contours = {spurred({0, 0}, 5.0, 4.0)};  // 4 mm spur, one slice
    s[9].contours = {disc({0, 0}, 3.5)};          // a bite lasting two slices
    s[10].contours = {disc({0, 0}, 3.5)};
    const auto before = s;
    medianAcrossSlices(s);
    const SliceContours plain{4.0, {disc({0, 0}, 5.0)}};
    CHECK(dice(s[4], plain) > 0.999);
    CHECK(regionOverlap(s[4], plain, 0.1).maxBoundaryMm < 0.01);
    CHECK(dice(s[9], plain) > 0.999);  // the bite: two of five slices
    CHECK(dice(s[10], plain) > 0.999);
    CHECK(dice(s[13], before[13]) == doctest::Approx(1.0));  // the last slice: no window
    CHECK(dice(before[4], plain) < 0.98);
    CHECK(dice(s[0], before[0]) == doctest::Approx(1.0));
    CHECK(s[0].zMm == doctest::Approx(0.0));
    CHECK(s[4].zMm == doctest::Approx(4.0));
  }

  TEST_CASE("a window of one slice each side leaves a change lasting two slices") {
    auto s = stackOf(7, 1.0);
    for (auto& sl : s) sl.contours = {disc({0, 0}, 5.0)};
    s[3].contours = {disc({0, 0}, 3.5)};
    s[4].contours = {disc({0, 0}, 3.5)};
    SliceMedianOptions narrow;
    narrow.halfWindow = 1;
    medianAcrossSlices(s, narrow);
    CHECK(std::abs(signedArea(s[3].contours[0].points)) ==
          doctest::Approx(std::abs(signedArea(disc({0, 0}, 3.5).points))).epsilon(1e-3));
  }

  TEST_CASE("steady growth and sideways drift are their own median") {
    auto s = stackOf(9, 1.0);
    for (std::size_t k = 0; k < s.size(); ++k) {
      s[k].contours = {disc({0.8 * static_cast<double>(k), -0.3 * static_cast<double>(k)},
                            3.0 + 0.4 * static_cast<double>(k), k % 2 == 1)};
    }
    const auto before = s;
    medianAcrossSlices(s);
    for (std::size_t k = 0; k < s.size(); ++k) {
      CAPTURE(k);
      REQUIRE(s[k].contours.size() == 1);
      CHECK(dice(s[k], before[k]) > 0.998);
    }
  }

  TEST_CASE(
      "a spur next to a split goes, the branches stay apart; a hole and a slice alone are left "
      "alone") {
    auto s = stackOf(7, 1.0);
    for (std::size_t k = 0; k < 3; ++k) s[k].contours = {disc({0, 0}, 6.0)};
    for (std::size_t k = 3; k < 7; ++k) s[k].contours = {disc({-3.5, 0}, 2.5), disc({3.5, 0}, 2.5)};
    s[2].contours = {spurred({0, 0}, 6.0, 3.0)};  // the slice before the split
    const auto before = s;
    medianAcrossSlices(s);
    // Slice 2's window (slices 0..4) follows the part through its split: both branches join
    // the group, and the spur, on one slice of five, goes.
    REQUIRE(s[2].contours.size() == 1);
    CHECK(dice(s[2], SliceContours{2.0, {disc({0, 0}, 6.0)}}) > 0.995);
    // The first slice past the split: the gap between the branches is on two slices of five
    // (the trunk's), so it stays open; the branches are as they were.
    REQUIRE(s[3].contours.size() == 2);
    CHECK(dice(s[3], before[3]) > 0.99);  // the spur pulls the drift line a little
    REQUIRE(s[4].contours.size() == 2);
    CHECK(dice(s[4], before[4]) > 0.99);

    auto ring = stackOf(5, 1.0);
    for (auto& sl : ring) sl.contours = {disc({0, 0}, 6.0), disc({0, 0}, 2.0)};
    ring[2].contours = {spurred({0, 0}, 6.0, 3.0), disc({0, 0}, 2.0)};
    const auto ringBefore = ring;
    medianAcrossSlices(ring);
    CHECK(dice(ring[2], ringBefore[2]) == doctest::Approx(1.0));  // nested: not filtered

    std::vector<SliceContours> one{{0.0, {spurred({0, 0}, 5.0, 3.0)}}};
    medianAcrossSlices(one);
    CHECK(one[0].contours[0].points.size() == 63);
  }

  TEST_CASE("slices without contours are stepped over; a window of 0 changes nothing") {
    auto s = stackOf(6, 1.0);
    for (auto& sl : s) sl.contours = {disc({0, 0}, 5.0)};
    s[2].contours.clear();  // the target lost on one frame
    s[3].contours = {spurred({0, 0}, 5.0, 4.0)};
    auto off = s;
    medianAcrossSlices(off, SliceMedianOptions{0, 2.0});
    CHECK(dice(off[3], s[3]) == doctest::Approx(1.0));
    medianAcrossSlices(s);
    CHECK(s[2].contours.empty());
    CHECK(dice(s[3], SliceContours{3.0, {disc({0, 0}, 5.0)}}) > 0.999);
  }

  TEST_CASE("parts whose medians would overlap keep their slice as it was") {
    // Two parts 0.4 mm apart that each drift towards the other on the neighbouring slices:
    // centroid-aligned, the medians keep their own slice's gap, but a spur bridging them on
    // one slice must not come back as two overlapping loops either way.
    auto s = stackOf(5, 1.0);
    for (auto& sl : s) sl.contours = {disc({-3.2, 0}, 3.0), disc({3.2, 0}, 3.0)};
    s[2].contours = {disc({-3.2, 0}, 3.0), spurred({3.2, 0}, 3.0, 0.1)};
    medianAcrossSlices(s);
    REQUIRE(s[2].contours.size() == 2);
    const RegionOverlap between = regionOverlap(SliceContours{0.0, {s[2].contours[0]}},
                                                SliceContours{0.0, {s[2].contours[1]}}, 0.1);
    CHECK(between.intersectionMm2 == doctest::Approx(0.0));
  }

  TEST_CASE("bad coordinates leave the slice as it is") {
    auto s = stackOf(5, 1.0);
    for (auto& sl : s) sl.contours = {disc({0, 0}, 5.0)};
    s[2].contours = {spurred({0, 0}, 5.0, 4.0)};
    s[2].contours[0].points[3].x = std::nan("");
    const auto before = s;
    medianAcrossSlices(s);
    CHECK(s[2].contours[0].points.size() == before[2].contours[0].points.size());
    CHECK(std::isnan(s[2].contours[0].points[3].x));
  }
}
