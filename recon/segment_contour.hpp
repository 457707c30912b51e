// contessa::recon — sub-pixel boundaries of a sampled level image: marching squares over a
// grid of floats, the tracer segment.cpp runs on its smoothed, masked level image.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "recon/geometry.hpp"

namespace contessa::recon {

/// Traces the boundaries of the set {value > 0} of a sampled image into closed loops, by
/// marching squares (Lorensen & Cline 1987, in 2D), with reusable scratch memory.
///
/// Grid: `width` x `height` samples, row-major, sample (i, j) at index j * width + i, at the
/// point (i, j) in grid units (column, row). A sample is inside when its value is > 0; every
/// sample on the grid's outermost rows and columns counts as outside whatever its value, so
/// every loop closes inside the grid. Each cell edge between an inside and an outside sample
/// carries one vertex, placed by linear interpolation of the values and kept at least 1/1000
/// of the edge away from both samples. Saddle cells are decided by the mean of their four
/// values (> 0: the two inside corners are joined).
///
/// Guarantees (the same argument as sliceImplicit in implicit_shapes.hpp): every loop is
/// closed (last point not repeated), has >= 4 points, no repeated point, and is simple;
/// different loops neither cross nor touch. Orientation: inside on the left when x grows to
/// the right and y grows upward, so with rows growing downward (image convention) outer
/// boundaries come out clockwise on screen; nothing downstream relies on it.
///
/// Thread rules: one tracer per thread; the values span is borrowed for the call only.
class LevelContourTracer {
 public:
  /// Samples outside [col0, col1] x [row0, row1] (inclusive) count as outside: the caller's
  /// promise that nothing is inside there, which limits the scan to the window. Plain data.
  struct Window {
    int col0 = 0;
    int row0 = 0;
    int col1 = 1 << 30;
    int row1 = 1 << 30;
  };

  /// Writes the loops into `points` (cleared first, grid units) and the index of each loop's
  /// first point into `loopStarts` (cleared first; loop k is points[loopStarts[k] ..
  /// loopStarts[k + 1]) or to the end). Nothing is written for grids under 3 x 3 or when
  /// values.size() < width * height, or when 2 * width * height does not fit 32 bits.
  /// Allocates only to grow its scratch and the two outputs. Cost O(window area) plus a
  /// clear of one byte per sample.
  void trace(std::span<const float> values, int width, int height, std::vector<Vec2>& points,
             std::vector<std::uint32_t>& loopStarts, Window window);
  /// As above over the whole grid.
  void trace(std::span<const float> values, int width, int height, std::vector<Vec2>& points,
             std::vector<std::uint32_t>& loopStarts) {
    trace(values, width, height, points, loopStarts, Window{});
  }

 private:
  std::vector<std::uint8_t> inside_;  // sample classification, 1 = inside
  std::vector<std::uint32_t> next_;   // exit edge -> entry edge of the same cell
  std::vector<std::uint32_t> exits_;  // edges with a link, in scan order
};

}  // namespace contessa::recon
