// contessa::recon — surface export and import (DESIGN.md "Formats", Surface).
//
// Formats and the references they follow:
//   PLY  Greg Turk, "The PLY Polygon File Format" (1994; paulbourke.net/dataformats/ply):
//        written binary_little_endian 1.0, read ascii and binary little/big endian.
//   STL  3D Systems, "StereoLithography Interface Specification" (1989): written binary
//        (80-byte header, uint32 count, 50 bytes per triangle); read binary and ASCII `solid`.
//   OBJ  Wavefront Technologies, "Advanced Visualizer" Appendix B1 (Object Files): `v` and `f`.
//   VTK  Kitware, "VTK File Formats" (docs.vtk.org, legacy simple format), version 3.0
//        ASCII POLYDATA written; version 2.0-4.2 `n id...` cells and version 5.1
//        OFFSETS/CONNECTIVITY cells read.
//
// Units: every coordinate is millimetres, written and read as is (no scaling). Winding is kept:
// triangles are counter-clockwise seen from outside in every format (strip_mesh.hpp), and the
// STL normal is computed from that winding.
//
// Thread rules: every function here is reentrant and uses no global state; calls on different
// meshes and paths may run concurrently. Concurrent writes to the same path are not supported
// (they share "<path>.tmp").
#pragma once

#include <cstdint>
#include <filesystem>
#include <string_view>

#include "platform/error.hpp"
#include "recon/strip_mesh.hpp"

namespace contessa::recon {

/// A surface file format, chosen by file extension.
enum class MeshFormat { Ply, Stl, Obj, Vtk };

/// Readers refuse files larger than this (2 GiB) with ErrorCode::BadInput.
inline constexpr std::uint64_t kMaxMeshFileBytes = std::uint64_t{2} << 30U;

/// The format named by the extension of `path` (.ply, .stl, .obj, .vtk; case-insensitive).
/// Errors: BadInput naming the path, the extension and the supported ones.
[[nodiscard]] Expected<MeshFormat> meshFormatFromPath(const std::filesystem::path& path);

/// Writes `mesh` to `path` in the format its extension names (see meshFormatFromPath and the
/// write* functions below). Every writer first writes "<path>.tmp" and renames it over `path`
/// only once the file is complete, so a failure never leaves a partial file at `path` (the
/// temporary file is removed). The mesh is borrowed for the call.
/// Errors: BadInput for an unknown extension or an invalid mesh (an index past the vertex array,
/// a non-finite vertex); Unsupported when the format cannot hold the mesh; Io when the OS
/// refuses to create, write or rename the file (message names the path and the OS reason).
[[nodiscard]] Expected<void> writeMesh(const StripMesh& mesh, const std::filesystem::path& path);

/// Binary little-endian PLY 1.0: `element vertex N` (float x y z, every vertex of the mesh,
/// referenced or not) and `element face M` (`property list uchar int vertex_indices`), one
/// triangle per non-degenerate triangle of strips, fans and loose triangles (forEachTriangle
/// order). Unsupported when there are more than 2^31-1 vertices. Errors as writeMesh.
[[nodiscard]] Expected<void> writePly(const StripMesh& mesh, const std::filesystem::path& path);

/// Binary STL: 80-byte header, uint32 triangle count, then per non-degenerate triangle the unit
/// normal (outward by the winding; zero for a zero-area triangle), its three vertices (float)
/// and a zero uint16. Unreferenced vertices are not written. Errors as writeMesh.
[[nodiscard]] Expected<void> writeStl(const StripMesh& mesh, const std::filesystem::path& path);

/// Wavefront OBJ: `v x y z` per vertex (shortest decimal that reads back to the same float) and
/// `f a b c` (1-based) per non-degenerate triangle. Errors as writeMesh.
[[nodiscard]] Expected<void> writeObj(const StripMesh& mesh, const std::filesystem::path& path);

/// Legacy ASCII VTK 3.0 POLYDATA: `POINTS N float` (round-trip decimals), `TRIANGLE_STRIPS`
/// with one cell per strip of mesh.strips (its index sequence as is, swaps included; strips with
/// fewer than 3 indices hold no triangle and are left out) and `POLYGONS` with one 3-vertex cell
/// per non-degenerate fan triangle and loose triangle. The size field of each section is the
/// number of integers in it (cell count plus all indices), as the legacy format defines it.
/// VTK's legacy reader (3D Slicer, ParaView) keeps them as strips. Errors as writeMesh.
[[nodiscard]] Expected<void> writeVtk(const StripMesh& mesh, const std::filesystem::path& path);

/// Reads the surface at `path` in the format its extension names (see the read* functions).
/// The file is read whole (at most kMaxMeshFileBytes) and parsed from memory; the result is a
/// new mesh owned by the caller.
/// Errors: Io when the file cannot be opened or read (missing, a folder, no permission);
/// BadInput for an unknown extension, a file over the size cap or malformed content. Every
/// message starts with the path and says where (line, or byte offset for binary data) and what
/// is wrong. Safe on any input: truncated files, counts larger than the file could hold,
/// out-of-range indices, NaN/inf coordinates and bad tokens are errors, never a crash, and no
/// allocation is larger than a small multiple of the file size.
[[nodiscard]] Expected<StripMesh> readMesh(const std::filesystem::path& path);

/// PLY, ascii or binary (little or big endian). Needs a `vertex` element with float or double
/// x, y, z (other vertex properties are skipped); reads the `face` element's `vertex_indices`
/// (or `vertex_index`) list with any integer count and index type. Polygons are fan-triangulated
/// into loose triangles; other elements are skipped. A file without faces gives a mesh of
/// vertices only. Errors as readMesh.
[[nodiscard]] Expected<StripMesh> readPly(const std::filesystem::path& path);

/// STL, binary or ASCII (`solid`). Vertices with identical coordinates are merged (exact match;
/// +0 and -0 are the same), so the result is an indexed mesh of loose triangles in file order.
/// Stored normals are ignored (the winding defines the side). Errors as readMesh.
[[nodiscard]] Expected<StripMesh> readStl(const std::filesystem::path& path);

/// OBJ `v` and `f` lines (`f` items as `a`, `a/b`, `a//c`, `a/b/c`; negative indices count back
/// from the last vertex read). Polygons are fan-triangulated into loose triangles; every other
/// line is ignored. Errors as readMesh.
[[nodiscard]] Expected<StripMesh> readObj(const std::filesystem::path& path);

/// Legacy ASCII VTK POLYDATA: POINTS (any numeric type, float precision kept), TRIANGLE_STRIPS
/// (kept as strips in StripMesh::strips, each followed by kRestart) and POLYGONS (triangles
/// become loose triangles, larger polygons are fan-triangulated into loose triangles; cells with
/// fewer than 3 points are dropped). VERTICES, LINES, FIELD data and METADATA are skipped;
/// reading stops at POINT_DATA/CELL_DATA. BINARY files and other datasets give Unsupported.
/// Errors otherwise as readMesh.
[[nodiscard]] Expected<StripMesh> readVtk(const std::filesystem::path& path);

/// Parses a surface held in memory (the readers' parser; the fuzz targets' entry point).
/// `sourceName` (usually the path) starts every error message. `bytes` is borrowed for the call.
/// Same results and errors as the read* function for `format`, without the Io cases.
[[nodiscard]] Expected<StripMesh> parseMesh(std::string_view bytes, MeshFormat format,
                                            std::string_view sourceName);

}  // namespace contessa::recon
