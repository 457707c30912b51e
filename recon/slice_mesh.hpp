// contessa::recon — contour stacks cut from a closed surface mesh: the way to turn a real
// shape (an OFF/PLY bone, the Stanford bunny) into a multi-contour input with a known true
// surface.
#pragma once

#include <cstddef>
#include <span>

#include "recon/geometry.hpp"
#include "recon/strip_mesh.hpp"

namespace contessa::recon {

/// The mesh cut by each plane z = zs[i] (cutMeshPolylinesAtZ, reslice.hpp: the plane rounded
/// to float, a vertex on the plane counting as above it), one slice per z in the order of zs
/// (strictly increasing zs make a valid ContourStack). Every closed polyline with at least 3
/// distinct points becomes a contour, with consecutive repeated points (and a last point
/// equal to the first) removed; its orientation is kept: for a mesh wound counter-clockwise
/// from outside, outer contours are counter-clockwise and holes clockwise. Open polylines
/// (where the mesh has a boundary or a non-manifold edge) and closed ones with fewer than 3
/// points are left out; when `openPolylines` is not null it receives the number of open ones
/// over all slices. A plane that misses the mesh gives an empty slice, kept so that slice i
/// is always at zs[i] (drop empty slices before reconstructing if the method needs it).
/// Contours are not checked for touching: a closed manifold mesh in general position gives
/// disjoint simple contours, but a plane through a vertex where the surface touches itself
/// may not.
/// The mesh and zs are borrowed for the call; `openPolylines` must be valid for the call.
/// Reentrant, no globals: any thread may call it. Cannot fail. O(slices x triangles).
[[nodiscard]] ContourStack sliceMesh(const StripMesh& closedMesh, std::span<const double> zs,
                                     std::size_t* openPolylines);

}  // namespace contessa::recon
