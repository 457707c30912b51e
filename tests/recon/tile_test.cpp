#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "recon/contour_ops.hpp"
#include "recon/strip_mesh.hpp"
#include "recon/tile.hpp"

using namespace contessa::recon;

namespace {

std::vector<Vec2> blob(std::size_t n, double r, double wobble, double phase, Vec2 c = {}) {
  std::vector<Vec2> p;
  for (std::size_t k = 0; k < n; ++k) {
    const double t =
        phase + 2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(n);
    const double rr = r * (1.0 + wobble * std::cos(3.0 * t + 0.4));
    p.push_back({c.x + rr * std::cos(t), c.y + rr * std::sin(t)});
  }
  return p;
}

double area3(Vec3 p, Vec3 q, Vec3 r) { return 0.5 * length(cross(q - p, r - p)); }

// Reference: the minimum-cost tiling (area + spanWeight · span²) by a plain dynamic
// programme for every start of B.
double bruteForceMinCost(const std::vector<Vec2>& a, double za, const std::vector<Vec2>& b,
                         double zb, double spanWeight) {
  const std::size_t n = a.size(), m = b.size();
  const Vec2 shift = areaCentroid(a) - areaCentroid(b);
  auto A = [&](std::size_t i) { return Vec3{a[i % n].x, a[i % n].y, za}; };
  auto B = [&](std::size_t j) {
    const Vec2 q = b[j % m] + shift;
    return Vec3{q.x, q.y, zb};
  };
  double best = INFINITY;
  for (std::size_t k = 0; k < m; ++k) {
    std::vector<double> d((n + 1) * (m + 1), INFINITY);
    d[0] = 0.0;
    for (std::size_t i = 0; i <= n; ++i) {
      for (std::size_t j = 0; j <= m; ++j) {
        double& c = d[i * (m + 1) + j];
        auto span2 = [](Vec3 p, Vec3 q) {
          return (p.x - q.x) * (p.x - q.x) + (p.y - q.y) * (p.y - q.y);
        };
        if (i > 0) {
          c = std::min(c, d[(i - 1) * (m + 1) + j] + area3(A(i - 1), A(i), B(k + j)) +
                              spanWeight * span2(A(i), B(k + j)));
        }
        if (j > 0) {
          c = std::min(c, d[i * (m + 1) + j - 1] + area3(A(i), B(k + j - 1), B(k + j)) +
                              spanWeight * span2(A(i), B(k + j)));
        }
      }
    }
    best = std::min(best, d[n * (m + 1) + m]);
  }
  return best;
}

}  // namespace

TEST_SUITE("recon") {
  TEST_CASE("divide and conquer over alignments finds the minimum-cost tiling") {
    TileScratch scratch;
    BandTiling t;
    TileOptions noPenalty;
    noPenalty.swapPenalty = 0.0;
    SUBCASE("area alone") { noPenalty.spanWeight = 0.0; }
    SUBCASE("area and span length") { noPenalty.spanWeight = 0.15; }
    for (int trial = 0; trial < 12; ++trial) {
      CAPTURE(trial);
      const auto a = blob(7 + static_cast<std::size_t>(trial) * 3, 10.0, 0.15, 0.1 * trial);
      const auto b = blob(5 + static_cast<std::size_t>(trial * 7 % 23), 9.0, 0.25, 1.7 * trial,
                          Vec2{0.5 * trial, -0.3 * trial});
      tileBand(a, 0.0, b, 2.5, noPenalty, scratch, t);
      CHECK(t.cost ==
            doctest::Approx(bruteForceMinCost(a, 0.0, b, 2.5, noPenalty.spanWeight)).epsilon(1e-4));
      std::size_t na = 0, nb = 0;
      for (auto mv : t.moves) (mv == 0 ? na : nb)++;
      CHECK(na == a.size());
      CHECK(nb == b.size());
    }
  }

  TEST_CASE("the swap penalty keeps a band strip nearly sequential") {
    const auto a = blob(30, 10.0, 0.1, 0.0);
    const auto b = blob(27, 10.5, 0.12, 0.05);
    TileScratch scratch;
    BandTiling plain, strip;
    TileOptions noPenalty;
    noPenalty.swapPenalty = 0.0;
    tileBand(a, 0.0, b, 2.0, noPenalty, scratch, plain);
    tileBand(a, 0.0, b, 2.0, TileOptions{}, scratch, strip);
    std::vector<std::uint32_t> s1, s2;
    const std::size_t swapsPlain = appendBandStrip(plain, 0, a.size(), 100, b.size(), s1);
    const std::size_t swapsStrip = appendBandStrip(strip, 0, a.size(), 100, b.size(), s2);
    CHECK(swapsStrip <= swapsPlain);
    CHECK(swapsStrip <= 4);  // |30 - 27| doubled advances are unavoidable, plus at most one
    // Index cost of the strip: 2 to start, one per triangle, one per swap, one restart.
    CHECK(s2.size() == 2 + a.size() + b.size() + swapsStrip + 1);
  }

  TEST_CASE("a band strip winds outward and uses every vertex") {
    const auto a = blob(12, 10.0, 0.0, 0.0);
    const auto b = blob(9, 8.0, 0.0, 0.3);
    TileScratch scratch;
    BandTiling t;
    tileBand(a, 0.0, b, 3.0, TileOptions{}, scratch, t);
    StripMesh m;
    for (const Vec2& p : a) m.vertices.push_back(toVec3f(Vec3{p.x, p.y, 0.0}));
    for (const Vec2& p : b) m.vertices.push_back(toVec3f(Vec3{p.x, p.y, 3.0}));
    appendBandStrip(t, 0, a.size(), 12, b.size(), m.strips);
    std::size_t tris = 0;
    forEachTriangle(m, [&](Triangle tr) {
      ++tris;
      const Vec3 p = toVec3(m.vertices[tr.a]), q = toVec3(m.vertices[tr.b]),
                 r = toVec3(m.vertices[tr.c]);
      const Vec3 normal = cross(q - p, r - p);
      const Vec3 centre = (p + q + r) * (1.0 / 3.0);
      CHECK(dot(normal, Vec3{centre.x, centre.y, 0.0}) > 0.0);  // points away from the axis
    });
    CHECK(tris == a.size() + b.size());
  }

  TEST_CASE("where one vertex must reach many the band uses a fan and fewer indices") {
    const auto a = blob(64, 10.0, 0.0, 0.0);  // a fine circle over a coarse square
    const auto b = blob(4, 9.0, 0.0, 0.2);
    TileScratch scratch;
    BandTiling t;
    tileBand(a, 0.0, b, 2.0, TileOptions{}, scratch, t);
    StripMesh withFans, stripOnly;
    for (StripMesh* m : {&withFans, &stripOnly}) {
      for (const Vec2& p : a) m->vertices.push_back(toVec3f(Vec3{p.x, p.y, 0.0}));
      for (const Vec2& p : b) m->vertices.push_back(toVec3f(Vec3{p.x, p.y, 2.0}));
    }
    appendBandStrip(t, 0, a.size(), 64, b.size(), withFans.strips, &withFans.fans);
    appendBandStrip(t, 0, a.size(), 64, b.size(), stripOnly.strips);
    CHECK_FALSE(withFans.fans.empty());
    CHECK(withFans.strips.size() + withFans.fans.size() < stripOnly.strips.size());
    // The same triangles, both outward.
    auto collect = [](const StripMesh& m) {
      std::vector<std::array<std::uint32_t, 3>> tris;
      forEachTriangle(m, [&](Triangle tr) {
        std::array<std::uint32_t, 3> k{tr.a, tr.b, tr.c};
        std::rotate(k.begin(), std::min_element(k.begin(), k.end()), k.end());
        tris.push_back(k);
      });
      std::sort(tris.begin(), tris.end());
      return tris;
    };
    CHECK(collect(withFans) == collect(stripOnly));
    CHECK(collect(withFans).size() == a.size() + b.size());
    forEachTriangle(withFans, [&](Triangle tr) {
      const Vec3 p = toVec3(withFans.vertices[tr.a]), q = toVec3(withFans.vertices[tr.b]),
                 r = toVec3(withFans.vertices[tr.c]);
      const Vec3 centre = (p + q + r) * (1.0 / 3.0);
      CHECK(dot(cross(q - p, r - p), Vec3{centre.x, centre.y, 0.0}) > 0.0);
    });
  }

  TEST_CASE("matched loops tile strictly alternating") {
    BandTiling t;
    tileMatchedLoops(5, t);
    std::vector<std::uint32_t> s;
    CHECK(appendBandStrip(t, 0, 5, 5, 5, s) == 0);
    CHECK(s.size() == 2 + 10 + 1);
  }
}
