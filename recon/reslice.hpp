// contessa::recon — the cut check: cross-sections of a mesh by planes z = const, and how far
// they are from the input contours of those planes.
#pragma once

#include <cstddef>
#include <vector>

#include "recon/geometry.hpp"
#include "recon/strip_mesh.hpp"

namespace contessa::recon {

/// A directed segment in a slice plane, mm.
struct Segment2 {
  Vec2 a;
  Vec2 b;
  friend constexpr bool operator==(const Segment2&, const Segment2&) = default;
};

/// A chain of cut segments: points in order; when isClosed, the last point joins the first
/// and is not repeated (like Polygon).
struct CutPolyline {
  std::vector<Vec2> points;
  bool isClosed = false;
  friend bool operator==(const CutPolyline&, const CutPolyline&) = default;
};

/// The cross-section of `mesh` (non-degenerate triangles) by the plane z = zMm, as one
/// segment per triangle that crosses the plane, in triangle order.
///
/// Plane and ties: the plane is zMm rounded to float (the precision of the vertices), and a
/// vertex exactly on it counts as strictly above it (symbolic perturbation: the plane is
/// taken infinitesimally below zMm). So every crossing point lies on an edge from a vertex
/// below to one above (a vertex on the plane is its own crossing point, exactly), a plane
/// through a slice's contour vertices gives back those contours exactly (each band
/// triangle below the slice contributes one contour edge), and a flat face lying in the
/// plane is above it: a mesh whose lowest vertices lie in the plane has an empty cut there,
/// while one whose highest vertices do gives back that top face's outline. Zero-length
/// segments (a triangle touching the plane at one vertex) are left out.
///
/// Direction: for a mesh wound counter-clockwise from outside, each segment runs
/// counter-clockwise (seen from +z) around the material: outer contours come out
/// counter-clockwise, holes clockwise.
///
/// The mesh is borrowed for the call only; the result is the caller's. Reentrant, no
/// globals: any thread may call it. Cannot fail. O(triangles).
[[nodiscard]] std::vector<Segment2> cutMeshAtZ(const StripMesh& mesh, double zMm);

/// The same cross-section chained into polylines: segments are joined where they cut the
/// same mesh edge, so a closed, consistently oriented mesh gives closed polylines (open
/// ones where the mesh has boundary; at a non-manifold edge the first unused continuation
/// is taken). Repeated consecutive points are merged and zero-length polylines dropped.
/// Order: polylines starting at an open end first, then closed ones, each by the triangle
/// order of its first segment. Same ownership and thread rules as cutMeshAtZ.
/// O(T log T) in the number of crossing triangles.
[[nodiscard]] std::vector<CutPolyline> cutMeshPolylinesAtZ(const StripMesh& mesh, double zMm);

/// How far the mesh's cut is from the input contours, mm, over two point sets together:
/// every input contour point, at its 2D distance to the nearest cut segment (the cut
/// reaches every input point), and every point of the cut polylines, at its distance to the
/// nearest input contour edge (the cut has no extra pieces). p95 is nearest-rank. Plain data.
struct ResliceError {
  double maxMm = 0.0;
  double p95Mm = 0.0;
  double meanMm = 0.0;
  std::size_t points = 0;  ///< size of both point sets together
};

/// The reslice error of one slice: the mesh cut at input.zMm (cutMeshPolylinesAtZ) against
/// input.contours. If one side is empty and the other is not, the distances of the other
/// side's points are +infinity; both empty gives zeros. Nearest segments are found through
/// a uniform grid, O((P + S) * k) for P points, S segments, k segments near a point.
/// Both arguments are borrowed for the call only. Reentrant, no globals. Cannot fail.
/// The mesh is cut twice, at input.zMm and one float step above it, and the second cut adds the
/// pieces the first lacks: a flat lid lying in the slice plane (where a part or an annulus
/// starts) is then seen too.
[[nodiscard]] ResliceError resliceError(const StripMesh& mesh, const SliceContours& input);

/// The reslice error over all slices of `input`, each cut at its own z: the statistics are
/// over the points of all slices together. Same rules as the single-slice overload.
[[nodiscard]] ResliceError resliceError(const StripMesh& mesh, const ContourStack& input);

}  // namespace contessa::recon
