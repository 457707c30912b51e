// The staircase of a band step (staircase.hpp): both slices' outlines as constraints of one
// constrained Delaunay triangulation (CGAL), each outline read back with the crossing points
// on it, and the triangles inside exactly one slice's material (by the outlines crossed from
// outside) as the terrace.
#include "recon/staircase.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_triangulation_plus_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cstddef>
#include <iterator>
#include <map>
#include <utility>

#include "recon/contour_ops.hpp"
#include "recon/detail/cgal_face_walk.hpp"
#include "recon/detail/segment_grid.hpp"
#include "recon/reslice.hpp"

namespace contessa::recon {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Cdt =
    CGAL::Constrained_Delaunay_triangulation_2<Kernel, CGAL::Default, CGAL::Exact_predicates_tag>;
using Triangulation = CGAL::Constrained_triangulation_plus_2<Cdt>;
using VertexHandle = Triangulation::Vertex_handle;

// Points of the two slices' outlines closer than this (mm) are merged into one.
constexpr double kMergeMm = 1e-4;

std::optional<Staircase> triangulate(Outlines lower, Outlines upper) {
  std::vector<std::span<const Vec2>> contours(lower.begin(), lower.end());
  contours.insert(contours.end(), upper.begin(), upper.end());
  Triangulation tr;
  std::vector<std::vector<VertexHandle>> handles(contours.size());
  for (std::size_t k = 0; k < contours.size(); ++k) {
    if (contours[k].size() < 3) return std::nullopt;
    for (const Vec2& p : contours[k]) handles[k].push_back(tr.insert(Kernel::Point_2(p.x, p.y)));
  }
  // Vertices of the other slice within kMergeMm of an edge (not of its ends) are put on the
  // edge: the edge is constrained through them. Outlines running along one line in both
  // slices (pixel-traced diagonals) then share those vertices, and their walls meet at
  // mid-height on common edges, where rounding alone would leave two constraints a hair apart,
  // walls touching without a shared vertex and a sliver of terrace between them.
  using ConstraintId = Triangulation::Constraint_id;
  std::vector<std::vector<std::vector<ConstraintId>>> edges(contours.size());
  std::vector<std::pair<double, VertexHandle>> along;
  for (std::size_t k = 0; k < contours.size(); ++k) {
    const std::span<const Vec2> c = contours[k];
    const std::vector<VertexHandle>& h = handles[k];
    const bool isLowerContour = k < lower.size();
    const std::size_t otherBegin = isLowerContour ? lower.size() : 0;
    const std::size_t otherEnd = isLowerContour ? contours.size() : lower.size();
    for (std::size_t i = 0; i < h.size(); ++i) {
      const VertexHandle a = h[i], b = h[(i + 1) % h.size()];
      if (a == b) return std::nullopt;  // two vertices of one contour at one point
      const Vec2 pa = c[i], pb = c[(i + 1) % c.size()];
      const double x0 = std::min(pa.x, pb.x) - kMergeMm, x1 = std::max(pa.x, pb.x) + kMergeMm;
      const double y0 = std::min(pa.y, pb.y) - kMergeMm, y1 = std::max(pa.y, pb.y) + kMergeMm;
      along.clear();
      for (std::size_t j = otherBegin; j < otherEnd; ++j) {
        for (std::size_t m = 0; m < contours[j].size(); ++m) {
          const Vec2 q = contours[j][m];
          if (q.x < x0 || q.x > x1 || q.y < y0 || q.y > y1) continue;
          if (length(q - pa) < kMergeMm || length(q - pb) < kMergeMm) continue;
          if (distanceToSegment(q, pa, pb) >= kMergeMm) continue;
          along.emplace_back(dot(q - pa, pb - pa), handles[j][m]);
        }
      }
      std::sort(along.begin(), along.end(),
                [](const auto& u, const auto& v) { return u.first < v.first; });
      std::vector<ConstraintId>& pieces = edges[k].emplace_back();
      VertexHandle from = a;
      for (const auto& [t, v] : along) {
        if (v == from) continue;
        pieces.push_back(tr.insert_constraint(from, v));
        from = v;
      }
      pieces.push_back(tr.insert_constraint(from, b));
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
    for (const auto& pieces : edges[k]) {
      for (std::size_t piece = 0; piece < pieces.size(); ++piece) {
        const ConstraintId cid = pieces[piece];
        const auto end = tr.vertices_in_constraint_end(cid);
        // Each edge's vertices run from its start to its end; the end is the next edge's start
        // (or the next piece's: only the first piece's start is the contour's vertex).
        for (auto it = tr.vertices_in_constraint_begin(cid); std::next(it) != end; ++it) {
          const std::uint32_t id = idOf(*it);
          const bool isCorner = piece == 0 && it == tr.vertices_in_constraint_begin(cid);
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
  // Which slices' material each face lies in, by the constraints crossed on the way to it
  // from outside (each of a slice's outlines through an edge turns that slice's material on
  // or off), not by a point test: a sliver between an outline and the other slice's vertex
  // on it (pixel-traced outlines along one diagonal) would be read either way by rounding,
  // and a terrace without it has a crack.
  std::map<const void*, bool> isLower;  // constraint -> from the lower slice
  for (std::size_t k = 0; k < contours.size(); ++k) {
    for (const auto& pieces : edges[k]) {
      for (const ConstraintId cid : pieces) isLower[cid.vl_ptr()] = k < lower.size();
    }
  }
  const auto state = detail::regionBits(tr, [&](const Triangulation::Face_handle& f, int i) {
    std::uint8_t flip = 0;  // bit 0 below, bit 1 above
    if (f->is_constrained(i)) {
      const VertexHandle va = f->vertex(Triangulation::cw(i)),
                         vb = f->vertex(Triangulation::ccw(i));
      for (auto c = tr.contexts_begin(va, vb); c != tr.contexts_end(va, vb); ++c) {
        flip = static_cast<std::uint8_t>(flip ^ (isLower.at(c->id().vl_ptr()) ? 1U : 2U));
      }
    }
    return flip;
  });
  for (auto f = tr.finite_faces_begin(); f != tr.finite_faces_end(); ++f) {
    const std::uint8_t inside = state.at(f);
    const bool below = (inside & 1U) != 0, above = (inside & 2U) != 0;
    if (below == above) continue;
    const std::array<std::uint32_t, 3> t{idOf(f->vertex(0)), idOf(f->vertex(1)),
                                         idOf(f->vertex(2))};
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;  // collapsed by a merge
    // CGAL's faces are counter-clockwise: facing up over the lower slice's material alone.
    out.terrace.push_back(below ? t : std::array<std::uint32_t, 3>{t[0], t[2], t[1]});
  }
  return out;
}

// Whether some vertex of `from` is further than limit from every edge of `to`.
bool anyVertexFar(Outlines from, Outlines to, double limit) {
  std::vector<Segment2> edges;
  for (const auto& c : to) {
    for (std::size_t i = 0; i < c.size(); ++i) edges.push_back({c[i], c[(i + 1) % c.size()]});
  }
  const detail::SegmentGrid grid(std::move(edges));
  for (const auto& c : from) {
    for (const Vec2& p : c) {
      if (grid.nearest(p) > limit) return true;
    }
  }
  return false;
}

}  // namespace

bool outlinesApart(Outlines lower, Outlines upper, double limitMm) {
  return anyVertexFar(lower, upper, limitMm) || anyVertexFar(upper, lower, limitMm);
}

std::optional<Staircase> staircase(Outlines lower, Outlines upper) {
  // CGAL reports a violated precondition (input it cannot triangulate) by throwing: no
  // staircase then, and no exception leaves this call.
  try {
    return triangulate(lower, upper);
  } catch (...) {
    return std::nullopt;
  }
}

}  // namespace contessa::recon
