// Private helper of recon: marching squares (the 2D form of marching cubes) over any signed
// field sampled on a square grid: the closed loops where it crosses zero. Used to slice
// implicit solids (implicit_shapes.hpp) and to trace the section half-way between two
// contours (detail/mid_section.hpp).
//
// Units: mm. Threads: reentrant (a ZeroSetTracer is one thread's scratch).
#pragma once

#include <cassert>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "recon/geometry.hpp"

namespace contessa::recon::detail {

/// One cell of marching squares. Corners and edges run counter-clockwise (edge k from corner k
/// to corner k+1); bit k of `mask` says corner k is inside. Calls link(exit, entry) for every
/// edge going inside -> outside ("exit") with the entry edge (outside -> inside) of the same
/// cell, so the inside lies left of each segment. A saddle (two opposite corners inside) asks
/// centreInside(): when true the inside corners are joined (exit k to entry k+1), else exit k
/// goes to entry k-1. Precondition: the cell is crossed (mask neither 0 nor 15). Shared by
/// ZeroSetTracer and the segmenter's LevelContourTracer.
template <class CentreInside, class Link>
inline void linkMarchingCell(unsigned mask, const std::uint32_t (&edge)[4],
                             CentreInside&& centreInside, Link&& link) {
  assert(mask != 0U && mask != 15U && "linkMarchingCell: the cell is not crossed");
  const bool in[4] = {(mask & 1U) != 0, (mask & 2U) != 0, (mask & 4U) != 0, (mask & 8U) != 0};
  if (mask == 5U || mask == 10U) {
    const bool isJoined = centreInside();
    for (std::size_t k = 0; k < 4; ++k) {
      if (in[k] && !in[(k + 1) % 4]) link(edge[k], edge[isJoined ? (k + 1) % 4 : (k + 3) % 4]);
    }
    return;
  }
  std::uint32_t exit = 0, entry = 0;
  for (std::size_t k = 0; k < 4; ++k) {
    if (in[k] && !in[(k + 1) % 4]) exit = edge[k];
    if (!in[k] && in[(k + 1) % 4]) entry = edge[k];
  }
  link(exit, entry);
}

/// Traces the zero set of a field over the grid of spacing `pixelMm` whose first point is
/// `originMm`, `nx` by `ny` points (the caller keeps the border outside). A grid point is
/// inside when its value is < 0 (0 is outside); each cell edge between an inside and an outside
/// point carries one vertex, placed by linear interpolation and kept at least 1/1000 pixel
/// from both ends. Ambiguous (saddle) cells are decided by the field at the cell centre:
/// inside joins the two inside corners. Loops enclosing less than 4 pixel^2 are dropped.
///
/// Guarantees: every loop is closed (last point not repeated), has >= 3 points, no repeated
/// point, and is simple; different loops neither cross nor touch. Why: every vertex lies
/// strictly inside its own grid edge and each crossed edge carries exactly one vertex, used by
/// one loop, so no two vertices coincide; each segment lies in one cell, a cell holds at most
/// two segments, and those cut off opposite corners, i.e. lie in the two triangles either side
/// of the cell's other diagonal, which they cannot reach; segments of different cells meet
/// only at the shared edge's vertex.
/// Orientation: the inside on the left, so outer loops are counter-clockwise and holes
/// clockwise. Loops come in the scan order (cell rows from low y, each from low x) of the first
/// cell they pass through; each starts on that cell's exit edge. Cost O(grid points) field
/// evaluations; no allocation once warmed up but the output.
class ZeroSetTracer {
 public:
  ZeroSetTracer(Vec2 originMm, double pixelMm, std::size_t nx, std::size_t ny);
  /// The grid over the box [loMm, hiMm] plus 2 pixels on every side (so its border lies
  /// outside whatever the box holds).
  [[nodiscard]] static ZeroSetTracer covering(Vec2 loMm, Vec2 hiMm, double pixelMm);
  [[nodiscard]] std::size_t columns() const { return nx_; }
  [[nodiscard]] std::size_t rows() const { return ny_; }
  [[nodiscard]] Vec2 origin() const { return {x0_, y0_}; }
  /// The loops of `field` (mm in, signed value out), appended to `out`.
  void trace(const std::function<double(Vec2)>& field, std::vector<Polygon>& out);

 private:
  [[nodiscard]] Vec2 point(std::size_t i, std::size_t j) const;
  [[nodiscard]] bool isInside(std::size_t i, std::size_t j) const {
    return value_[j * nx_ + i] < 0.0;
  }
  [[nodiscard]] std::uint32_t horizontal(std::size_t i, std::size_t j) const {
    return static_cast<std::uint32_t>(j * nx_ + i);
  }
  [[nodiscard]] std::uint32_t vertical(std::size_t i, std::size_t j) const {
    return static_cast<std::uint32_t>(nx_ * ny_ + j * nx_ + i);
  }
  void linkCell(std::size_t i, std::size_t j, const std::function<double(Vec2)>& field);
  void link(std::uint32_t exit, std::uint32_t entry);
  [[nodiscard]] Vec2 vertexOn(std::uint32_t e) const;

  double pixel_;
  double x0_;
  double y0_;
  std::size_t nx_;
  std::size_t ny_;
  std::vector<double> value_;         // field at grid point (i, j): index j * nx + i
  std::vector<std::uint32_t> next_;   // exit edge -> entry edge of the same cell, or kNoEdge
  std::vector<std::uint32_t> exits_;  // edges with a link, in scan order
};

}  // namespace contessa::recon::detail
