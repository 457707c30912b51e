// Branching bands through their half-way sections (detail::midSections, branchesDiffer, and
// SurfaceBuilder's branch bands): the section of a trunk and its branches by shape-based
// interpolation, in one piece or one per branch, and the surface tiled through it.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "recon/contour_ops.hpp"
#include "recon/detail/mid_section.hpp"
#include "recon/metrics.hpp"
#include "recon/reslice.hpp"
#include "recon/self_intersection.hpp"
#include "recon/surface_builder.hpp"
#include "support/surface_checks.hpp"

using namespace contessa;
using namespace contessa::recon;

namespace {

std::vector<Vec2> ellipse(Vec2 c, double rx, double ry, int n = 96) {
  std::vector<Vec2> p;
  for (int k = 0; k < n; ++k) {
    const double t = 2.0 * M_PI * k / n;
    p.push_back({c.x + rx * std::cos(t), c.y + ry * std::sin(t)});
  }
  return p;
}

std::size_t verticesAtZ(const StripMesh& m, double z) {
  return static_cast<std::size_t>(
      std::count_if(m.vertices.begin(), m.vertices.end(),
                    [&](const Vec3f& v) { return std::abs(v.z - z) < 1e-4; }));
}

}  // namespace

TEST_SUITE("recon") {
  TEST_CASE("the half-way section of a trunk and its branches is one piece or one per branch") {
    std::vector<std::vector<Vec2>> mids;
    // Branches near the trunk's centre: half-way the section is still one piece. At the
    // centre the trunk is 10 deep and the branches 3 away: mean -3.5, inside.
    const std::vector<std::vector<Vec2>> near = {ellipse({6, 0}, 3, 3), ellipse({-6, 0}, 3, 3)};
    REQUIRE(detail::midSections(ellipse({0, 0}, 10, 10), near, 0.2, mids));
    REQUIRE(mids.size() == 1);
    CHECK(signedArea(mids[0]) > 0.0);
    for (const Vec2 q : {Vec2{0, 0}, Vec2{6, 0}, Vec2{-6, 0}}) CHECK(containsPoint(mids[0], q));
    // Branches at the ends of a flat trunk: at its centre the trunk is 4 deep and the
    // branches 6 away (mean +1, outside), so the section has split.
    const std::vector<std::vector<Vec2>> far = {ellipse({9, 0}, 3, 3), ellipse({-9, 0}, 3, 3)};
    REQUIRE(detail::midSections(ellipse({0, 0}, 12, 4), far, 0.2, mids));
    REQUIRE(mids.size() == 2);
    for (const auto& m : mids) {
      CHECK(signedArea(m) > 0.0);
      CHECK_FALSE(containsPoint(m, Vec2{0, 0}));
      CHECK(containsPoint(m, Vec2{9, 0}) != containsPoint(m, Vec2{-9, 0}));
    }
    // Branches far outside a small trunk: nothing is inside half-way.
    const std::vector<std::vector<Vec2>> away = {ellipse({20, 0}, 2, 2), ellipse({-20, 0}, 2, 2)};
    CHECK_FALSE(detail::midSections(ellipse({0, 0}, 2, 2), away, 0.2, mids));
  }

  TEST_CASE("a trunk differs from its branches where a vertex of one is far from the other") {
    const std::vector<Vec2> trunk = ellipse({0, 0}, 10, 10);
    const std::vector<std::vector<Vec2>> alike = {ellipse({0, 0.5}, 10, 9.5)};
    CHECK_FALSE(detail::branchesDiffer(trunk, alike, 1.5));  // at most 1 mm apart
    // Two small branches: the trunk's rim at (0, +-10) is 9.2 mm from both.
    const std::vector<std::vector<Vec2>> small = {ellipse({7, 0}, 3, 3), ellipse({-7, 0}, 3, 3)};
    CHECK(detail::branchesDiffer(trunk, small, 3.0));
    CHECK_FALSE(detail::branchesDiffer(trunk, small, 9.5));
    // A branch vertex far outside the trunk counts too.
    const std::vector<std::vector<Vec2>> outside = {ellipse({0, 0}, 10, 10),
                                                    ellipse({30, 0}, 1, 1)};
    CHECK(detail::branchesDiffer(trunk, outside, 3.0));
  }

  TEST_CASE("a branching band whose contours differ much is tiled through its half-way sections") {
    // A round trunk over two small branches 1 mm up (half-way the section is one piece: the
    // split happens above it), and a flat trunk whose branches sit at its ends (one piece per
    // branch half-way: the split happens below it), each splitting upwards and, read the
    // other way, merging.
    struct Case {
      std::vector<Vec2> trunk;
      std::vector<std::vector<Vec2>> branches;
    };
    const Case cases[] = {
        {ellipse({0, 0}, 12, 12), {ellipse({7, 0}, 3, 3), ellipse({-7, 0}, 3, 3)}},
        {ellipse({0, 0}, 12, 4), {ellipse({9, 0}, 3, 3), ellipse({-9, 0}, 3, 3)}},
    };
    for (const Case& c : cases) {
      for (const bool splitsUp : {true, false}) {
        CAPTURE(splitsUp);
        ContourStack stack;
        SliceContours trunk{0.0, {Polygon{c.trunk}}}, branches{1.0, {}};
        for (const auto& b : c.branches) branches.contours.push_back(Polygon{b});
        if (!splitsUp) {
          trunk.zMm = 1.0;
          branches.zMm = 0.0;
        }
        stack.slices = splitsUp ? std::vector<SliceContours>{trunk, branches}
                                : std::vector<SliceContours>{branches, trunk};
        // The half-way sections themselves: steps whose sections lie far apart, or whose
        // tiling strays from the staircase, are not made staircases here.
        SurfaceOptions on;
        on.staircaseGapPerSpacing = 0.0;
        on.staircaseDeviationPerSpacing = 0.0;
        SurfaceBuilder builder(on);
        for (const auto& s : stack.slices) REQUIRE(builder.addSlice(s).has_value());
        const StripMesh& mesh = builder.mesh();
        test::checkSurfaceGuarantees(mesh, stack, 0.3, {2, 1});
        CHECK(builder.warnings().empty());
        // The sections' vertices at mid-height (direct tiling has only ridge vertices between
        // the slices, none exactly half-way but the junctions).
        CHECK(verticesAtZ(mesh, 0.5) > 20);
        // Turned off, the band is tiled directly: the same guarantees, no section.
        SurfaceOptions off = on;
        off.midSectionGapPerSpacing = 0.0;
        SurfaceBuilder direct(off);
        for (const auto& s : stack.slices) REQUIRE(direct.addSlice(s).has_value());
        test::checkSurfaceGuarantees(direct.mesh(), stack, 0.3, {2, 1});
        CHECK(verticesAtZ(direct.mesh(), 0.5) < verticesAtZ(mesh, 0.5));
      }
    }
  }

  TEST_CASE("replacing a branch slice tiled through half-way sections equals rebuilding") {
    ContourStack stack;
    stack.slices.push_back(SliceContours{0.0, {Polygon{ellipse({0, 0}, 12, 12)}}});
    stack.slices.push_back(
        SliceContours{1.0, {Polygon{ellipse({7, 0}, 3, 3)}, Polygon{ellipse({-7, 0}, 3, 3)}}});
    stack.slices.push_back(
        SliceContours{2.0, {Polygon{ellipse({7.5, 0}, 3, 3)}, Polygon{ellipse({-7.5, 0}, 3, 3)}}});
    SurfaceBuilder builder;
    for (const auto& s : stack.slices) REQUIRE(builder.addSlice(s).has_value());
    SliceContours moved = stack.slices[1];
    for (Polygon& c : moved.contours)
      for (Vec2& p : c.points) p = p + Vec2{0.0, 0.8};
    StripMesh mirror = builder.mesh();
    test::checkDeltaMirrors(mirror, builder.replaceSlice(1, moved), builder.mesh());
    ContourStack edited = stack;
    edited.slices[1] = moved;
    test::checkSurfaceGuarantees(builder.mesh(), edited, 0.3, {2, 1});
    SurfaceBuilder rebuilt;
    for (const auto& s : edited.slices) REQUIRE(rebuilt.addSlice(s).has_value());
    CHECK(verticesAtZ(rebuilt.mesh(), 0.5) > 20);  // the sections of the band below the branches
    CHECK(computeMeshStats(builder.mesh()).triangles == computeMeshStats(rebuilt.mesh()).triangles);
    CHECK(computeMeshStats(builder.mesh()).volumeMl ==
          doctest::Approx(computeMeshStats(rebuilt.mesh()).volumeMl).epsilon(1e-9));
  }
}
