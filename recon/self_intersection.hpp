// contessa::recon — self-intersection check: pairs of triangles of one mesh that cross or
// overlap.
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

#include "recon/strip_mesh.hpp"

namespace contessa::recon {

/// Relative tolerance of the intersection test: distances below kIntersectionEpsRel times
/// the mesh's bounding-box diagonal count as zero (touching counts as intersecting for
/// pairs that share no vertex), and angles below kIntersectionEpsRel radians as zero.
inline constexpr double kIntersectionEpsRel = 1e-9;

/// Counts the pairs of non-degenerate triangles of `mesh` that intersect, and appends the
/// first `maxReport` of them (in a deterministic order) to `*out` when `out` is not null.
///
/// Which pairs count (vertices are identified by index, never by position, so a mesh read
/// from STL must be welded first):
/// - no shared vertex: the closed triangles intersect (Moller's test), touching included;
///   coplanar overlapping triangles count;
/// - exactly one shared vertex: they meet in more than that vertex, i.e. an edge of one
///   crosses the other (the edge opposite the shared vertex, or, coplanar, the triangles'
///   interiors overlap near the vertex);
/// - two or three shared vertices (neighbours across an edge): never counted.
/// A zero-area triangle (collinear, distinct vertices) is tested as its longest edge against
/// triangles that share no vertex with it; it is never reported with one that does.
///
/// Cost: a bounding-volume hierarchy over the triangle boxes, O(T log T) for a surface.
/// The mesh is borrowed for the call only; `out` must stay valid for the call. Reentrant,
/// no globals: any thread may call it. Cannot fail.
/// `extentMm` > 0: the length the distance tolerance is relative to instead of the mesh's
/// own bounding-box diagonal (a piece checked on its own as the whole it joins would be).
std::size_t countSelfIntersections(const StripMesh& mesh, std::size_t maxReport,
                                   std::vector<std::pair<Triangle, Triangle>>* out,
                                   double extentMm = 0.0);

}  // namespace contessa::recon
