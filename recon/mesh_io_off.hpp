// contessa::recon — reading Object File Format (OFF) surfaces, as in the Princeton Shape
// Benchmark and CGAL's sample data (../shared/data/meshes). Kept apart from mesh_io.hpp until
// readMesh dispatches `.off` here; it follows the same rules (see mesh_io.hpp: units mm as in
// the file, winding kept, reentrant, no global state, any thread).
//
// Format: Geomview manual, "OFF files" (geomview.org/docs/html/OFF.html), ASCII form: a
// keyword `OFF` (or `COFF`, `NOFF`, `CNOFF`, `STOFF`... : colour, normal and texture
// variants), then `NVertices NFaces [NEdges]` on the keyword's line or the next content line,
// one vertex per line (x y z first; anything after them, such as normals or colours, is
// ignored), one face per line (`n v1 ... vn` with 0-based indices; anything after the n
// indices, such as a colour, is ignored). `#` starts a comment up to the end of the line;
// blank lines are skipped; anything after the last face (NEdges is never used) is ignored.
#pragma once

#include <filesystem>
#include <string_view>

#include "platform/error.hpp"
#include "recon/strip_mesh.hpp"

namespace contessa::recon {

/// Reads the OFF surface at `path`: every vertex (referenced or not) and every face
/// fan-triangulated into loose triangles (v1 vi vi+1), in file order. The file is read whole
/// (at most kMaxMeshFileBytes, mesh_io.hpp) and parsed from memory; the mesh is the caller's.
/// Errors: Io when the file cannot be opened or read; BadInput for a file over the cap or
/// malformed content (no OFF keyword, bad or missing counts, fewer vertex or face lines than
/// counted, a vertex with fewer than 3 numbers or a non-finite one, a face with fewer than 3
/// vertices, fewer indices than its count or an index outside [0, NVertices), NVertices >=
/// 2^32 - 1), every message starting with the path and naming the line; Unsupported for
/// `OFF BINARY`, 4D (`4OFF`) and n-dimensional (`nOFF`) files. Never crashes on any input; no
/// allocation is larger than a small multiple of the file size.
[[nodiscard]] Expected<StripMesh> readOff(const std::filesystem::path& path);

/// Parses OFF text held in memory (readOff's parser; the fuzz target's entry point).
/// `sourceName` (usually the path) starts every error message; `bytes` is borrowed for the
/// call. Same results and errors as readOff, without the Io cases.
[[nodiscard]] Expected<StripMesh> parseOff(std::string_view bytes, std::string_view sourceName);

}  // namespace contessa::recon
