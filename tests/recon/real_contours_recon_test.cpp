// Clinical contours nobody here made: the left lung of dicompyler's breast case
// (../shared/data/dicompyler-rtss/rtss.dcm: 165 contours on 80 planes, 3 mm apart, 40 planes
// with several contours and many holes).
#include <doctest/doctest.h>

#include "recon/metrics.hpp"
#include "recon/nesting.hpp"
#include "recon/reslice.hpp"
#include "recon/rtstruct_io.hpp"
#include "recon/self_intersection.hpp"
#include "recon/surface_builder.hpp"
#include "support/paths.hpp"

using namespace contessa;
using namespace contessa::recon;

TEST_SUITE("recon") {
  TEST_CASE("the left lung with its holes reconstructs closed and keeps the contours' volume") {
    std::vector<std::string> warnings;
    auto stack = readRtStructRoi(test::sharedDataDir() / "dicompyler-rtss" / "rtss.dcm", "Lt Lung",
                                 &warnings);
    REQUIRE(stack.has_value());
    // The contours' own volume: material area (outer minus holes) times the 3 mm spacing.
    double prismMl = 0.0;
    std::size_t holes = 0;
    for (const auto& s : stack->slices) {
      auto nested = nestContours(s, "lung");
      REQUIRE(nested.has_value());
      for (const auto& c : *nested) {
        prismMl += (isHole(c) ? -1.0 : 1.0) * c.areaMm2 * 3.0 / 1000.0;
        holes += isHole(c) ? 1 : 0;
      }
    }
    CHECK(holes > 50);
    SurfaceBuilder builder;
    for (const auto& s : stack->slices) REQUIRE(builder.addSlice(s).has_value());
    CHECK(builder.warnings().empty());
    const MeshStats st = computeMeshStats(builder.mesh());
    CHECK(st.isWatertight);
    CHECK(st.isConsistentlyOriented);
    CHECK(st.volumeMl == doctest::Approx(prismMl).epsilon(0.01));  // measured 2001.8 vs 2005.1 mL
    CHECK(resliceError(builder.mesh(), *stack).maxMm <= 0.3 + 1e-4);
    // 33 band steps are staircases: those with sections more than four spacings apart, those
    // whose tilings crossed themselves (the base's crescent closing into a ring around the
    // diaphragm's dome, a 3 -> 1 merge) and steps where parts branch, start or end whose
    // tilings strayed from the staircase by more than 0.35 spacings (the staircases joining
    // parts and holes where their regions overlap). 32 without correspondence's third chance
    // (continuationReachPerSpacing 0), whose sideways links of lone sections make one more
    // step stray; measured 29 components and Euler 50 with it, 32 and 54 without.
    CHECK(builder.staircaseSteps() == 33);
    CHECK(computeMeshStats(builder.mesh()).components <= 29);
    CHECK(countSelfIntersections(builder.mesh(), 0, nullptr) == 0);
  }
}
