// contessa::recon — distance between two surfaces (symmetric Hausdorff distance and its
// one-sided means and percentiles), by dense deterministic sampling.
#pragma once

#include "recon/strip_mesh.hpp"

namespace contessa::recon {

/// One-sided and symmetric distances between surfaces A and B, mm. "AtoB" statistics are
/// over the samples of A, each at its exact distance to the nearest triangle of B.
/// Percentiles are nearest-rank. Plain data.
struct SurfaceDistance {
  double maxAtoB = 0.0;
  double maxBtoA = 0.0;
  double hausdorff = 0.0;  ///< max(maxAtoB, maxBtoA)
  double meanAtoB = 0.0;
  double meanBtoA = 0.0;
  double p95AtoB = 0.0;
  double p95BtoA = 0.0;
};

/// Distances between the surfaces of `a` and `b` (non-degenerate triangles only).
///
/// Samples of a mesh: every vertex referenced by a triangle, plus, for each triangle with
/// longest edge L, the centroids of the n^2 congruent sub-triangles of its n-fold
/// subdivision, n = max(1, ceil(L / sampleSpacingMm)) (so samples lie about
/// sampleSpacingMm apart or closer; a sampleSpacingMm <= 0 means vertices only). Sampling is
/// deterministic; its cost is about 2 * area / sampleSpacingMm^2 samples per mesh, each
/// answered by a bounding-volume hierarchy in about O(log T). The one-sided maximum is
/// exact at the samples and underestimates the true one by at most about the spacing.
///
/// When one mesh has no triangle, the distances to it are +infinity (a mesh with no samples
/// gives 0 for its own side). Both meshes are borrowed for the call only. Reentrant, no
/// globals: any thread may call it. Cannot fail.
[[nodiscard]] SurfaceDistance surfaceDistance(const StripMesh& a, const StripMesh& b,
                                              double sampleSpacingMm);

/// True when every sample of `a` (sampled as surfaceDistance samples it) lies nearer than
/// `limitMm` to a triangle of `b`: surfaceDistance(a, b, sampleSpacingMm).maxAtoB < limitMm,
/// answered without measuring the samples' distances beyond the limit, and stopping at the
/// first sample that is not within it. An `a` with no triangle is within anything; a `b`
/// with none holds nothing within. Both meshes are borrowed for the call only. Reentrant, no
/// globals; allocates the samples and b's hierarchy. Cannot fail.
[[nodiscard]] bool surfaceWithin(const StripMesh& a, const StripMesh& b, double sampleSpacingMm,
                                 double limitMm);

}  // namespace contessa::recon
