// contessa::recon — nesting: the containment tree of one slice's contours, decided from the
// contours alone (their input orientation is ignored), with orientations normalised so that
// material is always on the left: outer boundaries counter-clockwise, holes clockwise, islands
// inside holes counter-clockwise again, and so on.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "platform/error.hpp"
#include "recon/geometry.hpp"

namespace contessa::recon {

/// One contour of a slice after nesting. Plain data.
struct NestedContour {
  /// mm; counter-clockwise when depth is even (material inside), clockwise when odd (a hole).
  std::vector<Vec2> points;
  /// 0 outer boundary, 1 hole, 2 island in a hole, ...
  int depth = 0;
  /// Index (in the same slice) of the contour directly around this one; -1 if none.
  int parent = -1;
  /// Unsigned area of the contour's polygon, mm².
  double areaMm2 = 0.0;
  friend bool operator==(const NestedContour&, const NestedContour&) = default;
};

/// True when the contour bounds a hole (odd depth): material lies outside it.
[[nodiscard]] bool isHole(const NestedContour& c);

/// The checks nestContours makes of each contour first: at least 3 points, every coordinate
/// finite and within kMaxAbsCoordinateMm, non-zero signed area. BadInput names `where` (and
/// the point). Reentrant; the points are borrowed for the call only.
[[nodiscard]] Expected<void> checkNestable(std::span<const Vec2> points, const std::string& where);

/// Nests the contours of one slice. The result has one entry per input contour, in input order:
/// its points are the input points, reversed where needed (keeping the first point first, so
/// point 0 stays point 0), with depth, parent and unsigned area filled in.
///
/// Assumes each contour already passed checkContour (simple, no repeated consecutive points, as
/// the contour stack reader guarantees); it does not look for a contour crossing itself. It
/// does re-check what the method needs to be well defined, and fails with ErrorCode::BadInput on
/// a contour with fewer than 3 points, a coordinate that is not finite or lies beyond
/// kMaxAbsCoordinateMm, or zero area, and on two different contours that cross or touch (the
/// message names both contours and their edges; edge k runs from input point k to point k+1).
/// `where` (e.g. "stack.json: slice 4") prefixes every message, followed by ", contour c" when
/// a single contour is at fault.
///
/// Cost: expected O(N) for N points in the slice (one uniform grid over all edges), plus
/// point-in-polygon tests only between contours whose bounding boxes nest.
/// Thread rules: reentrant; the slice is borrowed for the call only.
[[nodiscard]] Expected<std::vector<NestedContour>> nestContours(const SliceContours& slice,
                                                                const std::string& where);

/// Every pair (a, b), a < b, of different contours of the slice whose boundaries cross or touch
/// (the pairs nestContours rejects), in increasing order, each once. Contours must have at
/// least 3 finite points within kMaxAbsCoordinateMm (as nestContours checks). Cost as
/// nestContours' crossing pass, plus the pairs found. Reentrant; the slice is borrowed.
[[nodiscard]] std::vector<std::pair<std::size_t, std::size_t>> crossingContourPairs(
    const SliceContours& slice);

}  // namespace contessa::recon
