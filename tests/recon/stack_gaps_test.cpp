// Gaps in a sweep (frames without contours between frames with them) and in a stack (slices
// much further apart than its spacing): recon/stack_gaps.hpp.
#include <doctest/doctest.h>

#include <limits>
#include <vector>

#include "recon/stack_gaps.hpp"

using namespace contessa::recon;

namespace {

// A slice at z with one square contour, or none.
SliceContours sliceAt(double zMm, bool withContour) {
  SliceContours s;
  s.zMm = zMm;
  if (withContour) s.contours.push_back(Polygon{{{0, 0}, {1, 0}, {1, 1}, {0, 1}}});
  return s;
}

// Slices at z = 0, 1, 2, ... with a contour where `pattern` holds '#', none where '.'.
std::vector<SliceContours> sweepOf(const char* pattern) {
  std::vector<SliceContours> slices;
  for (const char* p = pattern; *p != '\0'; ++p)
    slices.push_back(sliceAt(static_cast<double>(p - pattern), *p == '#'));
  return slices;
}

ContourStack stackAt(std::vector<double> zs) {
  ContourStack s;
  for (const double z : zs) s.slices.push_back(sliceAt(z, true));
  return s;
}

}  // namespace

TEST_SUITE("recon") {
  TEST_CASE("empty runs within a sweep are those between slices with contours, not its ends") {
    CHECK(emptyRunsWithin(sweepOf("")).empty());
    CHECK(emptyRunsWithin(sweepOf("....")).empty());
    CHECK(emptyRunsWithin(sweepOf("..####..")).empty());
    CHECK(emptyRunsWithin(sweepOf("#")).empty());
    CHECK(emptyRunsWithin(sweepOf("#.#")) == std::vector<IndexRun>{{1, 1}});
    CHECK(emptyRunsWithin(sweepOf("..##...#.##..")) == std::vector<IndexRun>{{4, 6}, {8, 8}});
    CHECK(emptyRunsWithin(sweepOf("#.....#")) == std::vector<IndexRun>{{1, 5}});
  }

  TEST_CASE("spacing gaps are steps at least the factor times the stack's lower-median step") {
    // Even spacing: none; one slice missing (a step of 2): that step, with the spacing.
    CHECK(spacingGaps(stackAt({0, 2.5, 5, 7.5, 10})).empty());
    const std::vector<SpacingGap> missing = spacingGaps(stackAt({0, 2.5, 5, 10, 12.5}));
    REQUIRE(missing.size() == 1);
    CHECK(missing[0].lower == 2);
    CHECK(missing[0].gapMm == doctest::Approx(5.0));
    CHECK(missing[0].typicalMm == doctest::Approx(2.5));
    // A free-hand sweep's uneven steps (up to 1.7 times the typical one) are not gaps.
    CHECK(spacingGaps(stackAt({0, 1, 2.7, 3.6, 5.2, 6.2})).empty());
    // Three slices, one step five times the other: the lower median is the short one.
    const std::vector<SpacingGap> three = spacingGaps(stackAt({0, 1.5, 9}));
    REQUIRE(three.size() == 1);
    CHECK(three[0].lower == 1);
    CHECK(three[0].typicalMm == doctest::Approx(1.5));
    // The factor is the caller's; fewer than three slices, or a factor under 1 or not
    // finite, give none.
    CHECK(spacingGaps(stackAt({0, 1, 2.7, 3.6}), 1.5).size() == 1);
    CHECK(spacingGaps(stackAt({0, 10})).empty());
    CHECK(spacingGaps(stackAt({0, 1, 9}), 0.5).empty());
    CHECK(spacingGaps(stackAt({0, 1, 9}), std::numeric_limits<double>::quiet_NaN()).empty());
    CHECK(spacingGaps(stackAt({0, 1, 9}), std::numeric_limits<double>::infinity()).empty());
    // Slices at one z (outside ContourStack's contract, strictly increasing z): a typical step
    // of 0 gives none, rather than every step a gap.
    CHECK(spacingGaps(stackAt({0, 0, 0, 5})).empty());
  }
}
