// SegmentGrid (detail/segment_grid.hpp): cells listed in one array (counted, then filled),
// queries by growing square rings.
#include "recon/detail/segment_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "recon/contour_ops.hpp"

namespace contessa::recon::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::size_t kMaxCellsPerAxis = 2048;

}  // namespace

SegmentGrid::SegmentGrid(std::vector<Segment2> segs) : segs_(std::move(segs)) {
  if (segs_.empty()) return;
  double x0 = kInf, y0 = kInf, x1 = -kInf, y1 = -kInf;
  for (const Segment2& s : segs_) {
    x0 = std::min({x0, s.a.x, s.b.x});
    y0 = std::min({y0, s.a.y, s.b.y});
    x1 = std::max({x1, s.a.x, s.b.x});
    y1 = std::max({y1, s.a.y, s.b.y});
  }
  origin_ = {x0, y0};
  // About one segment per cell along a contour: cells ~ extent / sqrt(n) wide.
  const double extent = std::max(x1 - x0, y1 - y0);
  cell_ = extent > 0.0 ? extent / std::sqrt(static_cast<double>(segs_.size())) : 1.0;
  nx_ = cellsFor(x1 - x0);
  ny_ = cellsFor(y1 - y0);
  std::vector<std::uint32_t> counts(nx_ * ny_ + 1, 0);
  forEachCoveredCell([&](std::size_t c, std::uint32_t) { ++counts[c + 1]; });
  for (std::size_t c = 0; c < nx_ * ny_; ++c) counts[c + 1] += counts[c];
  start_ = counts;
  items_.resize(counts.back());
  forEachCoveredCell([&](std::size_t c, std::uint32_t s) { items_[counts[c]++] = s; });
}

SegmentGrid::Nearest SegmentGrid::nearestSegment(Vec2 p) const {
  if (segs_.empty()) return {kInf, 0};
  const auto ci = static_cast<std::ptrdiff_t>(clampCell(p.x - origin_.x, nx_));
  const auto cj = static_cast<std::ptrdiff_t>(clampCell(p.y - origin_.y, ny_));
  const auto maxRing = static_cast<std::ptrdiff_t>(std::max(nx_, ny_));
  double best = kInf;
  std::uint32_t bestIndex = 0;
  for (std::ptrdiff_t r = 0; r <= maxRing; ++r) {
    for (std::ptrdiff_t j = cj - r; j <= cj + r; ++j) {
      if (j < 0 || j >= static_cast<std::ptrdiff_t>(ny_)) continue;
      const bool isEdgeRow = j == cj - r || j == cj + r;
      const std::ptrdiff_t step = isEdgeRow ? 1 : std::max<std::ptrdiff_t>(1, 2 * r);
      for (std::ptrdiff_t i = ci - r; i <= ci + r; i += step) {
        if (i < 0 || i >= static_cast<std::ptrdiff_t>(nx_)) continue;
        const std::size_t c = static_cast<std::size_t>(j) * nx_ + static_cast<std::size_t>(i);
        for (std::uint32_t k = start_[c]; k < start_[c + 1]; ++k) {
          const Segment2& s = segs_[items_[k]];
          const double d = distanceToSegment(p, s.a, s.b);
          if (d < best) best = d, bestIndex = items_[k];
        }
      }
    }
    // Every segment not yet seen lies in cells outside this ring: at least r cells away.
    if (best <= static_cast<double>(r) * cell_) break;
  }
  return {best, bestIndex};
}

std::size_t SegmentGrid::cellsFor(double extent) const {
  const double n = std::floor(extent / cell_) + 1.0;
  return static_cast<std::size_t>(std::clamp(n, 1.0, static_cast<double>(kMaxCellsPerAxis)));
}

std::size_t SegmentGrid::clampCell(double offset, std::size_t n) const {
  const double c = std::floor(offset / cell_);
  return static_cast<std::size_t>(std::clamp(c, 0.0, static_cast<double>(n - 1)));
}

template <class Fn>
void SegmentGrid::forEachCoveredCell(Fn&& fn) const {
  for (std::size_t s = 0; s < segs_.size(); ++s) {
    const Segment2& g = segs_[s];
    const std::size_t i0 = clampCell(std::min(g.a.x, g.b.x) - origin_.x, nx_);
    const std::size_t i1 = clampCell(std::max(g.a.x, g.b.x) - origin_.x, nx_);
    const std::size_t j0 = clampCell(std::min(g.a.y, g.b.y) - origin_.y, ny_);
    const std::size_t j1 = clampCell(std::max(g.a.y, g.b.y) - origin_.y, ny_);
    for (std::size_t j = j0; j <= j1; ++j) {
      for (std::size_t i = i0; i <= i1; ++i) fn(j * nx_ + i, static_cast<std::uint32_t>(s));
    }
  }
}

}  // namespace contessa::recon::detail
