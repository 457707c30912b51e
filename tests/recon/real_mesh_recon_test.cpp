// Closed meshes nobody here made (CGAL's bunny and femur, ../shared/data/meshes), cut into
// contour stacks and reconstructed, compared with the original surface.
#include <doctest/doctest.h>

#include "recon/hausdorff.hpp"
#include "recon/mesh_io_off.hpp"
#include "recon/metrics.hpp"
#include "recon/reslice.hpp"
#include "recon/self_intersection.hpp"
#include "recon/slice_mesh.hpp"
#include "recon/surface_builder.hpp"
#include "support/paths.hpp"

#include <string>

using namespace contessa;
using namespace contessa::recon;

namespace {

// CGAL's bunny (10 cm) turned so that its `axis` ('x' or 'y') is the slices' (a cyclic turn:
// the mesh stays outward), cut every spacingMm from half a spacing above its lowest point, as
// the bench cuts it; empty slices dropped.
struct TurnedCut {
  StripMesh original;
  ContourStack stack;
};
TurnedCut cutTurnedBunny(char axis, double spacingMm) {
  auto original = readOff(test::sharedDataDir() / "meshes" / "bunny00.off");
  REQUIRE(original.has_value());
  for (Vec3f& v : original->vertices) {
    v = axis == 'x' ? Vec3f{v.y * 100.0F, v.z * 100.0F, v.x * 100.0F}
                    : Vec3f{v.z * 100.0F, v.x * 100.0F, v.y * 100.0F};
  }
  const MeshStats truth = computeMeshStats(*original);
  std::vector<double> zs;
  for (double z = truth.boundsMinMm.z + 0.5 * spacingMm; z < truth.boundsMaxMm.z; z += spacingMm)
    zs.push_back(z);
  ContourStack stack = sliceMesh(*original, zs, nullptr);
  std::erase_if(stack.slices, [](const SliceContours& s) { return s.contours.empty(); });
  return {std::move(*original), std::move(stack)};
}

// The stack built slice by slice: closed, outward, one body of genus 0, within the tolerance
// of its contours, free of self-intersections; returns its Hausdorff distance to `original`
// (0.5 mm samples).
double builtOneBodyDistance(const TurnedCut& cut, const SurfaceOptions& options) {
  SurfaceBuilder builder(options);
  for (const auto& s : cut.stack.slices) REQUIRE(builder.addSlice(s).has_value());
  const MeshStats st = computeMeshStats(builder.mesh());
  CHECK(st.isWatertight);
  CHECK(st.isConsistentlyOriented);
  CHECK(st.components == 1);
  CHECK(st.euler == 2);
  CHECK(resliceError(builder.mesh(), cut.stack).maxMm <= 0.3 + 1e-4);
  CHECK(countSelfIntersections(builder.mesh(), 0, nullptr) == 0);
  return surfaceDistance(builder.mesh(), cut.original, 0.5).hausdorff;
}

// A rule that brings the surface closer: within `below` with it, beyond `above` without.
void checkCloserWith(const TurnedCut& cut, const SurfaceOptions& with,
                     const SurfaceOptions& without, double below, double above) {
  CHECK(builtOneBodyDistance(cut, with) < below);
  CHECK(builtOneBodyDistance(cut, without) > above);
}

}  // namespace

TEST_SUITE("recon") {
  TEST_CASE(
      "the bunny and the femur, cut into slices, come back closed and close to the original") {
    struct Case {
      const char* file;
      double scale;  // the files are in arbitrary units: scale to a plausible size in mm
      double spacingMm;
      double maxHausdorffMm;
      double maxEdgeMm = 0.0;  // SurfaceOptions::maxEdgeMm
    };
    for (const Case c :
         {Case{"bunny00.off", 100.0, 2.0, 1.5}, Case{"bunny00.off", 100.0, 3.0, 2.5},
          Case{"femur.off", 400.0, 3.0, 3.0}, Case{"bunny00.off", 100.0, 1.0, 1.0, 2.0}}) {
      CAPTURE(c.file);
      CAPTURE(c.spacingMm);
      CAPTURE(c.maxEdgeMm);
      auto original = readOff(test::sharedDataDir() / "meshes" / c.file);
      REQUIRE(original.has_value());
      for (Vec3f& v : original->vertices) {
        v.x *= static_cast<float>(c.scale);
        v.y *= static_cast<float>(c.scale);
        v.z *= static_cast<float>(c.scale);
      }
      const MeshStats truth = computeMeshStats(*original);
      const auto n =
          static_cast<std::size_t>((truth.boundsMaxMm.z - truth.boundsMinMm.z) / c.spacingMm);
      std::vector<double> zs;
      for (std::size_t k = 0; k < n; ++k) {
        zs.push_back(truth.boundsMinMm.z + (static_cast<double>(k) + 0.5) *
                                               (truth.boundsMaxMm.z - truth.boundsMinMm.z) /
                                               static_cast<double>(n));
      }
      std::size_t open = 0;
      ContourStack sliced = sliceMesh(*original, zs, &open);
      CHECK(open == 0);
      ContourStack stack;
      for (auto& s : sliced.slices) {
        if (!s.contours.empty()) stack.slices.push_back(std::move(s));
      }
      SurfaceOptions options;
      options.maxEdgeMm = c.maxEdgeMm;
      SurfaceBuilder builder(options);
      for (const auto& s : stack.slices) REQUIRE(builder.addSlice(s).has_value());
      const MeshStats st = computeMeshStats(builder.mesh());
      CHECK(st.isWatertight);
      CHECK(st.isConsistentlyOriented);
      CHECK(st.volumeMl == doctest::Approx(truth.volumeMl).epsilon(0.01));
      CHECK(resliceError(builder.mesh(), stack).maxMm <= 0.3 + 1e-4);
      const SurfaceDistance d = surfaceDistance(builder.mesh(), *original, 0.5);
      // Measured: mean 0.25 (bunny at 2 mm), 0.35 (at 3 mm), 0.18 mm (femur) and 0.10 mm (bunny
      // at 1 mm with 2 mm longest edges); maxima 1.04, 2.04, 2.30 and 0.63 mm. Before steps
      // whose sections lie more than four spacings apart were staircases (staircaseGapPerSpacing)
      // the means were 0.16, 0.25, 0.15 and 0.04 mm and the maxima 1.6, 2.9, 2.4 and 0.65 mm
      // (1.9, 2.9, 2.4 and 1.2 before branching bands went through half-way sections too; femur
      // 3.3 before bands whose contours differ much were tiled through their half-way section,
      // 5.5 before pits in its end faces opened into the outside, 6.1 before ridge trees with
      // pockets). The femur's components (9 for a true 1: holes on one slice covered on both
      // sides stay closed bubbles, tiny tunnels and fragments do not overlap from slice to
      // slice) show where real shapes still fall short: see the README.
      CHECK(d.meanAtoB < 0.4);
      CHECK(d.meanBtoA < 0.5);
      CHECK(d.hausdorff < c.maxHausdorffMm);
      if (std::string(c.file) == "femur.off") {
        // Measured in this cut: 13 band steps whose tilings crossed themselves are staircases
        // (surface_builder.hpp), which leaves no intersecting pair (185 before) and 9
        // components (26 before: the staircases join parts and holes where they overlap).
        CHECK(builder.staircaseSteps() > 0);
        CHECK(st.components <= 9);
        CHECK(countSelfIntersections(builder.mesh(), 0, nullptr) == 0);
      }
      if (std::string(c.file) ==
          "bunny00.off") {  // the ears branch; the gap between them is a canyon;
        // at 3 mm a 44 mm² pit beside the branching ears opens into the outside (no bubble)
        CHECK(st.components == 1);
        CHECK(st.euler == 2);
      }
    }
  }

  TEST_CASE(
      "the bunny cut along its x axis: branching steps whose tiling strays from the staircase "
      "are staircases, within marching cubes' distance") {
    // The bunny turned so that its x axis is the slices' (the bench's "bunny along x @3mm"):
    // its ears and head go 1 -> 2 -> 1 many times. Tiled, the worst step was a 2 -> 1 merge
    // whose fans crossed the mouth of the notch between the branches (2.5 mm off), then a
    // split whose lobe was drawn out to the other slice (2.2 mm); as staircases they are
    // within half a spacing. Marching cubes on 0.5 mm voxels of the same contours: 1.74 mm.
    const TurnedCut cut = cutTurnedBunny('x', 3.0);
    SurfaceOptions tiledOnly;
    tiledOnly.staircaseDeviationPerSpacing = 0.0;
    // Measured (0.5 mm samples): 1.65 mm with the rule, 2.19 without.
    checkCloserWith(cut, SurfaceOptions{}, tiledOnly, 1.74, 2.0);
  }

  TEST_CASE(
      "the bunny cut along its y axis: one-to-one bands whose contours differ by 1.5 spacings "
      "go through their half-way sections, about as close as marching cubes") {
    // The bunny turned so that its y axis is the slices' (the bench's "bunny along y @2mm"):
    // where a lobe of one slice (an ear's tip, the tail) is absent from the next, a band tiled
    // directly draws the lobe out to the other slice. Through the half-way section
    // (shape-based interpolation) it ends half-way. Measured (0.5 mm samples): 1.14 mm with
    // sections from a shape difference of 1.5 spacings (the default), 1.50 from 3 (the
    // default before; the same with the centroids aligned); marching cubes on 0.5 mm voxels
    // of the same contours: 1.25 mm (0.2 mm samples, as the bench; ours there 1.16 and 1.53).
    // With sections whose centroids were aligned (before the second 2026-12-22 session)
    // 1.25 mm: at the worst place the section lay 1.5 mm from the bunny's true section
    // half-way (0.4 mm in place).
    const TurnedCut cut = cutTurnedBunny('y', 2.0);
    SurfaceOptions before;
    before.midSectionGapPerSpacing = 3.0;
    checkCloserWith(cut, SurfaceOptions{}, before, 1.22, 1.45);
  }
}
