// recon::placeRevision: a SweepSegmenter revision put in place in a per-frame list of slices.
#include <doctest/doctest.h>

#include <vector>

#include "recon/segment_sweep.hpp"

using namespace contessa;

namespace {

// A slice at z with one small square (or none).
recon::SliceContours slice(double z, bool hasContour) {
  recon::SliceContours s;
  s.zMm = z;
  if (hasContour)
    s.contours.push_back(recon::Polygon{{{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}, {0.0, 1.0}}});
  return s;
}

}  // namespace

TEST_SUITE("recon") {
  TEST_CASE(
      "a revision overwrites the frames missed before the first slice found and the slices it "
      "replaces") {
    // Frames 0-1 empty, 2-5 found; the revision recovers frame 1 and revises frames 2-3.
    std::vector<recon::SliceContours> perFrame = {slice(0, false), slice(1, false), slice(2, true),
                                                  slice(3, true),  slice(4, true),  slice(5, true)};
    recon::SweepRevision revision;
    revision.slices = {slice(10, true), slice(11, true), slice(12, true)};
    revision.replaces = 2;
    REQUIRE(recon::placeRevision(revision, perFrame));
    CHECK(perFrame[0].contours.empty());
    CHECK(perFrame[0].zMm == 0.0);
    CHECK(perFrame[1].zMm == 10.0);
    CHECK(perFrame[2].zMm == 11.0);
    CHECK(perFrame[3].zMm == 12.0);
    CHECK(perFrame[4].zMm == 4.0);
    CHECK(perFrame.size() == 6);
    CHECK(recon::placeRevision(recon::SweepRevision{}, perFrame));  // nothing to place
  }

  TEST_CASE("a revision that does not fit leaves the frames as they were") {
    std::vector<recon::SliceContours> perFrame = {slice(0, false), slice(1, true), slice(2, true)};
    recon::SweepRevision tooManyRecovered;
    tooManyRecovered.slices = {slice(10, true), slice(11, true), slice(12, true)};
    tooManyRecovered.replaces = 1;  // two recovered, one empty frame before the first found
    CHECK_FALSE(recon::placeRevision(tooManyRecovered, perFrame));
    recon::SweepRevision tooManyReplaced;
    tooManyReplaced.slices = {slice(10, true), slice(11, true), slice(12, true)};
    tooManyReplaced.replaces = 3;  // three replaced, two found
    CHECK_FALSE(recon::placeRevision(tooManyReplaced, perFrame));
    CHECK(perFrame[0].zMm == 0.0);
    CHECK(perFrame[1].zMm == 1.0);
    CHECK(perFrame[2].zMm == 2.0);
  }
}
