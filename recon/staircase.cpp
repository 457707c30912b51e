// The staircase of a band step (staircase.hpp): both slices' outlines as constraints of one
// constrained Delaunay triangulation (CGAL), each outline read back with the crossing points
// on it, and the triangles inside exactly one slice's material as the terrace.
#include "recon/staircase.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_triangulation_plus_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>

#include "recon/contour_ops.hpp"

namespace contessa::recon {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Cdt =
    CGAL::Constrained_Delaunay_triangulation_2<Kernel, CGAL::Default, CGAL::Exact_predicates_tag>;
using Triangulation = CGAL::Constrained_triangulation_plus_2<Cdt>;
using VertexHandle = Triangulation::Vertex_handle;

// Points of the two slices' outlines closer than this (mm) are merged into one.
constexpr double kMergeMm = 1e-4;

// Whether q is in a slice's material: inside an odd number of its contours.
bool inMaterial(std::span<const std::vector<Vec2>> contours, Vec2 q) {
  bool in = false;
  for (const std::vector<Vec2>& c : contours) in = in != containsPoint(c, q);
  return in;
}

}  // namespace

namespace {

std::optional<Staircase> triangulate(std::span<const std::vector<Vec2>> lower,
                                     std::span<const std::vector<Vec2>> upper) {
  std::vector<std::span<const Vec2>> contours;
  for (const std::vector<Vec2>& c : lower) contours.emplace_back(c);
  for (const std::vector<Vec2>& c : upper) contours.emplace_back(c);
  Triangulation tr;
  std::vector<std::vector<VertexHandle>> handles(contours.size());
  for (std::size_t k = 0; k < contours.size(); ++k) {
    if (contours[k].size() < 3) return std::nullopt;
    for (const Vec2& p : contours[k]) handles[k].push_back(tr.insert(Kernel::Point_2(p.x, p.y)));
  }
  using ConstraintId = Triangulation::Constraint_id;
  std::vector<std::vector<ConstraintId>> edges(contours.size());
  for (std::size_t k = 0; k < contours.size(); ++k) {
    const std::vector<VertexHandle>& h = handles[k];
    for (std::size_t i = 0; i < h.size(); ++i) {
      const VertexHandle a = h[i], b = h[(i + 1) % h.size()];
      if (a == b) return std::nullopt;  // two vertices of one contour at one point
      edges[k].push_back(tr.insert_constraint(a, b));
    }
  }
  // Points closer than kMergeMm are one point: a crossing constructed next to a vertex of
  // the other slice (an edge through that vertex, as rounded) would leave two vertices at one
  // float position and slivers between them. CGAL's triangulation joins such near neighbours
  // by an edge; each short edge merges its ends.
  std::map<VertexHandle, VertexHandle> parent;
  auto root = [&](VertexHandle v) {
    for (auto it = parent.find(v); it != parent.end() && it->second != v; it = parent.find(v))
      v = it->second;
    return v;
  };
  for (auto v = tr.finite_vertices_begin(); v != tr.finite_vertices_end(); ++v) parent[v] = v;
  for (auto e = tr.finite_edges_begin(); e != tr.finite_edges_end(); ++e) {
    const VertexHandle a = e->first->vertex(Triangulation::cw(e->second));
    const VertexHandle b = e->first->vertex(Triangulation::ccw(e->second));
    if (CGAL::to_double(CGAL::squared_distance(a->point(), b->point())) < kMergeMm * kMergeMm) {
      const VertexHandle ra = root(a), rb = root(b);
      if (ra != rb) parent[rb] = ra;
    }
  }
  Staircase out;
  std::map<VertexHandle, std::uint32_t> index;
  auto idOf = [&](VertexHandle v) {
    v = root(v);
    auto [it, added] = index.try_emplace(v, static_cast<std::uint32_t>(out.points.size()));
    if (added)
      out.points.push_back(Vec2{CGAL::to_double(v->point().x()), CGAL::to_double(v->point().y())});
    return it->second;
  };
  for (std::size_t k = 0; k < contours.size(); ++k) {
    std::vector<std::uint32_t> ring;
    std::vector<std::size_t> corner;
    for (const ConstraintId cid : edges[k]) {
      const auto end = tr.vertices_in_constraint_end(cid);
      // Each edge's vertices run from its start to its end; the end is the next edge's start.
      for (auto it = tr.vertices_in_constraint_begin(cid); std::next(it) != end; ++it) {
        const std::uint32_t id = idOf(*it);
        const bool isCorner = it == tr.vertices_in_constraint_begin(cid);
        if (!ring.empty() && ring.back() == id) {
          if (isCorner) {
            if (!corner.empty() && corner.back() == ring.size() - 1) return std::nullopt;
            corner.push_back(ring.size() - 1);
          }
          continue;
        }
        if (isCorner) corner.push_back(ring.size());
        ring.push_back(id);
      }
    }
    // The last points merged into the first: the ring closes on them.
    while (ring.size() > 1 && ring.back() == ring.front()) {
      if (corner.back() == ring.size() - 1) return std::nullopt;
      ring.pop_back();
    }
    if (ring.size() < 3) return std::nullopt;
    out.rings.push_back(std::move(ring));
    out.corners.push_back(std::move(corner));
  }
  for (auto f = tr.finite_faces_begin(); f != tr.finite_faces_end(); ++f) {
    const Kernel::Point_2 c =
        CGAL::centroid(f->vertex(0)->point(), f->vertex(1)->point(), f->vertex(2)->point());
    const Vec2 q{CGAL::to_double(c.x()), CGAL::to_double(c.y())};
    const bool below = inMaterial(lower, q), above = inMaterial(upper, q);
    if (below == above) continue;
    const std::array<std::uint32_t, 3> t{idOf(f->vertex(0)), idOf(f->vertex(1)),
                                         idOf(f->vertex(2))};
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;  // collapsed by a merge
    // CGAL's faces are counter-clockwise: facing up over the lower slice's material alone.
    out.terrace.push_back(below ? t : std::array<std::uint32_t, 3>{t[0], t[2], t[1]});
  }
  return out;
}

}  // namespace

namespace {

double segmentDistance(Vec2 q, Vec2 a, Vec2 b) {
  const Vec2 ab{b.x - a.x, b.y - a.y};
  const double len2 = ab.x * ab.x + ab.y * ab.y;
  const double t =
      len2 > 0.0 ? std::clamp(((q.x - a.x) * ab.x + (q.y - a.y) * ab.y) / len2, 0.0, 1.0) : 0.0;
  return std::hypot(q.x - a.x - t * ab.x, q.y - a.y - t * ab.y);
}

// Whether some vertex of `from` is further than limit from every edge of `to`.
bool anyVertexFar(std::span<const std::span<const Vec2>> from,
                  std::span<const std::span<const Vec2>> to, double limit) {
  if (from.empty()) return false;
  if (to.empty()) return true;
  double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
  for (const auto& c : to) {
    for (const Vec2& p : c) {
      x0 = std::min(x0, p.x), y0 = std::min(y0, p.y), x1 = std::max(x1, p.x),
      y1 = std::max(y1, p.y);
    }
  }
  // Cells of `limit`: an edge within limit of q has a point in q's cell or a neighbour, and is
  // listed in every cell its box meets (too many cells for the outlines' extent: coarser
  // ones, whose neighbourhood still covers the limit). The lists are one array (counted,
  // then filled).
  double cell = limit;
  while ((x1 - x0) / cell * (y1 - y0) / cell > 1e6) cell *= 2.0;
  const auto nx = static_cast<std::ptrdiff_t>((x1 - x0) / cell) + 1;
  const auto ny = static_cast<std::ptrdiff_t>((y1 - y0) / cell) + 1;
  auto column = [&](double x) { return static_cast<std::ptrdiff_t>(std::floor((x - x0) / cell)); };
  auto row = [&](double y) { return static_cast<std::ptrdiff_t>(std::floor((y - y0) / cell)); };
  std::vector<std::uint32_t> start(static_cast<std::size_t>(nx * ny) + 1, 0);
  std::vector<std::pair<Vec2, Vec2>> edges;
  auto eachCell = [&](Vec2 a, Vec2 b, auto&& fn) {
    for (std::ptrdiff_t r = row(std::min(a.y, b.y)); r <= row(std::max(a.y, b.y)); ++r)
      for (std::ptrdiff_t q = column(std::min(a.x, b.x)); q <= column(std::max(a.x, b.x)); ++q)
        fn(static_cast<std::size_t>(r * nx + q));
  };
  for (const auto& c : to) {
    for (std::size_t i = 0; i < c.size(); ++i)
      eachCell(c[i], c[(i + 1) % c.size()], [&](std::size_t k) { ++start[k + 1]; });
  }
  for (std::size_t k = 1; k < start.size(); ++k) start[k] += start[k - 1];
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  edges.resize(start.back());
  for (const auto& c : to) {
    for (std::size_t i = 0; i < c.size(); ++i) {
      const Vec2 a = c[i], b = c[(i + 1) % c.size()];
      eachCell(a, b, [&](std::size_t k) { edges[fill[k]++] = {a, b}; });
    }
  }
  for (const auto& c : from) {
    for (const Vec2& p : c) {
      bool near = false;
      const std::ptrdiff_t pr = row(p.y), pq = column(p.x);
      for (std::ptrdiff_t r = std::max<std::ptrdiff_t>(pr - 1, 0);
           r <= std::min(pr + 1, ny - 1) && !near; ++r) {
        for (std::ptrdiff_t q = std::max<std::ptrdiff_t>(pq - 1, 0);
             q <= std::min(pq + 1, nx - 1) && !near; ++q) {
          const auto k = static_cast<std::size_t>(r * nx + q);
          for (std::uint32_t e = start[k]; e < start[k + 1] && !near; ++e)
            near = segmentDistance(p, edges[e].first, edges[e].second) <= limit;
        }
      }
      if (!near) return true;
    }
  }
  return false;
}

}  // namespace

bool outlinesApart(std::span<const std::span<const Vec2>> lower,
                   std::span<const std::span<const Vec2>> upper, double limitMm) {
  return anyVertexFar(lower, upper, limitMm) || anyVertexFar(upper, lower, limitMm);
}

std::optional<Staircase> staircase(std::span<const std::vector<Vec2>> lower,
                                   std::span<const std::vector<Vec2>> upper) {
  // CGAL reports a violated precondition (input it cannot triangulate) by throwing: no
  // staircase then, and no exception leaves this call.
  try {
    return triangulate(lower, upper);
  } catch (...) {
    return std::nullopt;
  }
}

}  // namespace contessa::recon
