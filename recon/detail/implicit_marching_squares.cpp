// sliceImplicit: marching squares, the 2D form of marching cubes (W. E. Lorensen and
// H. E. Cline, "Marching cubes", SIGGRAPH 1987), over the signed distance sampled on a square
// grid in each slice plane.
//
// Method: classify grid points (inside when d < 0), then in each cell walk its corners
// counter-clockwise; an edge going inside -> outside is an "exit" edge, outside -> inside an
// "entry" edge, and each cell links every exit edge to an entry edge, so material lies left
// of each segment. Saddle cells (two opposite corners inside) link exit k to entry k+1 when
// the centre is inside (the inside corners joined) and to entry k-1 otherwise. Every crossed
// edge is an exit edge in exactly one of its two cells and an entry edge in the other, so the
// links form disjoint cycles: the contours. The links live in an array indexed by edge, reset
// as the cycles are walked, so a slice costs O(grid) with no per-slice allocation but the
// output.
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "recon/implicit_shapes.hpp"

namespace contessa::recon {
namespace {

constexpr std::uint32_t kNoEdge = std::numeric_limits<std::uint32_t>::max();
// Vertices stay this fraction of an edge away from its grid points, so distinct edges never
// share a vertex position (see sliceImplicit's guarantee) even where d is 0 at a grid point.
constexpr double kEndClearance = 1e-3;
constexpr double kMinLoopAreaPixels = 4.0;

class SliceGrid {
 public:
  SliceGrid(const ImplicitShape& shape, double pixelMm) : shape_(shape), pixel_(pixelMm) {
    const double margin = 2.0 * pixelMm;
    x0_ = shape.boundsMinMm.x - margin;
    y0_ = shape.boundsMinMm.y - margin;
    const auto points = [&](double extent) {
      return static_cast<std::size_t>(std::ceil((std::max(extent, 0.0) + 2.0 * margin) / pixelMm)) +
             1;
    };
    nx_ = points(shape.boundsMaxMm.x - shape.boundsMinMm.x);
    ny_ = points(shape.boundsMaxMm.y - shape.boundsMinMm.y);
    assert(2 * nx_ * ny_ < kNoEdge && "sliceImplicit: grid too large");
    value_.resize(nx_ * ny_);
    next_.assign(2 * nx_ * ny_, kNoEdge);
  }

  SliceContours slice(double z) {
    SliceContours out;
    out.zMm = z;
    for (std::size_t j = 0; j < ny_; ++j) {
      for (std::size_t i = 0; i < nx_; ++i)
        value_[j * nx_ + i] = signedDistance(shape_, point(i, j, z));
    }
    exits_.clear();
    for (std::size_t j = 0; j + 1 < ny_; ++j) {
      for (std::size_t i = 0; i + 1 < nx_; ++i) linkCell(i, j, z);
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
      if (std::abs(signedArea(loop.points)) >= minArea) out.contours.push_back(std::move(loop));
    }
    return out;
  }

 private:
  Vec3 point(std::size_t i, std::size_t j, double z) const {
    return {x0_ + static_cast<double>(i) * pixel_, y0_ + static_cast<double>(j) * pixel_, z};
  }
  bool isInside(std::size_t i, std::size_t j) const { return value_[j * nx_ + i] < 0.0; }
  std::uint32_t horizontal(std::size_t i, std::size_t j) const {
    return static_cast<std::uint32_t>(j * nx_ + i);
  }
  std::uint32_t vertical(std::size_t i, std::size_t j) const {
    return static_cast<std::uint32_t>(nx_ * ny_ + j * nx_ + i);
  }

  void linkCell(std::size_t i, std::size_t j, double z) {
    // Corners and edges counter-clockwise: edge k runs from corner k to corner k+1.
    const bool in[4] = {isInside(i, j), isInside(i + 1, j), isInside(i + 1, j + 1),
                        isInside(i, j + 1)};
    const unsigned mask =
        (in[0] ? 1U : 0U) | (in[1] ? 2U : 0U) | (in[2] ? 4U : 0U) | (in[3] ? 8U : 0U);
    if (mask == 0U || mask == 15U) return;
    const std::uint32_t edge[4] = {horizontal(i, j), vertical(i + 1, j), horizontal(i, j + 1),
                                   vertical(i, j)};
    if (mask == 5U || mask == 10U) {
      const Vec3 c = point(i, j, z) + Vec3{0.5 * pixel_, 0.5 * pixel_, 0.0};
      const bool isJoined = signedDistance(shape_, c) < 0.0;
      for (std::size_t k = 0; k < 4; ++k) {
        if (in[k] && !in[(k + 1) % 4]) link(edge[k], edge[isJoined ? (k + 1) % 4 : (k + 3) % 4]);
      }
      return;
    }
    std::uint32_t exit = kNoEdge, entry = kNoEdge;
    for (std::size_t k = 0; k < 4; ++k) {
      if (in[k] && !in[(k + 1) % 4]) exit = edge[k];
      if (!in[k] && in[(k + 1) % 4]) entry = edge[k];
    }
    link(exit, entry);
  }

  void link(std::uint32_t exit, std::uint32_t entry) {
    next_[exit] = entry;
    exits_.push_back(exit);
  }

  // The contour vertex on a crossed edge: the same for both cells that share the edge.
  Vec2 vertexOn(std::uint32_t e) const {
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

  static double signedArea(const std::vector<Vec2>& p) {
    double twice = 0.0;
    for (std::size_t k = 0; k < p.size(); ++k) twice += cross(p[k], p[(k + 1) % p.size()]);
    return 0.5 * twice;
  }

  const ImplicitShape& shape_;
  double pixel_;
  double x0_ = 0.0;
  double y0_ = 0.0;
  std::size_t nx_ = 0;
  std::size_t ny_ = 0;
  std::vector<double> value_;         // distance at grid point (i, j): index j * nx + i
  std::vector<std::uint32_t> next_;   // exit edge -> entry edge of the same cell, or kNoEdge
  std::vector<std::uint32_t> exits_;  // edges with a link, in scan order
};

}  // namespace

ContourStack sliceImplicit(const ImplicitShape& shape, std::span<const double> zs, double pixelMm) {
  assert(pixelMm > 0.0 && "sliceImplicit: pixel must be positive");
  ContourStack stack;
  stack.slices.reserve(zs.size());
  if (shape.nodes.empty()) {
    for (const double z : zs) stack.slices.push_back(SliceContours{z, {}});
    return stack;
  }
  SliceGrid grid(shape, pixelMm);
  for (const double z : zs) stack.slices.push_back(grid.slice(z));
  return stack;
}

}  // namespace contessa::recon
