// Medial-axis helpers of branch splitting (see detail/branch_medial.hpp). Methods: bisection
// along a line and Newton/Gauss-Newton steps on signed distances for bisectors and Voronoi
// vertices; a grid over the trunk seeds each junction search; dynamic programming over the
// triangulations of a pocket's polygon picks the ridge tree.
#include "recon/detail/branch_medial.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "recon/contour_ops.hpp"

namespace contessa::recon::detail {
namespace {

// Beyond this many items the triangulation search gives way to one junction shared by all.
constexpr std::size_t kMaxTriangulatedRuns = 16;

}  // namespace

double distanceToPolygon(Vec2 q, std::span<const Vec2> poly, bool boundaryOnly) {
  return distanceWithGrad(q, poly, boundaryOnly).d;
}

// Moves x along `normal` to where it is equally far from branches a and b (if the two
// distances change order within +-reach; otherwise x stays).
Vec2 medialAlong(Vec2 x, Vec2 normal, double reach, std::span<const Vec2> a,
                 std::span<const Vec2> b, bool boundaryOnly) {
  auto g = [&](double s) {
    const Vec2 p = x + normal * s;
    return distanceToPolygon(p, a, boundaryOnly) - distanceToPolygon(p, b, boundaryOnly);
  };
  double lo = -reach, hi = reach, glo = g(lo), ghi = g(hi);
  if ((glo > 0) == (ghi > 0)) return x;
  for (int it = 0; it < 30; ++it) {
    const double mid = 0.5 * (lo + hi), gm = g(mid);
    if ((gm > 0) == (glo > 0)) {
      lo = mid;
      glo = gm;
    } else {
      hi = mid;
    }
  }
  return x + normal * (0.5 * (lo + hi));
}

namespace {

// The point at angle theta around `centre` where the hole's region ends: the first point
// outside the hole that is at least as near the outer contour's rim as the hole's (marched
// in `step`s, then bisected), or, where the ray reaches the trunk first, the last point
// `margin` short of the trunk's rim; where neither comes within maxRadius, a point beyond it.
Vec2 holeRegionEdge(double theta, Vec2 centre, std::span<const Vec2> hole,
                    std::span<const Vec2> outer, std::span<const Vec2> trunk, double step,
                    double margin, double maxRadius) {
  const Vec2 dir{std::cos(theta), std::sin(theta)};
  double reach = 0.0;
  for (const Vec2& q : outer) reach = std::max(reach, length(q - centre));
  auto at = [&](double r) { return centre + dir * r; };
  auto f = [&](double r) {
    return distanceToPolygon(at(r), hole, true) - distanceToPolygon(at(r), outer, true);
  };
  auto t = [&](double r) { return distanceToPolygon(at(r), trunk, false) - margin; };
  auto fOutside = [&](double r) {  // f(r), or -1 inside the hole (one distance to it for both)
    const double dHole = distanceToPolygon(at(r), hole, false);
    return dHole > 0.0 ? dHole - distanceToPolygon(at(r), outer, true) : -1.0;
  };
  auto bisect = [](auto&& g, double lo, double hi) {  // g(lo) < 0 <= g(hi)
    for (int it = 0; it < 30; ++it) {
      const double mid = 0.5 * (lo + hi);
      (g(mid) >= 0.0 ? hi : lo) = mid;
    }
    return lo;
  };
  double last = 0.0, tLast = t(0.0);
  const double limit = std::min(reach, maxRadius);
  for (double s = step; s <= limit; s += step) {
    const double tHere = t(s);
    if (tHere < 0.0 && tLast >= 0.0) {
      return at(bisect([&](double r) { return -t(r); }, last, s));
    }
    if (fOutside(s) >= 0.0) return at(bisect(f, last, s));
    last = s;
    tLast = tHere;
  }
  return at(maxRadius < reach ? maxRadius + step : last);  // none within maxRadius: beyond it
}

// The angle of `from` around `centre` and the signed sweep to `to` that avoids `nearSide`.
std::pair<double, double> holeSweep(Vec2 from, Vec2 to, Vec2 nearSide, Vec2 centre) {
  constexpr double kTwoPi = 6.283185307179586;
  auto angle = [&](Vec2 p) { return std::atan2(p.y - centre.y, p.x - centre.x); };
  const double a = angle(from);
  auto ccw = [&](double b) { return std::fmod(b - a + 2.0 * kTwoPi, kTwoPi); };
  const double sweep = ccw(angle(to));
  return {a, ccw(angle(nearSide)) < sweep ? sweep - kTwoPi : sweep};
}

}  // namespace

std::vector<Vec2> aroundHole(Vec2 from, Vec2 to, Vec2 nearSide, Vec2 centre,
                             std::span<const Vec2> hole, std::span<const Vec2> outer,
                             std::span<const Vec2> trunk, std::size_t count, double step,
                             double margin, double maxRadius) {
  const auto [a, sweep] = holeSweep(from, to, nearSide, centre);
  std::vector<Vec2> out;
  out.reserve(count);
  for (std::size_t i = 1; i <= count; ++i) {
    const double t = static_cast<double>(i) / static_cast<double>(count + 1);
    out.push_back(
        holeRegionEdge(a + t * sweep, centre, hole, outer, trunk, step, margin, maxRadius));
  }
  return out;
}

double aroundHoleLength(Vec2 from, Vec2 to, Vec2 nearSide, Vec2 centre, std::span<const Vec2> hole,
                        std::span<const Vec2> outer, std::span<const Vec2> trunk,
                        std::size_t samples, double step, double margin, double maxRadius) {
  const std::vector<Vec2> p =
      aroundHole(from, to, nearSide, centre, hole, outer, trunk, samples, step, margin, maxRadius);
  double len = 0.0;
  Vec2 last = from;
  for (const Vec2& q : p) {
    len += length(q - last);
    last = q;
  }
  return len + length(to - last);
}

DistanceGrad distanceWithGrad(Vec2 q, std::span<const Vec2> poly, bool boundaryOnly) {
  DistanceGrad r;
  r.d = INFINITY;
  Vec2 nearest{};
  const std::size_t n = poly.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2 a = poly[j], ab = poly[i] - poly[j];
    const double l2 = dot(ab, ab);
    const double t = l2 > 0.0 ? std::clamp(dot(q - a, ab) / l2, 0.0, 1.0) : 0.0;
    const Vec2 c = a + ab * t;
    const double d = length(q - c);
    if (d < r.d) {
      r.d = d;
      nearest = c;
    }
  }
  r.grad = r.d > 1e-12 ? (q - nearest) * (1.0 / r.d) : Vec2{};
  if (!boundaryOnly && containsPoint(poly, q)) {
    r.d = -r.d;
    r.grad = r.grad * -1.0;
  }
  return r;
}

// x moved onto the bisector of branches a and b (d_a = d_b) by Newton steps along the
// gradient of d_a - d_b; x itself when that runs off further than maxMove.
Vec2 ontoBisector(Vec2 x, double maxMove, std::span<const Vec2> a, std::span<const Vec2> b,
                  bool boundaryOnly) {
  Vec2 p = x;
  for (int it = 0; it < 20; ++it) {
    const DistanceGrad da = distanceWithGrad(p, a, boundaryOnly);
    const DistanceGrad db = distanceWithGrad(p, b, boundaryOnly);
    const double f = da.d - db.d;
    const Vec2 g = da.grad - db.grad;
    const double g2 = dot(g, g);
    if (std::abs(f) < 1e-4 || g2 < 1e-12) break;
    Vec2 step = g * (f / g2);
    const double len = length(step);
    if (len > 0.5 * maxMove) step = step * (0.5 * maxMove / len);
    p = p - step;
    if (length(p - x) > maxMove) return x;
  }
  return p;
}

// The point equidistant from three branches (a Voronoi vertex of the gap's rough medial
// axis), by Gauss-Newton on d_a - d_b = 0, d_b - d_c = 0 from `start`. Returns false when it
// does not settle (parallel bisectors, or it runs off further than `reach` from start).
bool equidistantPoint(Vec2 start, double reach, std::span<const Vec2> a, std::span<const Vec2> b,
                      std::span<const Vec2> c, bool boundaryOnly, Vec2& out) {
  Vec2 p = start;
  for (int it = 0; it < 40; ++it) {
    const DistanceGrad da = distanceWithGrad(p, a, boundaryOnly);
    const DistanceGrad db = distanceWithGrad(p, b, boundaryOnly);
    const DistanceGrad dc = distanceWithGrad(p, c, boundaryOnly);
    const double f1 = da.d - db.d, f2 = db.d - dc.d;
    if (std::abs(f1) + std::abs(f2) < 1e-6) {
      out = p;
      return true;
    }
    const Vec2 g1 = da.grad - db.grad, g2 = db.grad - dc.grad;
    const double det = g1.x * g2.y - g1.y * g2.x;
    if (std::abs(det) < 1e-9) return false;
    Vec2 step{(f1 * g2.y - f2 * g1.y) / det, (g1.x * f2 - g2.x * f1) / det};
    const double len = length(step), cap = 0.25 * reach;
    if (len > cap) step = step * (cap / len);
    p = p - step;
    if (length(p - start) > reach) return false;
  }
  out = p;
  return true;
}

// Chooses the ridge tree of one pocket: the triangulation of the pocket's polygon (its items,
// each a branch, in cyclic order) whose junctions best fit the branches' Voronoi diagram
// inside the trunk (dynamic programming over polygon triangulations). A triangle's cost is
// its junction's distance to its three branches plus a large penalty for their disagreement,
// for every other branch nearer than that (the junction's circle must be empty, as in a
// Delaunay triangulation) and for lying outside the trunk. Junctions closer than half an edge
// share one tree node; new nodes are appended to nodeXY.
void triangulatePocket(std::span<const Vec2> trunk, const std::vector<std::span<const Vec2>>& items,
                       bool boundaryOnly, double meanEdge, std::vector<RunTriangle>& tris,
                       std::vector<Vec2>& nodeXY) {
  const std::size_t R = items.size();
  auto branchOf = [&](std::size_t k) { return items[k]; };
  std::vector<Vec2> centre(R);
  for (std::size_t k = 0; k < R; ++k) {
    Vec2 c{};
    for (const Vec2& p : branchOf(k)) c = c + p;
    centre[k] = c * (1.0 / static_cast<double>(branchOf(k).size()));
  }
  Vec2 lo = trunk[0], hi = trunk[0];
  for (const Vec2& p : trunk) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
  }
  if (R > kMaxTriangulatedRuns) {
    Vec2 j{};
    for (const Vec2& c : centre) j = j + c * (1.0 / static_cast<double>(R));
    nodeXY.push_back(j);
    for (std::size_t m = 1; m + 1 < R; ++m)
      tris.push_back(RunTriangle{{0, m, m + 1}, nodeXY.size() - 1});
    return;
  }
  // Signed distances to every branch on a grid over the trunk: each junction search starts at
  // the grid point inside the trunk where its three distances agree best (then Gauss-Newton).
  constexpr std::size_t kGrid = 48;
  const double cell = std::max(hi.x - lo.x, hi.y - lo.y) / static_cast<double>(kGrid);
  std::vector<Vec2> gridXY;
  for (std::size_t gy = 0; gy <= kGrid; ++gy) {
    for (std::size_t gx = 0; gx <= kGrid; ++gx) {
      const Vec2 q{lo.x + cell * static_cast<double>(gx), lo.y + cell * static_cast<double>(gy)};
      if (q.y <= hi.y && q.x <= hi.x && containsPoint(trunk, q)) gridXY.push_back(q);
    }
  }
  std::vector<double> gridD(gridXY.size() * R);
  for (std::size_t g = 0; g < gridXY.size(); ++g) {
    for (std::size_t k = 0; k < R; ++k)
      gridD[g * R + k] = distanceToPolygon(gridXY[g], branchOf(k), boundaryOnly);
  }
  std::vector<Vec2> junction(R * R * R);
  std::vector<double> triCost(R * R * R, 0.0);
  auto at = [R](std::size_t i, std::size_t m, std::size_t j) { return (i * R + m) * R + j; };
  for (std::size_t i = 0; i < R; ++i) {
    for (std::size_t m = i + 1; m < R; ++m) {
      for (std::size_t j = m + 1; j < R; ++j) {
        Vec2 start = (centre[i] + centre[m] + centre[j]) * (1.0 / 3.0);
        double bestSpread = INFINITY;
        for (std::size_t g = 0; g < gridXY.size(); ++g) {
          const double a = gridD[g * R + i], b = gridD[g * R + m], c = gridD[g * R + j];
          const double spread = std::max({a, b, c}) - std::min({a, b, c});
          if (spread < bestSpread) {
            bestSpread = spread;
            start = gridXY[g];
          }
        }
        Vec2 p = start;
        if (!equidistantPoint(start, 2.0 * cell, branchOf(i), branchOf(m), branchOf(j),
                              boundaryOnly, p)) {
          p = start;
        }
        const double di = distanceToPolygon(p, branchOf(i), boundaryOnly);
        const double dm = distanceToPolygon(p, branchOf(m), boundaryOnly);
        const double dj = distanceToPolygon(p, branchOf(j), boundaryOnly);
        const double r = std::max({di, dm, dj});
        double penalty = r - std::min({di, dm, dj});
        for (std::size_t o = 0; o < R; ++o) {
          if (o == i || o == m || o == j) continue;
          penalty += std::max(0.0, r - distanceToPolygon(p, branchOf(o), boundaryOnly));
        }
        if (!boundaryOnly) penalty += std::max(0.0, distanceToPolygon(p, trunk, false));
        junction[at(i, m, j)] = p;
        triCost[at(i, m, j)] = std::abs(r) + 100.0 * penalty;
      }
    }
  }
  // best[i][j]: cheapest triangulation of the sub-polygon i, i+1, ..., j.
  std::vector<double> best(R * R, 0.0);
  std::vector<std::size_t> pick(R * R, 0);
  for (std::size_t len = 2; len < R; ++len) {
    for (std::size_t i = 0; i + len < R; ++i) {
      const std::size_t j = i + len;
      best[i * R + j] = INFINITY;
      for (std::size_t m = i + 1; m < j; ++m) {
        const double c = best[i * R + m] + best[m * R + j] + triCost[at(i, m, j)];
        if (c < best[i * R + j]) {
          best[i * R + j] = c;
          pick[i * R + j] = m;
        }
      }
    }
  }
  const std::size_t firstJunction = nodeXY.size();
  std::vector<std::pair<std::size_t, std::size_t>> todo{{0, R - 1}};
  while (!todo.empty()) {
    const auto [i, j] = todo.back();
    todo.pop_back();
    if (j < i + 2) continue;
    const std::size_t m = pick[i * R + j];
    const Vec2 p = junction[at(i, m, j)];
    std::size_t node = nodeXY.size();
    for (std::size_t q = firstJunction; q < nodeXY.size(); ++q) {
      if (length(nodeXY[q] - p) < 0.5 * meanEdge) node = q;
    }
    if (node == nodeXY.size()) nodeXY.push_back(p);
    tris.push_back(RunTriangle{{i, m, j}, node});
    todo.emplace_back(i, m);
    todo.emplace_back(m, j);
  }
}

}  // namespace contessa::recon::detail
