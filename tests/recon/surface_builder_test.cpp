#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>

#include "recon/analytic_shapes.hpp"
#include "recon/contour_ops.hpp"
#include "recon/contour_stack_io.hpp"
#include "recon/hausdorff.hpp"
#include "recon/surface_builder.hpp"
#include "support/paths.hpp"
#include "support/surface_checks.hpp"

using namespace contessa;
using namespace contessa::recon;

namespace {

StripMesh build(const ContourStack& stack, SurfaceOptions o = {}) {
  auto m = reconstruct(stack, o);
  REQUIRE_MESSAGE(m.has_value(), (m ? "" : m.error().message));
  return *m;
}

// Triangles as sorted position triples rotated to start at the smallest vertex (winding kept).
std::multiset<std::tuple<float, float, float, float, float, float, float, float, float>>
triangleSet(const StripMesh& m) {
  std::multiset<std::tuple<float, float, float, float, float, float, float, float, float>> out;
  forEachTriangle(m, [&](Triangle t) {
    std::array<Vec3f, 3> v{m.vertices[t.a], m.vertices[t.b], m.vertices[t.c]};
    auto key = [](Vec3f p) { return std::tuple(p.x, p.y, p.z); };
    std::size_t first = 0;
    for (std::size_t k = 1; k < 3; ++k) {
      if (key(v[k]) < key(v[first])) first = k;
    }
    std::rotate(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(first), v.end());
    out.emplace(v[0].x, v[0].y, v[0].z, v[1].x, v[1].y, v[1].z, v[2].x, v[2].y, v[2].z);
  });
  return out;
}

double relErr(double a, double b) { return std::abs(a - b) / std::abs(b); }

}  // namespace

TEST_SUITE("recon") {
  // Chords of a convex contour lie inside it, so tessellating at tolerance t loses about
  // (2/3)·t·perimeter of each slice's area (2% on a 20 mm sphere at the default 0.3 mm).
  // Volume accuracy is therefore checked at fine spacing AND a fine tolerance (0.1 mm).
  TEST_CASE("a finely sliced sphere gives a closed surface within 1% of its volume") {
    const RadialShape s = sphereShape(20.0);
    const auto zs = slabCentres(s, 60);
    const ContourStack stack = sliceShape(s, zs, 240, 0.3);
    SurfaceOptions fine;
    fine.toleranceMm = 0.1;
    const StripMesh mesh = build(stack, fine);
    const MeshStats st = test::checkSurfaceGuarantees(mesh, stack, 0.1);
    CHECK(relErr(st.volumeMl, shapeVolumeMl(s)) < 0.01);
    CHECK(st.indicesPerTriangle < 1.2);
  }

  TEST_CASE("a finely sliced ellipsoid gives a closed surface within 1% of its volume") {
    const RadialShape s = ellipsoidShape(25.0, 15.0, 30.0);
    const ContourStack stack = sliceShape(s, slabCentres(s, 80), 300, 0.0);
    SurfaceOptions fine;
    fine.toleranceMm = 0.1;
    const StripMesh mesh = build(stack, fine);
    const MeshStats st = test::checkSurfaceGuarantees(mesh, stack, 0.1);
    CHECK(relErr(st.volumeMl, shapeVolumeMl(s)) < 0.01);
  }

  TEST_CASE(
      "a cylinder closes with flat lids half a slice beyond its end slices, a sphere with domes") {
    const RadialShape s = cylinderShape(10.0, 30.0);
    const auto zs = slabCentres(s, 15);  // 2 mm slabs, end slices 1 mm inside the flat ends
    const ContourStack stack = sliceShape(s, zs, 120, 0.0);
    const StripMesh mesh = build(stack);
    const MeshStats st = test::checkSurfaceGuarantees(mesh, stack, 0.3);
    // Between the end slices the surface is the prism over the tessellated circle (area A).
    // The sections do not taper towards the ends, so each cap is a wall up to the flat end
    // (h = 1 mm out) and a lid: the solid is the prism over the tessellated circle, h longer
    // at each end.
    SurfaceBuilder builder;
    for (const auto& sl : stack.slices) REQUIRE(builder.addSlice(sl).has_value());
    const double a = signedArea(builder.tessellated(0));
    const double prism = a * (zs.back() - zs.front() + 2.0) / 1000.0;
    CHECK(st.volumeMl == doctest::Approx(prism).epsilon(0.01));
    CHECK(st.boundsMaxMm.z == doctest::Approx(zs.back() + 1.0));
    CHECK(st.boundsMinMm.z == doctest::Approx(zs.front() - 1.0));
    // A sphere's end sections shrink about 3x from one slice in (2.85x here): its caps stay
    // domes, whose top is at most a small flat ring (measured 0.28 of the end section's
    // radius), not a lid over the end section.
    const RadialShape ball = sphereShape(20.0);
    const auto bz = slabCentres(ball, 20);
    const StripMesh bm = build(sliceShape(ball, bz, 160, 0.0));
    const double endRadius = std::sqrt(20.0 * 20.0 - bz.back() * bz.back());
    for (const Vec3f& v : bm.vertices) {
      if (v.z > bz.back() + 0.99) CHECK(std::hypot(v.x, v.y) < 0.35 * endRadius);
    }
    const MeshStats bst = computeMeshStats(bm);
    CHECK(bst.boundsMaxMm.z <= bz.back() + 1.0 + 1e-4);
  }

  TEST_CASE(
      "a prostate-like gland at 18 slices is closed, compact and within 0.5 mm of the truth") {
    RadialShape s = prostateShape();
    SUBCASE("2 mm apart") {}
    SUBCASE("3 mm apart (a flat lid in the end plane would miss the tip by 1.5 mm)") {
      s.zMinMm = -27.0;
      s.zMaxMm = 27.0;
    }
    const ContourStack stack = sliceShape(s, slabCentres(s, 18), 180, 0.1);
    const StripMesh mesh = build(stack);
    const MeshStats st = test::checkSurfaceGuarantees(mesh, stack, 0.3);
    CHECK(relErr(st.volumeMl, shapeVolumeMl(s)) < 0.04);
    CHECK(st.triangles < 1549);  // a twentieth of marching cubes' 30988 on such a gland
    CHECK(st.indicesPerTriangle <= 1.15);
    const SurfaceDistance d = surfaceDistance(mesh, trueSurfaceMesh(s, 400, 720), 0.25);
    CHECK_MESSAGE(d.hausdorff <= 0.5, "Hausdorff " << d.hausdorff << " mm");
  }

  TEST_CASE("irregular slice spacing still gives a closed surface") {
    const RadialShape s = sphereShape(15.0);
    std::vector<double> zs;
    for (double z = -14.0; z < 14.0; z += 0.6 + 0.5 * std::abs(std::sin(z * 1.7))) zs.push_back(z);
    const ContourStack stack = sliceShape(s, zs, 150, 0.0);
    const StripMesh mesh = build(stack);
    const MeshStats st = test::checkSurfaceGuarantees(mesh, stack, 0.3);
    CHECK(relErr(st.volumeMl, shapeVolumeMl(s)) < 0.05);
  }

  TEST_CASE("contours with very different point counts tile without spikes") {
    const RadialShape s = ellipsoidShape(18.0, 12.0, 20.0);
    const auto zs = slabCentres(s, 16);
    ContourStack stack;
    for (std::size_t k = 0; k < zs.size(); ++k) {
      const double z = zs[k];
      const std::size_t points = (k % 2 == 0) ? 500 : 9;  // dense digitising vs a coarse polygon
      stack.slices.push_back(
          sliceShape(s, std::span(&z, 1), points, 0.37 * static_cast<double>(k)).slices[0]);
    }
    const StripMesh mesh = build(stack);
    const MeshStats st = test::checkSurfaceGuarantees(mesh, stack, 0.3);
    CHECK(st.minAngleDegMin > 0.5);
    // No spikes: every vertex stays within the solid's bounding box plus the cap height.
    CHECK(st.boundsMaxMm.x <= 18.0 + 1e-3);
    CHECK(st.boundsMinMm.x >= -18.0 - 1e-3);
  }

  TEST_CASE("circles over squares close with fans, and replacing a slice keeps them right") {
    ContourStack stack;
    for (int k = 0; k < 8; ++k) {
      SliceContours sl;
      sl.zMm = 2.0 * k;
      Polygon p;
      if (k % 2 == 0) {
        for (int i = 0; i < 400; ++i) {
          const double t = 2.0 * M_PI * i / 400.0;
          p.points.push_back({15.0 * std::cos(t), 15.0 * std::sin(t)});
        }
      } else {
        p.points = {{-11, -11}, {11, -11}, {11, 11}, {-11, 11}};
      }
      sl.contours.push_back(p);
      stack.slices.push_back(sl);
    }
    SurfaceOptions o;
    o.toleranceMm = 0.05;
    o.midSectionGapPerSpacing = 0.0;  // the bands tiled directly: the fans are what is tested
    SurfaceBuilder builder(o);
    for (const auto& sl : stack.slices) REQUIRE(builder.addSlice(sl).has_value());
    const MeshStats st = test::checkSurfaceGuarantees(builder.mesh(), stack, 0.05);
    CHECK(st.fans > 0);
    CHECK(st.trianglesInFans > st.triangles / 4);
    SliceContours wider = stack.slices[3];
    for (auto& q : wider.contours[0].points) q = q * 1.2;
    StripMesh mirror = builder.mesh();
    auto d = builder.replaceSlice(3, wider);
    test::checkDeltaMirrors(mirror, d, builder.mesh());
    stack.slices[3] = wider;
    CHECK(triangleSet(compact(builder.mesh())) == triangleSet(build(stack, o)));
    test::checkSurfaceGuarantees(compact(builder.mesh()), stack, 0.05);
  }

  TEST_CASE("shifted and rotated contours tile along the solid, not across it") {
    RadialShape s = ellipsoidShape(14.0, 8.0, 20.0);
    SUBCASE("oblique") { s.shiftPerMm = Vec2{0.6, -0.3}; }
    SUBCASE("twisted") { s.twistRadPerMm = 0.05; }
    SUBCASE("both, with contours starting at unrelated points") {
      s.shiftPerMm = Vec2{0.4, 0.4};
      s.twistRadPerMm = 0.03;
    }
    const auto zs = slabCentres(s, 20);
    ContourStack stack;
    for (std::size_t k = 0; k < zs.size(); ++k) {
      const double z = zs[k];
      stack.slices.push_back(
          sliceShape(s, std::span(&z, 1), 160, 1.3 * static_cast<double>(k)).slices[0]);
    }
    SurfaceOptions fine;
    fine.toleranceMm = 0.1;
    const StripMesh mesh = build(stack, fine);
    const MeshStats st = test::checkSurfaceGuarantees(mesh, stack, 0.1);
    CHECK(relErr(st.volumeMl, shapeVolumeMl(s)) < 0.025);
    const SurfaceDistance d = surfaceDistance(mesh, trueSurfaceMesh(s, 300, 400), 0.5);
    CHECK(d.hausdorff < 1.0);
  }

  TEST_CASE("the mesh is closed after every slice and deltas mirror it exactly") {
    const RadialShape s = prostateShape();
    const ContourStack stack = sliceShape(s, slabCentres(s, 12), 120, 0.0);
    SurfaceBuilder builder;
    StripMesh mirror;
    for (std::size_t k = 0; k < stack.slices.size(); ++k) {
      auto d = builder.addSlice(stack.slices[k]);
      test::checkDeltaMirrors(mirror, d, builder.mesh());
      CHECK(d->capsAdded.size() == (k == 0 ? 2U : (k == 1 ? 2U : 1U)));
      const MeshStats st = computeMeshStats(builder.mesh());
      CHECK(st.isWatertight);
      CHECK(st.isConsistentlyOriented);
      CHECK(st.euler == 2);
      CHECK(st.volumeMl > 0.0);
      if (k >= 2) {  // only the top cap goes; everything before it is kept
        CHECK(d->keepVertices > 0);
        CHECK(d->capsRemoved.size() == 1);
        CHECK(d->capsRemoved[0].isTop);
      }
    }
  }

  TEST_CASE("replacing a slice re-tiles only its bands and equals a rebuild") {
    const RadialShape s = ellipsoidShape(16.0, 11.0, 18.0);
    ContourStack stack = sliceShape(s, slabCentres(s, 10), 100, 0.0);
    RadialShape fatter = s;
    fatter.semiAxisXMm = 17.5;
    for (std::size_t index :
         {std::size_t{0}, std::size_t{1}, std::size_t{5}, std::size_t{8}, std::size_t{9}}) {
      CAPTURE(index);
      SurfaceBuilder builder;
      for (const auto& sl : stack.slices) REQUIRE(builder.addSlice(sl).has_value());
      const double z = stack.slices[index].zMm;
      const SliceContours replacement = sliceShape(fatter, std::span(&z, 1), 130, 0.2).slices[0];
      StripMesh mirror = builder.mesh();
      const std::size_t before = mirror.strips.size();
      auto d = builder.replaceSlice(index, replacement);
      test::checkDeltaMirrors(mirror, d, builder.mesh());
      // Local: the appended strips are two bands and the caps, not the whole mesh.
      CHECK(d->strips.size() < before / 2);
      ContourStack edited = stack;
      edited.slices[index] = replacement;
      const StripMesh rebuilt = build(edited);
      CHECK(triangleSet(compact(builder.mesh())) == triangleSet(rebuilt));
      test::checkSurfaceGuarantees(compact(builder.mesh()), edited, 0.3);
    }
  }

  TEST_CASE("a single slice is closed by two caps") {
    const RadialShape s = sphereShape(10.0);
    const double z = 0.0;
    const ContourStack stack = sliceShape(s, std::span(&z, 1), 64, 0.0);
    const StripMesh mesh = build(stack);
    test::checkSurfaceGuarantees(mesh, stack, 0.3);
  }

  TEST_CASE("bad slices are refused and leave the surface as it was") {
    const RadialShape s = sphereShape(10.0);
    const auto zs = slabCentres(s, 4);
    const ContourStack stack = sliceShape(s, zs, 64, 0.0);
    SurfaceBuilder builder;
    REQUIRE(builder.addSlice(stack.slices[0]).has_value());
    REQUIRE(builder.addSlice(stack.slices[1]).has_value());
    const StripMesh before = builder.mesh();
    SUBCASE("same z") {
      auto r = builder.addSlice(stack.slices[1]);
      REQUIRE_FALSE(r.has_value());
      CHECK(r.error().message.find("slice 2") != std::string::npos);
    }
    SUBCASE("two contours crossing each other") {
      SliceContours two = stack.slices[2];
      two.contours.push_back(two.contours[0]);
      for (auto& p : two.contours[1].points) p.x += 1.0;
      auto r = builder.addSlice(two);
      REQUIRE_FALSE(r.has_value());
      CHECK(r.error().code == ErrorCode::BadInput);
      CHECK(r.error().message.find("contour 0") != std::string::npos);
      CHECK(r.error().message.find("contour 1") != std::string::npos);
    }
    SUBCASE("too few points") {
      SliceContours few = stack.slices[2];
      few.contours[0].points.resize(2);
      CHECK_FALSE(builder.addSlice(few).has_value());
    }
    SUBCASE("a NaN") {
      SliceContours nan = stack.slices[2];
      nan.contours[0].points[5].y = std::nan("");
      auto r = builder.addSlice(nan);
      REQUIRE_FALSE(r.has_value());
      CHECK(r.error().message.find("point 5") != std::string::npos);
    }
    CHECK(builder.mesh() == before);
  }

  TEST_CASE("the planning system's structures reconstruct close to its own volumes") {
    // SlicerRT's Eclipse phantom: the planning system's volumes (cc) from its DVH table.
    struct Case {
      const char* file;
      double eclipseMl;
    };
    for (const Case c :
         {Case{"eclipse_bladder.json", 116.8}, Case{"eclipse_ptv.json", 48.6},
          Case{"eclipse_rectum.json", 30.3}, Case{"eclipse_femoral_head_lt.json", 49.2},
          Case{"eclipse_femoral_head_rt.json", 50.0}}) {
      CAPTURE(c.file);
      std::vector<std::string> warnings;
      auto stack = readContourStack(test::sourceDir() / "fixtures" / c.file, &warnings);
      REQUIRE(stack.has_value());
      const StripMesh mesh = build(*stack);
      const MeshStats st = test::checkSurfaceGuarantees(mesh, *stack, 0.3);
      // Planning systems cap structures differently (Eclipse extends end slices by a slab);
      // 3% covers that difference, measured 0.9-2.1%.
      CHECK(relErr(st.volumeMl, c.eclipseMl) < 0.03);
    }
  }
}
