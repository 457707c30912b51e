#include "recon/strip_mesh.hpp"

#include <algorithm>

namespace contessa::recon {

std::vector<Triangle> triangleList(const StripMesh& mesh) {
  std::vector<Triangle> out;
  out.reserve(mesh.strips.size() + mesh.fans.size() + mesh.triangles.size() / 3);
  forEachTriangle(mesh, [&](Triangle t) { out.push_back(t); });
  return out;
}

std::size_t triangleCount(const StripMesh& mesh) {
  std::size_t n = 0;
  forEachTriangle(mesh, [&](Triangle) { ++n; });
  return n;
}

StripMesh meshFromTriangles(std::vector<Vec3f> vertices, std::span<const Triangle> tris) {
  StripMesh m;
  m.vertices = std::move(vertices);
  m.triangles.reserve(tris.size() * 3);
  for (const Triangle& t : tris) {
    m.triangles.insert(m.triangles.end(), {t.a, t.b, t.c});
  }
  return m;
}

namespace {
// Copies the primitives of `in` (separated by kRestart) into `out`, dropping empty
// primitives and primitives with fewer than `minCount` indices, remapping indices.
void compactPrimitives(const std::vector<std::uint32_t>& in, std::size_t minCount,
                       const std::vector<std::uint32_t>& remap, std::vector<std::uint32_t>& out) {
  std::size_t start = 0;
  for (std::size_t i = 0; i <= in.size(); ++i) {
    if (i == in.size() || in[i] == kRestart) {
      if (i - start >= minCount) {
        for (std::size_t k = start; k < i; ++k) out.push_back(remap[in[k]]);
        out.push_back(kRestart);
      }
      start = i + 1;
    }
  }
}
}  // namespace

StripMesh compact(const StripMesh& mesh) {
  const std::uint32_t kUnused = kRestart;
  std::vector<std::uint32_t> remap(mesh.vertices.size(), kUnused);
  StripMesh out;
  // Referenced vertices keep their relative order.
  auto mark = [&](const std::vector<std::uint32_t>& idx) {
    for (std::uint32_t i : idx) {
      if (i != kRestart && i < remap.size()) remap[i] = 0;
    }
  };
  mark(mesh.strips);
  mark(mesh.fans);
  std::vector<std::uint32_t> loose;
  loose.reserve(mesh.triangles.size());
  for (std::size_t k = 0; k + 2 < mesh.triangles.size(); k += 3) {
    const std::uint32_t a = mesh.triangles[k], b = mesh.triangles[k + 1], c = mesh.triangles[k + 2];
    if (a == b || b == c || a == c) continue;
    loose.insert(loose.end(), {a, b, c});
  }
  mark(loose);
  std::uint32_t next = 0;
  for (std::size_t i = 0; i < remap.size(); ++i) {
    if (remap[i] != kUnused) {
      remap[i] = next++;
      out.vertices.push_back(mesh.vertices[i]);
    }
  }
  compactPrimitives(mesh.strips, 3, remap, out.strips);
  compactPrimitives(mesh.fans, 3, remap, out.fans);
  out.triangles.reserve(loose.size());
  for (std::uint32_t i : loose) out.triangles.push_back(remap[i]);
  return out;
}

void applyDelta(StripMesh& mesh, const MeshDelta& delta) {
  for (const IndexRange& r : delta.clearedStrips) {
    std::fill(mesh.strips.begin() + static_cast<std::ptrdiff_t>(r.begin),
              mesh.strips.begin() + static_cast<std::ptrdiff_t>(r.end), kRestart);
  }
  for (const IndexRange& r : delta.clearedFans) {
    std::fill(mesh.fans.begin() + static_cast<std::ptrdiff_t>(r.begin),
              mesh.fans.begin() + static_cast<std::ptrdiff_t>(r.end), kRestart);
  }
  for (const IndexRange& r : delta.clearedTriangles) {
    std::fill(mesh.triangles.begin() + static_cast<std::ptrdiff_t>(r.begin),
              mesh.triangles.begin() + static_cast<std::ptrdiff_t>(r.end), 0U);
  }
  mesh.vertices.resize(delta.keepVertices);
  mesh.strips.resize(delta.keepStrips);
  mesh.fans.resize(delta.keepFans);
  mesh.triangles.resize(delta.keepTriangles);
  mesh.vertices.insert(mesh.vertices.end(), delta.vertices.begin(), delta.vertices.end());
  mesh.strips.insert(mesh.strips.end(), delta.strips.begin(), delta.strips.end());
  mesh.fans.insert(mesh.fans.end(), delta.fans.begin(), delta.fans.end());
  mesh.triangles.insert(mesh.triangles.end(), delta.triangles.begin(), delta.triangles.end());
}

}  // namespace contessa::recon
