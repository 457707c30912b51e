// contessa::gl — vertex-cache order and analysis through meshoptimizer (vertex_cache.hpp).
#include "gl/vertex_cache.hpp"

#include <meshoptimizer.h>

namespace contessa::gl {
namespace {

std::vector<unsigned> flatIndices(const recon::StripMesh& mesh) {
  std::vector<unsigned> idx;
  idx.reserve(3 * recon::triangleCount(mesh));
  recon::forEachTriangle(mesh, [&](recon::Triangle t) {
    idx.push_back(t.a);
    idx.push_back(t.b);
    idx.push_back(t.c);
  });
  return idx;
}

}  // namespace

recon::StripMesh cacheOptimizedList(const recon::StripMesh& mesh) {
  const std::vector<unsigned> idx = flatIndices(mesh);
  recon::StripMesh out;
  out.vertices = mesh.vertices;
  out.triangles.resize(idx.size());
  if (!idx.empty()) {
    meshopt_optimizeVertexCache(out.triangles.data(), idx.data(), idx.size(), mesh.vertices.size());
  }
  return out;
}

VertexCacheStats analyzeVertexCache(const recon::StripMesh& mesh, unsigned cacheSize) {
  const std::vector<unsigned> idx = flatIndices(mesh);
  if (idx.empty()) return {};
  const meshopt_VertexCacheStatistics s =
      meshopt_analyzeVertexCache(idx.data(), idx.size(), mesh.vertices.size(), cacheSize, 0, 0);
  return VertexCacheStats{s.acmr, s.atvr};
}

}  // namespace contessa::gl
