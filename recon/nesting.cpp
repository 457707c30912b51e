// contessa::recon — nesting of one slice's contours (issue 3).
//
// Method
// 1. Each contour is re-checked for what the method needs to be well defined: at least 3
//    points, finite coordinates within kMaxAbsCoordinateMm, non-zero signed area. Simplicity
//    of each contour is checkContour's job (the stack reader runs it) and is not repeated here.
// 2. Different contours must be disjoint. One pass over all edges of the slice with a uniform
//    grid, as findSelfCrossing does for one contour: every edge is bucketed (counting sort) into
//    the cells its segment passes through, and within each cell only pairs of edges from
//    different contours are tested with segmentsMeet. Unlike findSelfCrossing's bounding-box
//    bucketing, an edge claims only the cells of its own row-by-row x-range, so a long diagonal
//    edge (a coarse outer contour around many fine ones) costs O(length / cell), not O(area).
//    The first meeting pair, in cell order, is reported (crossingContourPairs collects them
//    all).
// 3. Containment. Once contours neither cross nor touch, contour i lies inside contour j
//    exactly when any one vertex of i does. Contours are sorted by decreasing area: only a
//    larger contour can contain a smaller one, and only if its bounding box covers the
//    smaller one's. The contours around i form a chain ordered by area, so walking the larger
//    candidates from the smallest upwards, the first that contains i is its parent. The
//    point-in-polygon test is a winding number from the signs of cross products (Sunday's
//    crossing rule), with no division, so it agrees with segmentsMeet's predicate.
// 4. depth = depth(parent) + 1 (a parent precedes its children in the sorted order), and each
//    contour is reversed where its orientation disagrees with its depth's parity.
#include "recon/nesting.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <optional>
#include <span>
#include <utility>

#include "recon/contour_ops.hpp"

namespace contessa::recon {

bool isHole(const NestedContour& c) { return c.depth % 2 != 0; }

Expected<void> checkNestable(std::span<const Vec2> p, const std::string& where) {
  if (p.size() < 3) {
    return fail(ErrorCode::BadInput,
                where + ": " + std::to_string(p.size()) + " point(s), a contour needs at least 3");
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec2 q = p[i];
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || std::abs(q.x) > kMaxAbsCoordinateMm ||
        std::abs(q.y) > kMaxAbsCoordinateMm) {
      return fail(ErrorCode::BadInput, where + ", point " + std::to_string(i) +
                                           ": coordinate is not a finite number within 100 m");
    }
  }
  if (signedArea(p) == 0.0) return fail(ErrorCode::BadInput, where + ": contour has zero area");
  return {};
}

namespace {

struct Box {
  double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;
};

Box boundingBox(std::span<const Vec2> p) {
  Box b{p[0].x, p[0].y, p[0].x, p[0].y};
  for (const Vec2& q : p) {
    b.x0 = std::min(b.x0, q.x);
    b.y0 = std::min(b.y0, q.y);
    b.x1 = std::max(b.x1, q.x);
    b.y1 = std::max(b.y1, q.y);
  }
  return b;
}

bool covers(const Box& outer, const Box& inner) {
  return outer.x0 <= inner.x0 && inner.x1 <= outer.x1 && outer.y0 <= inner.y0 &&
         inner.y1 <= outer.y1;
}

// One edge of the slice that meets an edge of another contour.
struct ContourCrossing {
  std::size_t contourA = 0, edgeA = 0;  // contourA < contourB
  std::size_t contourB = 0, edgeB = 0;
};

// Step 2 of the method. Edges are numbered globally, contour by contour: edge g belongs to
// contour c when first[c] <= g < first[c + 1] and runs from point g - first[c] to the next.
// Calls onCrossing(ContourCrossing) for meeting edge pairs of different contours, in cell
// order, until it returns false (a pair meeting in several cells may come more than once).
template <class Fn>
void forEachContourCrossing(const std::vector<Polygon>& contours, Fn&& onCrossing) {
  const std::size_t k = contours.size();
  if (k < 2) return;
  std::vector<std::size_t> first(k + 1, 0);
  for (std::size_t c = 0; c < k; ++c) first[c + 1] = first[c] + contours[c].points.size();
  const std::size_t n = first[k];
  std::vector<std::uint32_t> contourOf(n);
  double minX = contours[0].points[0].x, maxX = minX;
  double minY = contours[0].points[0].y, maxY = minY, edgeSum = 0.0;
  for (std::size_t c = 0; c < k; ++c) {
    const std::vector<Vec2>& p = contours[c].points;
    for (std::size_t i = 0; i < p.size(); ++i) {
      contourOf[first[c] + i] = static_cast<std::uint32_t>(c);
      minX = std::min(minX, p[i].x);
      maxX = std::max(maxX, p[i].x);
      minY = std::min(minY, p[i].y);
      maxY = std::max(maxY, p[i].y);
      edgeSum += length(p[i + 1 == p.size() ? 0 : i + 1] - p[i]);
    }
  }
  auto endpoints = [&](std::size_t g) {
    const std::vector<Vec2>& p = contours[contourOf[g]].points;
    const std::size_t i = g - first[contourOf[g]];
    return std::pair<Vec2, Vec2>{p[i], p[i + 1 == p.size() ? 0 : i + 1]};
  };

  // Cells about two mean edge lengths wide, at most ~4n of them (as in findSelfCrossing).
  const double w = std::max(maxX - minX, 1e-9), h = std::max(maxY - minY, 1e-9);
  const double maxCells = 4.0 * static_cast<double>(n) + 16.0;
  double cell =
      std::max({2.0 * edgeSum / static_cast<double>(n), std::sqrt(w * h / maxCells), 1e-9});
  while ((w / cell + 1.0) * (h / cell + 1.0) > maxCells) cell *= 1.5;
  const auto gx = static_cast<std::size_t>(w / cell) + 1;
  const auto gy = static_cast<std::size_t>(h / cell) + 1;
  auto cellX = [&](double x) {
    return std::min(gx - 1, static_cast<std::size_t>(std::max(0.0, (x - minX) / cell)));
  };
  auto cellY = [&](double y) {
    return std::min(gy - 1, static_cast<std::size_t>(std::max(0.0, (y - minY) / cell)));
  };
  // Slack so that rounding in the row clipping below never drops a cell two meeting edges
  // share: a few ulps of the coordinates, and a tiny fraction of a cell.
  const double slack = 1e-7 * cell + 1e-13 * (std::abs(minX) + std::abs(minY) + w + h);

  // Calls fn(cell index) for each cell edge g passes through, row by row.
  auto forCells = [&](std::size_t g, auto&& fn) {
    const auto [a, b] = endpoints(g);
    const double lo = std::min(a.y, b.y), hi = std::max(a.y, b.y);
    const std::size_t y0 = cellY(lo), y1 = cellY(hi);
    for (std::size_t y = y0; y <= y1; ++y) {
      double xa = std::min(a.x, b.x), xb = std::max(a.x, b.x);
      if (y0 != y1) {  // clip the segment to this row's slab (b.y != a.y here)
        const double s0 = y == y0 ? lo : std::max(lo, minY + static_cast<double>(y) * cell - slack);
        const double s1 =
            y == y1 ? hi : std::min(hi, minY + static_cast<double>(y + 1) * cell + slack);
        const double t0 = (s0 - a.y) / (b.y - a.y), t1 = (s1 - a.y) / (b.y - a.y);
        const double u0 = a.x + (b.x - a.x) * t0, u1 = a.x + (b.x - a.x) * t1;
        xa = std::max(xa, std::min(u0, u1) - slack);
        xb = std::min(xb, std::max(u0, u1) + slack);
        xb = std::max(xa, xb);
      }
      for (std::size_t x = cellX(xa), x1 = cellX(xb); x <= x1; ++x) fn(y * gx + x);
    }
  };
  std::vector<std::size_t> start(gx * gy + 1, 0);
  for (std::size_t g = 0; g < n; ++g) forCells(g, [&](std::size_t c) { ++start[c + 1]; });
  for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
  std::vector<std::uint32_t> items(start.back());
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  for (std::size_t g = 0; g < n; ++g) {
    forCells(g, [&](std::size_t c) { items[fill[c]++] = static_cast<std::uint32_t>(g); });
  }

  // Items of a cell are in increasing edge order, so each contour's edges form one run: test
  // every run against the runs after it, never an edge against its own contour.
  for (std::size_t c = 0; c + 1 < start.size(); ++c) {
    const std::size_t end = start[c + 1];
    for (std::size_t runBegin = start[c]; runBegin < end;) {
      const std::uint32_t runContour = contourOf[items[runBegin]];
      std::size_t runEnd = runBegin + 1;
      while (runEnd < end && contourOf[items[runEnd]] == runContour) ++runEnd;
      for (std::size_t i = runBegin; i < runEnd; ++i) {
        const auto [a0, a1] = endpoints(items[i]);
        for (std::size_t j = runEnd; j < end; ++j) {
          const auto [b0, b1] = endpoints(items[j]);
          if (segmentsMeet(a0, a1, b0, b1)) {
            const std::size_t ca = runContour, cb = contourOf[items[j]];
            if (!onCrossing(ContourCrossing{ca, items[i] - first[ca], cb, items[j] - first[cb]}))
              return;
          }
        }
      }
      runBegin = runEnd;
    }
  }
}

}  // namespace

std::vector<std::pair<std::size_t, std::size_t>> crossingContourPairs(const SliceContours& slice) {
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  forEachContourCrossing(slice.contours, [&](const ContourCrossing& x) {
    pairs.emplace_back(std::min(x.contourA, x.contourB), std::max(x.contourA, x.contourB));
    return true;
  });
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

Expected<std::vector<NestedContour>> nestContours(const SliceContours& slice,
                                                  const std::string& where) {
  const std::vector<Polygon>& contours = slice.contours;
  const std::size_t k = contours.size();
  std::vector<double> signedAreas(k);
  for (std::size_t c = 0; c < k; ++c) {
    if (auto ok = checkNestable(contours[c].points, where + ", contour " + std::to_string(c));
        !ok) {
      return std::unexpected(ok.error());
    }
    signedAreas[c] = signedArea(contours[c].points);
  }
  std::optional<ContourCrossing> x;
  forEachContourCrossing(contours, [&](const ContourCrossing& c) {
    x = c;
    return false;
  });
  if (x) {
    return fail(ErrorCode::BadInput,
                where + ": contour " + std::to_string(x->contourA) + " (edge " +
                    std::to_string(x->edgeA) + ") and contour " + std::to_string(x->contourB) +
                    " (edge " + std::to_string(x->edgeB) +
                    ") cross or touch; contours of one slice must be disjoint");
  }

  std::vector<Box> boxes(k);
  for (std::size_t c = 0; c < k; ++c) boxes[c] = boundingBox(contours[c].points);
  std::vector<std::size_t> order(k);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return std::abs(signedAreas[a]) > std::abs(signedAreas[b]);
  });

  std::vector<NestedContour> out(k);
  for (std::size_t pos = 0; pos < k; ++pos) {
    const std::size_t c = order[pos];
    const Vec2 probe = contours[c].points[0];
    for (std::size_t q = pos; q-- > 0;) {  // larger contours, smallest first
      const std::size_t j = order[q];
      if (covers(boxes[j], boxes[c]) && containsPoint(contours[j].points, probe)) {
        out[c].parent = static_cast<int>(j);
        out[c].depth = out[j].depth + 1;  // j was placed earlier in this loop
        break;
      }
    }
  }
  for (std::size_t c = 0; c < k; ++c) {
    NestedContour& nc = out[c];
    nc.points = contours[c].points;
    nc.areaMm2 = std::abs(signedAreas[c]);
    const bool wantCcw = !isHole(nc);
    if ((signedAreas[c] > 0.0) != wantCcw) std::reverse(nc.points.begin() + 1, nc.points.end());
  }
  return out;
}

}  // namespace contessa::recon
