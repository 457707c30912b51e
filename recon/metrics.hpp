// contessa::recon — mesh statistics for tests, benchmarks and the report: primitive counts,
// topology (watertight, orientation, Euler characteristic, components), volume, area,
// triangle quality and bounds.
#pragma once

#include <cstddef>
#include <cstdint>

#include "recon/geometry.hpp"
#include "recon/strip_mesh.hpp"

namespace contessa::recon {

/// Statistics of a StripMesh. Everything is computed over the non-degenerate triangles
/// (forEachTriangle) and the vertices they reference; unreferenced vertices are ignored.
/// An edge is an unordered pair of vertex indices (vertices are never welded by position).
/// Plain data; an empty mesh gives all zeros (and, vacuously, isWatertight and
/// isConsistentlyOriented true: check `triangles > 0` as well).
struct MeshStats {
  // ---- counts ----
  std::size_t triangles = 0;          ///< non-degenerate triangles
  std::size_t vertices = 0;           ///< vertices referenced by those triangles
  std::size_t edges = 0;              ///< distinct undirected edges of those triangles
  std::size_t strips = 0;             ///< non-empty strips of mesh.strips (runs between kRestart)
  std::size_t fans = 0;               ///< non-empty fans of mesh.fans
  std::size_t looseTriangles = 0;     ///< non-degenerate triangles of mesh.triangles
  std::size_t trianglesInStrips = 0;  ///< non-degenerate triangles made by the strips
  std::size_t trianglesInFans = 0;    ///< non-degenerate triangles made by the fans
  std::size_t stripIndexCount = 0;    ///< mesh.strips.size(): every entry, kRestart included
  std::size_t fanIndexCount = 0;      ///< mesh.fans.size(): every entry, kRestart included
  /// (stripIndexCount + fanIndexCount + 3 * looseTriangles) / triangles; 0 without triangles.
  double indicesPerTriangle = 0.0;
  /// trianglesInStrips / strips (triangles per strip); 0 without strips.
  double meanStripLength = 0.0;

  // ---- topology ----
  std::size_t boundaryEdges = 0;     ///< edges used by exactly one triangle
  std::size_t nonManifoldEdges = 0;  ///< edges used by more than two triangles
  /// Every edge used by two or more triangles is used equally often in each direction (for
  /// a manifold edge: once each way), so the windings of neighbours agree.
  bool isConsistentlyOriented = false;
  bool isWatertight = false;   ///< boundaryEdges == 0 && nonManifoldEdges == 0
  std::size_t components = 0;  ///< triangles connected through shared edges (not vertices)
  std::int64_t euler = 0;      ///< vertices - edges + triangles

  // ---- geometry ----
  /// Signed volume (divergence theorem about the origin), mm^3 / 1000: positive when the
  /// triangles face outward. Exact for closed meshes; origin-dependent for open ones.
  double volumeMl = 0.0;
  double areaMm2 = 0.0;  ///< total triangle area, mm^2
  /// Smallest interior angle of each triangle, degrees: its minimum over the mesh and its
  /// 5th and 50th percentiles over triangles (nearest rank).
  double minAngleDegMin = 0.0;
  double minAngleDegP5 = 0.0;
  double minAngleDegP50 = 0.0;
  Vec3 boundsMinMm;  ///< axis-aligned bounding box of the referenced vertices
  Vec3 boundsMaxMm;
};

/// Computes the statistics of `mesh`. O(triangles + vertices) time and memory, apart from
/// sorting the edges around each vertex (small runs).
/// Precondition (programmer bug otherwise, asserted): every index other than kRestart is
/// < mesh.vertices.size(). The mesh is borrowed for the call only. Reentrant, no globals:
/// any thread may call it. Cannot fail.
[[nodiscard]] MeshStats computeMeshStats(const StripMesh& mesh);

}  // namespace contessa::recon
