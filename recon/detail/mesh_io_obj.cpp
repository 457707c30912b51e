// Wavefront OBJ reader and writer. Format: Wavefront Technologies, "Object Files (.obj)",
// Advanced Visualizer manual, Appendix B1: one statement per line; `v x y z [w]` geometric
// vertices, `f v1[/vt1][/vn1] ...` faces with 1-based indices, negative ones counting back from
// the last vertex defined. Everything else (vt, vn, g, o, s, usemtl, mtllib, l, p, comments)
// does not change the surface and is ignored.
//
// The reader makes two passes: the first counts `v` lines so that positive indices can be
// checked against the whole vertex list with the line of the offending face.
#include <cstdint>
#include <string>
#include <vector>

#include "recon/detail/mesh_io_common.hpp"
#include "recon/mesh_io.hpp"

namespace contessa::recon {
namespace detail {

Expected<StripMesh> parseObj(std::string_view data, std::string_view name) {
  std::uint64_t totalVertices = 0;
  {
    TextScanner counter(data);
    std::string_view line;
    while (counter.nextLine(line)) {
      std::string_view rest = line;
      if (nextToken(rest) == "v") ++totalVertices;
    }
  }
  if (totalVertices >= kRestart) {
    return badInput(name, "", "too many vertices (" + std::to_string(totalVertices) + ")");
  }
  StripMesh mesh;
  mesh.vertices.reserve(static_cast<std::size_t>(totalVertices));
  TextScanner text(data);
  std::string_view line;
  while (text.nextLine(line)) {
    std::string_view rest = line;
    const std::string_view keyword = nextToken(rest);
    if (keyword == "v") {
      float c[3];
      for (float& value : c) {
        const std::string_view token = nextToken(rest);
        if (token.empty()) {
          return badInput(name, lineRef(text.line()), "vertex needs 3 coordinates");
        }
        const NumStatus status = parseFloat(token, value);
        if (status != NumStatus::Ok) {
          return badInput(name, lineRef(text.line()),
                          "vertex coordinate " + badNumberText(token, status));
        }
      }
      mesh.vertices.push_back({c[0], c[1], c[2]});
    } else if (keyword == "f") {
      const std::int64_t defined = static_cast<std::int64_t>(mesh.vertices.size());
      std::uint32_t first = 0;
      std::uint32_t prev = 0;
      std::size_t k = 0;
      for (std::string_view item = nextToken(rest); !item.empty() && item[0] != '#';
           item = nextToken(rest), ++k) {
        const std::string_view vertexPart = item.substr(0, item.find('/'));
        std::int64_t index = 0;
        if (!parseInt(vertexPart, index)) {
          return badInput(name, lineRef(text.line()),
                          "face item " + quoted(item) + " does not start with a vertex index");
        }
        // 1-based; -1 is the last vertex defined so far; 0 is never valid.
        const std::int64_t zeroBased = index < 0 ? defined + index : index - 1;
        if (index == 0 || zeroBased < 0 || static_cast<std::uint64_t>(zeroBased) >= totalVertices) {
          return badInput(
              name, lineRef(text.line()),
              "face index " + std::to_string(index) + " is out of range (" +
                  std::to_string(index < 0 ? defined : static_cast<std::int64_t>(totalVertices)) +
                  " vertices, indices start at 1)");
        }
        const auto i = static_cast<std::uint32_t>(zeroBased);
        if (k == 0) {
          first = i;
        } else if (k >= 2) {  // fan: (v0, v[k-1], v[k])
          mesh.triangles.insert(mesh.triangles.end(), {first, prev, i});
        }
        prev = i;
      }
      if (k < 3) {
        return badInput(name, lineRef(text.line()),
                        "a face needs at least 3 vertices, this one has " + std::to_string(k));
      }
    }
  }
  return mesh;
}

}  // namespace detail

Expected<void> writeObj(const StripMesh& mesh, const std::filesystem::path& path) {
  if (Expected<void> ok = detail::validateForWrite(mesh, path); !ok) return ok;
  Expected<detail::TmpFileWriter> out = detail::TmpFileWriter::open(path);
  if (!out) return std::unexpected(out.error());
  out->put("# contessa surface, units mm\n");
  for (const Vec3f& v : mesh.vertices) {
    out->put("v ");
    out->putXyzLine(v);
  }
  forEachTriangle(mesh, [&](Triangle t) {
    out->put("f ");
    out->putUint(std::uint64_t{t.a} + 1);
    out->put(' ');
    out->putUint(std::uint64_t{t.b} + 1);
    out->put(' ');
    out->putUint(std::uint64_t{t.c} + 1);
    out->put('\n');
  });
  return out->commit();
}

}  // namespace contessa::recon
