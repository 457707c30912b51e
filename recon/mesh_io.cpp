// Surface export and import: format choice by extension and dispatch to the per-format
// readers and writers in recon/detail/mesh_io_<format>.cpp (format references: mesh_io.hpp).
#include "recon/mesh_io.hpp"

#include <string>

#include "recon/detail/mesh_io_common.hpp"

namespace contessa::recon {

Expected<MeshFormat> meshFormatFromPath(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  struct Entry {
    std::string_view ext;
    MeshFormat format;
  };
  constexpr Entry kFormats[] = {{".ply", MeshFormat::Ply},
                                {".stl", MeshFormat::Stl},
                                {".obj", MeshFormat::Obj},
                                {".vtk", MeshFormat::Vtk}};
  for (const Entry& e : kFormats) {
    if (detail::equalsNoCase(ext, e.ext)) return e.format;
  }
  const std::string what =
      ext.empty() ? std::string("has no extension") : "unknown extension " + detail::quoted(ext);
  return fail(ErrorCode::BadInput, path.string() + ": " + what +
                                       " for a surface file (supported: .ply, .stl, .obj, .vtk)");
}

Expected<void> writeMesh(const StripMesh& mesh, const std::filesystem::path& path) {
  const Expected<MeshFormat> format = meshFormatFromPath(path);
  if (!format) return std::unexpected(format.error());
  switch (*format) {
    case MeshFormat::Ply:
      return writePly(mesh, path);
    case MeshFormat::Stl:
      return writeStl(mesh, path);
    case MeshFormat::Obj:
      return writeObj(mesh, path);
    case MeshFormat::Vtk:
      return writeVtk(mesh, path);
  }
  return fail(ErrorCode::BadInput, path.string() + ": unknown surface format");
}

Expected<StripMesh> parseMesh(std::string_view bytes, MeshFormat format,
                              std::string_view sourceName) {
  switch (format) {
    case MeshFormat::Ply:
      return detail::parsePly(bytes, sourceName);
    case MeshFormat::Stl:
      return detail::parseStl(bytes, sourceName);
    case MeshFormat::Obj:
      return detail::parseObj(bytes, sourceName);
    case MeshFormat::Vtk:
      return detail::parseVtk(bytes, sourceName);
  }
  return detail::badInput(sourceName, "", "unknown surface format");
}

namespace {
Expected<StripMesh> readAs(const std::filesystem::path& path, MeshFormat format) {
  const Expected<std::string> bytes = detail::readFileCapped(path, kMaxMeshFileBytes);
  if (!bytes) return std::unexpected(bytes.error());
  return parseMesh(*bytes, format, path.string());
}
}  // namespace

Expected<StripMesh> readMesh(const std::filesystem::path& path) {
  const Expected<MeshFormat> format = meshFormatFromPath(path);
  if (!format) return std::unexpected(format.error());
  return readAs(path, *format);
}

Expected<StripMesh> readPly(const std::filesystem::path& path) {
  return readAs(path, MeshFormat::Ply);
}
Expected<StripMesh> readStl(const std::filesystem::path& path) {
  return readAs(path, MeshFormat::Stl);
}
Expected<StripMesh> readObj(const std::filesystem::path& path) {
  return readAs(path, MeshFormat::Obj);
}
Expected<StripMesh> readVtk(const std::filesystem::path& path) {
  return readAs(path, MeshFormat::Vtk);
}

}  // namespace contessa::recon
