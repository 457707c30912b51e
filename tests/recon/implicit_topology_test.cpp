// Reconstruction of the implicit test solids: topology and distance to the true surface.
#include <doctest/doctest.h>

#include "recon/hausdorff.hpp"
#include "recon/implicit_shapes.hpp"
#include "recon/surface_builder.hpp"
#include "support/surface_checks.hpp"

using namespace contessa;
using namespace contessa::recon;

TEST_SUITE("recon") {
  TEST_CASE("branching, holes, islands and tori reconstruct closed with the right topology") {
    struct Case {
      const char* name;
      ImplicitShape shape;
      test::Topology topology;
      double maxHausdorffMm;  // measured 0.30-0.69 mm at 30 slices (bench: README)
    };
    const Case cases[] = {
        {"tube splitting in two", tubeSplit2(), {2, 1}, 0.8},
        {"tube splitting in three", tubeSplit3(), {2, 1}, 0.9},
        {"torus lying across the slices", torusLying(), {0, 1}, 0.8},
        {"torus standing in the slices", torusStanding(), {0, 1}, 0.5},
        {"bowl open upward", bowl(), {2, 1}, 0.6},
        {"two separate bodies", twoBodies(), {4, 2}, 0.5},
        {"island inside a hole", islandInHole(), {4, 2}, 0.8},
        {"C closing into an O (Bajaj's canyon)", cShapeToO(), {2, 1}, 0.45},
    };
    for (const Case& c : cases) {
      CAPTURE(c.name);
      const ContourStack stack = sliceImplicit(c.shape, slabCentresOf(c.shape, 30), 0.25);
      SurfaceBuilder builder;
      for (const auto& s : stack.slices) REQUIRE(builder.addSlice(s).has_value());
      CHECK(builder.warnings().empty());
      test::checkSurfaceGuarantees(builder.mesh(), stack, 0.3, c.topology);
      const SurfaceDistance d = surfaceDistance(builder.mesh(), implicitSurfaceMesh(c.shape, 0.4), 0.3);
      CHECK_MESSAGE(d.hausdorff <= c.maxHausdorffMm, "Hausdorff " << d.hausdorff << " mm");
    }
  }
}
