// Private helpers of recon/hausdorff.cpp and recon/self_intersection.cpp: axis-aligned boxes
// and the bounding-volume hierarchy both build over them.
//
// Method: top-down median split. Each node bounds the boxes of its items; an inner node splits
// its items at the median of their centres along the axis where the centres spread widest
// (std::nth_element), until at most kBvhLeafSize items remain. Median splits keep the depth at
// log2(N / kBvhLeafSize) + 1, so a depth-first query fits a fixed stack of kBvhStackSize ids
// for any N a uint32_t can index. The queries themselves (nearest triangle, overlapping boxes)
// stay with their callers.
//
// Units: coordinates as given (mm throughout recon). Threads: plain data and pure functions;
// a built Bvh is never modified by a query, so any number of threads may query one at once.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "recon/geometry.hpp"

namespace contessa::recon::detail {

/// An axis-aligned box, mm. Default-constructed it is empty (lo = +inf, hi = -inf), so the
/// first add() sets it. Plain data.
struct Box {
  Vec3 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
          std::numeric_limits<double>::infinity()};
  Vec3 hi{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
          -std::numeric_limits<double>::infinity()};

  /// Grows the box to contain p.
  void add(Vec3 p) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  /// Grows the box to contain b.
  void add(const Box& b) {
    add(b.lo);
    add(b.hi);
  }
  /// Squared distance from p to the closed box, mm^2 (0 inside).
  [[nodiscard]] double distanceSq(Vec3 p) const {
    const double dx = std::max({lo.x - p.x, 0.0, p.x - hi.x});
    const double dy = std::max({lo.y - p.y, 0.0, p.y - hi.y});
    const double dz = std::max({lo.z - p.z, 0.0, p.z - hi.z});
    return dx * dx + dy * dy + dz * dz;
  }
  /// The closed boxes share at least one point.
  [[nodiscard]] bool overlaps(const Box& b) const {
    return lo.x <= b.hi.x && b.lo.x <= hi.x && lo.y <= b.hi.y && b.lo.y <= hi.y && lo.z <= b.hi.z &&
           b.lo.z <= hi.z;
  }
};

/// Most items in one leaf.
inline constexpr std::size_t kBvhLeafSize = 4;
/// Node ids a depth-first traversal of any Bvh from buildBvh can hold on its stack at once.
inline constexpr std::size_t kBvhStackSize = 128;

/// One node of a Bvh. Plain data.
struct BvhNode {
  Box box;                 ///< bounds the boxes of every item below
  std::uint32_t left = 0;  ///< inner node: children, indices into Bvh::nodes
  std::uint32_t right = 0;
  std::uint32_t first = 0;  ///< leaf: items Bvh::order[first, first + count)
  std::uint32_t count = 0;  ///< 0 for inner nodes
  std::uint32_t maxId = 0;  ///< largest item id below (lets "ids above k" queries skip subtrees)
};

/// A bounding-volume hierarchy over items 0..N-1. Plain data, copyable.
struct Bvh {
  std::vector<BvhNode> nodes;        ///< root at 0, then depth-first; empty when N = 0
  std::vector<std::uint32_t> order;  ///< item ids in leaf order (near ids are near in space)
};

/// Builds the hierarchy over items whose boxes are `boxes[i]` and whose split keys are
/// `centres[i]` (same length N, N < 2^32). Deterministic: equal inputs give equal trees.
/// Borrows both spans for the call only; allocates the result. Cannot fail.
[[nodiscard]] Bvh buildBvh(std::span<const Box> boxes, std::span<const Vec3> centres);

}  // namespace contessa::recon::detail
