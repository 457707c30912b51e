// Marching squares (W. E. Lorensen and H. E. Cline, "Marching cubes", SIGGRAPH 1987, in 2D)
// over a sampled field; see detail/marching_squares.hpp.
//
// Method: classify grid points (inside when the value is < 0), then in each cell walk its
// corners counter-clockwise; an edge going inside -> outside is an "exit" edge, outside ->
// inside an "entry" edge, and each cell links every exit edge to an entry edge, so the inside
// lies left of each segment. Saddle cells (two opposite corners inside) link exit k to entry
// k+1 when the centre is inside (the inside corners joined) and to entry k-1 otherwise. Every
// crossed edge is an exit edge in exactly one of its two cells and an entry edge in the other,
// so the links form disjoint cycles: the loops. The links live in an array indexed by edge,
// reset as the cycles are walked.
#include "recon/detail/marching_squares.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "recon/contour_ops.hpp"

namespace contessa::recon::detail {
namespace {

constexpr std::uint32_t kNoEdge = std::numeric_limits<std::uint32_t>::max();
// Vertices stay this fraction of an edge away from its grid points, so distinct edges never
// share a vertex position even where the field is 0 at a grid point.
constexpr double kEndClearance = 1e-3;
constexpr double kMinLoopAreaPixels = 4.0;

}  // namespace

ZeroSetTracer::ZeroSetTracer(Vec2 originMm, double pixelMm, std::size_t nx, std::size_t ny)
    : pixel_(pixelMm), x0_(originMm.x), y0_(originMm.y), nx_(nx), ny_(ny) {
  assert(2 * nx_ * ny_ < kNoEdge && "ZeroSetTracer: grid too large");
  value_.resize(nx_ * ny_);
  next_.assign(2 * nx_ * ny_, kNoEdge);
}

ZeroSetTracer ZeroSetTracer::covering(Vec2 loMm, Vec2 hiMm, double pixelMm) {
  const double margin = 2.0 * pixelMm;
  const auto points = [&](double extent) {
    return static_cast<std::size_t>(std::ceil((std::max(extent, 0.0) + 2.0 * margin) / pixelMm)) +
           1;
  };
  return ZeroSetTracer(loMm - Vec2{margin, margin}, pixelMm, points(hiMm.x - loMm.x),
                       points(hiMm.y - loMm.y));
}

void ZeroSetTracer::trace(const std::function<double(Vec2)>& field, std::vector<Polygon>& out) {
  for (std::size_t j = 0; j < ny_; ++j) {
    for (std::size_t i = 0; i < nx_; ++i) value_[j * nx_ + i] = field(point(i, j));
  }
  exits_.clear();
  for (std::size_t j = 0; j + 1 < ny_; ++j) {
    for (std::size_t i = 0; i + 1 < nx_; ++i) linkCell(i, j, field);
  }
  const double minArea = kMinLoopAreaPixels * pixel_ * pixel_;
  for (const std::uint32_t start : exits_) {
    if (next_[start] == kNoEdge) continue;  // already walked
    Polygon loop;
    std::uint32_t e = start;
    while (next_[e] != kNoEdge) {
      loop.points.push_back(vertexOn(e));
      const std::uint32_t following = next_[e];
      next_[e] = kNoEdge;
      e = following;
    }
    if (std::abs(signedArea(loop.points)) >= minArea) out.push_back(std::move(loop));
  }
}

Vec2 ZeroSetTracer::point(std::size_t i, std::size_t j) const {
  return {x0_ + static_cast<double>(i) * pixel_, y0_ + static_cast<double>(j) * pixel_};
}

void ZeroSetTracer::linkCell(std::size_t i, std::size_t j,
                             const std::function<double(Vec2)>& field) {
  // Corners and edges counter-clockwise: edge k runs from corner k to corner k+1.
  const bool in[4] = {isInside(i, j), isInside(i + 1, j), isInside(i + 1, j + 1),
                      isInside(i, j + 1)};
  const unsigned mask =
      (in[0] ? 1U : 0U) | (in[1] ? 2U : 0U) | (in[2] ? 4U : 0U) | (in[3] ? 8U : 0U);
  if (mask == 0U || mask == 15U) return;
  const std::uint32_t edge[4] = {horizontal(i, j), vertical(i + 1, j), horizontal(i, j + 1),
                                 vertical(i, j)};
  linkMarchingCell(
      mask, edge,
      [&] {
        return field(point(i, j) + Vec2{0.5 * pixel_, 0.5 * pixel_}) < 0.0;
      },
      [&](std::uint32_t exit, std::uint32_t entry) { link(exit, entry); });
}

void ZeroSetTracer::link(std::uint32_t exit, std::uint32_t entry) {
  next_[exit] = entry;
  exits_.push_back(exit);
}

// The loop vertex on a crossed edge: the same for both cells that share the edge.
Vec2 ZeroSetTracer::vertexOn(std::uint32_t e) const {
  const bool isVertical = e >= nx_ * ny_;
  const std::size_t p = isVertical ? e - nx_ * ny_ : e;
  const std::size_t i = p % nx_, j = p / nx_;
  const std::size_t q = isVertical ? p + nx_ : p + 1;
  const Vec2 a{x0_ + static_cast<double>(i) * pixel_, y0_ + static_cast<double>(j) * pixel_};
  const Vec2 step = isVertical ? Vec2{0.0, pixel_} : Vec2{pixel_, 0.0};
  const double da = value_[p], db = value_[q];
  // From the inside end: d_in < 0 <= d_out, so the denominator is never 0.
  if (da < 0.0) return a + step * std::clamp(da / (da - db), kEndClearance, 1.0 - kEndClearance);
  return a + step * (1.0 - std::clamp(db / (db - da), kEndClearance, 1.0 - kEndClearance));
}

}  // namespace contessa::recon::detail
