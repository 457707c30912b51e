// contessa_render_bench: rendering on this machine's OpenGL (Mesa llvmpipe here, a GPU on a
// workstation), Release, 512x512 off-screen, each draw followed by glFinish.
//  1. Frame time of the same surface drawn as triangle strips (the StripMesh as built: strips
//     joined by primitive restart, plus fans) and as an indexed triangle list ordered for the
//     vertex cache (meshoptimizer), for meshes from 1k to 1M triangles, the two renderers
//     drawn alternately so that both see the same machine load; with the simulated
//     post-transform cache cost (ACMR, 16 entries) of each order.
//  2. The live path on prostate-sized surfaces (Eclipse's prostate PTV, an analytic gland):
//     SurfaceBuilder::addSlice, then MeshRenderer::append of its delta and a redraw, per slice,
//     with and without multisampling.
// Usage: contessa_render_bench [--backend egl|osmesa] [--samples N] [--max-triangles N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "gl/camera.hpp"
#include "gl/gl_context.hpp"
#include "gl/mesh_renderer.hpp"
#include "gl/vertex_cache.hpp"
#include "recon/analytic_shapes.hpp"
#include "recon/contour_stack_io.hpp"
#include "recon/surface_builder.hpp"

using namespace contessa;
using Clock = std::chrono::steady_clock;

namespace {

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

// An ellipsoid (40 x 30 x 50 mm) cut into `slices` contours of `points` points, reconstructed
// with a tolerance small enough to keep every point: about 2 * slices * points triangles.
recon::StripMesh ellipsoidMesh(std::size_t slices, std::size_t points) {
  const auto shape = recon::ellipsoidShape(20.0, 15.0, 25.0);
  const auto zs = recon::slabCentres(shape, slices);
  recon::SurfaceOptions o;
  o.toleranceMm = 1e-4;
  o.expectedSlices = slices;
  auto mesh = recon::reconstruct(recon::sliceShape(shape, zs, points, 0.1), o);
  if (!mesh) {
    std::fprintf(stderr, "reconstruct: %s\n", mesh.error().message.c_str());
    std::exit(1);
  }
  return std::move(*mesh);
}

gl::MeshRenderer makeRenderer(gl::GlContext& ctx, int samples) {
  gl::RenderOptions o;
  o.samples = samples;
  auto r = gl::MeshRenderer::create(ctx, o);
  if (!r) {
    std::fprintf(stderr, "renderer: %s\n", r.error().message.c_str());
    std::exit(3);
  }
  return std::move(*r);
}

double timedDraw(gl::MeshRenderer& r, const gl::Camera& cam) {
  const auto t0 = Clock::now();
  r.draw(cam);
  r.finish();
  return msSince(t0);
}

void stripsVersusList(gl::GlContext& ctx, int samples, std::size_t maxTriangles) {
  std::printf(
      "\n== strips vs cache-ordered indexed list, 512x512, %dx MSAA, median of alternating draws\n",
      samples);
  std::printf("  %10s %9s %9s %7s | %9s %9s %7s | %6s %6s %6s\n", "triangles", "strip idx",
              "strips ms", "Mtri/s", "list idx", "list ms", "Mtri/s", "ratio", "ACMR s", "ACMR l");
  const std::pair<std::size_t, std::size_t> sizes[] = {
      {16, 32}, {50, 100}, {158, 316}, {500, 1000}};
  for (const auto& [slices, points] : sizes) {
    const recon::StripMesh strips = ellipsoidMesh(slices, points);
    const std::size_t tris = recon::triangleCount(strips);
    if (tris > maxTriangles * 11 / 10) break;
    const recon::StripMesh list = gl::cacheOptimizedList(strips);
    auto a = makeRenderer(ctx, samples);
    auto b = makeRenderer(ctx, samples);
    if (!a.setMesh(strips) || !b.setMesh(list)) std::exit(1);
    const auto cam = gl::fitCamera(a.bounds(), gl::View::Iso, 1.0);
    for (int i = 0; i < 3; ++i) {
      timedDraw(a, cam);
      timedDraw(b, cam);
    }
    std::vector<double> ta, tb;
    const auto start = Clock::now();
    while ((ta.size() < 200 && msSince(start) < 3000.0) || ta.size() < 7) {
      ta.push_back(timedDraw(a, cam));
      tb.push_back(timedDraw(b, cam));
    }
    const double ma = percentile(ta, 0.5), mb = percentile(tb, 0.5);
    const std::size_t stripIdx =
        strips.strips.size() + strips.fans.size() + strips.triangles.size();
    const auto ca = gl::analyzeVertexCache(strips), cb = gl::analyzeVertexCache(list);
    std::printf("  %10zu %9zu %9.3f %7.1f | %9zu %9.3f %7.1f | %6.2f %6.3f %6.3f\n", tris, stripIdx,
                ma, static_cast<double>(tris) / ma / 1000.0, list.triangles.size(), mb,
                static_cast<double>(tris) / mb / 1000.0, ma / mb, ca.acmr, cb.acmr);
  }
  std::printf(
      "  ratio = strips ms / list ms (> 1: the list is faster). Index counts are what each draw "
      "reads.\n");
}

// The live path: each slice of `stack` added to a SurfaceBuilder, its delta appended to the
// renderer and the picture redrawn (a fixed camera on the finished surface, as a live view
// settles on it). Rounds after the first (which warms caches and the shader JIT) are timed.
void appendAndRedraw(gl::GlContext& ctx, const char* name, const recon::ContourStack& stack,
                     int samples) {
  const auto finished = recon::reconstruct(stack, {});
  if (!finished) std::exit(1);
  gl::Bounds box;
  for (const auto& v : finished->vertices) box.extend(v);
  const auto cam = gl::fitCamera(box, gl::View::Iso, 1.0);
  std::vector<double> tAdd, tAppend, tDraw, tTotal, tLast;
  constexpr int kRounds = 11;
  for (int round = 0; round < kRounds; ++round) {
    recon::SurfaceBuilder builder{recon::SurfaceOptions{}};
    auto r = makeRenderer(ctx, samples);
    for (std::size_t i = 0; i < stack.slices.size(); ++i) {
      const auto t0 = Clock::now();
      auto delta = builder.addSlice(stack.slices[i]);
      const double add = msSince(t0);
      const auto t1 = Clock::now();
      if (!delta || !r.append(*delta)) std::exit(1);
      const double app = msSince(t1);
      const double draw = timedDraw(r, cam);
      if (round == 0) continue;
      tAdd.push_back(add);
      tAppend.push_back(app);
      tDraw.push_back(draw);
      tTotal.push_back(app + draw);
      if (i + 1 == stack.slices.size()) tLast.push_back(app + draw);
    }
  }
  std::printf("\n== live, %s: %zu slices, %zu triangles at the end, 512x512, %s, %d rounds\n", name,
              stack.slices.size(), recon::triangleCount(*finished),
              samples > 1 ? (std::to_string(samples) + "x MSAA").c_str() : "no MSAA", kRounds - 1);
  auto row = [](const char* what, const std::vector<double>& v) {
    std::printf("  %-36s median %7.3f ms  p95 %7.3f ms  max %7.3f ms\n", what, percentile(v, 0.5),
                percentile(v, 0.95), percentile(v, 1.0));
  };
  row("SurfaceBuilder::addSlice", tAdd);
  row("MeshRenderer::append", tAppend);
  row("redraw (draw + glFinish)", tDraw);
  row("append + redraw, every slice", tTotal);
  row("append + redraw, last slice (whole)", tLast);
}

}  // namespace

int main(int argc, char** argv) {
  gl::GlBackend backend = gl::GlBackend::Auto;
  int samples = 4;
  std::size_t maxTriangles = 1100000;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--backend") == 0) {
      auto b = gl::parseGlBackend(argv[i + 1]);
      if (!b) {
        std::fprintf(stderr, "%s\n", b.error().message.c_str());
        return 2;
      }
      backend = *b;
    } else if (std::strcmp(argv[i], "--samples") == 0) {
      samples = std::atoi(argv[i + 1]);
    } else if (std::strcmp(argv[i], "--max-triangles") == 0) {
      maxTriangles = static_cast<std::size_t>(std::atoll(argv[i + 1]));
    }
  }
  auto ctx = gl::openGlContext(backend);
  if (!ctx) {
    std::fprintf(stderr, "contessa_render_bench: %s\n", ctx.error().message.c_str());
    return 3;
  }
  std::printf("contessa_render_bench on %s\n", gl::describe((*ctx)->info()).c_str());
  // Eclipse's prostate PTV (real planning contours, 20 slices): the paper's prostate in size.
  auto ptv = recon::readContourStack(
      std::string(CONTESSA_SOURCE_DIR) + "/fixtures/eclipse_ptv.json", nullptr);
  if (!ptv) {
    std::fprintf(stderr, "%s\n", ptv.error().message.c_str());
    return 2;
  }
  // The analytic prostate-like gland, 24 slices of 96 points.
  const auto shape = recon::prostateShape();
  const auto zs = recon::slabCentres(shape, 24);
  const auto gland = recon::sliceShape(shape, zs, 96, 0.3);
  for (const int s : {samples, 0}) {
    appendAndRedraw(**ctx, "Eclipse prostate PTV", *ptv, s);
    appendAndRedraw(**ctx, "analytic gland", gland, s);
  }
  stripsVersusList(**ctx, samples, maxTriangles);
  return 0;
}
