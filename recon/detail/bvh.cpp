// Bounding-volume hierarchy build: top-down median split of the item centres along the
// widest axis (see bvh.hpp).
#include "recon/detail/bvh.hpp"

#include <algorithm>
#include <cassert>
#include <cstddef>

namespace contessa::recon::detail {
namespace {

double component(Vec3 v, int axis) { return axis == 0 ? v.x : (axis == 1 ? v.y : v.z); }

// Builds the node over order[begin, end) and its subtree; returns the node's index. Nodes are
// appended in depth-first order (a node before its left subtree, that before the right one).
std::uint32_t buildNode(Bvh& bvh, std::size_t begin, std::size_t end, std::span<const Box> boxes,
                        std::span<const Vec3> centres) {
  const auto index = static_cast<std::uint32_t>(bvh.nodes.size());
  bvh.nodes.emplace_back();
  Box box;
  Box centreBox;
  std::uint32_t maxId = 0;
  for (std::size_t i = begin; i < end; ++i) {
    const std::uint32_t id = bvh.order[i];
    box.add(boxes[id]);
    centreBox.add(centres[id]);
    maxId = std::max(maxId, id);
  }
  bvh.nodes[index].box = box;
  bvh.nodes[index].maxId = maxId;
  if (end - begin <= kBvhLeafSize) {
    bvh.nodes[index].first = static_cast<std::uint32_t>(begin);
    bvh.nodes[index].count = static_cast<std::uint32_t>(end - begin);
    return index;
  }
  const Vec3 e = centreBox.hi - centreBox.lo;
  const int axis = e.x >= e.y && e.x >= e.z ? 0 : (e.y >= e.z ? 1 : 2);
  const std::size_t mid = begin + (end - begin) / 2;
  std::nth_element(bvh.order.begin() + static_cast<std::ptrdiff_t>(begin),
                   bvh.order.begin() + static_cast<std::ptrdiff_t>(mid),
                   bvh.order.begin() + static_cast<std::ptrdiff_t>(end),
                   [&](std::uint32_t x, std::uint32_t y) {
                     return component(centres[x], axis) < component(centres[y], axis);
                   });
  const std::uint32_t left = buildNode(bvh, begin, mid, boxes, centres);
  const std::uint32_t right = buildNode(bvh, mid, end, boxes, centres);
  bvh.nodes[index].left = left;
  bvh.nodes[index].right = right;
  return index;
}

}  // namespace

Bvh buildBvh(std::span<const Box> boxes, std::span<const Vec3> centres) {
  assert(boxes.size() == centres.size());
  Bvh bvh;
  if (boxes.empty()) return bvh;
  bvh.order.resize(boxes.size());
  for (std::size_t i = 0; i < boxes.size(); ++i) bvh.order[i] = static_cast<std::uint32_t>(i);
  bvh.nodes.reserve(2 * boxes.size() / kBvhLeafSize + 2);
  buildNode(bvh, 0, boxes.size(), boxes, centres);
  return bvh;
}

}  // namespace contessa::recon::detail
