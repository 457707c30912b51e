// Joining overlapping contours (recon/merge_overlaps.hpp): unions of parts and of holes, the
// join gap's closing, refusals; then a real mesh of overlapping parts (CGAL's bones) cut into
// contours, merged and reconstructed.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "recon/contour_ops.hpp"
#include "recon/hausdorff.hpp"
#include "recon/merge_overlaps.hpp"
#include "recon/mesh_io_off.hpp"
#include "recon/metrics.hpp"
#include "recon/nesting.hpp"
#include "recon/reslice.hpp"
#include "recon/self_intersection.hpp"
#include "recon/slice_mesh.hpp"
#include "recon/surface_builder.hpp"
#include "support/paths.hpp"
#include "support/test_polygons.hpp"

using namespace contessa;
using namespace contessa::recon;
using test::circle;
using test::reversed;
using test::square;

namespace {

// Material area of a slice: outer regions minus holes, by nesting.
double materialMm2(const SliceContours& s) {
  auto n = nestContours(s, "test");
  REQUIRE(n.has_value());
  double a = 0.0;
  for (const NestedContour& c : *n) a += isHole(c) ? -c.areaMm2 : c.areaMm2;
  return a;
}

}  // namespace

TEST_SUITE("recon") {
  TEST_CASE("contours that cross become the outline of their union, whatever their orientation") {
    // Two 10 mm squares overlapping in a 5 x 10 mm strip (one of them clockwise), and a third
    // square apart from both, kept as it is.
    SliceContours s{2.5, {square(0, 0, 10), reversed(square(5, 0, 10)), square(40, 0, 5)}};
    REQUIRE(!nestContours(s, "test").has_value());  // the builder refuses them as they are
    auto m = mergeOverlappingContours(s, "slice 3");
    REQUIRE(m.has_value());
    CHECK(m->groups == 1);
    CHECK(m->contoursIn == 2);
    CHECK(m->contoursOut == 1);
    CHECK(m->slice.zMm == 2.5);
    REQUIRE(m->slice.contours.size() == 2);
    CHECK(std::abs(signedArea(m->slice.contours[0].points)) == doctest::Approx(150.0));
    CHECK(m->slice.contours[1] == s.contours[2]);  // untouched, in place
    CHECK(materialMm2(m->slice) == doctest::Approx(175.0));
  }

  TEST_CASE("a slice without overlaps comes back unchanged") {
    SliceContours s{0.0, {circle({0, 0}, 10, 64), circle({0, 0}, 4, 32), circle({30, 0}, 5, 32)}};
    auto m = mergeOverlappingContours(s, "slice 0", 0.3);
    REQUIRE(m.has_value());
    CHECK(m->groups == 0);
    CHECK(m->slice == s);
  }

  TEST_CASE("overlapping holes of one part become one hole; parts closing a ring make a hole") {
    // Two holes crossing each other inside a 40 mm square: one cavity, the union of the two.
    SliceContours holes{0.0, {square(-20, -20, 40), circle({-3, 0}, 5, 64), circle({3, 0}, 5, 64)}};
    auto m = mergeOverlappingContours(holes, "slice 1");
    REQUIRE(m.has_value());
    CHECK(m->groups == 1);
    REQUIRE(m->slice.contours.size() == 2);
    const double lens = 2.0 * 25.0 * std::acos(0.6) - 2.0 * 3.0 * 4.0;  // the two discs' overlap
    const double disc = std::abs(signedArea(circle({0, 0}, 5, 64).points));
    CHECK(materialMm2(m->slice) == doctest::Approx(1600.0 - 2.0 * disc + lens).epsilon(0.01));
    auto nested = nestContours(m->slice, "test");
    REQUIRE(nested.has_value());
    CHECK(isHole((*nested)[1]));
    // Four bars crossing at the corners of a frame: one part with a square hole in it.
    SliceContours frame{0.0, {square(0, 0, 3), square(0, 0, 3), square(0, 0, 3), square(0, 0, 3)}};
    frame.contours[0] = Polygon{{{0, 0}, {20, 0}, {20, 3}, {0, 3}}};
    frame.contours[1] = Polygon{{{17, -1}, {20, -1}, {20, 20}, {17, 20}}};
    frame.contours[2] = Polygon{{{0, 17}, {21, 17}, {21, 20}, {0, 20}}};
    frame.contours[3] = Polygon{{{0, 0}, {3, 0}, {3, 21}, {0, 21}}};
    auto f = mergeOverlappingContours(frame, "slice 2");
    REQUIRE(f.has_value());
    CHECK(f->contoursOut == 2);
    auto fn = nestContours(f->slice, "test");
    REQUIRE(fn.has_value());
    CHECK(std::count_if(fn->begin(), fn->end(), [](const NestedContour& c) { return isHole(c); }) ==
          1);
    CHECK(materialMm2(f->slice) == doctest::Approx(20.0 * 20.0 - 14.0 * 14.0 + 3.0 + 3.0 + 3.0));
  }

  TEST_CASE("the join gap merges contours closer than it and moves no boundary by more than half") {
    // Two squares 0.2 mm apart: not crossing, but closer than a 0.3 mm gap.
    SliceContours s{0.0, {square(0, 0, 10), square(10.2, 0, 10)}};
    auto exact = mergeOverlappingContours(s, "slice 0");
    REQUIRE(exact.has_value());
    CHECK(exact->groups == 0);
    auto joined = mergeOverlappingContours(s, "slice 0", 0.3);
    REQUIRE(joined.has_value());
    CHECK(joined->groups == 1);
    REQUIRE(joined->slice.contours.size() == 1);
    // The bridge fills the 0.2 x 10 mm gap; every point of the result lies within 0.15 mm of
    // an input edge, and every input point within 0.15 mm of the result or inside the gap's walls.
    CHECK(materialMm2(joined->slice) == doctest::Approx(202.0).epsilon(0.005));
    for (const Vec2& q : joined->slice.contours[0].points) {
      double best = INFINITY;
      for (const Polygon& p : s.contours) {
        for (std::size_t e = 0; e < p.points.size(); ++e) {
          best = std::min(best,
                          distanceToSegment(q, p.points[e], p.points[(e + 1) % p.points.size()]));
        }
      }
      CHECK(best <= 0.15 + 1e-6);
    }
  }

  TEST_CASE("a group is of its largest contour's kind: a part crossing a hole joins the cavity") {
    // A 20 mm square with a 10 mm hole, and a 4 mm square lying across the hole's right edge
    // (wound either way): the largest of the group (the hole) has depth 1, so the group is a
    // cavity, the small square's half inside the hole is cavity too.
    for (const bool flip : {false, true}) {
      SliceContours s{0.0, {square(0, 0, 20), reversed(square(5, 5, 10)), square(13, 8, 4)}};
      if (flip) s.contours[2] = reversed(s.contours[2]);
      auto m = mergeOverlappingContours(s, "slice 0");
      REQUIRE(m.has_value());
      CHECK(m->groups == 1);
      CHECK(materialMm2(m->slice) == doctest::Approx(400.0 - 100.0 - 8.0));
    }
  }

  TEST_CASE("contours nestContours would refuse by themselves are refused, named") {
    SliceContours degenerate{0.0, {square(0, 0, 10), Polygon{{{0, 0}, {1, 1}, {2, 2}}}}};
    auto d = mergeOverlappingContours(degenerate, "cut.json: slice 7");
    REQUIRE(!d.has_value());
    CHECK(d.error().code == ErrorCode::BadInput);
    CHECK(d.error().message.find("cut.json: slice 7, contour 1: contour has zero area") !=
          std::string::npos);
    SliceContours far{0.0, {Polygon{{{0, 0}, {1e6, 0}, {0, 1}}}}};
    auto f = mergeOverlappingContours(far, "slice 0");
    REQUIRE(!f.has_value());
    CHECK(f.error().message.find("slice 0, contour 0") != std::string::npos);
  }

  TEST_CASE("random overlapping discs and holes merge into loops the builder takes") {
    // 200 slices of 3-9 discs of random size and place (many overlapping, some nested, some
    // within the join gap), merged with a 0.3 mm gap: the result must nest (loops simple and
    // disjoint) on every slice, and two copies of a slice must reconstruct closed.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> pos(-12.0, 12.0), rad(0.5, 8.0);
    std::uniform_int_distribution<int> count(3, 9), points(5, 40);
    std::size_t merged = 0;
    for (int trial = 0; trial < 200; ++trial) {
      CAPTURE(trial);
      SliceContours s{0.0, {}};
      const int n = count(rng);
      for (int i = 0; i < n; ++i)
        s.contours.push_back(circle({pos(rng), pos(rng)}, rad(rng), points(rng)));
      auto m = mergeOverlappingContours(s, "trial", 0.3);
      REQUIRE(m.has_value());
      merged += m->groups;
      REQUIRE(nestContours(m->slice, "merged").has_value());
      CHECK(crossingContourPairs(m->slice).empty());
      SliceContours up = m->slice;
      up.zMm = 2.0;
      auto mesh = reconstruct(ContourStack{{m->slice, up}}, SurfaceOptions{});
      REQUIRE(mesh.has_value());
      const MeshStats st = computeMeshStats(*mesh);
      CHECK(st.isWatertight);
      CHECK(st.isConsistentlyOriented);
    }
    CHECK(merged > 200);
  }

  TEST_CASE(
      "CGAL's bones (26 overlapping parts), cut, merged and reconstructed: closed and clean") {
    auto original = readOff(test::sharedDataDir() / "meshes" / "bones.off");
    REQUIRE(original.has_value());
    for (Vec3f& v : original->vertices) v = Vec3f{v.x * 20.0F, v.y * 20.0F, v.z * 20.0F};
    const MeshStats truth = computeMeshStats(*original);
    REQUIRE(truth.components == 26);
    for (const double spacing : {2.0, 3.0}) {
      CAPTURE(spacing);
      std::vector<double> zs;
      for (double z = truth.boundsMinMm.z + 0.5 * spacing; z < truth.boundsMaxMm.z; z += spacing)
        zs.push_back(z);
      ContourStack stack = sliceMesh(*original, zs, nullptr);
      std::erase_if(stack.slices, [](const SliceContours& s) { return s.contours.empty(); });
      // As cut, parts overlap on some slices: the builder refuses those slices.
      CHECK(!reconstruct(stack, SurfaceOptions{}).has_value());
      std::size_t groups = 0;
      for (std::size_t k = 0; k < stack.slices.size(); ++k) {
        auto m = mergeOverlappingContours(stack.slices[k], "slice " + std::to_string(k), 0.3);
        REQUIRE(m.has_value());
        groups += m->groups;
        stack.slices[k] = std::move(m->slice);
      }
      CHECK(groups > 10);
      auto mesh = reconstruct(stack, SurfaceOptions{});
      REQUIRE(mesh.has_value());
      const MeshStats st = computeMeshStats(*mesh);
      CHECK(st.isWatertight);
      CHECK(st.isConsistentlyOriented);
      CHECK(st.nonManifoldEdges == 0);
      CHECK(countSelfIntersections(*mesh, 0, nullptr) == 0);
      CHECK(resliceError(*mesh, stack).maxMm <= 0.3 + 1e-4);
      // The union's volume: below the parts' sum (149.3 mL counts the overlaps twice), and the
      // chord loss of the tolerance. Measured 148.5 and 148.1 mL at 2 and 3 mm.
      CHECK(st.volumeMl < truth.volumeMl);
      CHECK(st.volumeMl > 0.98 * truth.volumeMl);
      // Every point of the surface lies near the parts' surface (the union's boundary is part
      // of it; the other way, the parts' surfaces inside the union are not on the surface).
      // Measured 1.27 and 1.51 mm at 2 and 3 mm.
      const SurfaceDistance d = surfaceDistance(*mesh, *original, 0.5);
      CHECK(d.maxAtoB < 2.0);
      CHECK(d.meanAtoB < 0.4);
      CHECK(st.components < 26);  // overlapping parts joined
    }
  }
}
