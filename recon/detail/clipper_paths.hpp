// Private helpers of recon/correspond.cpp, recon/region_overlap.cpp and recon/slice_median.cpp:
// contours on Clipper's integer grid and their bounding boxes. Clipper stays out of every public
// header (only .cpp files include this one).
//
// Units: the grid is 0.1 µm (kClipperUnitsPerMm per mm), so +-kMaxAbsCoordinateMm fits
// Clipper's fast 62-bit range; callers check their coordinates against it first. Threads:
// pure functions.
#pragma once

#include <polyclipping/clipper.hpp>

#include <algorithm>
#include <cmath>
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

}  // namespace contessa::recon::detail
