#include "recon/contour_ops.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace contessa::recon {

double signedArea(std::span<const Vec2> p) {
  const std::size_t n = p.size();
  if (n < 3) return 0.0;
  // Shoelace relative to p[0] for precision far from the origin.
  double twice = 0.0;
  for (std::size_t i = 1; i + 1 < n; ++i) twice += cross(p[i] - p[0], p[i + 1] - p[0]);
  return 0.5 * twice;
}

Vec2 areaCentroid(std::span<const Vec2> p) {
  const std::size_t n = p.size();
  if (n == 0) return {};
  double a = 0.0, cx = 0.0, cy = 0.0;
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const Vec2 u = p[i] - p[0], v = p[i + 1] - p[0];
    const double w = cross(u, v);
    a += w;
    cx += w * (u.x + v.x);
    cy += w * (u.y + v.y);
  }
  if (std::abs(a) < 1e-12) {
    Vec2 m{};
    for (const Vec2& q : p) m = m + q;
    return m * (1.0 / static_cast<double>(n));
  }
  return Vec2{p[0].x + cx / (3.0 * a), p[0].y + cy / (3.0 * a)};
}

double perimeter(std::span<const Vec2> p) {
  double s = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) s += length(p[(i + 1) % p.size()] - p[i]);
  return s;
}

bool isStarShapedAround(std::span<const Vec2> p, Vec2 c) {
  const std::size_t n = p.size();
  if (n < 3) return false;
  for (std::size_t i = 0; i < n; ++i) {
    if (cross(p[i] - c, p[(i + 1) % n] - c) <= 0.0) return false;
  }
  return true;
}

bool isConvex(std::span<const Vec2> p) {
  const std::size_t n = p.size();
  if (n < 3) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = p[(i + n - 1) % n], b = p[i], c = p[(i + 1) % n];
    if (cross(b - a, c - b) < 0.0) return false;
  }
  return true;
}

namespace {

int orient(Vec2 a, Vec2 b, Vec2 c) {
  const double v = cross(b - a, c - a);
  return (v > 0.0) - (v < 0.0);
}

bool onSegment(Vec2 a, Vec2 b, Vec2 q) {
  return std::min(a.x, b.x) <= q.x && q.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= q.y &&
         q.y <= std::max(a.y, b.y);
}

bool segmentsIntersect(Vec2 p1, Vec2 p2, Vec2 q1, Vec2 q2) {
  // Segments whose boxes are apart cannot meet. Tested first, this also keeps rounding in the
  // orientations of nearly collinear segments (a traced staircase of 0.002 mm steps along a
  // diagonal) from reporting two disjoint pieces of one line as crossing.
  if (std::max(p1.x, p2.x) < std::min(q1.x, q2.x) || std::max(q1.x, q2.x) < std::min(p1.x, p2.x) ||
      std::max(p1.y, p2.y) < std::min(q1.y, q2.y) || std::max(q1.y, q2.y) < std::min(p1.y, p2.y)) {
    return false;
  }
  const int o1 = orient(p1, p2, q1), o2 = orient(p1, p2, q2);
  const int o3 = orient(q1, q2, p1), o4 = orient(q1, q2, p2);
  if (o1 != o2 && o3 != o4) return true;
  if (o1 == 0 && onSegment(p1, p2, q1)) return true;
  if (o2 == 0 && onSegment(p1, p2, q2)) return true;
  if (o3 == 0 && onSegment(q1, q2, p1)) return true;
  if (o4 == 0 && onSegment(q1, q2, p2)) return true;
  return false;
}

// Adjacent edges that fold back onto each other (a spike) also make a contour non-simple.
std::optional<EdgeCrossing> findFoldBack(std::span<const Vec2> p) {
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = p[(i + n - 1) % n], b = p[i], c = p[(i + 1) % n];
    if (cross(b - a, c - b) == 0.0 && dot(b - a, c - b) < 0.0) {
      return EdgeCrossing{(i + n - 1) % n, i};
    }
  }
  return std::nullopt;
}

}  // namespace

std::optional<EdgeCrossing> findSelfCrossing(std::span<const Vec2> p) {
  const std::size_t n = p.size();
  if (n < 4) return std::nullopt;  // a triangle with distinct points cannot cross itself
  if (n <= 64) {  // small polygons (tessellated contours): all pairs, no allocation
    struct Box {
      double x0, x1, y0, y1;
    };
    Box box[64];
    for (std::size_t e = 0; e < n; ++e) {
      const Vec2 a = p[e], b = p[e + 1 == n ? 0 : e + 1];
      box[e] = {std::min(a.x, b.x), std::max(a.x, b.x), std::min(a.y, b.y), std::max(a.y, b.y)};
    }
    for (std::size_t e1 = 0; e1 < n; ++e1) {
      for (std::size_t e2 = e1 + 2; e2 < n; ++e2) {
        if (e1 == 0 && e2 == n - 1) continue;
        if (box[e1].x1 < box[e2].x0 || box[e2].x1 < box[e1].x0 || box[e1].y1 < box[e2].y0 ||
            box[e2].y1 < box[e1].y0) {
          continue;  // bounding boxes apart: cannot meet
        }
        if (segmentsIntersect(p[e1], p[(e1 + 1) % n], p[e2], p[(e2 + 1) % n])) {
          return EdgeCrossing{e1, e2};
        }
      }
    }
    return findFoldBack(p);
  }
  double minX = p[0].x, maxX = p[0].x, minY = p[0].y, maxY = p[0].y, edgeSum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    minX = std::min(minX, p[i].x);
    maxX = std::max(maxX, p[i].x);
    minY = std::min(minY, p[i].y);
    maxY = std::max(maxY, p[i].y);
    edgeSum += length(p[(i + 1) % n] - p[i]);
  }
  // Grid with cells about two mean edge lengths wide, at most ~4n cells.
  const double w = std::max(maxX - minX, 1e-9), h = std::max(maxY - minY, 1e-9);
  double cell = std::max(2.0 * edgeSum / static_cast<double>(n), 1e-9);
  const double maxCells = 4.0 * static_cast<double>(n) + 16.0;
  while ((w / cell + 1.0) * (h / cell + 1.0) > maxCells) cell *= 1.5;
  const auto gx = static_cast<std::size_t>(w / cell) + 1,
             gy = static_cast<std::size_t>(h / cell) + 1;
  auto cellX = [&](double x) {
    return std::min(gx - 1, static_cast<std::size_t>(std::max(0.0, (x - minX) / cell)));
  };
  auto cellY = [&](double y) {
    return std::min(gy - 1, static_cast<std::size_t>(std::max(0.0, (y - minY) / cell)));
  };
  // Bucket edges by the cells their bounding boxes cover (counting sort into one array).
  std::vector<std::uint32_t> count(gx * gy + 1, 0);
  auto forCells = [&](std::size_t e, auto&& fn) {
    const Vec2 a = p[e], b = p[(e + 1) % n];
    const std::size_t x0 = cellX(std::min(a.x, b.x)), x1 = cellX(std::max(a.x, b.x));
    const std::size_t y0 = cellY(std::min(a.y, b.y)), y1 = cellY(std::max(a.y, b.y));
    for (std::size_t y = y0; y <= y1; ++y)
      for (std::size_t x = x0; x <= x1; ++x) fn(y * gx + x);
  };
  for (std::size_t e = 0; e < n; ++e) forCells(e, [&](std::size_t c) { ++count[c + 1]; });
  for (std::size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
  std::vector<std::uint32_t> items(count.back());
  std::vector<std::uint32_t> fill(count.begin(), count.end() - 1);
  for (std::size_t e = 0; e < n; ++e)
    forCells(e, [&](std::size_t c) { items[fill[c]++] = static_cast<std::uint32_t>(e); });
  for (std::size_t c = 0; c + 1 < count.size(); ++c) {
    for (std::uint32_t i = count[c]; i < count[c + 1]; ++i) {
      for (std::uint32_t j = i + 1; j < count[c + 1]; ++j) {
        std::size_t e1 = items[i], e2 = items[j];
        if (e1 > e2) std::swap(e1, e2);
        if (e2 == e1 + 1 || (e1 == 0 && e2 == n - 1)) continue;  // adjacent edges share a vertex
        if (segmentsIntersect(p[e1], p[(e1 + 1) % n], p[e2], p[(e2 + 1) % n])) {
          return EdgeCrossing{e1, e2};
        }
      }
    }
  }
  return findFoldBack(p);
}

bool containsPoint(std::span<const Vec2> poly, Vec2 q) {
  // Winding number by cross-product signs only (no division), non-zero inside.
  int winding = 0;
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = poly[i], b = poly[i + 1 == n ? 0 : i + 1];
    if (a.y <= q.y) {
      if (b.y > q.y && cross(b - a, q - a) > 0.0) ++winding;  // upward, q on its left
    } else if (b.y <= q.y && cross(b - a, q - a) < 0.0) {
      --winding;  // downward, q on its right
    }
  }
  return winding != 0;
}

double distanceToSegment(Vec2 q, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double len2 = dot(ab, ab);
  const double t = len2 > 0.0 ? std::clamp(dot(q - a, ab) / len2, 0.0, 1.0) : 0.0;
  return length(q - (a + ab * t));
}

std::size_t removeRepeatedPoints(std::vector<Vec2>& points) {
  if (points.empty()) return 0;
  std::size_t w = 1;
  for (std::size_t r = 1; r < points.size(); ++r) {
    if (!(points[r] == points[w - 1])) points[w++] = points[r];
  }
  while (w > 1 && points[w - 1] == points[0]) --w;
  const std::size_t removed = points.size() - w;
  points.resize(w);
  return removed;
}

Expected<void> checkContour(std::vector<Vec2>& points, const std::string& where,
                            std::vector<std::string>* warnings) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec2 q = points[i];
    if (!std::isfinite(q.x) || !std::isfinite(q.y)) {
      return fail(ErrorCode::BadInput,
                  where + ", point " + std::to_string(i) + ": coordinate is not a finite number");
    }
    if (std::abs(q.x) > kMaxAbsCoordinateMm || std::abs(q.y) > kMaxAbsCoordinateMm) {
      return fail(ErrorCode::BadInput, where + ", point " + std::to_string(i) +
                                           ": coordinate beyond 100 m (absurd for mm)");
    }
  }
  const std::size_t before = points.size();
  const std::size_t removed = removeRepeatedPoints(points);
  if (removed > 0 && warnings != nullptr) {
    warnings->push_back(where + ": dropped " + std::to_string(removed) +
                        " repeated consecutive point(s)");
  }
  if (points.size() < 3) {
    return fail(ErrorCode::BadInput, where + ": " + std::to_string(points.size()) +
                                         " distinct point(s), a contour needs at least 3 (had " +
                                         std::to_string(before) + ")");
  }
  // A contour whose points all lie on one line encloses nothing; say so rather than
  // "crosses itself". Otherwise crossings come first (a figure eight also has ~zero area).
  double extent = 0.0, offLine = 0.0;
  std::size_t farthest = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double d = length(points[i] - points[0]);
    if (d > extent) {
      extent = d;
      farthest = i;
    }
  }
  const Vec2 axis = points[farthest] - points[0];
  for (const Vec2& q : points) offLine = std::max(offLine, std::abs(cross(axis, q - points[0])));
  if (offLine <= 1e-12 * std::max(extent * extent, 1e-300)) {
    return fail(ErrorCode::BadInput, where + ": contour has zero area (all points on one line)");
  }
  if (const auto x = findSelfCrossing(points)) {
    return fail(ErrorCode::BadInput, where + ": contour crosses itself (edge " +
                                         std::to_string(x->edgeA) + " meets edge " +
                                         std::to_string(x->edgeB) + ")");
  }
  if (std::abs(signedArea(points)) <= 1e-9 * extent * extent) {
    return fail(ErrorCode::BadInput, where + ": contour has zero area");
  }
  return {};
}

}  // namespace contessa::recon

namespace contessa::recon {

bool segmentsMeet(Vec2 a0, Vec2 a1, Vec2 b0, Vec2 b1) { return segmentsIntersect(a0, a1, b0, b1); }

}  // namespace contessa::recon
