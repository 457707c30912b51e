// A simple polygon's triangles by CGAL's constrained Delaunay triangulation (polygon_cdt.hpp).
// The faces inside are found by walking from outside and flipping at every constraint
// (detail/cgal_face_walk.hpp, as the staircase's terrace does).
#include "recon/detail/polygon_cdt.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <cstdint>
#include <map>

#include "recon/detail/cgal_face_walk.hpp"

namespace contessa::recon::detail {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<Kernel, CGAL::Default,
                                                       CGAL::No_constraint_intersection_tag>;

std::optional<std::vector<std::uint32_t>> triangulate(std::span<const Vec2> polygon) {
  const std::size_t n = polygon.size();
  if (n < 3) return std::nullopt;
  Cdt cdt;
  std::map<Cdt::Vertex_handle, std::uint32_t> index;
  std::vector<Cdt::Vertex_handle> handles;
  handles.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Cdt::Vertex_handle v = cdt.insert(Kernel::Point_2(polygon[i].x, polygon[i].y));
    if (!index.try_emplace(v, static_cast<std::uint32_t>(i)).second)
      return std::nullopt;  // a repeated point
    handles.push_back(v);
  }
  // A vertex on another edge splits that constraint: still no new vertex.
  for (std::size_t i = 0; i < n; ++i) cdt.insert_constraint(handles[i], handles[(i + 1) % n]);
  if (cdt.number_of_vertices() != n) return std::nullopt;
  const auto inside = regionBits(cdt, [](const Cdt::Face_handle& f, int i) {
    return static_cast<std::uint8_t>(f->is_constrained(i) ? 1U : 0U);
  });
  std::vector<std::uint32_t> out;
  out.reserve(3 * (n - 2));
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (inside.at(f) == 0) continue;
    out.insert(out.end(), {index[f->vertex(0)], index[f->vertex(1)], index[f->vertex(2)]});
  }
  if (out.size() != 3 * (n - 2)) return std::nullopt;  // not simple after all
  return out;
}

}  // namespace

std::optional<std::vector<std::uint32_t>> triangulateSimplePolygon(std::span<const Vec2> polygon) {
  // CGAL reports input it cannot take (crossing constraints with No_constraint_intersection_tag)
  // by throwing: no triangles then, and no exception leaves this call.
  try {
    return triangulate(polygon);
  } catch (...) {
    return std::nullopt;
  }
}

}  // namespace contessa::recon::detail
