// contessa::recon — a band step tiled as a staircase: each slice's sections held to
// mid-height by vertical walls, and the flat terrace between them there (the part of one
// slice's material that the other lacks). SurfaceBuilder's last resort for a band step whose
// tiling crosses itself: a staircase never does, whatever the contours.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "recon/geometry.hpp"

namespace contessa::recon {

/// A slice's contours, each a loop of points (mm), borrowed: what the staircase functions read.
using Outlines = std::span<const std::span<const Vec2>>;

/// The mid-height part of a staircase between two slices' contours (plain data, mm).
///
/// `rings` holds one ring per contour, the lower slice's contours first, then the upper
/// slice's, in the order given: the contour's outline at mid-height as indices into `points`,
/// starting at its vertex 0 and running in its own direction, with every point where another
/// contour's outline meets it inserted where it lies (so walls and terrace share their edges).
/// `corners[k][i]` is the position in rings[k] of contour k's vertex i (increasing in i).
/// `terrace` is the flat part at mid-height, point indices wound outward: counter-clockwise
/// seen from above over the lower slice's material that the upper lacks (it faces up), and
/// clockwise over the upper slice's material that the lower lacks (it faces down).
struct Staircase {
  std::vector<Vec2> points;
  std::vector<std::vector<std::uint32_t>> rings;
  std::vector<std::vector<std::size_t>> corners;
  std::vector<std::array<std::uint32_t, 3>> terrace;
};

/// The staircase of a band step between the contours `lower` and `upper` (each a slice's
/// whole set: closed, simple, not crossing each other within the slice, counter-clockwise
/// outer boundaries and clockwise holes; material is inside an odd number of them).
///
/// The terrace is a constrained Delaunay triangulation of both slices' outlines together
/// (CGAL, exact predicates; where outlines of the two slices cross, the crossing point is
/// constructed in doubles and shared by both rings; a vertex of one slice within 1e-4 mm of
/// an edge of the other is put on that edge, and points closer than 1e-4 mm are merged),
/// keeping the triangles inside exactly one slice's material, found by the outlines crossed
/// from outside. Returns nullopt when a ring cannot be formed (two vertices of one contour at
/// one point or merged, a contour with fewer than three vertices) or CGAL rejects the input;
/// throws nothing. O((n + k) log n) for n vertices and k crossings, plus a box test of every
/// vertex against every edge of the other slice (O(n^2) at worst; a staircase is the last
/// resort).
/// Arguments are borrowed for the call only. Reentrant, no globals.
[[nodiscard]] std::optional<Staircase> staircase(Outlines lower, Outlines upper);

/// Whether some vertex of one slice's contours lies further than limitMm (> 0) from every
/// contour outline of the other slice (either way round): the one-sided Hausdorff distance
/// between the two slices' outlines, compared with a limit. Through a uniform grid of the
/// other slice's edges (detail/segment_grid.hpp), about O((n + m) k) for n and m vertices and
/// k edges near a vertex.
/// Arguments are borrowed for the call only. Reentrant, no globals. Cannot fail.
[[nodiscard]] bool outlinesApart(Outlines lower, Outlines upper, double limitMm);

}  // namespace contessa::recon
