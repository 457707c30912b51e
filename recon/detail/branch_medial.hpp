// Private helpers of recon/branch.cpp: the rough medial axis of the gap between branches —
// signed distances to polygons, points equidistant from two or three branches, and the
// choice of a pocket's ridge tree (the dual of a triangulation of its branches).
//
// Units: mm. Threads: pure functions of their arguments; any thread may call them.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "recon/geometry.hpp"

namespace contessa::recon::detail {

/// Distance from q to the polygon's boundary; negative inside unless `boundaryOnly`.
[[nodiscard]] double distanceToPolygon(Vec2 q, std::span<const Vec2> poly, bool boundaryOnly);

/// Signed distance to a polygon's boundary (as distanceToPolygon) and its gradient (a unit
/// vector pointing away from the nearest boundary point, flipped inside).
struct DistanceGrad {
  double d = 0.0;
  Vec2 grad{};
};
[[nodiscard]] DistanceGrad distanceWithGrad(Vec2 q, std::span<const Vec2> poly, bool boundaryOnly);

/// x moved along `normal` to where it is equally far from branches a and b, by bisection, if
/// the two distances change order within +-reach; otherwise x itself.
[[nodiscard]] Vec2 medialAlong(Vec2 x, Vec2 normal, double reach, std::span<const Vec2> a,
                               std::span<const Vec2> b, bool boundaryOnly);

/// x moved onto the bisector of branches a and b (d_a = d_b) by Newton steps along the
/// gradient of d_a - d_b; x itself when that runs off further than maxMove.
[[nodiscard]] Vec2 ontoBisector(Vec2 x, double maxMove, std::span<const Vec2> a,
                                std::span<const Vec2> b, bool boundaryOnly);

/// The point equidistant from three branches (a Voronoi vertex of the gap's rough medial
/// axis), by Gauss-Newton on d_a - d_b = 0, d_b - d_c = 0 from `start`, into `out`. False
/// when it does not settle (parallel bisectors, or it runs off further than `reach`).
[[nodiscard]] bool equidistantPoint(Vec2 start, double reach, std::span<const Vec2> a,
                                    std::span<const Vec2> b, std::span<const Vec2> c,
                                    bool boundaryOnly, Vec2& out);

/// The ridge of a pit canyon (a hole on one slice over no material of the other, where the
/// trunk lies beside it): `count` points from leaf `from` to leaf `to` (both on the trunk's
/// rim, excluded) around the far side of the hole, each on the boundary of the hole's region
/// (the points nearer the hole's rim than the outer contour's), found by bisection along
/// the ray from the hole's centroid `centre`. The sweep goes the way round that does not
/// pass the direction of `nearSide` (a point of the hole's own trunk run). A ray that reaches
/// the trunk first gives the point `margin` short of the trunk's rim. The search along a ray
/// stops at `maxRadius`: a ray that finds no edge within it gives a point just beyond it (the
/// caller rejects the ridge), which keeps the cost at maxRadius / step distance evaluations a
/// ray.
[[nodiscard]] std::vector<Vec2> aroundHole(Vec2 from, Vec2 to, Vec2 nearSide, Vec2 centre,
                                           std::span<const Vec2> hole, std::span<const Vec2> outer,
                                           std::span<const Vec2> trunk, std::size_t count,
                                           double step, double margin, double maxRadius);

/// Arc length of the curve aroundHole would follow, sampled at `samples` points (for
/// choosing its count).
[[nodiscard]] double aroundHoleLength(Vec2 from, Vec2 to, Vec2 nearSide, Vec2 centre,
                                      std::span<const Vec2> hole, std::span<const Vec2> outer,
                                      std::span<const Vec2> trunk, std::size_t samples, double step,
                                      double margin, double maxRadius);

/// One junction of a ridge tree: a triangle of a pocket's polygon of branches.
struct RunTriangle {
  std::size_t v[3] = {0, 0, 0};  ///< items (vertices of the pocket's polygon)
  std::size_t node = 0;          ///< tree node of its junction (index into nodeXY)
  [[nodiscard]] bool has(std::size_t x) const { return v[0] == x || v[1] == x || v[2] == x; }
  [[nodiscard]] std::size_t third(std::size_t a, std::size_t b) const {
    for (std::size_t c : v) {
      if (c != a && c != b) return c;
    }
    return v[0];
  }
};

/// Chooses the ridge tree of one pocket: the triangulation of the pocket's polygon (its
/// items, each a branch polygon, in cyclic order; at least 3) whose junctions best fit the
/// branches' Voronoi diagram inside the trunk (dynamic programming over polygon
/// triangulations, O(M^3) junction solves for M items; beyond 16 items one junction shared by
/// all). A triangle's cost is its junction's distance to its three branches plus a large
/// penalty for their disagreement, for every other branch nearer than that (the junction's
/// circle must be empty, as in a Delaunay triangulation) and for lying outside the trunk.
/// Junctions closer than half of `meanEdge` share one tree node. Appends the triangles to
/// `tris` and the new junction nodes to `nodeXY`.
void triangulatePocket(std::span<const Vec2> trunk, const std::vector<std::span<const Vec2>>& items,
                       bool boundaryOnly, double meanEdge, std::vector<RunTriangle>& tris,
                       std::vector<Vec2>& nodeXY);

}  // namespace contessa::recon::detail
