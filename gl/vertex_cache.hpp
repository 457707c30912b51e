// contessa::gl — the same surface as an indexed triangle list ordered for the vertex cache, and
// the cache's cost of each order (meshoptimizer: Kapoulkine, github.com/zeux/meshoptimizer;
// meshopt_optimizeVertexCache is Forsyth's "Linear-speed vertex cache optimisation", 2006, as
// tuned there; meshopt_analyzeVertexCache simulates a FIFO post-transform cache).
//
// Used for the honest comparison the benchmark makes (strips vs list) and reported in the
// README. Free functions, any thread, inputs borrowed for the call.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "recon/strip_mesh.hpp"

namespace contessa::gl {

/// The mesh's non-degenerate triangles (winding kept) as loose triangles of a new mesh, in the
/// order meshopt_optimizeVertexCache chooses; the vertex array is the same. Drawn by
/// MeshRenderer as one GL_TRIANGLES call.
[[nodiscard]] recon::StripMesh cacheOptimizedList(const recon::StripMesh& mesh);

/// Cost of an index stream for a FIFO post-transform cache of `cacheSize` entries.
struct VertexCacheStats {
  double acmr = 0.0;  ///< vertices transformed per triangle (0.5 best, 3 worst)
  double atvr = 0.0;  ///< vertices transformed per vertex (1 best)
  friend constexpr bool operator==(const VertexCacheStats&, const VertexCacheStats&) = default;
};

/// The cache cost of drawing `mesh` as it is: its triangles in draw order (strips, fans, loose
/// triangles; what the GPU's cache sees of a strip is its triangles' corners in that order).
/// An empty mesh gives zeros.
[[nodiscard]] VertexCacheStats analyzeVertexCache(const recon::StripMesh& mesh,
                                                  unsigned cacheSize = 16);

}  // namespace contessa::gl
