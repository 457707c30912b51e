// Private helpers of recon/correspond.cpp, recon/region_overlap.cpp, recon/slice_median.cpp,
// recon/merge_overlaps.cpp, recon/segment_sweep.cpp and recon/segment_edge_level.cpp:
// contours on Clipper's integer grid, their bounding boxes, the area two of them share, and
// closed regions offset and made strictly simple again. Clipper
// stays out of every public header (only .cpp files include this one).
//
// Units: the grid is 0.1 µm (kClipperUnitsPerMm per mm), so +-kMaxAbsCoordinateMm fits
// Clipper's fast 62-bit range; callers check their coordinates against it first. Threads:
// pure functions.
#pragma once

#include <polyclipping/clipper.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <span>

#include "recon/contour_ops.hpp"
#include "recon/geometry.hpp"

namespace contessa::recon::detail {

inline constexpr double kClipperUnitsPerMm = 1.0e4;
inline constexpr double kClipperMm2PerUnit2 = 1.0 / (kClipperUnitsPerMm * kClipperUnitsPerMm);

/// Whether a coordinate (mm) is finite and within +-kMaxAbsCoordinateMm: on the grid.
inline bool fitsClipperGrid(double mm) {
  return std::isfinite(mm) && std::abs(mm) <= kMaxAbsCoordinateMm;
}

/// mm -> grid units (rounded).
inline ClipperLib::cInt toClipperUnits(double mm) {
  return static_cast<ClipperLib::cInt>(std::llround(mm * kClipperUnitsPerMm));
}

/// The points on the grid, in their order.
inline ClipperLib::Path toClipperPath(std::span<const Vec2> points) {
  ClipperLib::Path path;
  path.reserve(points.size());
  for (const Vec2& q : points)
    path.push_back(ClipperLib::IntPoint(toClipperUnits(q.x), toClipperUnits(q.y)));
  return path;
}

/// The path back in mm, its points in their order.
inline Polygon fromClipperPath(const ClipperLib::Path& path) {
  Polygon out;
  out.points.reserve(path.size());
  for (const ClipperLib::IntPoint& q : path) {
    out.points.push_back({static_cast<double>(q.X) / kClipperUnitsPerMm,
                          static_cast<double>(q.Y) / kClipperUnitsPerMm});
  }
  return out;
}

/// A path's bounding box on the grid.
struct ClipperBox {
  ClipperLib::cInt minX = 0, minY = 0, maxX = 0, maxY = 0;
};

/// The box covering both.
inline ClipperBox merged(const ClipperBox& a, const ClipperBox& b) {
  return {std::min(a.minX, b.minX), std::min(a.minY, b.minY), std::max(a.maxX, b.maxX),
          std::max(a.maxY, b.maxY)};
}

/// The bounding box of `path` (not empty).
inline ClipperBox boundsOf(const ClipperLib::Path& path) {
  ClipperBox b{path[0].X, path[0].Y, path[0].X, path[0].Y};
  for (const ClipperLib::IntPoint& q : path) {
    b.minX = std::min(b.minX, q.X);
    b.minY = std::min(b.minY, q.Y);
    b.maxX = std::max(b.maxX, q.X);
    b.maxY = std::max(b.maxY, q.Y);
  }
  return b;
}

/// A contour on the grid: its path in the input's order, the path's box, and the polygon's
/// area (mm², > 0) and orientation.
struct GridContour {
  ClipperLib::Path path;
  ClipperBox box;
  double areaMm2 = 0.0;
  bool isClockwise = false;
};

/// `points` on the grid; none when it cannot be clipped: fewer than 3 points, a coordinate off
/// the grid (fitsClipperGrid), or zero area.
inline std::optional<GridContour> toGridContour(std::span<const Vec2> points) {
  if (points.size() < 3) return std::nullopt;
  for (const Vec2& q : points) {
    if (!fitsClipperGrid(q.x) || !fitsClipperGrid(q.y)) return std::nullopt;
  }
  const double area = signedArea(points);
  if (!(std::abs(area) > 0.0)) return std::nullopt;
  GridContour g;
  g.path = toClipperPath(points);
  g.box = boundsOf(g.path);
  g.areaMm2 = std::abs(area);
  g.isClockwise = area < 0.0;
  return g;
}

/// The area (mm², >= 0) where closed paths `a` and `b` overlap (non-zero fill), clipped with
/// `clipper` into `solution` (both cleared first: callers clipping many pairs reuse them). 0
/// when either path is degenerate (Clipper refuses it).
inline double intersectionMm2(ClipperLib::Clipper& clipper, ClipperLib::Paths& solution,
                              const ClipperLib::Path& a, const ClipperLib::Path& b) {
  clipper.Clear();
  solution.clear();
  if (!clipper.AddPath(a, ClipperLib::ptSubject, true) ||
      !clipper.AddPath(b, ClipperLib::ptClip, true)) {
    return 0.0;
  }
  if (!clipper.Execute(ClipperLib::ctIntersection, solution, ClipperLib::pftNonZero,
                       ClipperLib::pftNonZero)) {
    return 0.0;
  }
  // Outer rings of the solution are positive, its holes negative: the sum is the net area.
  double units2 = 0.0;
  for (const ClipperLib::Path& ring : solution) units2 += ClipperLib::Area(ring);
  return std::max(0.0, units2 * kClipperMm2PerUnit2);
}

/// The closed paths `loops` (outer boundaries positive, holes negative) offset by `delta` grid
/// units (> 0 outwards) with round joins whose chords stray at most `arcTolerance` units. The
/// result may overlap itself where loops came within 2 |delta|: pass it to strictlySimpleUnion.
inline ClipperLib::Paths offsetClosed(const ClipperLib::Paths& loops, double delta,
                                      double arcTolerance) {
  ClipperLib::ClipperOffset offset(2.0, arcTolerance);
  offset.AddPaths(loops, ClipperLib::jtRound, ClipperLib::etClosedPolygon);
  ClipperLib::Paths out;
  offset.Execute(out, delta);
  return out;
}

/// The union of `paths` (non-zero fill) as strictly simple loops: outer boundaries positive,
/// holes negative, none touching another.
inline ClipperLib::Paths strictlySimpleUnion(const ClipperLib::Paths& paths) {
  ClipperLib::Clipper tidy;
  tidy.StrictlySimple(true);
  tidy.AddPaths(paths, ClipperLib::ptSubject, true);
  ClipperLib::Paths out;
  tidy.Execute(ClipperLib::ctUnion, out, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  return out;
}

}  // namespace contessa::recon::detail
