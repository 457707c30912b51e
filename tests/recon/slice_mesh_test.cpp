#include <doctest/doctest.h>

#include <cstddef>
#include <vector>

#include "recon/contour_ops.hpp"
#include "recon/mesh_io_off.hpp"
#include "recon/metrics.hpp"
#include "recon/slice_mesh.hpp"
#include "support/paths.hpp"
#include "support/test_meshes.hpp"

using namespace contessa;
using namespace contessa::recon;

TEST_SUITE("recon") {
  TEST_CASE("slicing the bunny at 30 heights gives closed contours only") {
    // ../shared/data/meshes (beside the repository, in CI too): a closed genus-0 mesh.
    const Expected<StripMesh> bunny = readOff(test::sharedDataDir() / "meshes" / "bunny00.off");
    REQUIRE(bunny.has_value());
    const MeshStats st = computeMeshStats(*bunny);
    std::vector<double> zs;
    const double dz = (st.boundsMaxMm.z - st.boundsMinMm.z) / 30.0;
    for (int k = 0; k < 30; ++k) zs.push_back(st.boundsMinMm.z + (k + 0.5) * dz);
    std::size_t open = 99;
    const ContourStack stack = sliceMesh(*bunny, zs, &open);
    CHECK(open == 0);
    REQUIRE(stack.slices.size() == 30);
    double area = 0.0;
    for (std::size_t s = 0; s < zs.size(); ++s) {
      INFO("slice " << s);
      CHECK(stack.slices[s].zMm == zs[s]);
      CHECK_FALSE(stack.slices[s].contours.empty());
      for (const Polygon& c : stack.slices[s].contours) {
        REQUIRE(c.points.size() >= 3);
        CHECK(c.points.front() != c.points.back());
        CHECK_FALSE(findSelfCrossing(c.points).has_value());
        area += signedArea(c.points);
      }
    }
    // Outer contours counter-clockwise, holes clockwise: the signed areas add up to material.
    CHECK(area > 0.0);
  }

  TEST_CASE("slicing a torus mesh gives an outer contour and a clockwise hole") {
    const StripMesh ring = test::torus(48, 24, 12.0, 4.0);
    const std::vector<double> zs = {0.3};
    std::size_t open = 99;
    const ContourStack stack = sliceMesh(ring, zs, &open);
    CHECK(open == 0);
    REQUIRE(stack.slices[0].contours.size() == 2);
    const double a0 = signedArea(stack.slices[0].contours[0].points);
    const double a1 = signedArea(stack.slices[0].contours[1].points);
    CHECK(a0 * a1 < 0.0);  // one outer (CCW), one hole (CW)
    CHECK(std::max(a0, a1) > -std::min(a0, a1));
  }

  TEST_CASE("planes that miss the mesh keep their empty slices") {
    const StripMesh box = test::cube(10.0);
    const std::vector<double> zs = {-5.0, 5.0, 15.0};
    const ContourStack stack = sliceMesh(box, zs, nullptr);
    REQUIRE(stack.slices.size() == 3);
    CHECK(stack.slices[0].contours.empty());
    CHECK(stack.slices[1].contours.size() == 1);
    CHECK(stack.slices[2].contours.empty());
  }

  TEST_CASE("an open mesh's cut is counted as open polylines, not contours") {
    StripMesh box = test::cube(10.0);
    box.triangles.resize(box.triangles.size() - 3);  // one triangle of the x = 10 face gone
    const std::vector<double> zs = {2.0, 5.0, 8.0};
    std::size_t open = 0;
    const ContourStack stack = sliceMesh(box, zs, &open);
    std::size_t contours = 0;
    for (const SliceContours& s : stack.slices) contours += s.contours.size();
    CHECK(open + contours == 3);
    CHECK(open >= 1);
  }
}
