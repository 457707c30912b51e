// Shallow concavities of segmented sections filled (see segment_concavity.hpp).
//
// Why. Bright speckle just inside a dark target's boundary reads as background, and the
// boundary bends round it: a bite 1-2 mm deep and 3-4 mm wide, most often at the bottom of a
// small section (tube and torus sections 4-8 mm across, the gland's bottom under its weakest
// echo). The band and the shape prior carry a bite on for two or three frames, which the
// median across slices then keeps, and the surface's largest distance to the truth sits in
// it. The sections the phantom and the clinical targets of a sweep give (a gland, a vessel, a
// duct, a cyst) are convex or nearly so wherever one contour holds one part. A true
// concavity that shallow is filled too: the waist of a section about to split (the phantom's
// true sections: the tube's hull 0.4% and 2.6% above it on the two slices before its last
// one-contour slice, the torus's 0.3% and 4.2%; on that last slice 7.2% and 16.4%, which
// stay) — at most the bite's own size, and measured a net gain on every tube and torus
// setting.
//
// Measured (second 2026-12-24 session; contessa_bench_acquire, side by side with the version
// before in one run, surface Hausdorff medians over draws 5-10, unseen draws in the README):
// see README "Shallow concavities filled". 0.05 against 0.08 and 0.12: 0.12 took the lower-
// contrast torus further (1.61 -> 1.39 mm) but made the default torus worse (1.18 -> 1.29)
// and the baseband torus's volume +5.2%; 0.08 made the default torus 1.29 mm as well.
#include "recon/segment_concavity.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "recon/contour_ops.hpp"
#include "recon/detail/median.hpp"

namespace contessa::recon {

namespace {

// A point this close to a hull edge (mm) lies on it.
constexpr double kOnEdgeMm = 1e-9;

// The turn o -> a -> b (geometry.hpp's cross of the two edges from o): > 0 counter-clockwise.
double turn(Vec2 o, Vec2 a, Vec2 b) { return cross(a - o, b - o); }

// Indices of the convex hull's vertices (Andrew's monotone chain; collinear points left out),
// in ascending index order.
std::vector<std::size_t> hullIndices(const std::vector<Vec2>& p) {
  if (p.size() < 3) return {};
  std::vector<std::size_t> order(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return p[a].x < p[b].x || (p[a].x == p[b].x && p[a].y < p[b].y);
  });
  std::vector<std::size_t> hull(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < order.size(); ++i) {  // lower chain
    while (k >= 2 && turn(p[hull[k - 2]], p[hull[k - 1]], p[order[i]]) <= 0.0) --k;
    hull[k++] = order[i];
  }
  for (std::size_t i = order.size() - 1, t = k + 1; i-- > 0;) {  // upper chain
    while (k >= t && turn(p[hull[k - 2]], p[hull[k - 1]], p[order[i]]) <= 0.0) --k;
    hull[k++] = order[i];
  }
  hull.resize(k > 0 ? k - 1 : 0);  // the last point repeats the first
  std::sort(hull.begin(), hull.end());
  return hull;
}

double medianEdge(const std::vector<Vec2>& p) {
  std::vector<double> len(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec2 a = p[i], b = p[(i + 1) % p.size()];
    len[i] = std::hypot(b.x - a.x, b.y - a.y);
  }
  return detail::upperMedian(len);
}

// The contour with its runs off the hull replaced by resampled chords; `chords` gets each
// chord's end points (for the checks against other contours). Empty when nothing changes.
std::vector<Vec2> filled(const std::vector<Vec2>& p, const std::vector<std::size_t>& hull,
                         std::vector<std::pair<Vec2, Vec2>>& chords) {
  chords.clear();
  const double step = std::max(medianEdge(p), 1e-6);
  std::vector<Vec2> out;
  out.reserve(p.size());
  const std::size_t n = p.size(), m = hull.size();
  for (std::size_t h = 0; h < m; ++h) {
    const std::size_t i = hull[h], j = hull[(h + 1) % m];
    const std::size_t run = (j + n - i) % n;  // edges from i to j along the contour
    out.push_back(p[i]);
    if (run <= 1) continue;
    const Vec2 a = p[i], b = p[j];
    // A run lying on the hull's edge (collinear points) never leaves the hull: kept as it is.
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    bool leaves = false;
    for (std::size_t r = 1; r < run && !leaves; ++r) {
      leaves = std::abs(turn(a, b, p[(i + r) % n])) > kOnEdgeMm * len;
    }
    if (!leaves) {
      for (std::size_t r = 1; r < run; ++r) out.push_back(p[(i + r) % n]);
      continue;
    }
    const double pieces = std::clamp(std::ceil(len / step), 1.0, static_cast<double>(4 * n));
    for (int s = 1; s < static_cast<int>(pieces); ++s) {
      const double t = static_cast<double>(s) / pieces;
      out.push_back({a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t});
    }
    chords.emplace_back(a, b);
  }
  if (chords.empty()) out.clear();
  return out;
}

bool reaches(const std::vector<Vec2>& shape, const std::vector<std::pair<Vec2, Vec2>>& chords,
             const std::vector<Vec2>& other) {
  for (const Vec2 q : other) {
    if (containsPoint(shape, q)) return true;
  }
  for (const auto& [a, b] : chords) {
    for (std::size_t i = 0; i < other.size(); ++i) {
      if (segmentsMeet(a, b, other[i], other[(i + 1) % other.size()])) return true;
    }
  }
  return false;
}

}  // namespace

void fillShallowConcavities(std::span<SliceContours> slices, double maxHullExcess) {
  if (!(maxHullExcess > 0.0)) return;
  std::vector<std::pair<Vec2, Vec2>> chords;
  for (SliceContours& slice : slices) {
    std::vector<Polygon>& cs = slice.contours;
    for (std::size_t c = 0; c < cs.size(); ++c) {
      const std::vector<Vec2>& p = cs[c].points;
      if (p.size() < 3) continue;
      bool nested = false;
      for (std::size_t o = 0; o < cs.size() && !nested; ++o) {
        if (o == c || cs[o].points.empty()) continue;
        nested = containsPoint(p, cs[o].points.front()) || containsPoint(cs[o].points, p.front());
      }
      if (nested) continue;
      const double area = std::abs(signedArea(p));
      if (!(area > 0.0) || !std::isfinite(area)) continue;
      const std::vector<std::size_t> hull = hullIndices(p);
      if (hull.size() < 3) continue;
      std::vector<Vec2> hullPoints;
      hullPoints.reserve(hull.size());
      for (const std::size_t i : hull) hullPoints.push_back(p[i]);
      if (std::abs(signedArea(hullPoints)) > (1.0 + maxHullExcess) * area) continue;
      std::vector<Vec2> shape = filled(p, hull, chords);
      // Index order is hull order only on a strictly simple contour; one that touches itself
      // (a zero-width spike) could come out crossed: left as it is.
      if (shape.empty() || findSelfCrossing(shape).has_value()) continue;
      bool blocked = false;
      for (std::size_t o = 0; o < cs.size() && !blocked; ++o) {
        if (o != c) blocked = reaches(shape, chords, cs[o].points);
      }
      if (!blocked) cs[c].points = std::move(shape);
    }
  }
}

}  // namespace contessa::recon
