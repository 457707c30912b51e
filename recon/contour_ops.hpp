// contessa::recon — contour utilities: area, orientation, centroid, and the checks that
// decide whether a digitised contour is usable (enough points, finite, simple).
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "platform/error.hpp"
#include "recon/geometry.hpp"

namespace contessa::recon {

/// Signed area (mm²) of the closed polygon; > 0 when counter-clockwise (x right, y up).
[[nodiscard]] double signedArea(std::span<const Vec2> points);

/// Area centroid (mm) of the closed polygon; the vertex mean when the area is ~0.
[[nodiscard]] Vec2 areaCentroid(std::span<const Vec2> points);

/// Perimeter (mm) of the closed polygon.
[[nodiscard]] double perimeter(std::span<const Vec2> points);

/// True when every edge sweeps counter-clockwise around `center`, i.e. the CCW polygon is
/// strictly star-shaped with respect to `center` (each ray from it meets the boundary once).
[[nodiscard]] bool isStarShapedAround(std::span<const Vec2> ccwPoints, Vec2 center);

/// True when the CCW polygon is convex (no reflex vertex; collinear vertices allowed).
[[nodiscard]] bool isConvex(std::span<const Vec2> ccwPoints);

/// Two edges of a polygon that cross: edge i runs from point i to point i+1 (mod n).
struct EdgeCrossing {
  std::size_t edgeA = 0;
  std::size_t edgeB = 0;
};

/// Finds one pair of non-adjacent edges that intersect (touching counts), or nullopt when the
/// polygon is simple. Expected O(n) with a uniform grid over the edges; worst case O(n²).
/// Assumes no two consecutive points are equal (see removeRepeatedPoints).
[[nodiscard]] std::optional<EdgeCrossing> findSelfCrossing(std::span<const Vec2> points);

/// Removes consecutive repeated points (including a last point equal to the first, i.e. a
/// closed contour written with its start repeated). Returns how many were removed.
std::size_t removeRepeatedPoints(std::vector<Vec2>& points);

/// Point-in-polygon test (non-zero winding, any orientation; for a simple polygon the same as
/// even-odd). A point on the boundary may go either way. Reentrant.
[[nodiscard]] bool containsPoint(std::span<const Vec2> polygon, Vec2 q);

/// Distance (mm) from q to the segment [a, b].
[[nodiscard]] double distanceToSegment(Vec2 q, Vec2 a, Vec2 b);

/// Coordinates farther than this from the origin are rejected as absurd (100 m).
inline constexpr double kMaxAbsCoordinateMm = 1.0e5;

/// Checks one contour for use in a stack and cleans it in place: drops repeated consecutive
/// points (one warning each contour, appended to `warnings` when non-null), then rejects
/// non-finite or absurd coordinates, fewer than 3 distinct points, zero area and
/// self-crossings. `where` prefixes every message (e.g. "stack.json: slice 3, contour 0").
/// Thread rules: reentrant.
[[nodiscard]] Expected<void> checkContour(std::vector<Vec2>& points, const std::string& where,
                                          std::vector<std::string>* warnings);

}  // namespace contessa::recon

namespace contessa::recon {

/// True when the closed segments a0–a1 and b0–b1 share a point: they cross, one ends on the
/// other, or they overlap collinearly (touching counts, as in findSelfCrossing, which uses the
/// same predicate). Decided by the floating-point signs of cross products. Thread rules: pure.
[[nodiscard]] bool segmentsMeet(Vec2 a0, Vec2 a1, Vec2 b0, Vec2 b1);

}  // namespace contessa::recon
