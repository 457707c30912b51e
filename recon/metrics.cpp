// Mesh statistics.
//
// Method: one pass over the triangle list for the per-triangle quantities; edges by a
// counting sort on the smaller vertex index (compressed rows: vertex -> its incident edges
// with a larger index), so equal undirected edges become neighbours in O(T + V) and only the
// short per-vertex runs are sorted; components by union-find over triangles joined at every
// shared edge (union by size with path halving: Tarjan & van Leeuwen, "Worst-case analysis
// of set union algorithms", J. ACM 31(2), 1984).
//
// Volume: the divergence theorem over a triangulated surface, V = sum (a . (b x c)) / 6
// (Zhang & Chen, "Efficient feature extraction for 2D/3D objects in mesh representation",
// ICIP 2001). Minimum angle: the angle opposite the shortest edge (law of sines), computed
// with atan2(|u x v|, u . v), which stays accurate for needles and slivers.
#include "recon/metrics.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace contessa::recon {
namespace {

// Non-empty runs between kRestart markers.
std::size_t countRuns(const std::vector<std::uint32_t>& indices) {
  std::size_t runs = 0;
  bool inRun = false;
  for (std::uint32_t i : indices) {
    if (i == kRestart) {
      inRun = false;
    } else if (!inRun) {
      inRun = true;
      ++runs;
    }
  }
  return runs;
}

// Non-degenerate fan triangles, the same rule as forEachTriangle.
std::size_t countFanTriangles(const std::vector<std::uint32_t>& f) {
  std::size_t n = 0;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= f.size(); ++i) {
    if (i == f.size() || f[i] == kRestart) {
      for (std::size_t k = start + 1; k + 1 < i; ++k) {
        const std::uint32_t a = f[start], b = f[k], c = f[k + 1];
        if (a != b && b != c && a != c) ++n;
      }
      start = i + 1;
    }
  }
  return n;
}

std::size_t countLooseTriangles(const std::vector<std::uint32_t>& t) {
  std::size_t n = 0;
  for (std::size_t k = 0; k + 2 < t.size(); k += 3) {
    if (t[k] != t[k + 1] && t[k + 1] != t[k + 2] && t[k] != t[k + 2]) ++n;
  }
  return n;
}

// Nearest-rank percentile (pct in 1..100) of a non-empty vector; reorders it.
double nearestRank(std::vector<double>& v, std::size_t pct) {
  const std::size_t rank = std::max<std::size_t>(1, (pct * v.size() + 99) / 100);
  auto nth = v.begin() + static_cast<std::ptrdiff_t>(rank - 1);
  std::nth_element(v.begin(), nth, v.end());
  return *nth;
}

struct UnionFind {
  explicit UnionFind(std::size_t n) : parent_(n), size_(n, 1) {
    for (std::size_t i = 0; i < n; ++i) parent_[i] = static_cast<std::uint32_t>(i);
  }
  std::uint32_t find(std::uint32_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
  }
  std::vector<std::uint32_t> parent_;
  std::vector<std::uint32_t> size_;
};

// One use of an undirected edge (lo, hi) by a triangle, stored in lo's row.
struct EdgeUse {
  std::uint32_t hi = 0;
  std::uint32_t tri = 0;
  bool isForward = false;  // the triangle runs lo -> hi
};

void addEdgeStats(const std::vector<Triangle>& tris, std::size_t vertexCount, MeshStats& s) {
  // Compressed rows by the smaller vertex index.
  std::vector<std::uint32_t> rowStart(vertexCount + 1, 0);
  for (const Triangle& t : tris) {
    ++rowStart[std::min(t.a, t.b) + 1];
    ++rowStart[std::min(t.b, t.c) + 1];
    ++rowStart[std::min(t.c, t.a) + 1];
  }
  for (std::size_t v = 0; v < vertexCount; ++v) rowStart[v + 1] += rowStart[v];
  std::vector<EdgeUse> uses(tris.size() * 3);
  std::vector<std::uint32_t> fill(rowStart.begin(), rowStart.end() - 1);
  for (std::size_t i = 0; i < tris.size(); ++i) {
    const std::uint32_t v[3] = {tris[i].a, tris[i].b, tris[i].c};
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t from = v[k], to = v[(k + 1) % 3];
      const std::uint32_t lo = std::min(from, to);
      uses[fill[lo]++] = EdgeUse{std::max(from, to), static_cast<std::uint32_t>(i), from == lo};
    }
  }

  UnionFind components(tris.size());
  bool isOriented = true;
  for (std::size_t v = 0; v < vertexCount; ++v) {
    const auto rowBegin = uses.begin() + rowStart[v];
    const auto rowEnd = uses.begin() + rowStart[v + 1];
    std::sort(rowBegin, rowEnd, [](const EdgeUse& x, const EdgeUse& y) { return x.hi < y.hi; });
    for (auto it = rowBegin; it != rowEnd;) {
      auto runEnd = it;
      std::size_t forward = 0;
      while (runEnd != rowEnd && runEnd->hi == it->hi) {
        forward += runEnd->isForward ? 1 : 0;
        components.unite(it->tri, runEnd->tri);
        ++runEnd;
      }
      const auto count = static_cast<std::size_t>(runEnd - it);
      ++s.edges;
      if (count == 1) ++s.boundaryEdges;
      if (count > 2) ++s.nonManifoldEdges;
      if (count >= 2 && 2 * forward != count) isOriented = false;
      it = runEnd;
    }
  }
  s.isConsistentlyOriented = isOriented;
  s.isWatertight = s.boundaryEdges == 0 && s.nonManifoldEdges == 0;
  for (std::size_t i = 0; i < tris.size(); ++i) {
    if (components.find(static_cast<std::uint32_t>(i)) == i) ++s.components;
  }
}

}  // namespace

MeshStats computeMeshStats(const StripMesh& mesh) {
  MeshStats s;
  s.stripIndexCount = mesh.strips.size();
  s.fanIndexCount = mesh.fans.size();
  s.strips = countRuns(mesh.strips);
  s.fans = countRuns(mesh.fans);
  s.looseTriangles = countLooseTriangles(mesh.triangles);
  s.trianglesInFans = countFanTriangles(mesh.fans);

  const std::vector<Triangle> tris = triangleList(mesh);
  s.triangles = tris.size();
  s.trianglesInStrips = s.triangles - s.trianglesInFans - s.looseTriangles;
  if (s.triangles > 0) {
    s.indicesPerTriangle =
        static_cast<double>(s.stripIndexCount + s.fanIndexCount + 3 * s.looseTriangles) /
        static_cast<double>(s.triangles);
  }
  if (s.strips > 0) {
    s.meanStripLength = static_cast<double>(s.trianglesInStrips) / static_cast<double>(s.strips);
  }

  // Referenced vertices and their bounds.
  const std::size_t vertexCount = mesh.vertices.size();
  std::vector<std::uint8_t> isUsed(vertexCount, 0);
  for (const Triangle& t : tris) {
    assert(t.a < vertexCount && t.b < vertexCount && t.c < vertexCount);
    isUsed[t.a] = isUsed[t.b] = isUsed[t.c] = 1;
  }
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Vec3 lo{kInf, kInf, kInf};
  Vec3 hi{-kInf, -kInf, -kInf};
  for (std::size_t v = 0; v < vertexCount; ++v) {
    if (isUsed[v] == 0) continue;
    ++s.vertices;
    const Vec3 p = toVec3(mesh.vertices[v]);
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  if (s.vertices > 0) {
    s.boundsMinMm = lo;
    s.boundsMaxMm = hi;
  }

  // Per-triangle geometry.
  double volume6 = 0.0;
  double area2 = 0.0;
  std::vector<double> minAngles;
  minAngles.reserve(tris.size());
  for (const Triangle& t : tris) {
    const Vec3 a = toVec3(mesh.vertices[t.a]);
    const Vec3 b = toVec3(mesh.vertices[t.b]);
    const Vec3 c = toVec3(mesh.vertices[t.c]);
    volume6 += dot(a, cross(b, c));
    const Vec3 ab = b - a, bc = c - b, ca = a - c;
    area2 += length(cross(ab, c - a));
    // The smallest angle lies opposite the shortest edge.
    const double lab = dot(ab, ab), lbc = dot(bc, bc), lca = dot(ca, ca);
    Vec3 u, w;  // the two edges leaving the vertex opposite the shortest edge
    if (lab <= lbc && lab <= lca) {
      u = a - c;
      w = b - c;
    } else if (lbc <= lca) {
      u = b - a;
      w = c - a;
    } else {
      u = a - b;
      w = c - b;
    }
    minAngles.push_back(std::atan2(length(cross(u, w)), dot(u, w)) * (180.0 / std::numbers::pi));
  }
  s.volumeMl = volume6 / 6.0 / 1000.0;
  s.areaMm2 = area2 / 2.0;
  if (!minAngles.empty()) {
    s.minAngleDegMin = *std::min_element(minAngles.begin(), minAngles.end());
    s.minAngleDegP50 = nearestRank(minAngles, 50);
    s.minAngleDegP5 = nearestRank(minAngles, 5);
  }

  addEdgeStats(tris, vertexCount, s);
  s.euler = static_cast<std::int64_t>(s.vertices) - static_cast<std::int64_t>(s.edges) +
            static_cast<std::int64_t>(s.triangles);
  return s;
}

}  // namespace contessa::recon
