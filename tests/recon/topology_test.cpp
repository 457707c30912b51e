// Surfaces of several contours per slice: separate bodies, holes, islands, branching.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "recon/contour_ops.hpp"
#include "recon/hausdorff.hpp"
#include "recon/implicit_shapes.hpp"
#include "recon/metrics.hpp"
#include "recon/self_intersection.hpp"
#include "recon/surface_builder.hpp"
#include "support/surface_checks.hpp"

using namespace contessa;
using namespace contessa::recon;

namespace {

Polygon circle(Vec2 c, double r, int n = 96, double phase = 0.0) {
  Polygon p;
  for (int k = 0; k < n; ++k) {
    const double t = phase + 2.0 * M_PI * k / n;
    p.points.push_back({c.x + r * std::cos(t), c.y + r * std::sin(t)});
  }
  return p;
}

// `p` traversed the other way round (a circle made clockwise: a hole).
Polygon reversed(Polygon p) {
  std::reverse(p.points.begin(), p.points.end());
  return p;
}

// A disk of radius rOut around (cx, 0) with a cavity of radius rIn, opened to the outside by
// a straight slot of half-width hw along +x: a C, counter-clockwise, its slot walls sampled
// `wallStep` mm apart (0: their ends only).
Polygon cWithSlot(double cx, double rOut, double rIn, double hw, double wallStep) {
  Polygon p;
  const double aOut = std::asin(hw / rOut), aIn = std::asin(hw / rIn);
  const double xOut = std::sqrt(rOut * rOut - hw * hw), xIn = std::sqrt(rIn * rIn - hw * hw);
  for (int k = 0; k <= 60; ++k) {  // the outer arc, counter-clockwise from the slot's +y side
    const double t = aOut + (2.0 * M_PI - 2.0 * aOut) * k / 60.0;
    p.points.push_back({cx + rOut * std::cos(t), rOut * std::sin(t)});
  }
  auto wall = [&](double y, bool inward) {
    const int n = wallStep > 0.0 ? static_cast<int>((xOut - xIn) / wallStep) : 0;
    for (int k = 1; k <= n; ++k) {
      const double x =
          inward ? xOut - k * (xOut - xIn) / (n + 1) : xIn + k * (xOut - xIn) / (n + 1);
      p.points.push_back({cx + x, y});
    }
  };
  wall(-hw, true);
  for (int k = 0; k <= 32; ++k) {  // the cavity's arc, clockwise round its centre
    const double t = -aIn - (2.0 * M_PI - 2.0 * aIn) * k / 32.0;
    p.points.push_back({cx + rIn * std::cos(t), rIn * std::sin(t)});
  }
  wall(hw, false);
  return p;
}

// A disk of radius rOut around the origin with two cavities of radius rIn at x = -+d, each
// opened to the outside by a straight slot of half-width hw along -x and +x: one outline,
// counter-clockwise.
Polygon twoSlots(double rOut, double d, double rIn, double hw) {
  Polygon p;
  const double aOut = std::asin(hw / rOut), aIn = std::asin(hw / rIn);
  auto arc = [&](Vec2 c, double r, double from, double to, int n) {
    for (int k = 0; k <= n; ++k) {
      const double t = from + (to - from) * k / n;
      p.points.push_back({c.x + r * std::cos(t), c.y + r * std::sin(t)});
    }
  };
  arc({0, 0}, rOut, aOut, M_PI - aOut, 30);               // upper outer arc
  arc({-d, 0}, rIn, M_PI - aIn, -M_PI + aIn, 24);         // left cavity, clockwise
  arc({0, 0}, rOut, M_PI + aOut, 2.0 * M_PI - aOut, 30);  // lower outer arc
  arc({d, 0}, rIn, -aIn, -2.0 * M_PI + aIn, 24);          // right cavity, clockwise
  return p;  // the slots' walls: the straight edges between the arcs' ends
}

StripMesh build(const ContourStack& stack, SurfaceBuilder* keep = nullptr) {
  SurfaceBuilder local;
  SurfaceBuilder& b = keep != nullptr ? *keep : local;
  for (const auto& s : stack.slices) {
    auto d = b.addSlice(s);
    REQUIRE_MESSAGE(d.has_value(), (d ? "" : d.error().message));
  }
  return b.mesh();
}

// The same slices upside down, `spacing` apart from z = 0.
std::vector<SliceContours> upsideDown(std::vector<SliceContours> slices, double spacing) {
  std::reverse(slices.begin(), slices.end());
  for (std::size_t k = 0; k < slices.size(); ++k) slices[k].zMm = spacing * static_cast<double>(k);
  return slices;
}

// An implicit solid cut at `count` slab centres shifted by `shift` spacings (as the bench's
// topology sweep cuts them), empty slices dropped.
ContourStack cutAtSlabs(const ImplicitShape& shape, std::size_t count, double shift) {
  std::vector<double> zs = slabCentresOf(shape, count);
  const double spacing = zs[1] - zs[0];
  for (double& z : zs) z += shift * spacing;
  ContourStack cut = sliceImplicit(shape, zs, 0.25);
  std::erase_if(cut.slices, [](const SliceContours& s) { return s.contours.empty(); });
  return cut;
}

// Material area of a slice whose contours are an outer boundary and holes inside it.
double materialArea(const SliceContours& s) {
  double a = std::abs(signedArea(s.contours[0].points));
  for (std::size_t c = 1; c < s.contours.size(); ++c)
    a -= std::abs(signedArea(s.contours[c].points));
  return a;
}

// One big blob (r 12.5) or two small ones (r 5, at x = +-7) per slice, 2 mm apart: `pairsInMiddle`
// puts the pair on the middle slices [middleFrom, middleTo) and blobs elsewhere, else the other
// way round.
ContourStack blobsAndPairs(int slices, int middleFrom, int middleTo, bool pairsInMiddle) {
  ContourStack stack;
  for (int k = 0; k < slices; ++k) {
    SliceContours s{2.0 * k, {}};
    const bool middle = k >= middleFrom && k < middleTo;
    if (middle != pairsInMiddle) {
      s.contours.push_back(circle({0, 0}, 12.5, 120));
    } else {
      s.contours.push_back(circle({-7, 0}, 5.0));
      s.contours.push_back(circle({7, 0}, 5.0, 80, 0.2));
    }
    stack.slices.push_back(s);
  }
  return stack;
}

// Builds `stack`, replaces slice `index` by itself scaled by `scale` about the origin, and
// CHECKs that the returned delta mirrors the mesh and that the result has the triangles and
// volume of rebuilding the edited stack. Returns the compacted result and the edited stack.
std::pair<StripMesh, ContourStack> replaceScaled(const ContourStack& stack, std::size_t index,
                                                 double scale) {
  SurfaceBuilder builder;
  for (const auto& s : stack.slices) REQUIRE(builder.addSlice(s).has_value());
  SliceContours replacement = stack.slices[index];
  for (auto& c : replacement.contours) {
    for (auto& p : c.points) p = p * scale;
  }
  StripMesh mirror = builder.mesh();
  test::checkDeltaMirrors(mirror, builder.replaceSlice(index, replacement), builder.mesh());
  ContourStack edited = stack;
  edited.slices[index] = replacement;
  StripMesh replaced = compact(builder.mesh());
  const MeshStats rebuilt = computeMeshStats(build(edited));
  CHECK(computeMeshStats(replaced).triangles == rebuilt.triangles);
  CHECK(computeMeshStats(replaced).volumeMl == doctest::Approx(rebuilt.volumeMl).epsilon(1e-6));
  return {std::move(replaced), std::move(edited)};
}

}  // namespace

TEST_SUITE("recon") {
  TEST_CASE("two separate bodies give two closed components") {
    ContourStack stack;
    for (int k = 0; k < 12; ++k) {
      const double z = -11.0 + 2.0 * k;
      const double r = std::sqrt(std::max(1.0, 144.0 - z * z));
      SliceContours s{z, {circle({-15, 0}, r), circle({15, 0}, 0.8 * r)}};
      stack.slices.push_back(s);
    }
    const StripMesh mesh = build(stack);
    test::checkSurfaceGuarantees(mesh, stack, 0.3, {4, 2});
  }

  TEST_CASE("a torus standing in the slices (every slice an annulus) has Euler characteristic 0") {
    ContourStack stack;
    const double R = 15.0, r = 6.0;
    for (int k = 0; k < 12; ++k) {
      const double z = -5.5 + 1.0 * k;
      const double w = std::sqrt(r * r - z * z);
      stack.slices.push_back(
          SliceContours{z, {circle({0, 0}, R + w), circle({0, 0}, R - w, 80, 0.1)}});
    }
    SurfaceBuilder b;
    const StripMesh mesh = build(stack, &b);
    const MeshStats st = test::checkSurfaceGuarantees(mesh, stack, 0.3, {0, 1});
    // Volume of the stacked annuli (prism rule) against the mesh: same order, within 6%.
    double prism = 0.0;
    for (const auto& s : stack.slices) prism += materialArea(s) * 1.0;
    CHECK(std::abs(st.volumeMl * 1000.0 - prism) / prism < 0.06);
    CHECK(b.warnings().empty());
  }

  TEST_CASE("an annulus's end lid bridges its hole past vertices on the bridge's line") {
    // A square ring whose square hole has two corners on the outer square's diagonal: the
    // bridge from the hole's rightmost corner (-4, -4) to the nearest outer corner (-10, -10)
    // touches the hole's corner (-6, -6) and runs across the hole, which the crossing test
    // (touching edges do not cross) let through: the end lids overlapped the hole (44
    // intersecting pairs, 2 non-manifold edges) before the second 2026-12-22 session.
    const std::vector<Vec2> outer{{-10, -10}, {10, -10}, {10, 10}, {-10, 10}};
    const std::vector<Vec2> hole{{-6, -6}, {-6, -4}, {-4, -4}, {-4, -6}};  // clockwise
    for (const int slices : {1, 2, 3}) {
      CAPTURE(slices);
      ContourStack stack;
      for (int k = 0; k < slices; ++k)
        stack.slices.push_back(SliceContours{1.0 * k, {Polygon{outer}, Polygon{hole}}});
      SurfaceBuilder b;
      const StripMesh mesh = build(stack, &b);
      const MeshStats st = test::checkSurfaceGuarantees(mesh, stack, 0.3, {0, 1});
      CHECK(st.volumeMl * 1000.0 == doctest::Approx(396.0 * slices).epsilon(0.02));
    }
    // Two holes on one vertical line (x = 0): the second hole's bridge goes to a vertex the
    // first hole's bridge made twice, (2, -1), and must join the copy whose edges open
    // towards it (the other copy folded the ring: 140-160 intersecting pairs, 2 non-manifold
    // edges in a sweep of such pairs of holes).
    const std::vector<Vec2> upperHole{{-2, 1}, {-2, 3}, {0, 3}, {0, 1}};
    const std::vector<Vec2> lowerHole{{0, -3}, {0, -1}, {2, -1}, {2, -3}};
    ContourStack two;
    for (int k = 0; k < 2; ++k) {
      two.slices.push_back(
          SliceContours{1.0 * k, {Polygon{outer}, Polygon{upperHole}, Polygon{lowerHole}}});
    }
    SurfaceBuilder b;
    const StripMesh mesh = build(two, &b);
    test::checkSurfaceGuarantees(mesh, two, 0.3, {-2, 1});
  }

  TEST_CASE("a bowl whose hole opens upward is closed with Euler characteristic 2") {
    ContourStack stack;
    for (int k = 0; k < 10; ++k) {
      const double z = 1.0 + 2.0 * k;
      SliceContours s{z, {circle({0, 0}, 10.0 + 0.6 * k)}};
      if (k >= 3) s.contours.push_back(circle({0, 0}, 2.0 + 0.9 * (k - 3), 64, 0.2));  // the cavity
      stack.slices.push_back(s);
    }
    const StripMesh mesh = build(stack);
    test::checkSurfaceGuarantees(mesh, stack, 0.3, {2, 1});
  }

  TEST_CASE("an island inside a hole is its own closed body") {
    ContourStack stack;
    for (int k = 0; k < 8; ++k) {
      const double z = 2.0 * k;
      SliceContours s{z, {circle({0, 0}, 20.0), circle({0, 0}, 14.0, 90, 0.1)}};
      if (k >= 2 && k <= 5) s.contours.push_back(circle({1, 0}, 6.0, 60, 0.3));
      stack.slices.push_back(s);
    }
    const StripMesh mesh = build(stack);
    // A thick tube (genus 1, Euler 0) around a separate rod (Euler 2).
    test::checkSurfaceGuarantees(mesh, stack, 0.3, {2, 2});
  }

  TEST_CASE("a tube splitting into two and into three stays one closed body") {
    for (const int branches : {2, 3}) {
      CAPTURE(branches);
      ContourStack stack;
      for (int k = 0; k < 6; ++k)
        stack.slices.push_back(SliceContours{2.0 * k, {circle({0, 0}, 12.0)}});
      for (int k = 6; k < 12; ++k) {
        SliceContours s{2.0 * k, {}};
        const double spread = 5.0 + 1.2 * (k - 6);
        for (int b = 0; b < branches; ++b) {
          const double a = 2.0 * M_PI * b / branches + 0.3;
          s.contours.push_back(circle({spread * std::cos(a), spread * std::sin(a)},
                                      branches == 2 ? 4.5 : 3.8, 72, 0.1 * b));
        }
        stack.slices.push_back(s);
      }
      SurfaceBuilder b;
      const StripMesh mesh = build(stack, &b);
      test::checkSurfaceGuarantees(mesh, stack, 0.3, {2, 1});
      CHECK(b.warnings().empty());
    }
  }

  TEST_CASE(
      "a trunk whose centre opens just before it splits opens into the gaps between the branches") {
    // Below the split the trunk is an annulus (its centre a 1 mm hole, over none of the
    // branches' material): split into one sector per branch, the hole joins the gaps, where
    // capping it made a bubble (Euler 4, two components).
    for (const bool splitsUp : {true, false}) {
      CAPTURE(splitsUp);
      const Polygon hole = reversed(circle({0, 0}, 1.0, 16, 0.1));
      std::vector<SliceContours> slices{{0.0, {circle({0, 0}, 12.0)}},
                                        {2.0, {circle({0, 0}, 12.0), hole}}};
      for (const double z : {4.0, 6.0}) {
        SliceContours s{z, {}};
        for (int b = 0; b < 3; ++b) {
          const double a = 2.0 * M_PI * b / 3 + 0.3;
          s.contours.push_back(circle({7.0 * std::cos(a), 7.0 * std::sin(a)}, 3.5, 60, 0.1 * b));
        }
        slices.push_back(s);
      }
      if (!splitsUp) slices = upsideDown(slices, 2.0);
      ContourStack stack;
      stack.slices = slices;
      SurfaceBuilder builder;
      const StripMesh mesh = build(stack, &builder);
      test::checkSurfaceGuarantees(mesh, stack, 0.3, {2, 1});
      CHECK(builder.warnings().empty());
    }
    // The analytic 1->3 tube cut into 8 slices, and into 40 shifted by +0.27 spacing: the
    // slice under the split has a 0.5 (1.5) mm² hole at its centre. At 40 the ridges' points
    // next to the small hole fall into it when moved onto the branches' bisector: they stay
    // on the straight line from leaf to leaf there.
    const ImplicitShape tube = tubeSplit3();
    for (const auto& [count, shift] :
         {std::pair{std::size_t{8}, 0.0}, std::pair{std::size_t{40}, 0.27}}) {
      CAPTURE(count);
      const ContourStack cut = cutAtSlabs(tube, count, shift);
      bool annulus = false;
      for (const SliceContours& s : cut.slices) annulus = annulus || s.contours.size() == 2;
      REQUIRE(annulus);
      test::checkSurfaceGuarantees(build(cut), cut, 0.3, {2, 1});
    }
  }

  TEST_CASE(
      "a split whose ridge would fold by the trunk's rim is tiled through its half-way sections") {
    // The analytic 1->2 tube cut into 8 and 60 slab-centre slices shifted as the bench's sweep
    // does: tiled directly, the split's ridge ran close to the trunk's rim and its triangles
    // crossed (7 and 17 pairs); the class is then tiled again through its sections.
    const ImplicitShape tube = tubeSplit2();
    for (const auto& [count, shift] :
         {std::pair{std::size_t{8}, -0.3}, std::pair{std::size_t{60}, 0.27}}) {
      CAPTURE(count);
      const ContourStack cut = cutAtSlabs(tube, count, shift);
      SurfaceBuilder builder;
      test::checkSurfaceGuarantees(build(cut, &builder), cut, 0.3, {2, 1});
      CHECK(builder.warnings().empty());
    }
  }

  TEST_CASE(
      "small sections budding off along the rim get ridges along the rim, not through the middle") {
    // A section of radius 10 above which it shrinks to 9.4 and three small buds (r 0.3) stand
    // at its rim, two 7 mm apart and one opposite: one 1->4 class whose dominant branch keeps
    // two runs, with a pocket of two buds and one of one. Before pockets, a run between the
    // buds went to a bud and one junction sat near the centre, 9 mm inside the solid (the
    // femur's 21 mm error).
    ContourStack stack;
    stack.slices.push_back(SliceContours{0.0, {circle({0, 0}, 10.0)}});
    SliceContours top{1.5, {circle({0, 0}, 9.4)}};
    for (const double a : {0.0, 0.7, M_PI})
      top.contours.push_back(circle({9.85 * std::cos(a), 9.85 * std::sin(a)}, 0.3, 24));
    stack.slices.push_back(top);
    stack.slices.push_back(SliceContours{3.0, {circle({0, 0}, 8.0)}});
    stack.slices[2].contours.push_back(top.contours[2]);  // one bud goes on
    // The ridges themselves are what is checked here: this step's tiling crosses itself (a
    // bud's loop a sliver above one trunk edge), so by default it would be a staircase.
    SurfaceOptions ridgesOnly;
    ridgesOnly.staircaseWhereCrossing = false;
    SurfaceBuilder b(ridgesOnly);
    const StripMesh mesh = build(stack, &b);
    CHECK(b.warnings().empty());
    const MeshStats st = computeMeshStats(mesh);
    CHECK(st.isWatertight);
    CHECK(st.isConsistentlyOriented);
    CHECK(st.components == 1);
    CHECK(st.euler == 2);
    std::size_t ridge = 0;
    for (const Vec3f& v : mesh.vertices) {
      if (v.z <= 0.0F || v.z >= 1.5F) continue;  // slice 0, or caps above slice 1
      ++ridge;
      CHECK(std::hypot(v.x, v.y) >
            7.0);  // near the rim (kept 0.3 edge, 1.4 mm, inside it), not near the centre
    }
    CHECK(ridge > 0);
    // Not yet free of self-intersections: a bud sitting on the rim above one trunk edge has
    // a sliver loop whose band folds into the dominant one (measured 13 pairs; 88 before
    // pockets). Ridges that follow each bud's Voronoi cell would remove them (README).
    CHECK(countSelfIntersections(mesh, 0, nullptr) <= 20);
    // By default that step is a staircase: nothing crosses, the topology is the same.
    SurfaceBuilder byDefault;
    const StripMesh stair = build(stack, &byDefault);
    CHECK(byDefault.staircaseSteps() == 1);
    const MeshStats ss = computeMeshStats(stair);
    CHECK(ss.isWatertight);
    CHECK(ss.isConsistentlyOriented);
    CHECK(ss.components == 1);
    CHECK(ss.euler == 2);
    CHECK(countSelfIntersections(stair, 0, nullptr) == 0);
  }

  TEST_CASE("a cavity whose walls do not taper gets a flat floor once the slice above it is in") {
    // A cup: discs on slices 0-2, then annuli (hole r 6) on slices 3-8. The hole starts at
    // slice 3; when slice 4 comes, its section is the same, so the floor is a wall down to
    // z 5 (half a spacing) and a flat lid there, not a dome. Every delta mirrors the mesh.
    // (By default the step below the hole's start is a staircase instead: its first cap, a
    // dome, strays more than 0.35 spacings from the staircase; the staircase's floor is the
    // same flat floor at z 5, checked at the end. Here the caps alone.)
    ContourStack stack;
    for (int k = 0; k < 9; ++k) {
      SliceContours s{2.0 * k, {circle({0, 0}, 10.0)}};
      if (k >= 3) s.contours.push_back(circle({0, 0}, 6.0, 64, 0.2));
      stack.slices.push_back(s);
    }
    SurfaceOptions capsOnly;
    capsOnly.staircaseDeviationPerSpacing = 0.0;
    SurfaceBuilder b(capsOnly);
    StripMesh mirror;
    for (std::size_t k = 0; k < stack.slices.size(); ++k) {
      auto d = b.addSlice(stack.slices[k]);
      test::checkDeltaMirrors(mirror, d, b.mesh());
      if (k == 4) {  // slice 4 reshapes the cavity's floor cap below slice 3: removed and added
        auto floorCap = [](const CapRef& c) { return c.slice == 3 && !c.isTop; };
        CHECK(std::count_if(d->capsRemoved.begin(), d->capsRemoved.end(), floorCap) == 1);
        CHECK(std::count_if(d->capsAdded.begin(), d->capsAdded.end(), floorCap) == 1);
      }
    }
    const StripMesh mesh = compact(b.mesh());
    test::checkSurfaceGuarantees(mesh, stack, 0.3, {2, 1});
    std::size_t floor = 0;
    for (const Vec3f& v : mesh.vertices) {
      if (v.z > 4.0F && v.z < 6.0F) {
        CHECK(v.z == doctest::Approx(5.0));
        CHECK(std::hypot(v.x, v.y) < 6.0 + 1e-3);
        ++floor;
      }
    }
    CHECK(floor > 0);
    // The same stack in one go gives the same surface.
    SurfaceBuilder again(capsOnly);
    CHECK(computeMeshStats(mesh).volumeMl ==
          doctest::Approx(computeMeshStats(build(stack, &again)).volumeMl).epsilon(1e-9));
    // By default: one staircase step, the same volume (wall to z 5, flat floor there).
    SurfaceBuilder byDefault;
    const StripMesh stair = build(stack, &byDefault);
    CHECK(byDefault.staircaseSteps() == 1);
    test::checkSurfaceGuarantees(stair, stack, 0.3, {2, 1});
    CHECK(computeMeshStats(stair).volumeMl ==
          doctest::Approx(computeMeshStats(mesh).volumeMl).epsilon(1e-6));
  }

  TEST_CASE("one blob splitting into two that merge again is a torus lying across the slices") {
    // Bottom of the ring, its two sides, its top: genus 1, Euler characteristic 0.
    const ContourStack stack = blobsAndPairs(14, 4, 10, true);
    SurfaceBuilder b;
    const StripMesh mesh = build(stack, &b);
    test::checkSurfaceGuarantees(mesh, stack, 0.3, {0, 1});
    CHECK(b.warnings().empty());
  }

  TEST_CASE("two rods merging into one and splitting again stay genus 0") {
    const ContourStack stack = blobsAndPairs(14, 4, 10, false);
    SurfaceBuilder b;
    const StripMesh mesh = build(stack, &b);
    test::checkSurfaceGuarantees(mesh, stack, 0.3, {2, 1});
    CHECK(b.warnings().empty());
  }

  TEST_CASE("an N to M class is tiled by its largest overlaps, not capped on both sides") {
    // Below: a disk A and a small island b beside it; above: A shifted 5 mm, so that it covers
    // b, and an island c on A's far side, covered by A below. One class, two contours on each
    // side. Largest overlap first: A with A above, then b merging into it; c would make the
    // group N to M and starts as a body of its own.
    ContourStack stack;
    stack.slices.push_back(SliceContours{0.0, {circle({0, 0}, 10.0), circle({14, 0}, 2.0, 32)}});
    stack.slices.push_back(SliceContours{2.0, {circle({5, 0}, 10.0), circle({-9, 0}, 2.0, 32)}});
    // The tiling alone (no staircase for a tiling that strays from it): capped on both sides
    // (before), the class came out as four bodies; by largest overlaps, two.
    SurfaceOptions tiledOnly;
    tiledOnly.staircaseDeviationPerSpacing = 0.0;
    SurfaceBuilder b(tiledOnly);
    const StripMesh mesh = build(stack, &b);
    test::checkSurfaceGuarantees(mesh, stack, 0.3, {4, 2});
    REQUIRE(b.warnings().size() == 1);
    CHECK(b.warnings()[0].find("linked by their largest overlaps as [ 0 1 -> 0 ], the others "
                               "capped") != std::string::npos);
    CHECK(b.staircaseSteps() == 0);
    // By default c's own body (its cap a spacing's fraction above A's band, inside A's region
    // below) strays from the step's staircase by more than 0.35 spacings, and the staircase
    // joins the three as their overlaps say: one body, no warning.
    SurfaceBuilder d;
    test::checkSurfaceGuarantees(build(stack, &d), stack, 0.3, {2, 1});
    CHECK(d.warnings().empty());
    CHECK(d.staircaseSteps() == 1);
  }

  TEST_CASE("replacing a slice next to branches, holes and caps equals rebuilding the stack") {
    // A ring that branches (1 -> 2 -> 1) with a cavity in its bottom (a hole on slices 1 and 2
    // only). The hole ends under the gap between the two branches (over no material), so it
    // opens into that gap (the trunk's annulus split into one sector per branch) and the
    // cavity is part of the outside: a torus, Euler 0, one component. (Before the annulus
    // split it closed as a bubble: Euler 2, two components.)
    ContourStack stack = blobsAndPairs(12, 3, 9, true);
    for (const int k : {1, 2})
      stack.slices[static_cast<std::size_t>(k)].contours.push_back(circle({0, 0}, 3.0, 40, 0.3));
    for (const std::size_t index : {std::size_t{0}, std::size_t{2}, std::size_t{3}, std::size_t{8},
                                    std::size_t{9}, std::size_t{11}}) {
      CAPTURE(index);
      const auto [replaced, edited] = replaceScaled(stack, index, 1.05);
      test::checkSurfaceGuarantees(replaced, edited, 0.3, {0, 1});
    }
  }

  TEST_CASE(
      "a pit in an end face, seen on one slice as a hole over no material, opens into the "
      "outside") {
    // A disk r 20 with a small hole beside a narrower section above (or below): the hole is a
    // pit whose mouth lies in the step between them, not a closed bubble (which would add a
    // second component and 2 to the Euler characteristic).
    for (const bool opensUp : {true, false}) {
      for (const double holeX : {12.0, 15.0}) {
        CAPTURE(opensUp);
        CAPTURE(holeX);
        const Polygon hole = reversed(circle({holeX, 0}, 1.5, 24, 0.1));
        std::vector<SliceContours> slices{{0.0, {circle({0, 0}, 19.0, 80)}},
                                          {3.0, {circle({0, 0}, 20.0, 80), hole}},
                                          {6.0, {circle({0, 0}, 8.0, 40)}},
                                          {9.0, {circle({0, 0}, 6.5, 40)}}};
        if (!opensUp) slices = upsideDown(slices, 3.0);  // the pit opens downward
        ContourStack stack;
        stack.slices = slices;
        SurfaceBuilder builder;
        const StripMesh mesh = build(stack, &builder);
        CHECK(builder.warnings().empty());
        const MeshStats st = test::checkSurfaceGuarantees(mesh, stack, 0.3, {2, 1});
        // The pit's walls are part of the surface: its volume is the material's.
        CHECK(st.volumeMl > 0.0);
        // Still incremental: replacing any slice (scaled by 1.02) equals rebuilding the stack.
        for (std::size_t index = 0; index < stack.slices.size(); ++index) {
          CAPTURE(index);
          const MeshStats replaced = computeMeshStats(replaceScaled(stack, index, 1.02).first);
          CHECK(replaced.euler == 2);
          CHECK(replaced.components == 1);
        }
      }
    }
  }

  TEST_CASE("a C closing into an O closes its notch flat at mid-height") {
    // The analytic C (a slot through the wall of a cup, its ceiling at z 12) cut into 12 slices
    // (2.5 mm: the C at 11.25, the O at 13.75), both ways up. Tiled straight from the C to the
    // O, the notch's ceiling rose from mid-height to the O's slice and was 1.65 mm from the
    // truth (marching cubes: 1.29). Now the C rises straight to mid-height, where the notch is
    // a flat ceiling and the O's contours begin: 1.02 mm (the largest distance is elsewhere).
    const ImplicitShape shape = cShapeToO();
    const ContourStack cut = cutAtSlabs(shape, 12, 0.0);
    const double spacing = cut.slices[1].zMm - cut.slices[0].zMm;
    const double zC = cut.slices[4].zMm, zMid = zC + 0.5 * spacing;
    REQUIRE(cut.slices[4].contours.size() == 1);
    REQUIRE(cut.slices[5].contours.size() == 2);
    for (const bool flipped : {false, true}) {
      CAPTURE(flipped);
      ContourStack stack = cut;
      if (flipped) stack.slices = upsideDown(cut.slices, spacing);
      SurfaceBuilder builder;
      StripMesh mesh = build(stack, &builder);
      CHECK(builder.warnings().empty());
      test::checkSurfaceGuarantees(mesh, stack, 0.3, {2, 1});
      if (flipped) {  // back into the solid's frame
        const double top = cut.slices.back().zMm;
        for (Vec3f& v : mesh.vertices) v.z = static_cast<float>(top - v.z);
      }
      // Every vertex of the C is copied at mid-height (its walls rise straight), the slot's
      // ceiling there included; none lies between the C's slice and mid-height.
      std::size_t atMid = 0, between = 0;
      for (const Vec3f& v : mesh.vertices) {
        if (std::abs(v.z - zMid) < 1e-4) ++atMid;
        if (v.z > zC + 1e-3 && v.z < zMid - 1e-3) ++between;
      }
      const std::size_t cIndex = flipped ? cut.slices.size() - 1 - 4 : 4;
      CHECK(atMid >= builder.tessellated(cIndex).size() + 2);
      CHECK(between == 0);
      const SurfaceDistance d = surfaceDistance(mesh, implicitSurfaceMesh(shape, 0.4), 0.3);
      CHECK_MESSAGE(d.hausdorff <= 1.15, "Hausdorff " << d.hausdorff << " mm");
      // Still incremental: replacing the C or the O (scaled by 1.01) equals rebuilding.
      for (const std::size_t index : {std::size_t{4}, std::size_t{5}}) {
        const MeshStats replaced = computeMeshStats(replaceScaled(stack, index, 1.01).first);
        CHECK(replaced.euler == 2);
      }
    }
  }

  TEST_CASE("notches with walls of several vertices, or two notches in one contour, close over") {
    // Drawn contours, 2 mm apart, both ways up: two slices of a notched disk (radius 15) below
    // two of the disk with its cavities closed over and one of the plain disk (the cavities
    // end there: blind pockets opening through the notches, Euler 2). One notch (a slot of
    // half-width 3 into a cavity of radius 6) with its walls sampled every mm closes flat at
    // mid-height; two notches in one contour (two holes of one outer contour) close through
    // the other slice's contours copied at mid-height.
    auto hole = [](Vec2 c, double r) { return reversed(circle(c, r, 48)); };
    for (const bool two : {false, true}) {
      for (const bool flipped : {false, true}) {
        CAPTURE(two);
        CAPTURE(flipped);
        std::vector<SliceContours> slices;
        for (int k = 0; k < 5; ++k) {
          SliceContours s{2.0 * k, {}};
          if (k < 2) {
            s.contours.push_back(two ? twoSlots(15.0, 6.0, 3.0, 1.5)
                                     : cWithSlot(0.0, 15.0, 6.0, 3.0, 1.0));
          } else {
            s.contours.push_back(circle({0, 0}, 15.0));
            if (k == 4) {
              // the top: the cavities have ended
            } else if (two) {
              s.contours.push_back(hole({-6.0, 0}, 3.0));
              s.contours.push_back(hole({6.0, 0}, 3.0));
            } else {
              s.contours.push_back(hole({0, 0}, 6.0));
            }
          }
          slices.push_back(std::move(s));
        }
        if (flipped) slices = upsideDown(slices, 2.0);
        ContourStack stack;
        stack.slices = slices;
        SurfaceOptions options;
        options.maxEdgeMm = 1.5;  // the slot's walls keep vertices between their ends
        SurfaceBuilder builder(options);
        const StripMesh mesh = build(stack, &builder);
        CHECK(builder.warnings().empty());
        test::checkSurfaceGuarantees(mesh, stack, 0.3, {2, 1});
        // Closed at mid-height (z 3; 5 upside down): the C's vertices (one notch: nothing
        // between its slice and mid-height) or the O's (two notches: the split's ridges lie
        // between) are copied there.
        const double zC = flipped ? 6.0 : 2.0, zMid = flipped ? 5.0 : 3.0;
        std::size_t atMid = 0, between = 0;
        for (const Vec3f& v : mesh.vertices) {
          atMid += std::abs(v.z - zMid) < 1e-4 ? 1 : 0;
          between += std::abs(v.z - zC) > 1e-4 && std::abs(v.z - zMid) > 1e-4 &&
                             (v.z - zC) * (v.z - zMid) < 0.0
                         ? 1
                         : 0;
        }
        const std::size_t cSlice = flipped ? 3 : 1, oSlice = 2;
        if (two) {
          CHECK(atMid >= builder.tessellated(oSlice, 0).size() +
                             builder.tessellated(oSlice, 1).size() +
                             builder.tessellated(oSlice, 2).size());
          CHECK(between > 0);
        } else {
          CHECK(atMid >= builder.tessellated(cSlice).size());
          CHECK(between == 0);
        }
        // Still incremental: replacing a slice next to the notch equals rebuilding.
        CHECK(computeMeshStats(replaceScaled(stack, cSlice, 1.01).first).euler == 2);
      }
    }
  }

  TEST_CASE("a pit beside one branch of a splitting trunk opens into the outside too") {
    // A disk r 20 with a small hole splits into two disks above; the hole lies beside the right
    // one, over no material: it opens into the step beside that branch (one body, Euler 2).
    // (Branches of r 6 to 6.5 at x = +-8 to 9 give the same topology but 3-4 intersecting
    // triangle pairs where the pit's ridge passes the branch loop's ridge: see the README.)
    const Polygon hole = reversed(circle({17.0, -1}, 1.0, 20, 0.1));
    ContourStack stack;
    stack.slices = {{0.0, {circle({0, 0}, 19.0, 80)}},
                    {3.0, {circle({0, 0}, 20.0, 80), hole}},
                    {6.0, {circle({-9, -1}, 7.0, 48), circle({9, -1}, 7.0, 48, 0.1)}},
                    {9.0, {circle({-9, -1}, 6.0, 48), circle({9, -1}, 6.0, 48, 0.1)}}};
    SurfaceBuilder builder;
    const StripMesh mesh = build(stack, &builder);
    CHECK(builder.warnings().empty());
    test::checkSurfaceGuarantees(mesh, stack, 0.3, {2, 1});
  }
}
