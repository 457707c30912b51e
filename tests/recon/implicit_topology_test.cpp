// Reconstruction of the implicit test solids: topology and distance to the true surface.
#include <doctest/doctest.h>

#include <cmath>
#include <iterator>
#include <utility>

#include "recon/hausdorff.hpp"
#include "recon/implicit_shapes.hpp"
#include "recon/metrics.hpp"
#include "recon/reslice.hpp"
#include "recon/self_intersection.hpp"
#include "recon/surface_builder.hpp"
#include "support/surface_checks.hpp"

using namespace contessa;
using namespace contessa::recon;

namespace {

// Cuts `shape` at `count` slab centres, builds it with the default options and checks the
// guarantees, the topology and the Hausdorff distance to the true surface; returns the cut.
ContourStack checkReconstruction(const ImplicitShape& shape, std::size_t count,
                                 test::Topology topology, double maxHausdorffMm) {
  const ContourStack stack = sliceImplicit(shape, slabCentresOf(shape, count), 0.25);
  SurfaceBuilder builder;
  for (const auto& s : stack.slices) REQUIRE(builder.addSlice(s).has_value());
  CHECK(builder.warnings().empty());
  test::checkSurfaceGuarantees(builder.mesh(), stack, 0.3, topology);
  const SurfaceDistance d = surfaceDistance(builder.mesh(), implicitSurfaceMesh(shape, 0.4), 0.3);
  CHECK_MESSAGE(d.hausdorff <= maxHausdorffMm, "Hausdorff " << d.hausdorff << " mm");
  return stack;
}

}  // namespace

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
      checkReconstruction(c.shape, 30, c.topology, c.maxHausdorffMm);
    }
  }

  TEST_CASE("the same solids tiled as staircases in every step keep every guarantee") {
    // SurfaceOptions::staircaseEveryStep: each band step as walls to mid-height and a flat
    // terrace, at 30 and 12 slices. The staircase is the builder's last resort for steps whose
    // tiling crosses itself; here it meets every kind of step (splits, merges, holes that
    // start and end, islands, a canyon) and must keep the topology and the cut check. It is
    // further from the truth than the tiling: at most half a spacing plus the tolerance.
    const std::pair<const char*, ImplicitShape> shapes[] = {{"1->2", tubeSplit2()},
                                                            {"1->3", tubeSplit3()},
                                                            {"torus lying", torusLying()},
                                                            {"torus standing", torusStanding()},
                                                            {"bowl", bowl()},
                                                            {"two bodies", twoBodies()},
                                                            {"island in hole", islandInHole()},
                                                            {"C to O", cShapeToO()}};
    const test::Topology topologies[] = {{2, 1}, {2, 1}, {0, 1}, {0, 1},
                                         {2, 1}, {4, 2}, {4, 2}, {2, 1}};
    for (std::size_t k = 0; k < std::size(shapes); ++k) {
      for (const std::size_t slices : {std::size_t{30}, std::size_t{12}}) {
        CAPTURE(shapes[k].first);
        CAPTURE(slices);
        const ImplicitShape& shape = shapes[k].second;
        const ContourStack stack = sliceImplicit(shape, slabCentresOf(shape, slices), 0.25);
        SurfaceOptions options;
        options.staircaseEveryStep = true;
        SurfaceBuilder builder(options);
        for (const auto& s : stack.slices) REQUIRE(builder.addSlice(s).has_value());
        CHECK(builder.staircaseSteps() == stack.slices.size() - 1);
        test::checkSurfaceGuarantees(builder.mesh(), stack, 0.3, topologies[k]);
        const double spacing = stack.slices[1].zMm - stack.slices[0].zMm;
        const SurfaceDistance d =
            surfaceDistance(builder.mesh(), implicitSurfaceMesh(shape, 0.4), 0.3);
        CHECK_MESSAGE(d.hausdorff <= 0.5 * spacing + 0.3 + 0.4,
                      "Hausdorff " << d.hausdorff << " mm");
      }
    }
  }
  TEST_CASE("a rod and a channel thinner than the spacing, lying obliquely, stay one part") {
    // At 12 slices (about 2.1 mm apart) no two sections of the 1.2 mm rod or channel overlap
    // (each moves 2.1 mm in x, its ellipse is 1.7 mm long): overlap alone reads every section
    // as a part that starts and one that ends (a chain of blobs, a chain of closed bubbles in
    // the block), and the drift needs a first link. Correspondence's third chance links the
    // lone sections whose outlines come within 1.5 spacings (continuationReachPerSpacing).
    struct Case {
      const char* name;
      ImplicitShape shape;
      test::Topology topology;
      double maxHausdorffMm;  // measured 0.76 (rod) and 0.61 mm (channel)
    };
    const Case cases[] = {{"oblique rod", obliqueRod(), {2, 1}, 0.9},
                          {"oblique channel through a block", obliqueChannel(), {0, 1}, 0.7}};
    for (const Case& c : cases) {
      CAPTURE(c.name);
      const ContourStack stack = checkReconstruction(c.shape, 12, c.topology, c.maxHausdorffMm);
      // Without the third chance the sections fall apart (measured: the rod 12 parts, the
      // channel 11 bubbles besides the block).
      SurfaceOptions off;
      off.continuationReachPerSpacing = 0.0;
      SurfaceBuilder apart(off);
      for (const auto& s : stack.slices) REQUIRE(apart.addSlice(s).has_value());
      const MeshStats st = computeMeshStats(apart.mesh());
      CHECK(st.components >= 10);
    }
  }
  TEST_CASE("with keepContourArea every solid at 30 slices is within 2% of its volume") {
    // The guarantee at fine spacing. The tessellation's inscribed polygons lose
    // 1.3-8.7% of the volume by default (tubes of 3.5-4 mm radius the most, the 1.2 mm rod
    // 39%); measured with keepContourArea -0.9 .. +1.6% (the channel's block -1.9%).
    const ImplicitShape shapes[] = {tubeSplit2(), tubeSplit3(),    torusLying(),   torusStanding(),
                                    bowl(),       twoBodies(),     islandInHole(), cShapeToO(),
                                    obliqueRod(), obliqueChannel()};
    for (std::size_t k = 0; k < std::size(shapes); ++k) {
      CAPTURE(k);
      const ContourStack stack = sliceImplicit(shapes[k], slabCentresOf(shapes[k], 30), 0.25);
      SurfaceOptions options;
      options.keepContourArea = true;
      SurfaceBuilder builder(options);
      // A refused slice (its second contour has two points) leaves nothing behind for the
      // next one.
      SliceContours bad = stack.slices[0];
      bad.contours.push_back(Polygon{{{0.0, 0.0}, {1.0, 0.0}}});
      CHECK_FALSE(builder.addSlice(bad).has_value());
      for (const auto& s : stack.slices) REQUIRE(builder.addSlice(s).has_value());
      const MeshStats st = computeMeshStats(builder.mesh());
      CHECK(st.isWatertight);
      CHECK(st.isConsistentlyOriented);
      CHECK(countSelfIntersections(builder.mesh(), 0, nullptr) == 0);
      CHECK(resliceError(builder.mesh(), stack).maxMm <= 0.3 + 1e-4);
      const double truth = implicitVolumeMl(shapes[k], 0.25);
      CHECK_MESSAGE(std::abs(st.volumeMl / truth - 1.0) < 0.02,
                    "volume " << st.volumeMl << " mL of " << truth);
    }
    // The default, side by side: the tube splitting in two is 8.7% short.
    const ContourStack tube = sliceImplicit(tubeSplit2(), slabCentresOf(tubeSplit2(), 30), 0.25);
    SurfaceBuilder plain;
    for (const auto& s : tube.slices) REQUIRE(plain.addSlice(s).has_value());
    CHECK(computeMeshStats(plain.mesh()).volumeMl < 0.95 * implicitVolumeMl(tubeSplit2(), 0.25));
  }
}
