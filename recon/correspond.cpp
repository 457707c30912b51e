// Correspondence by true overlap of the filled regions. Two contours of adjacent slices bound
// the same part when the part's cross-sections overlap in projection: for a solid sampled finely
// enough along z, consecutive sections of one part overlap by most of their area, and
// sections of different parts do not overlap at all. Overlap here is exact: both polygons go to
// integer coordinates (0.1 µm, so ±kMaxAbsCoordinateMm fits Clipper's fast 62-bit range) and
// are intersected by Vatti clipping (Clipper 6, Angus Johnson), non-zero fill; a pair whose
// bounding boxes do not overlap (touching boxes meet in zero area) is rejected before clipping.
// Links are made only between contours of one kind, and a fraction of the smaller area is
// required so that slivers from digitisation noise between neighbouring parts do not merge them.
// Contours that find no partner get the cross-shadow second chance: shifted by the caller's
// predicted drift of their centroid (extrapolated along the part's axis), they are tested
// against the upper contours that are still alone, which recovers oblique parts that move more
// than their width per slice; those still alone on both sides get a third chance, linked by
// nearness of their outlines (the first step of such a part, before it has a drift). The
// classes are the connected components of the link graph
// (union–find), so 1→N, N→1 and N→M branching come out as one class each.
#include "recon/correspond.hpp"

#include <polyclipping/clipper.hpp>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <numeric>

#include "recon/contour_ops.hpp"
#include "recon/detail/branch_medial.hpp"
#include "recon/detail/clipper_paths.hpp"

namespace contessa::recon {
namespace {

namespace cl = ClipperLib;

using detail::kClipperMm2PerUnit2;
using detail::toClipperUnits;
// A drift longer than the widest possible stack cannot bring a contour over another one.
constexpr double kMaxDriftMm = 2.0 * kMaxAbsCoordinateMm;

using Box = detail::ClipperBox;

// Open boxes: boxes that only touch bound a zero-area intersection, which never links.
bool boxesOverlap(const Box& a, const Box& b, cl::cInt dx, cl::cInt dy) {
  return a.minX + dx < b.maxX && b.minX < a.maxX + dx && a.minY + dy < b.maxY &&
         b.minY < a.maxY + dy;
}

// One contour converted for clipping. `isUsable` is false for contours that can never link.
struct Prepared {
  cl::Path path;
  Box box;
  double areaMm2 = 0.0;
  bool isHole = false;
  bool isUsable = false;
};

Prepared prepare(std::span<const Vec2> points, bool isHole) {
  Prepared p;
  p.isHole = isHole;
  auto g = detail::toGridContour(points);
  if (!g) return p;
  p.path = std::move(g->path);
  p.box = g->box;
  p.areaMm2 = g->areaMm2;
  p.isUsable = true;
  return p;
}

// Clipper state reused over all pairs of one call (one allocation pattern per call, not per pair).
struct Clipping {
  cl::Clipper clipper;
  cl::Paths solution;
  cl::Path shifted;

  double intersectionMm2(const cl::Path& a, const cl::Path& b) {
    return detail::intersectionMm2(clipper, solution, a, b);
  }

  double shiftedIntersectionMm2(const cl::Path& a, cl::cInt dx, cl::cInt dy, const cl::Path& b) {
    shifted.resize(a.size());
    for (std::size_t k = 0; k < a.size(); ++k) shifted[k] = cl::IntPoint(a[k].X + dx, a[k].Y + dy);
    return intersectionMm2(shifted, b);
  }
};

bool isLinkable(double overlapMm2, const Prepared& a, const Prepared& b, double minFraction) {
  return overlapLinks(overlapMm2, a.areaMm2, b.areaMm2, CorrespondOptions{minFraction});
}

struct DisjointSets {
  std::vector<std::uint32_t> parent;

  explicit DisjointSets(std::size_t n) : parent(n) {
    std::iota(parent.begin(), parent.end(), std::uint32_t{0});
  }
  std::uint32_t find(std::uint32_t v) {
    while (parent[v] != v) {
      parent[v] = parent[parent[v]];  // path halving
      v = parent[v];
    }
    return v;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// The third chance (correspond.hpp): lone lower and upper contours of one kind whose outlines
// come within reachMm, nearest pairs first, one such link per contour.
void linkNearLoners(std::span<const RegionRef> lower, std::span<const RegionRef> upper,
                    const std::vector<Prepared>& lo, const std::vector<Prepared>& up,
                    const std::vector<bool>& lowerLinked, const std::vector<bool>& upperLinked,
                    double reachMm, DisjointSets& sets, std::size_t nL) {
  struct Pair {
    double gapMm;
    std::uint32_t i, j;
  };
  std::vector<Pair> pairs;
  // The grid boxes, grown by the reach (and one unit for their rounding): a pair whose boxes
  // stay further apart has no outlines within it.
  const cl::cInt r = toClipperUnits(reachMm) + 1;
  for (std::size_t i = 0; i < lo.size(); ++i) {
    if (lowerLinked[i] || !lo[i].isUsable) continue;
    const Box& a = lo[i].box;
    for (std::size_t j = 0; j < up.size(); ++j) {
      if (upperLinked[j] || !up[j].isUsable || up[j].isHole != lo[i].isHole) continue;
      const Box& b = up[j].box;
      if (b.minX > a.maxX + r || a.minX > b.maxX + r || b.minY > a.maxY + r || a.minY > b.maxY + r)
        continue;
      double gap = INFINITY;
      for (const Vec2& q : lower[i].points)
        gap = std::min(gap, detail::distanceToPolygon(q, upper[j].points, true));
      for (const Vec2& q : upper[j].points)
        gap = std::min(gap, detail::distanceToPolygon(q, lower[i].points, true));
      if (gap < reachMm)
        pairs.push_back({gap, static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    return a.gapMm != b.gapMm ? a.gapMm < b.gapMm : (a.i != b.i ? a.i < b.i : a.j < b.j);
  });
  std::vector<bool> lowTaken(lo.size(), false), upTaken(up.size(), false);
  for (const Pair& p : pairs) {
    if (lowTaken[p.i] || upTaken[p.j]) continue;
    lowTaken[p.i] = upTaken[p.j] = true;
    sets.unite(p.i, static_cast<std::uint32_t>(nL + p.j));
  }
}

}  // namespace

std::vector<CorrespondenceClass> correspond(std::span<const RegionRef> lower,
                                            std::span<const RegionRef> upper,
                                            const CorrespondOptions& options,
                                            std::span<const Vec2> lowerDriftMm) {
  assert(lowerDriftMm.empty() || lowerDriftMm.size() == lower.size());
  const std::size_t nL = lower.size(), nU = upper.size();

  std::vector<Prepared> lo, up;
  lo.reserve(nL);
  up.reserve(nU);
  for (const RegionRef& r : lower) lo.push_back(prepare(r.points, r.isHole));
  for (const RegionRef& r : upper) up.push_back(prepare(r.points, r.isHole));

  // Nodes 0..nL-1 are the lower contours, nL..nL+nU-1 the upper ones.
  DisjointSets sets(nL + nU);
  const auto upperNode = [nL](std::size_t j) { return static_cast<std::uint32_t>(nL + j); };
  std::vector<bool> lowerLinked(nL, false), upperLinked(nU, false);
  Clipping clipping;

  for (std::size_t i = 0; i < nL; ++i) {
    if (!lo[i].isUsable) continue;
    for (std::size_t j = 0; j < nU; ++j) {
      if (!up[j].isUsable || up[j].isHole != lo[i].isHole) continue;
      if (!boxesOverlap(lo[i].box, up[j].box, 0, 0)) continue;
      if (!isLinkable(clipping.intersectionMm2(lo[i].path, up[j].path), lo[i], up[j],
                      options.minOverlapFraction)) {
        continue;
      }
      sets.unite(static_cast<std::uint32_t>(i), upperNode(j));
      lowerLinked[i] = true;
      upperLinked[j] = true;
    }
  }

  if (!lowerDriftMm.empty()) {
    // The partners available to the second pass are those the first pass left alone; links
    // made in this pass do not take an upper contour away from another drifting lower one.
    const std::vector<bool> upperAlone = [&] {
      std::vector<bool> alone(nU);
      for (std::size_t j = 0; j < nU; ++j) alone[j] = !upperLinked[j];
      return alone;
    }();
    for (std::size_t i = 0; i < nL; ++i) {
      const Vec2 d = lowerDriftMm[i];
      if (lowerLinked[i] || !lo[i].isUsable) continue;
      if (!std::isfinite(d.x) || !std::isfinite(d.y) || std::abs(d.x) > kMaxDriftMm ||
          std::abs(d.y) > kMaxDriftMm) {
        continue;
      }
      const cl::cInt dx = toClipperUnits(d.x), dy = toClipperUnits(d.y);
      for (std::size_t j = 0; j < nU; ++j) {
        if (!upperAlone[j] || !up[j].isUsable || up[j].isHole != lo[i].isHole) continue;
        if (!boxesOverlap(lo[i].box, up[j].box, dx, dy)) continue;
        if (!isLinkable(clipping.shiftedIntersectionMm2(lo[i].path, dx, dy, up[j].path), lo[i],
                        up[j], options.minOverlapFraction)) {
          continue;
        }
        sets.unite(static_cast<std::uint32_t>(i), upperNode(j));
        lowerLinked[i] = true;
        upperLinked[j] = true;  // for the third chance (this pass reads upperAlone)
      }
    }
  }

  if (options.nearReachMm > 0.0)
    linkNearLoners(lower, upper, lo, up, lowerLinked, upperLinked, options.nearReachMm, sets, nL);

  // Visiting lower nodes, then upper nodes, in index order creates the classes in the promised
  // order and fills each index list already sorted.
  std::vector<CorrespondenceClass> classes;
  constexpr std::uint32_t kNone = ~std::uint32_t{0};
  std::vector<std::uint32_t> classOfRoot(nL + nU, kNone);
  for (std::size_t v = 0; v < nL + nU; ++v) {
    const std::uint32_t root = sets.find(static_cast<std::uint32_t>(v));
    if (classOfRoot[root] == kNone) {
      classOfRoot[root] = static_cast<std::uint32_t>(classes.size());
      classes.emplace_back();
    }
    CorrespondenceClass& c = classes[classOfRoot[root]];
    if (v < nL) {
      c.lower.push_back(static_cast<std::uint32_t>(v));
    } else {
      c.upper.push_back(static_cast<std::uint32_t>(v - nL));
    }
  }
  return classes;
}

bool overlapLinks(double overlapMm2, double aMm2, double bMm2, const CorrespondOptions& options) {
  return overlapMm2 > 0.0 && overlapMm2 >= options.minOverlapFraction * std::min(aMm2, bMm2);
}

double overlapAreaMm2(std::span<const Vec2> a, std::span<const Vec2> b) {
  const Prepared pa = prepare(a, false), pb = prepare(b, false);
  if (!pa.isUsable || !pb.isUsable || !boxesOverlap(pa.box, pb.box, 0, 0)) return 0.0;
  Clipping clipping;
  return clipping.intersectionMm2(pa.path, pb.path);
}

}  // namespace contessa::recon
