// Error-bounded tessellation of a digitised contour by greedy cone intersection
// (Williams 1978, "An efficient algorithm for the piecewise linear approximation of planar
// curves"; Sklansky & Gonzalez 1980). From the current vertex c, a point q at distance d > tol
// is within tol of a ray from c iff the ray's direction lies within asin(tol/d) of q's
// direction. Intersecting these cones over the points after c gives the directions a segment
// from c may take; the farthest point whose own direction lies in the cone (and which is at
// least as far from c as every point it skips, so every skipped point projects inside the
// segment) becomes the next vertex. Each point is looked at about once per vertex, so the cost
// is near-linear. Directions are compared as pseudo-angles (monotone in the angle, no trig).
#include "recon/tessellate.hpp"

#include <algorithm>
#include <cmath>

#include "recon/contour_ops.hpp"

namespace contessa::recon {
namespace {

// Monotone map of the angle of (x, y) in (-pi, pi] to (-2, 2].
inline double pseudoAngle(double x, double y) {
  const double s = std::abs(x) + std::abs(y);
  if (s == 0.0) return 0.0;
  const double p = y / s;
  if (x >= 0.0) return p;
  return y >= 0.0 ? 2.0 - p : -2.0 - p;
}

void greedy(std::span<const Vec2> P, double tol, std::vector<std::uint32_t>& out) {
  const std::size_t n = P.size();
  Vec2 mean{};
  for (const Vec2& q : P) mean = mean + q;
  mean = mean * (1.0 / static_cast<double>(n));
  std::size_t s0 = 0;
  double far = -1.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 d = P[i] - mean;
    const double dd = dot(d, d);
    if (dd > far) {
      far = dd;
      s0 = i;
    }
  }
  auto at = [&](std::size_t rel) {  // rel <= n: one conditional subtract instead of a modulo
    const std::size_t i = s0 + rel;
    return P[i >= n ? i - n : i];
  };
  out.clear();
  std::size_t cur = 0;
  while (cur < n) {
    out.push_back(static_cast<std::uint32_t>(s0 + cur >= n ? s0 + cur - n : s0 + cur));
    const Vec2 c = at(cur);
    const std::size_t last = std::min(n, cur + n - 1);
    std::size_t best = cur + 1;
    bool haveWedge = false;
    Vec2 ref{};
    double lo = 0.0, hi = 0.0, maxD = 0.0;
    for (std::size_t e = cur + 1; e <= last; ++e) {
      const Vec2 q = at(e) - c;
      const double d = length(q);
      bool admissible = d >= maxD;
      if (admissible && haveWedge) {
        const double pa = pseudoAngle(dot(ref, q), cross(ref, q));
        admissible = pa >= lo && pa <= hi;
      }
      if (admissible) best = e;
      if (e == last) break;
      maxD = std::max(maxD, d);
      if (d <= tol) continue;
      const double sinA = tol / d, cosA = std::sqrt(1.0 - sinA * sinA);
      const Vec2 dir = q * (1.0 / d);
      const Vec2 left{dir.x * cosA - dir.y * sinA, dir.x * sinA + dir.y * cosA};
      const Vec2 right{dir.x * cosA + dir.y * sinA, -dir.x * sinA + dir.y * cosA};
      if (!haveWedge) {
        ref = dir;
        lo = pseudoAngle(dot(ref, right), cross(ref, right));
        hi = pseudoAngle(dot(ref, left), cross(ref, left));
        haveWedge = true;
        continue;
      }
      const double pl = pseudoAngle(dot(ref, left), cross(ref, left));
      const double pr = pseudoAngle(dot(ref, right), cross(ref, right));
      if (pr <= pl) {
        lo = std::max(lo, pr);
        hi = std::min(hi, pl);
      } else if (hi >= pr) {  // the cone wraps through +-pi; the wedge lies within +-pi/2
        lo = std::max(lo, pr);
      } else {
        hi = std::min(hi, pl);
      }
      if (lo > hi) break;  // no direction serves every point so far
    }
    cur = best;
  }
}

// Splits every chosen edge longer than maxEdge at input points about equally far apart along
// the contour, then adds back the farthest skipped point of any piece that no longer holds its
// points within tol (a split point may lie on the other side of the edge than its neighbours).
void splitLongEdges(std::span<const Vec2> P, double maxEdge, double tol,
                    std::vector<std::uint32_t>& idx, std::vector<std::uint32_t>& scratch) {
  const std::size_t n = P.size();
  auto arc = [&](std::size_t i, std::size_t j) { return (j + n - i) % n; };  // steps from i to j
  scratch.clear();
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const std::uint32_t i = idx[k], j = idx[(k + 1) % idx.size()];
    scratch.push_back(i);
    const double len = length(P[j] - P[i]);
    const std::size_t steps = arc(i, j) == 0 ? n : arc(i, j);
    if (!(len > maxEdge) || steps < 2) continue;
    double total = 0.0;
    for (std::size_t s = 0; s < steps; ++s) total += length(P[(i + s + 1) % n] - P[(i + s) % n]);
    // At most one piece per input step (a tiny maxEdge must not overflow the count).
    const auto pieces =
        static_cast<std::size_t>(std::min(std::ceil(len / maxEdge), static_cast<double>(steps)));
    double along = 0.0;
    std::size_t piece = 1;
    const std::size_t runStart = scratch.size() - 1;
    for (std::size_t s = 1; s < steps && piece < pieces; ++s) {
      along += length(P[(i + s) % n] - P[(i + s - 1) % n]);
      if (along >= total * static_cast<double>(piece) / static_cast<double>(pieces)) {
        scratch.push_back(static_cast<std::uint32_t>((i + s) % n));
        ++piece;
      }
    }
    // Re-check each piece of this edge (Douglas-Peucker on the few that fail).
    scratch.push_back(j);
    for (std::size_t q = runStart; q + 1 < scratch.size();) {
      const std::uint32_t u = scratch[q], w = scratch[q + 1];
      double worst = tol;
      std::size_t at = 0;
      for (std::size_t s = 1; s < arc(u, w); ++s) {
        const double d = distanceToSegment(P[(u + s) % n], P[u], P[w]);
        if (d > worst) worst = d, at = s;
      }
      if (at == 0) {
        ++q;
      } else {
        scratch.insert(scratch.begin() + static_cast<std::ptrdiff_t>(q + 1),
                       static_cast<std::uint32_t>((u + at) % n));
      }
    }
    scratch.pop_back();  // j starts the next edge
  }
  idx.swap(scratch);
}

}  // namespace

void tessellateIndices(std::span<const Vec2> contour, double toleranceMm,
                       std::vector<std::uint32_t>& outIndices, double maxEdgeMm) {
  const std::size_t n = contour.size();
  outIndices.clear();
  if (n <= 3 || !(toleranceMm > 0.0)) {
    for (std::size_t i = 0; i < n; ++i) outIndices.push_back(static_cast<std::uint32_t>(i));
    return;
  }
  std::vector<Vec2> chosen;
  std::vector<std::uint32_t> scratch;
  double tol = toleranceMm;
  for (int attempt = 0; attempt < 8; ++attempt, tol *= 0.5) {
    greedy(contour, tol, outIndices);
    if (maxEdgeMm > 0.0) splitLongEdges(contour, maxEdgeMm, tol, outIndices, scratch);
    if (outIndices.size() < 3) continue;
    chosen.clear();
    for (std::uint32_t i : outIndices) chosen.push_back(contour[i]);
    if (!findSelfCrossing(chosen) && std::abs(signedArea(chosen)) > 0.0) return;
  }
  outIndices.clear();
  for (std::size_t i = 0; i < n; ++i) outIndices.push_back(static_cast<std::uint32_t>(i));
}

std::vector<Vec2> tessellate(std::span<const Vec2> contour, double toleranceMm) {
  std::vector<std::uint32_t> idx;
  tessellateIndices(contour, toleranceMm, idx);
  std::vector<Vec2> out;
  out.reserve(idx.size());
  for (std::uint32_t i : idx) out.push_back(contour[i]);
  return out;
}

void areaKeepingVertices(std::span<const Vec2> contour, std::span<const std::uint32_t> indices,
                         double maxShiftMm, double minLossFraction, std::vector<Vec2>& out) {
  out.clear();
  for (std::uint32_t i : indices) out.push_back(contour[i]);
  const std::size_t m = indices.size(), n = contour.size();
  if (m < 3 || !(maxShiftMm > 0.0)) return;
  // a[k]: signed area (the contour's orientation) of the arc from vertex k to vertex k+1
  // closed by the edge back; the contour's area is the polygon's plus their sum.
  std::vector<double> a(m, 0.0);
  double lost = 0.0;
  for (std::size_t k = 0; k < m; ++k) {
    const std::size_t i = indices[k], j = indices[(k + 1) % m];
    const Vec2 o = contour[i];
    double twice = 0.0;
    for (std::size_t s = i; s != j;) {
      const std::size_t t = (s + 1) % n;
      twice += cross(contour[s] - o, contour[t] - o);
      s = t;
    }
    a[k] = 0.5 * twice;
    lost += a[k];
  }
  const double before = signedArea(out), full = before + lost;
  if (!(std::abs(lost) > minLossFraction * std::abs(full))) return;
  // Each vertex's share of its two arcs, as a move along the normal of the chord between its
  // neighbours: dA = |w| shift / 2 to first order.
  std::vector<Vec2> step(m), moved(m);
  for (std::size_t k = 0; k < m; ++k) {
    const Vec2 w = out[(k + 1) % m] - out[(k + m - 1) % m];
    const double len = length(w);
    step[k] = len > 0.0 ? Vec2{w.y, -w.x} * ((a[(k + m - 1) % m] + a[k]) / (len * len)) : Vec2{};
  }
  auto place = [&](double scale) {
    for (std::size_t k = 0; k < m; ++k) {
      const double l = length(step[k]) * scale;
      moved[k] =
          l > maxShiftMm ? out[k] + step[k] * (scale * maxShiftMm / l) : out[k] + step[k] * scale;
    }
  };
  // Every input point within the tolerance of its moved edge, and each moved edge's middle
  // within it of the arc it replaces (the cut of the surface at the slice is this polygon).
  auto withinTolerance = [&] {
    for (std::size_t k = 0; k < m; ++k) {
      const Vec2 u = moved[k], v = moved[(k + 1) % m], mid = (u + v) * 0.5;
      double midGap = INFINITY;
      for (std::size_t s = indices[k];; s = (s + 1) % n) {
        if (distanceToSegment(contour[s], u, v) > maxShiftMm) return false;
        midGap = std::min(midGap, length(contour[s] - mid));
        if (s == indices[(k + 1) % m]) break;
      }
      if (midGap > maxShiftMm) return false;
    }
    return true;
  };
  // One secant step on the moves' scale for the second-order part (few vertices: a 4-gon
  // over a circle overshoots by about a sixth of the loss); then smaller moves where the
  // outline would leave the tolerance (a vertex between a bulge and a hollow).
  place(1.0);
  const double gained = signedArea(moved) - before;
  double scale = std::abs(gained) > 0.0 ? std::clamp(lost / gained, 0.0, 1.5) : 1.0;
  for (int attempt = 0; attempt < 4; ++attempt, scale *= 0.5) {
    place(scale);
    const double after = signedArea(moved);
    if ((before > 0.0) != (after > 0.0) || findSelfCrossing(moved)) return;
    if (withinTolerance()) {
      out.swap(moved);
      return;
    }
  }
}

double distanceToLoop(Vec2 q, std::span<const Vec2> loop) {
  double best = INFINITY;
  const std::size_t n = loop.size();
  for (std::size_t i = 0; i < n; ++i)
    best = std::min(best, distanceToSegment(q, loop[i], loop[(i + 1) % n]));
  return best;
}

}  // namespace contessa::recon
