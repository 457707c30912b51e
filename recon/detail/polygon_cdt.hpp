// Private helper of recon/cap.cpp: a simple polygon's triangles by CGAL's constrained
// Delaunay triangulation (exact predicates), robust where ear clipping is not (long collinear
// runs of a pixel-traced outline, vertices lying on the diagonals an ear would cut).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "recon/geometry.hpp"

namespace contessa::recon::detail {

/// The triangles of the region inside `polygon` (any orientation), as index triples into it,
/// counter-clockwise, without new vertices: polygon.size() - 2 of them for a simple polygon.
/// None when the polygon is not simple as CGAL sees it (its edges cross or touch away from
/// their shared ends: a constraint would need a new vertex, or two points coincide), or when
/// CGAL refuses it. Reentrant; allocates.
[[nodiscard]] std::optional<std::vector<std::uint32_t>> triangulateSimplePolygon(
    std::span<const Vec2> polygon);

}  // namespace contessa::recon::detail
