// The share of a slice's edge-level distance the second pass applies (edgeLevelWeight): none
// up to half the full rim, all of it from the full rim, linear between. refineSweep itself is
// tested on phantom sweeps (tests/phantom/sweep_segment_test.cpp).
#include <doctest/doctest.h>

#include <limits>

#include "recon/segment.hpp"
#include "recon/segment_refine.hpp"

using namespace contessa::recon;

TEST_CASE("the sweep's share of the edge level grows from half the full rim to all of it") {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  CHECK(edgeLevelWeight(0.5, 2.0) == 0.0);
  CHECK(edgeLevelWeight(1.0, 2.0) == 0.0);
  CHECK(edgeLevelWeight(1.5, 2.0) == doctest::Approx(0.5));
  CHECK(edgeLevelWeight(1.8, 2.4) == doctest::Approx(0.5));
  CHECK(edgeLevelWeight(2.0, 2.0) == 1.0);
  CHECK(edgeLevelWeight(6.0, 2.0) == 1.0);
  CHECK(edgeLevelWeight(-3.0, 2.0) == 0.0);
  CHECK(edgeLevelWeight(kNaN, 2.0) == 0.0);
  CHECK(edgeLevelWeight(kInf, 2.0) == 1.0);
  CHECK(edgeLevelWeight(-kInf, 2.0) == 0.0);
  // No gate: 0, negative, subnormal, NaN or infinite full rims.
  for (const double full : {0.0, -1.0, std::numeric_limits<double>::denorm_min(), kNaN, kInf})
    CHECK(edgeLevelWeight(0.1, full) == 1.0);
  CHECK(SegmentOptions{}.edgeLevelRimDb == 2.0);
}
