// Tests for gl/vertex_cache: the cache-ordered list holds the same triangles, and its
// simulated cache cost is lower than the strips' and far lower than a shuffled order's.
#include "gl/vertex_cache.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <random>
#include <tuple>

#include "recon/analytic_shapes.hpp"
#include "recon/surface_builder.hpp"

using namespace contessa;

namespace {

// Triangles with their corners rotated so the smallest index comes first (same winding).
std::vector<recon::Triangle> canonical(const recon::StripMesh& mesh) {
  std::vector<recon::Triangle> t = recon::triangleList(mesh);
  for (auto& x : t) {
    while (x.a > x.b || x.a > x.c) x = {x.b, x.c, x.a};
  }
  std::sort(t.begin(), t.end(),
            [](auto p, auto q) { return std::tie(p.a, p.b, p.c) < std::tie(q.a, q.b, q.c); });
  return t;
}

}  // namespace

TEST_SUITE("gl") {
  TEST_CASE("The cache-ordered list has exactly the strips' triangles, winding kept") {
    const auto shape = recon::prostateShape();
    const auto zs = recon::slabCentres(shape, 20);
    const auto mesh = recon::reconstruct(recon::sliceShape(shape, zs, 80), {}).value();
    const auto list = gl::cacheOptimizedList(mesh);
    CHECK(list.strips.empty());
    CHECK(list.fans.empty());
    CHECK(list.vertices == mesh.vertices);
    CHECK(canonical(list) == canonical(mesh));

    const auto strips = gl::analyzeVertexCache(mesh);
    const auto optimized = gl::analyzeVertexCache(list);
    CHECK(optimized.acmr < strips.acmr);
    CHECK(optimized.acmr > 0.5);
    CHECK(optimized.atvr >= 1.0);

    recon::StripMesh shuffled = list;
    std::vector<recon::Triangle> t = recon::triangleList(list);
    std::shuffle(t.begin(), t.end(), std::mt19937(7));
    shuffled = recon::meshFromTriangles(list.vertices, t);
    CHECK(gl::analyzeVertexCache(shuffled).acmr > 1.5 * optimized.acmr);
  }

  TEST_CASE("An empty mesh has no cache cost and an empty list") {
    const recon::StripMesh empty;
    CHECK(gl::analyzeVertexCache(empty) == gl::VertexCacheStats{});
    CHECK(gl::cacheOptimizedList(empty).triangles.empty());
  }

}  // TEST_SUITE
