// The half-way section of a one-to-one band by shape-based interpolation (see
// detail/mid_section.hpp; Raya & Udupa 1990, "Shape-based interpolation of multidimensional
// objects"): the mean of the two signed distances, traced by detail::ZeroSetTracer.
#include "recon/detail/mid_section.hpp"

#include <algorithm>
#include <cmath>

#include "recon/contour_ops.hpp"
#include "recon/detail/marching_squares.hpp"
#include "recon/detail/segment_grid.hpp"

namespace contessa::recon::detail {
namespace {

// Pixels per side of the coarse grid whose values spare most grid points their distances.
constexpr std::size_t kCoarsePixels = 4;
// At most this many grid points a side (a 100 mm section at 0.2 mm).
constexpr std::size_t kMaxGridSide = 512;

// A polygon's edges, prepared for many signed-distance queries: the nearest edge found through a
// uniform grid (detail/segment_grid.hpp), the sign from the side of that edge, or of both edges
// where the nearest point is their shared vertex. For a simple polygon the nearest boundary
// point tells inside from outside exactly: the open segment from the query to it crosses no
// boundary. Degenerate corners (a zero-length edge) fall back to the winding number.
class EdgeTable {
 public:
  explicit EdgeTable(std::span<const Vec2> poly)
      : isCounterClockwise_(signedArea(poly) > 0.0), grid_(segmentsOf(poly)) {
    edges_.reserve(poly.size());
    for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
      const Vec2 ab = poly[i] - poly[j];
      const double l2 = dot(ab, ab);
      edges_.push_back({poly[j], ab, l2 > 0.0 ? 1.0 / l2 : 0.0});
    }
  }
  // Distance to the boundary, negative inside (non-zero winding, as containsPoint).
  [[nodiscard]] double signedDistance(Vec2 q) const {
    const SegmentGrid::Nearest n = grid_.nearestSegment(q);
    if (!std::isfinite(n.distance)) return INFINITY;
    const std::size_t m = edges_.size();
    // Edge k runs from vertex k-1 to vertex k (grid segment k is the same edge).
    const Edge& e = edges_[n.index];
    const double t = dot(q - e.a, e.ab) * e.invLength2;
    bool isLeft = false;
    if (t > 0.0 && t < 1.0) {
      isLeft = cross(e.ab, q - e.a) > 0.0;
    } else {
      const std::size_t in = t <= 0.0 ? (n.index + m - 1) % m : n.index;
      const Edge& ein = edges_[in];
      const Edge& eout = edges_[(in + 1) % m];
      if (ein.invLength2 == 0.0 || eout.invLength2 == 0.0) return slowSignedDistance(q);
      const Vec2 u = q - eout.a;  // from the shared vertex
      const bool leftIn = cross(ein.ab, u) > 0.0, leftOut = cross(eout.ab, u) > 0.0;
      isLeft = cross(ein.ab, eout.ab) > 0.0 ? (leftIn && leftOut) : (leftIn || leftOut);
    }
    return isLeft == isCounterClockwise_ ? -n.distance : n.distance;
  }

 private:
  struct Edge {
    Vec2 a, ab;
    double invLength2;
  };
  static std::vector<Segment2> segmentsOf(std::span<const Vec2> poly) {
    std::vector<Segment2> segs;
    segs.reserve(poly.size());
    for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
      segs.push_back({poly[j], poly[i]});
    }
    return segs;
  }
  // Every edge: the exact minimum and the winding number.
  [[nodiscard]] double slowSignedDistance(Vec2 q) const {
    double best = INFINITY;
    int winding = 0;
    for (const Edge& e : edges_) {
      const Vec2 aq = q - e.a;
      const double t = std::clamp(dot(aq, e.ab) * e.invLength2, 0.0, 1.0);
      const Vec2 d = aq - e.ab * t;
      best = std::min(best, dot(d, d));
      const double side = cross(e.ab, aq);
      if (e.a.y <= q.y) {
        if (e.a.y + e.ab.y > q.y && side > 0.0) ++winding;
      } else if (e.a.y + e.ab.y <= q.y && side < 0.0) {
        --winding;
      }
    }
    return winding != 0 ? -std::sqrt(best) : std::sqrt(best);
  }

  bool isCounterClockwise_;
  SegmentGrid grid_;
  std::vector<Edge> edges_;
};

// Whether some point of `p` is further than gapMm from every edge of every polygon of `qs`.
// The scan for each point starts at the edge that served the point before, so where the
// shapes agree it stops after an edge or two: O(|p| + |q|) for the common band, O(|p| |q|)
// at worst.
bool anyBeyond(std::span<const Vec2> p, std::span<const std::span<const Vec2>> qs, double gapMm) {
  std::size_t hintPoly = 0, hint = 0;
  for (const Vec2& x : p) {
    bool near = false;
    for (std::size_t n = 0; n < qs.size() && !near; ++n) {
      const std::size_t pi = (hintPoly + n) % qs.size();
      const std::span<const Vec2> q = qs[pi];
      const std::size_t m = q.size();
      const std::size_t start = pi == hintPoly ? hint : 0;
      for (std::size_t k = 0; k < m && !near; ++k) {
        const std::size_t e = (start + k) % m;
        if (distanceToSegment(x, q[e], q[(e + 1) % m]) <= gapMm)
          near = true, hint = e, hintPoly = pi;
      }
    }
    if (!near) return true;
  }
  return false;
}

}  // namespace

bool branchesDiffer(std::span<const Vec2> trunk, std::span<const std::vector<Vec2>> branches,
                    double gapMm) {
  std::vector<std::span<const Vec2>> all(branches.begin(), branches.end());
  if (anyBeyond(trunk, all, gapMm)) return true;
  const std::span<const Vec2> t[1] = {trunk};
  for (const std::vector<Vec2>& b : branches)
    if (anyBeyond(b, t, gapMm)) return true;
  return false;
}

bool shapesDiffer(std::span<const Vec2> a, std::span<const Vec2> b, double gapMm) {
  const Vec2 ca = areaCentroid(a), cb = areaCentroid(b);
  const double scale =
      std::sqrt(std::abs(signedArea(a)) / std::max(std::abs(signedArea(b)), 1e-12));
  std::vector<Vec2> moved(b.begin(), b.end());
  for (Vec2& q : moved) q = ca + (q - cb) * scale;
  const std::span<const Vec2> qa[1] = {a}, qm[1] = {moved};
  return anyBeyond(a, qm, gapMm) || anyBeyond(moved, qa, gapMm);
}

namespace {

// The loops of the zero set of (d_lower + d_upper) / 2, d_upper the signed distance to the
// union of `upper` (disjoint regions) moved by -shift, traced over the contours' bounding box;
// false when the grid cannot be set up. Loops come in the tracer's orientation
// (counter-clockwise around the inside).
bool traceMeanZeroSet(std::span<const Vec2> lower, std::span<const std::vector<Vec2>> upper,
                      Vec2 shift, double finestPixelMm, std::vector<Polygon>& loops) {
  if (upper.empty()) return false;
  std::vector<std::vector<Vec2>> moved(upper.begin(), upper.end());
  Vec2 lo{INFINITY, INFINITY}, hi{-INFINITY, -INFINITY};
  auto extend = [&](Vec2 q) {
    lo = {std::min(lo.x, q.x), std::min(lo.y, q.y)};
    hi = {std::max(hi.x, q.x), std::max(hi.y, q.y)};
  };
  for (const Vec2& q : lower) extend(q);
  for (std::vector<Vec2>& m : moved) {
    for (Vec2& q : m) {
      q = q - shift;
      extend(q);
    }
  }
  // The grid: finestPixelMm, coarser where the contours are so large that it would pass
  // kMaxGridSide points a side (a bounded cost whatever the tolerance asked for).
  const double span = std::max(hi.x - lo.x, hi.y - lo.y);
  if (!std::isfinite(span) || !(finestPixelMm > 0.0)) return false;
  const double pixelMm = std::max(finestPixelMm, span / static_cast<double>(kMaxGridSide - 8));
  auto tracer = ZeroSetTracer::covering(lo, hi, pixelMm);
  const std::size_t nx = tracer.columns(), ny = tracer.rows();
  const Vec2 origin = tracer.origin();
  const EdgeTable ea(lower);
  std::vector<EdgeTable> eb;
  eb.reserve(moved.size());
  for (const std::vector<Vec2>& m : moved) eb.emplace_back(m);
  auto exact = [&](Vec2 p) {
    double union_ = INFINITY;
    for (const EdgeTable& e : eb) union_ = std::min(union_, e.signedDistance(p));
    return 0.5 * (ea.signedDistance(p) + union_);
  };
  // The mean of two distances is 1-Lipschitz: a point further from zero than its distance to
  // the nearest coarse grid point plus a pixel, judged by that point's value, has no
  // neighbour across zero (no grid edge from it crosses the zero set), so it needs only the
  // sign, the coarse point's. The coarse points themselves are judged the same way by a grid
  // four times coarser still: where that grid's value says they lie far from zero, they keep
  // its sign and a lower bound on their distance from zero (|v| minus the distance between
  // them, still a valid bound for the fine points' test), and only the rest are exact.
  const double coarse = kCoarsePixels * pixelMm;
  const std::size_t cx = (nx - 1) / kCoarsePixels + 2, cy = (ny - 1) / kCoarsePixels + 2;
  const double coarser = kCoarsePixels * coarse;
  const std::size_t kx = (cx - 1) / kCoarsePixels + 2, ky = (cy - 1) / kCoarsePixels + 2;
  std::vector<double> far(kx * ky);
  for (std::size_t j = 0; j < ky; ++j) {
    for (std::size_t i = 0; i < kx; ++i) {
      far[j * kx + i] =
          exact(origin + Vec2{static_cast<double>(i) * coarser, static_cast<double>(j) * coarser});
    }
  }
  std::vector<double> corner(cx * cy);
  for (std::size_t j = 0; j < cy; ++j) {
    for (std::size_t i = 0; i < cx; ++i) {
      const Vec2 p =
          origin + Vec2{static_cast<double>(i) * coarse, static_cast<double>(j) * coarse};
      const std::size_t fi = std::min((i + kCoarsePixels / 2) / kCoarsePixels, kx - 1);
      const std::size_t fj = std::min((j + kCoarsePixels / 2) / kCoarsePixels, ky - 1);
      const double v = far[fj * kx + fi];
      const double bound =
          std::abs(v) - length(p - (origin + Vec2{static_cast<double>(fi) * coarser,
                                                  static_cast<double>(fj) * coarser}));
      corner[j * cx + i] = bound > 2.0 * coarse ? std::copysign(bound, v) : exact(p);
    }
  }
  auto field = [&](Vec2 p) {
    const Vec2 g = (p - origin) * (1.0 / coarse);
    const auto i = std::min(static_cast<std::size_t>(std::max(0.0, std::round(g.x))), cx - 1);
    const auto j = std::min(static_cast<std::size_t>(std::max(0.0, std::round(g.y))), cy - 1);
    const double v = corner[j * cx + i];
    const Vec2 q = origin + Vec2{static_cast<double>(i) * coarse, static_cast<double>(j) * coarse};
    return std::abs(v) > length(p - q) + pixelMm ? v : exact(p);
  };
  // Inside (< 0) is the contours' region: material for outer contours, the cavity for holes.
  tracer.trace(field, loops);
  return true;
}

}  // namespace

bool midSection(std::span<const Vec2> a, std::span<const Vec2> b, double finestPixelMm,
                std::vector<Vec2>& out, bool alignCentroids) {
  const Vec2 shift = alignCentroids ? areaCentroid(b) - areaCentroid(a) : Vec2{};
  const std::vector<Vec2> upper(b.begin(), b.end());
  std::vector<Polygon> loops;
  if (!traceMeanZeroSet(a, std::span<const std::vector<Vec2>>(&upper, 1), shift, finestPixelMm,
                        loops) ||
      loops.size() != 1 || loops[0].points.size() < 3) {
    return false;
  }
  out = std::move(loops[0].points);
  const Vec2 half = shift * 0.5;
  for (Vec2& p : out) p = p + half;
  if ((signedArea(out) > 0.0) != (signedArea(a) > 0.0)) std::reverse(out.begin(), out.end());
  return true;
}

bool midSections(std::span<const Vec2> trunk, std::span<const std::vector<Vec2>> branches,
                 double finestPixelMm, std::vector<std::vector<Vec2>>& out) {
  std::vector<Polygon> loops;
  if (!traceMeanZeroSet(trunk, branches, Vec2{}, finestPixelMm, loops) || loops.empty()) {
    return false;
  }
  // Every loop must bound the inside (counter-clockwise from the tracer): a loop around a
  // gap (a hole in the section) is not a section the branches' bands can go through.
  out.clear();
  for (Polygon& l : loops) {
    if (l.points.size() < 3 || !(signedArea(l.points) > 0.0)) return false;
    out.push_back(std::move(l.points));
  }
  return true;
}

}  // namespace contessa::recon::detail
