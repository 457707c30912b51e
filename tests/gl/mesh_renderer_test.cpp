// Tests for gl/mesh_renderer on both real backends (Mesa llvmpipe through EGL and OSMesa):
// the silhouette of a sphere against its analytic projection, the two backends against each
// other, slice-by-slice appends against the finished mesh, shading, overlays, bad deltas.
#include "gl/mesh_renderer.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "recon/analytic_shapes.hpp"
#include "recon/surface_builder.hpp"
#include "support/render_checks.hpp"

using namespace contessa;

namespace {

std::unique_ptr<gl::GlContext> context(gl::GlBackend backend) {
  auto ctx = gl::openGlContext(backend);
  REQUIRE_MESSAGE(ctx.has_value(), (ctx ? "" : ctx.error().message));
  return std::move(*ctx);
}

gl::MeshRenderer renderer(gl::GlContext& ctx, gl::RenderOptions options = {}) {
  auto r = gl::MeshRenderer::create(ctx, options);
  REQUIRE_MESSAGE(r.has_value(), (r ? "" : r.error().message));
  return std::move(*r);
}

gl::RgbaImage render(gl::MeshRenderer& r, const recon::StripMesh& mesh, gl::View view) {
  REQUIRE(r.setMesh(mesh).has_value());
  const auto& o = r.options();
  r.draw(gl::fitCamera(r.bounds(), view, static_cast<double>(o.width) / o.height));
  return r.snapshot();
}

// The prostate-like gland cut into 24 slices: a reconstructed strip surface.
recon::ContourStack prostateStack() {
  const auto shape = recon::prostateShape();
  const auto zs = recon::slabCentres(shape, 24);
  return recon::sliceShape(shape, zs, 96, 0.3);
}

constexpr double kRadiusMm = 20.0;

// Adds every slice of `stack` to `builder` and appends each delta to `live`.
void appendAll(gl::MeshRenderer& live, recon::SurfaceBuilder& builder,
               const recon::ContourStack& stack) {
  for (const auto& slice : stack.slices)
    REQUIRE(live.append(builder.addSlice(slice).value()).has_value());
}

// What `live` draws beside what a renderer with the same options draws when given `finished`
// in one setMesh (one camera, fitted to the finished mesh), and that renderer's upload.
struct SideBySide {
  gl::RgbaImage live, whole;
  std::size_t wholeBytes = 0;
};
SideBySide againstWhole(gl::GlContext& ctx, gl::MeshRenderer& live,
                        const recon::StripMesh& finished, gl::View view) {
  auto whole = renderer(ctx, live.options());
  REQUIRE(whole.setMesh(finished).has_value());
  const auto cam = gl::fitCamera(whole.bounds(), view, 1.0);
  live.draw(cam);
  whole.draw(cam);
  return {live.snapshot(), whole.snapshot(), whole.uploadedBytes()};
}

}  // namespace

TEST_SUITE("gl") {
  TEST_CASE("A sphere's silhouette covers its analytic projection, on both backends") {
    // A fine polyhedral sphere: its outline is within 0.02% of pi r^2 (chords of 256 segments).
    const auto sphere = recon::trueSurfaceMesh(recon::sphereShape(kRadiusMm), 128, 256);
    for (const auto backend : {gl::GlBackend::Egl, gl::GlBackend::Osmesa}) {
      CAPTURE(gl::backendName(backend));
      auto ctx = context(backend);
      auto r = renderer(*ctx);
      for (const auto view : {gl::View::Front, gl::View::Top, gl::View::Iso}) {
        REQUIRE(r.setMesh(sphere).has_value());
        const auto cam = gl::fitCamera(r.bounds(), view, 1.0);
        r.draw(cam);
        const auto img = r.snapshot();
        const double ppmm = cam.pixelsPerMm(img.height);
        const double expected = std::numbers::pi * kRadiusMm * kRadiusMm * ppmm * ppmm;
        const double got = static_cast<double>(test::countOn(test::silhouette(img)));
        CAPTURE(expected);
        CHECK(got == doctest::Approx(expected).epsilon(0.02));
      }
    }
  }

  TEST_CASE("EGL and OSMesa give the same shaded picture") {
    const auto mesh = recon::reconstruct(prostateStack(), {}).value();
    auto egl = context(gl::GlBackend::Egl);
    auto r1 = renderer(*egl);
    const auto a = render(r1, mesh, gl::View::Iso);
    auto osmesa = context(gl::GlBackend::Osmesa);
    auto r2 = renderer(*osmesa);
    const auto b = render(r2, mesh, gl::View::Iso);
    CHECK(test::iou(test::silhouette(a), test::silhouette(b)) >= 0.97);
    // Same shader source on both: the shading agrees too, not only the outline.
    CHECK(test::fractionDiffering(a, b, 8) < 0.01);
  }

  TEST_CASE("Appending slices one by one gives the picture of the finished mesh") {
    const auto stack = prostateStack();
    auto ctx = context(gl::GlBackend::Egl);
    auto live = renderer(*ctx);
    recon::SurfaceBuilder builder{recon::SurfaceOptions{}};
    std::size_t beforeLast = 0;
    std::size_t lastDeltaBytes = 0;
    for (std::size_t i = 0; i < stack.slices.size(); ++i) {
      if (i + 1 == stack.slices.size()) beforeLast = live.uploadedBytes();
      auto delta = builder.addSlice(stack.slices[i]);
      REQUIRE(delta.has_value());
      REQUIRE(live.append(*delta).has_value());
      lastDeltaBytes = delta->vertices.size() * sizeof(recon::Vec3f) +
                       (delta->strips.size() + delta->fans.size() + delta->triangles.size()) * 4;
      // The mirror is the builder's mesh, index for index.
      REQUIRE(live.mesh() == builder.mesh());
    }
    const std::size_t appendBytes = live.uploadedBytes() - beforeLast;

    const SideBySide p = againstWhole(*ctx, live, builder.mesh(), gl::View::Iso);
    CHECK(test::countOn(test::silhouette(p.live)) > 10000);
    CHECK(test::iou(test::silhouette(p.live), test::silhouette(p.whole)) >= 0.999);
    CHECK(test::fractionDiffering(p.live, p.whole, 2) < 0.001);

    // The last append sent its delta (positions, indices, the normals it touched), not the mesh.
    const std::size_t wholeBytes = p.wholeBytes;
    CAPTURE(appendBytes);
    CAPTURE(lastDeltaBytes);
    CAPTURE(wholeBytes);
    CHECK(appendBytes < wholeBytes / 8);
    CHECK(appendBytes <= 4 * lastDeltaBytes);
  }

  TEST_CASE("A replaced slice re-draws as the rebuilt mesh") {
    auto stack = prostateStack();
    auto ctx = context(gl::GlBackend::Osmesa);
    auto live = renderer(*ctx);
    recon::SurfaceBuilder builder{recon::SurfaceOptions{}};
    appendAll(live, builder, stack);
    // Re-segmented slice 10: shrunk by 10% about its centroid.
    recon::SliceContours changed = stack.slices[10];
    for (auto& p : changed.contours[0].points) p = {p.x * 0.9, p.y * 0.9};
    auto delta = builder.replaceSlice(10, changed);
    REQUIRE(delta.has_value());
    const bool clearsSomething = !delta->clearedStrips.empty() || !delta->clearedFans.empty();
    CHECK(clearsSomething);
    REQUIRE(live.append(*delta).has_value());
    CHECK(live.mesh() == builder.mesh());
    const SideBySide p = againstWhole(*ctx, live, builder.mesh(), gl::View::Front);
    CHECK(test::fractionDiffering(p.live, p.whole, 2) < 0.001);
  }

  TEST_CASE("The surface is shaded, lit from the upper left, not flat") {
    const auto sphere = recon::trueSurfaceMesh(recon::sphereShape(kRadiusMm), 64, 128);
    auto ctx = context(gl::GlBackend::Egl);
    auto r = renderer(*ctx);
    const auto img = render(r, sphere, gl::View::Front);
    const auto s = test::silhouette(img);
    double sum = 0, sum2 = 0;
    std::size_t n = 0;
    for (int y = 0; y < img.height; ++y) {
      for (int x = 0; x < img.width; ++x) {
        if (!s[static_cast<std::size_t>(y * img.width + x)]) continue;
        const double l = test::luma(img, x, y);
        sum += l;
        sum2 += l * l;
        ++n;
      }
    }
    REQUIRE(n > 0);
    const double mean = sum / static_cast<double>(n);
    const double sd = std::sqrt(std::max(0.0, sum2 / static_cast<double>(n) - mean * mean));
    CHECK(sd > 20.0);
    // Upper-left of the disk faces the key light; lower-right faces away.
    const int c = img.width / 2;
    const int q = static_cast<int>(
        0.5 * kRadiusMm * gl::fitCamera(r.bounds(), gl::View::Front, 1.0).pixelsPerMm(img.height));
    CHECK(test::luma(img, c - q, c - q) > test::luma(img, c + q, c + q) + 40.0);
  }

  TEST_CASE("Wireframe and contour overlays draw over the shading") {
    const auto stack = prostateStack();
    const auto mesh = recon::reconstruct(stack, {}).value();
    auto ctx = context(gl::GlBackend::Egl);
    gl::RenderOptions wired;
    wired.wireframe = true;
    auto plain = renderer(*ctx);
    auto lines = renderer(*ctx, wired);
    const auto a = render(plain, mesh, gl::View::Front);
    const auto b = render(lines, mesh, gl::View::Front);
    auto dark = [](const gl::RgbaImage& img) {
      std::size_t n = 0;
      for (std::size_t i = 0; i < img.rgba.size(); i += 4)
        n += (img.rgba[i] < 70 && img.rgba[i + 1] < 70) ? 1U : 0U;
      return n;
    };
    CHECK(dark(b) > dark(a) + 2000);
    // One camera for all three pictures (contour points can lie a little outside the
    // tessellated surface and would widen the fitted box).
    const auto cam = gl::fitCamera(plain.bounds(), gl::View::Front, 1.0);
    for (const auto& s : stack.slices) plain.addContours(s);
    plain.draw(cam);
    const auto c = plain.snapshot();
    std::size_t blue = 0;
    for (std::size_t i = 0; i < c.rgba.size(); i += 4)
      blue += (c.rgba[i + 2] > 150 && c.rgba[i] < 80) ? 1U : 0U;
    CHECK(blue > 1000);
    plain.clearContours();
    plain.draw(cam);
    CHECK(test::fractionDiffering(plain.snapshot(), a, 2) < 0.001);
  }

  TEST_CASE("Wireframe lines follow appends and cleared caps") {
    const auto stack = prostateStack();
    auto ctx = context(gl::GlBackend::Egl);
    gl::RenderOptions wired;
    wired.wireframe = true;
    auto live = renderer(*ctx, wired);
    recon::SurfaceBuilder builder{recon::SurfaceOptions{}};
    appendAll(live, builder, stack);
    const SideBySide p = againstWhole(*ctx, live, builder.mesh(), gl::View::Side);
    CHECK(test::fractionDiffering(p.live, p.whole, 2) < 0.002);
  }

  TEST_CASE("A delta that does not fit the mesh is refused and changes nothing") {
    auto ctx = context(gl::GlBackend::Egl);
    auto r = renderer(*ctx);
    recon::SurfaceBuilder builder{recon::SurfaceOptions{}};
    const auto stack = prostateStack();
    REQUIRE(r.append(builder.addSlice(stack.slices[0]).value()).has_value());
    const recon::StripMesh before = r.mesh();
    const std::size_t bytes = r.uploadedBytes();
    SUBCASE("index past the vertices") {
      recon::MeshDelta d;
      d.keepVertices = before.vertices.size();
      d.keepStrips = before.strips.size();
      d.keepFans = before.fans.size();
      d.keepTriangles = before.triangles.size();
      d.triangles = {0, 1, static_cast<std::uint32_t>(before.vertices.size() + 5)};
      auto ok = r.append(d);
      REQUIRE_FALSE(ok.has_value());
      CHECK(ok.error().code == ErrorCode::BadInput);
      CHECK(ok.error().message.find("past the") != std::string::npos);
    }
    SUBCASE("keeps more than there is") {
      recon::MeshDelta d;
      d.keepVertices = before.vertices.size() + 1;
      REQUIRE_FALSE(r.append(d).has_value());
    }
    SUBCASE("clears past what it keeps") {
      recon::MeshDelta d;
      d.keepVertices = before.vertices.size();
      d.keepStrips = 2;
      d.clearedStrips = {{0, 3}};
      REQUIRE_FALSE(r.append(d).has_value());
    }
    SUBCASE("a non-finite vertex") {
      recon::StripMesh bad = before;
      bad.vertices[0].x = std::nanf("");
      REQUIRE_FALSE(r.setMesh(bad).has_value());
    }
    CHECK(r.mesh() == before);
    CHECK(r.uploadedBytes() == bytes);
  }

  TEST_CASE(
      "Faces seen from behind are culled, or drawn in the back-face colour when culling is off") {
    // One triangle wound clockwise as seen by the front camera (which looks along +y).
    recon::StripMesh tri;
    tri.vertices = {{-10, 0, -10}, {0, 0, 10}, {10, 0, -10}};
    tri.triangles = {0, 1, 2};  // (x, z) on screen: (-10,-10), (0,10), (10,-10): clockwise
    recon::StripMesh reversed = tri;
    reversed.triangles = {0, 2, 1};
    auto ctx = context(gl::GlBackend::Egl);
    gl::RenderOptions noCull;
    noCull.cullBackFaces = false;
    auto culled = renderer(*ctx);
    auto both = renderer(*ctx, noCull);
    const auto front = render(culled, reversed, gl::View::Front);
    CHECK(test::countOn(test::silhouette(front)) > 1000);
    CHECK(test::countOn(test::silhouette(render(culled, tri, gl::View::Front))) == 0);
    const auto back = render(both, tri, gl::View::Front);
    REQUIRE(test::countOn(test::silhouette(back)) > 1000);
    // The back-face colour is grey-blue: blue above red at the centre.
    CHECK(back.at(back.width / 2, back.height / 2, 2) >
          back.at(back.width / 2, back.height / 2, 0));
  }

  TEST_CASE("A picture size outside 1..8192 is refused") {
    auto ctx = context(gl::GlBackend::Egl);
    gl::RenderOptions o;
    o.width = 0;
    auto r = gl::MeshRenderer::create(*ctx, o);
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().code == ErrorCode::BadInput);
  }

}  // TEST_SUITE
