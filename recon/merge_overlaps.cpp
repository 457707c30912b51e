// contessa::recon — joining overlapping contours (merge_overlaps.hpp).
//
// Method: crossing pairs (nesting's edge grid) are joined into groups by union-find. A group's
// depth is the number of contours outside it whose region holds its largest contour's first
// point (no such contour crosses it, so one point decides): even, a group of parts; odd, of
// cavities. Clipper unites the group with every path turned to the group's kind: positive
// winding for parts, negative for cavities. Nesting later orients the loops by depth. With a
// join gap, contours closer than it are grouped as well, and each union is closed by a disc
// of half the gap (Clipper's offset out and back in).
#include "recon/merge_overlaps.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "recon/contour_ops.hpp"
#include "recon/detail/clipper_paths.hpp"
#include "recon/nesting.hpp"

namespace contessa::recon {
namespace {

namespace cl = ClipperLib;

std::size_t findRoot(std::vector<std::size_t>& parent, std::size_t i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

Expected<MergedSlice> mergeOverlappingContours(const SliceContours& slice, const std::string& where,
                                               double joinGapMm) {
  const std::vector<Polygon>& contours = slice.contours;
  const std::size_t k = contours.size();
  // The checks nestContours makes first, so that the crossing pass and Clipper are defined;
  // every contour on Clipper's grid then (the same bounds).
  std::vector<detail::GridContour> grid;
  grid.reserve(k);
  for (std::size_t c = 0; c < k; ++c) {
    const std::string at = where + ", contour " + std::to_string(c);
    if (auto ok = checkNestable(contours[c].points, at); !ok) return std::unexpected(ok.error());
    auto g = detail::toGridContour(contours[c].points);
    if (!g) return fail(ErrorCode::BadInput, at + ": contour cannot be clipped");
    grid.push_back(*std::move(g));
  }
  MergedSlice out;
  out.slice.zMm = slice.zMm;
  auto pairs = crossingContourPairs(slice);
  if (joinGapMm > 0.0) {
    // Pairs closer than the gap: boxes first, then vertex-to-edge distances both ways.
    const cl::cInt gap = detail::toClipperUnits(joinGapMm);
    auto near = [&](const std::vector<Vec2>& p, const std::vector<Vec2>& q) {
      for (const Vec2& x : p) {
        for (std::size_t e = 0; e < q.size(); ++e) {
          if (distanceToSegment(x, q[e], q[(e + 1) % q.size()]) < joinGapMm) return true;
        }
      }
      return false;
    };
    for (std::size_t a = 0; a < k; ++a) {
      for (std::size_t b = a + 1; b < k; ++b) {
        const detail::ClipperBox &ba = grid[a].box, &bb = grid[b].box;
        if (ba.minX - gap > bb.maxX || bb.minX - gap > ba.maxX || ba.minY - gap > bb.maxY ||
            bb.minY - gap > ba.maxY) {
          continue;
        }
        if (near(contours[a].points, contours[b].points) ||
            near(contours[b].points, contours[a].points)) {
          pairs.emplace_back(a, b);
        }
      }
    }
  }
  if (pairs.empty()) {
    out.slice = slice;
    return out;
  }
  std::vector<std::size_t> parent(k);
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  for (const auto& [a, b] : pairs) parent[findRoot(parent, a)] = findRoot(parent, b);
  std::vector<std::vector<std::size_t>> members(k);
  for (std::size_t c = 0; c < k; ++c) members[findRoot(parent, c)].push_back(c);

  auto depthOf = [&](std::size_t c, std::size_t root) {
    std::size_t depth = 0;
    for (std::size_t o = 0; o < k; ++o) {
      if (findRoot(parent, o) != root && containsPoint(contours[o].points, contours[c].points[0]))
        ++depth;
    }
    return depth;
  };
  for (std::size_t c = 0; c < k; ++c) {
    const std::size_t root = findRoot(parent, c);
    const std::vector<std::size_t>& group = members[root];
    if (group.size() < 2) {
      out.slice.contours.push_back(contours[c]);
      continue;
    }
    if (group.front() != c) continue;  // the group's loops go where its first contour was
    // The group's kind by the depth of its largest contour among the other contours: parts
    // (even) or holes of the same parts (odd).
    const std::size_t largest = *std::max_element(
        group.begin(), group.end(),
        [&](std::size_t a, std::size_t b) { return grid[a].areaMm2 < grid[b].areaMm2; });
    const bool holes = depthOf(largest, root) % 2 != 0;
    // Orientation says nothing (as in nestContours): every contour is of the group's kind.
    cl::Clipper clipper;
    clipper.StrictlySimple(true);
    for (const std::size_t m : group) {
      cl::Path path = grid[m].path;
      if (grid[m].isClockwise != holes) cl::ReversePath(path);
      clipper.AddPath(path, cl::ptSubject, true);
    }
    const cl::PolyFillType fill = holes ? cl::pftNegative : cl::pftPositive;
    cl::Paths loops;
    if (!clipper.Execute(cl::ctUnion, loops, fill, fill)) {
      return fail(ErrorCode::BadInput, where + ": contours " + std::to_string(group[0]) +
                                           " and others overlap but could not be united");
    }
    if (joinGapMm > 0.0) {
      // The closing by a disc of half the gap: out by it, then back in. It fills the gaps
      // narrower than joinGapMm between the group's regions and moves no boundary further
      // than half of it; the result is again made strictly simple by a union.
      const double delta = 0.5 * joinGapMm * detail::kClipperUnitsPerMm;
      const double arcTolerance = std::max(1.0, 0.05 * delta);
      loops = detail::strictlySimpleUnion(detail::offsetClosed(
          detail::offsetClosed(loops, delta, arcTolerance), -delta, arcTolerance));
    }
    ++out.groups;
    out.contoursIn += group.size();
    for (const cl::Path& loop : loops) {
      Polygon p = detail::fromClipperPath(loop);
      if (p.points.size() < 3 || signedArea(p.points) == 0.0) continue;
      out.slice.contours.push_back(std::move(p));
      ++out.contoursOut;
    }
  }
  return out;
}

}  // namespace contessa::recon
