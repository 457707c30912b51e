// Private helper of recon/reslice.cpp, recon/staircase.cpp and recon/detail/mid_section.cpp: a
// uniform grid over 2D segments for nearest-segment distance queries.
//
// Cells are about extent / sqrt(n) wide (one segment per cell along a contour), at most 2048
// a side; each segment is listed in every cell its bounding box covers. A query searches
// growing square rings around its cell until the ring's distance bound exceeds the best
// distance found.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "recon/geometry.hpp"
#include "recon/reslice.hpp"

namespace contessa::recon::detail {

class SegmentGrid {
 public:
  /// Takes the segments (mm). O(n + covered cells).
  explicit SegmentGrid(std::vector<Segment2> segs);

  /// Distance (mm) from p to the nearest segment; +infinity when there is none. Const: any
  /// number of threads may query one grid.
  [[nodiscard]] double nearest(Vec2 p) const { return nearestSegment(p).distance; }

  /// The nearest segment to a point: its distance (mm; +infinity when there is none) and its
  /// index in the constructor's vector (the first such segment in the search's order on a
  /// tie). Const: any number of threads may query one grid.
  struct Nearest {
    double distance;
    std::uint32_t index;
  };
  [[nodiscard]] Nearest nearestSegment(Vec2 p) const;

 private:
  [[nodiscard]] std::size_t cellsFor(double extent) const;
  [[nodiscard]] std::size_t clampCell(double offset, std::size_t n) const;
  // fn(cell, segment) for every cell the segment's bounding box covers.
  template <class Fn>
  void forEachCoveredCell(Fn&& fn) const;

  std::vector<Segment2> segs_;
  Vec2 origin_;
  double cell_ = 1.0;
  std::size_t nx_ = 1;
  std::size_t ny_ = 1;
  std::vector<std::uint32_t> start_;
  std::vector<std::uint32_t> items_;
};

}  // namespace contessa::recon::detail
