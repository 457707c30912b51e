// LevelContourTracer: marching squares (W. E. Lorensen and H. E. Cline, "Marching cubes",
// SIGGRAPH 1987, in 2D) over a sampled level image, windowed and allocation-free for the
// real-time path; the grid twin of detail::ZeroSetTracer (detail/marching_squares.hpp, which
// evaluates a field), with which it shares the cell rule (detail::linkMarchingCell).
//
// Method: classify samples (inside when v > 0; the grid border is forced outside), then walk
// each cell's corners counter-clockwise; an edge going inside -> outside is an "exit" edge,
// outside -> inside an "entry" edge, and each cell links every exit edge to an entry edge, so
// the inside lies left of each segment. Saddle cells link exit k to entry k+1 when the mean of
// the four values is inside (the inside corners joined) and to entry k-1 otherwise. Every
// crossed edge is an exit edge in exactly one of its two cells and an entry edge in the other,
// so the links form disjoint cycles: the loops. The link array is indexed by edge and reset
// as the cycles are walked, so a call costs O(grid) with no allocation once warm.
#include "recon/segment_contour.hpp"

#include <algorithm>
#include <cstddef>
#include <limits>

#include "recon/detail/marching_squares.hpp"

namespace contessa::recon {
namespace {

constexpr std::uint32_t kNoEdge = std::numeric_limits<std::uint32_t>::max();
// Vertices stay this fraction of an edge away from its samples, so distinct edges never share
// a vertex position even where a value is exactly 0 at a sample.
constexpr double kEndClearance = 1e-3;

struct Grid {
  std::span<const float> v;
  const std::uint8_t* in = nullptr;  // classification, 1 = inside
  std::size_t nx = 0;
  std::size_t ny = 0;

  [[nodiscard]] bool isInside(std::size_t p) const { return in[p] != 0; }
  // The value used for interpolation: a sample forced outside reads as at most 0.
  [[nodiscard]] double value(std::size_t p) const {
    const double x = v[p];
    return in[p] != 0 ? x : std::min(0.0, x);
  }
  [[nodiscard]] std::uint32_t horizontal(std::size_t i, std::size_t j) const {
    return static_cast<std::uint32_t>(j * nx + i);
  }
  [[nodiscard]] std::uint32_t vertical(std::size_t i, std::size_t j) const {
    return static_cast<std::uint32_t>(nx * ny + j * nx + i);
  }

  // The loop vertex on a crossed edge: the same for both cells that share the edge.
  [[nodiscard]] Vec2 vertexOn(std::uint32_t e) const {
    const bool isVertical = e >= nx * ny;
    const std::size_t p = isVertical ? e - nx * ny : e;
    const std::size_t q = isVertical ? p + nx : p + 1;
    const Vec2 a{static_cast<double>(p % nx), static_cast<double>(p / nx)};
    const Vec2 step = isVertical ? Vec2{0.0, 1.0} : Vec2{1.0, 0.0};
    const double va = value(p), vb = value(q);
    // From the inside end: v_in > 0 >= v_out, so the denominator is > 0.
    const double t = isInside(p) ? va / (va - vb) : 1.0 - vb / (vb - va);
    return a + step * std::clamp(t, kEndClearance, 1.0 - kEndClearance);
  }
};

}  // namespace

void LevelContourTracer::trace(std::span<const float> values, int width, int height,
                               std::vector<Vec2>& points, std::vector<std::uint32_t>& loopStarts,
                               Window window) {
  points.clear();
  loopStarts.clear();
  if (width < 3 || height < 3) return;
  const std::size_t nx = static_cast<std::size_t>(width), ny = static_cast<std::size_t>(height);
  if (values.size() < nx * ny || 2 * nx * ny >= kNoEdge) return;
  // Samples that may be inside: the window without the grid's outermost rows and columns.
  const int c0 = std::max(window.col0, 1), c1 = std::min(window.col1, width - 2);
  const int r0 = std::max(window.row0, 1), r1 = std::min(window.row1, height - 2);
  if (c0 > c1 || r0 > r1) return;
  if (inside_.size() != nx * ny) {
    inside_.assign(nx * ny, 0);
  } else {
    // Clear the ring a previous, larger window may have left around this one's cells.
    std::fill(inside_.begin(), inside_.end(), std::uint8_t{0});
  }
  for (int j = r0; j <= r1; ++j) {
    const float* row = values.data() + static_cast<std::size_t>(j) * nx;
    std::uint8_t* in = inside_.data() + static_cast<std::size_t>(j) * nx;
    for (int i = c0; i <= c1; ++i) in[i] = row[i] > 0.0F ? 1 : 0;
  }
  const Grid g{values, inside_.data(), nx, ny};
  if (next_.size() < 2 * nx * ny) next_.assign(2 * nx * ny, kNoEdge);
  exits_.clear();

  const auto link = [&](std::uint32_t exitEdge, std::uint32_t entryEdge) {
    next_[exitEdge] = entryEdge;
    exits_.push_back(exitEdge);
  };
  // Cells (i, j) with corners (i..i+1, j..j+1) that touch the window's samples.
  for (std::size_t j = static_cast<std::size_t>(r0 - 1); j <= static_cast<std::size_t>(r1); ++j) {
    const std::uint8_t* lower = inside_.data() + j * nx;
    const std::uint8_t* upper = lower + nx;
    for (std::size_t i = static_cast<std::size_t>(c0 - 1); i <= static_cast<std::size_t>(c1); ++i) {
      // Corners and edges counter-clockwise: edge k runs from corner k to corner k+1.
      const unsigned mask =
          static_cast<unsigned>(lower[i]) | (static_cast<unsigned>(lower[i + 1]) << 1U) |
          (static_cast<unsigned>(upper[i + 1]) << 2U) | (static_cast<unsigned>(upper[i]) << 3U);
      if (mask == 0U || mask == 15U) continue;
      const std::uint32_t edge[4] = {g.horizontal(i, j), g.vertical(i + 1, j),
                                     g.horizontal(i, j + 1), g.vertical(i, j)};
      detail::linkMarchingCell(
          mask, edge,
          [&] {
            return 0.25 * (g.value(j * nx + i) + g.value(j * nx + i + 1) +
                           g.value((j + 1) * nx + i) + g.value((j + 1) * nx + i + 1)) >
                   0.0;
          },
          link);
    }
  }
  for (const std::uint32_t start : exits_) {
    if (next_[start] == kNoEdge) continue;  // already walked
    loopStarts.push_back(static_cast<std::uint32_t>(points.size()));
    std::uint32_t e = start;
    while (next_[e] != kNoEdge) {
      points.push_back(g.vertexOn(e));
      const std::uint32_t following = next_[e];
      next_[e] = kNoEdge;
      e = following;
    }
  }
}

}  // namespace contessa::recon
