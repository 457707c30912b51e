// contessa::recon — the surface as triangle strips and fans over one shared vertex array.
//
// Layout (what gl/ uploads as one draw): `strips` holds every strip, each followed by
// kRestart (GL_PRIMITIVE_RESTART_FIXED_INDEX for 32-bit indices), so the whole array is one
// glDrawElements(GL_TRIANGLE_STRIP). `fans` holds fans the same way (first index of each fan
// is its hub). `triangles` holds loose triangles, three indices each.
//
// Winding: every triangle is counter-clockwise seen from outside the surface, with the usual
// strip rule (triangle k of a strip is (v[k], v[k+1], v[k+2]) for even k and
// (v[k+1], v[k], v[k+2]) for odd k). A strip may repeat an index ("swap"): the degenerate
// triangles it makes are not triangles of the surface and every consumer drops them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "recon/geometry.hpp"

namespace contessa::recon {

inline constexpr std::uint32_t kRestart = 0xFFFFFFFFU;

/// The mesh. Plain data, copyable. Vertices may be unreferenced after replaceSlice
/// (see compact()).
struct StripMesh {
  std::vector<Vec3f> vertices;           ///< mm
  std::vector<std::uint32_t> strips;     ///< strips, each terminated by kRestart
  std::vector<std::uint32_t> fans;       ///< fans (hub first), each terminated by kRestart
  std::vector<std::uint32_t> triangles;  ///< loose triangles, 3 indices each
  friend bool operator==(const StripMesh&, const StripMesh&) = default;
};

/// A triangle by vertex index, counter-clockwise seen from outside.
struct Triangle {
  std::uint32_t a = 0;
  std::uint32_t b = 0;
  std::uint32_t c = 0;
  friend constexpr bool operator==(const Triangle&, const Triangle&) = default;
};

/// Calls fn(Triangle) for every non-degenerate triangle of the mesh, in order: strips, fans,
/// loose triangles. A triangle is degenerate when two of its indices are equal.
template <class Fn>
void forEachTriangle(const StripMesh& mesh, Fn&& fn);

/// The same for the fan and loose triangles only (what formats without strips or fans, such
/// as VTK's POLYGONS, store as plain triangles), in forEachTriangle's order.
template <class Fn>
void forEachFanOrLooseTriangle(const StripMesh& mesh, Fn&& fn);

/// The mesh as a plain triangle list (non-degenerate triangles only, winding kept).
[[nodiscard]] std::vector<Triangle> triangleList(const StripMesh& mesh);

/// Number of non-degenerate triangles.
[[nodiscard]] std::size_t triangleCount(const StripMesh& mesh);

/// Builds a mesh of loose triangles only (readers of PLY/STL/OBJ produce these).
[[nodiscard]] StripMesh meshFromTriangles(std::vector<Vec3f> vertices,
                                          std::span<const Triangle> tris);

/// Removes unreferenced vertices, empty primitives and repeated restart markers; keeps every
/// triangle and its winding. O(mesh).
[[nodiscard]] StripMesh compact(const StripMesh& mesh);

/// A range [begin, end) of one index array of a StripMesh.
struct IndexRange {
  std::size_t begin = 0;
  std::size_t end = 0;
  friend constexpr bool operator==(const IndexRange&, const IndexRange&) = default;
};

/// Which cap a delta touched: the cap at the bottom (below the first slice) or at the top
/// (above the last slice) of contour `contour` of slice `slice`.
struct CapRef {
  std::size_t slice = 0;
  std::size_t contour = 0;
  bool isTop = true;
  friend constexpr bool operator==(const CapRef&, const CapRef&) = default;
};

/// What one SurfaceBuilder::addSlice/replaceSlice changed, so a renderer can mirror the mesh
/// without re-uploading it. Apply in this order: (1) overwrite every cleared range with
/// kRestart (strips, fans) or index 0 (triangles: three equal indices make a degenerate);
/// (2) truncate each array to its keep* size; (3) append the new data.
/// Cleared ranges always lie below the keep* sizes.
struct MeshDelta {
  std::size_t keepVertices = 0;
  std::size_t keepStrips = 0;
  std::size_t keepFans = 0;
  std::size_t keepTriangles = 0;
  std::vector<Vec3f> vertices;           ///< appended after keepVertices
  std::vector<std::uint32_t> strips;     ///< appended after keepStrips
  std::vector<std::uint32_t> fans;       ///< appended after keepFans
  std::vector<std::uint32_t> triangles;  ///< appended after keepTriangles
  std::vector<IndexRange> clearedStrips;
  std::vector<IndexRange> clearedFans;
  std::vector<IndexRange> clearedTriangles;
  std::vector<CapRef> capsRemoved;
  std::vector<CapRef> capsAdded;
};

/// Applies a delta to a mesh (see MeshDelta for the order). Cost O(delta) amortised.
void applyDelta(StripMesh& mesh, const MeshDelta& delta);

// ---- implementation of the template ----
template <class Fn>
void forEachTriangle(const StripMesh& mesh, Fn&& fn) {
  const auto& s = mesh.strips;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= s.size(); ++i) {
    if (i == s.size() || s[i] == kRestart) {
      for (std::size_t k = start; k + 2 < i; ++k) {
        const std::uint32_t a = s[k], b = s[k + 1], c = s[k + 2];
        if (a == b || b == c || a == c) continue;
        if (((k - start) & 1U) == 0) {
          fn(Triangle{a, b, c});
        } else {
          fn(Triangle{b, a, c});
        }
      }
      start = i + 1;
    }
  }
  forEachFanOrLooseTriangle(mesh, fn);
}

template <class Fn>
void forEachFanOrLooseTriangle(const StripMesh& mesh, Fn&& fn) {
  const auto& f = mesh.fans;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= f.size(); ++i) {
    if (i == f.size() || f[i] == kRestart) {
      for (std::size_t k = start + 1; k + 1 < i; ++k) {
        const std::uint32_t a = f[start], b = f[k], c = f[k + 1];
        if (a == b || b == c || a == c) continue;
        fn(Triangle{a, b, c});
      }
      start = i + 1;
    }
  }
  const auto& t = mesh.triangles;
  for (std::size_t k = 0; k + 2 < t.size(); k += 3) {
    const std::uint32_t a = t[k], b = t[k + 1], c = t[k + 2];
    if (a == b || b == c || a == c) continue;
    fn(Triangle{a, b, c});
  }
}

}  // namespace contessa::recon
