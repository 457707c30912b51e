// Legacy VTK PolyData reader and writer. Format: Kitware, "VTK File Formats" (legacy simple
// format): `# vtk DataFile Version x.y`, a title line, `ASCII`, `DATASET POLYDATA`, then
// sections `POINTS n type` (3n numbers) and cell sections `VERTICES|LINES|POLYGONS|
// TRIANGLE_STRIPS n size`. Up to version 4.2 a cell section holds n cells written as
// `count id...` and `size` is the number of integers (n + all ids); from version 5.1 it holds
// `OFFSETS type` (n offsets, n = cells + 1) and `CONNECTIVITY type` (size ids). Attribute data
// (POINT_DATA, CELL_DATA) ends the geometry; it is not read.
//
// VTK strips use the same winding rule as GL and StripMesh (triangle k is (k, k+1, k+2) for
// even k, (k+1, k, k+2) for odd k), so strips are written and read back index for index.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "recon/detail/mesh_io_common.hpp"
#include "recon/mesh_io.hpp"

namespace contessa::recon {
namespace detail {
namespace {

enum class CellKind : std::uint8_t { Vertices, Lines, Polygons, Strips };

bool isVtkPointType(std::string_view type) {
  constexpr std::string_view kTypes[] = {
      "float",         "double",        "unsigned_char", "char",          "unsigned_short",
      "short",         "unsigned_int",  "int",           "unsigned_long", "long",
      "vtkIdType",     "vtktypeint8",   "vtktypeuint8",  "vtktypeint16",  "vtktypeuint16",
      "vtktypeint32",  "vtktypeuint32", "vtktypeint64",  "vtktypeuint64", "vtktypefloat32",
      "vtktypefloat64"};
  for (const std::string_view t : kTypes) {
    if (equalsNoCase(type, t)) return true;
  }
  return false;
}

class VtkParser {
 public:
  VtkParser(std::string_view data, std::string_view name) : text_(data), name_(name) {}

  Expected<StripMesh> run();

 private:
  std::unexpected<Error> error(std::string_view what) const {
    return badInput(name_, lineRef(text_.line()), what);
  }
  // The next token as a count in [0, limit] (by default: what the rest of the file can hold);
  // `what` names it for messages, `limitText` says where the limit comes from.
  Expected<std::uint64_t> count(std::string_view what, std::uint64_t limit,
                                std::string_view limitText = "the rest of the file can hold");
  // The next token as a point index; remembers the largest one and its line.
  Expected<std::uint32_t> index(std::string_view section);
  Expected<void> points();
  Expected<void> cells(CellKind kind, std::string_view section);
  void addCell(CellKind kind, const std::vector<std::uint32_t>& ids);
  void skipMetadata();
  Expected<void> skipField();
  // Tokens `n` values can fill at least: each needs a character and a separator.
  [[nodiscard]] std::uint64_t tokenRoom() const { return (text_.remaining() + 1) / 2; }

  TextScanner text_;
  std::string_view name_;
  StripMesh mesh_;
  bool havePoints_ = false;
  bool haveIndex_ = false;
  std::uint32_t maxIndex_ = 0;
  std::size_t maxIndexLine_ = 0;
  std::vector<std::uint32_t> cell_;  // scratch: ids of the cell being read
};

Expected<std::uint64_t> VtkParser::count(std::string_view what, std::uint64_t limit,
                                         std::string_view limitText) {
  const std::string_view token = text_.next();
  if (token.empty()) return error("file ends where " + std::string(what) + " was expected");
  std::int64_t value = 0;
  if (!parseInt(token, value) || value < 0) {
    return error(std::string(what) + " " + quoted(token) + " is not a count");
  }
  if (static_cast<std::uint64_t>(value) > limit) {
    return error(std::string(what) + " " + std::to_string(value) + " is too large (" +
                 std::string(limitText) + " " + std::to_string(limit) + ")");
  }
  return static_cast<std::uint64_t>(value);
}

Expected<std::uint32_t> VtkParser::index(std::string_view section) {
  const std::string_view token = text_.next();
  if (token.empty()) return error("file ends inside " + std::string(section) + " (truncated)");
  std::int64_t value = 0;
  if (!parseInt(token, value)) {
    return error(std::string(section) + ": point index " + quoted(token) + " is not an integer");
  }
  if (value < 0 || value >= static_cast<std::int64_t>(kRestart)) {
    return error(std::string(section) + ": point index " + std::to_string(value) +
                 " is out of range");
  }
  const auto i = static_cast<std::uint32_t>(value);
  if (!haveIndex_ || i > maxIndex_) {
    haveIndex_ = true;
    maxIndex_ = i;
    maxIndexLine_ = text_.line();
  }
  return i;
}

Expected<void> VtkParser::points() {
  if (havePoints_) return error("second POINTS section");
  havePoints_ = true;
  const Expected<std::uint64_t> n =
      count("point count", std::min<std::uint64_t>(kRestart - 1, tokenRoom() / 3));
  if (!n) return std::unexpected(n.error());
  const std::string_view type = text_.next();
  if (!isVtkPointType(type)) return error("unknown POINTS data type " + quoted(type));
  const bool isFloat = equalsNoCase(type, "float");
  mesh_.vertices.reserve(static_cast<std::size_t>(*n));
  for (std::uint64_t p = 0; p < *n; ++p) {
    float c[3];
    for (float& value : c) {
      const std::string_view token = text_.next();
      if (token.empty()) return error("file ends inside POINTS (truncated)");
      NumStatus status = NumStatus::Ok;
      if (isFloat) {
        status = parseFloat(token, value);
      } else {
        double wide = 0.0;
        status = parseDouble(token, wide);
        value = static_cast<float>(wide);
        if (status == NumStatus::Ok && !std::isfinite(value)) status = NumStatus::OutOfRange;
      }
      if (status != NumStatus::Ok) {
        return error("point " + std::to_string(p) + ": coordinate " + badNumberText(token, status));
      }
    }
    mesh_.vertices.push_back({c[0], c[1], c[2]});
  }
  return {};
}

void VtkParser::addCell(CellKind kind, const std::vector<std::uint32_t>& ids) {
  if (kind == CellKind::Strips) {
    mesh_.strips.insert(mesh_.strips.end(), ids.begin(), ids.end());
    mesh_.strips.push_back(kRestart);
  } else if (kind == CellKind::Polygons && ids.size() >= 3) {
    for (std::size_t k = 2; k < ids.size(); ++k) {  // fan: (v0, v[k-1], v[k])
      mesh_.triangles.insert(mesh_.triangles.end(), {ids[0], ids[k - 1], ids[k]});
    }
  }
}

Expected<void> VtkParser::cells(CellKind kind, std::string_view section) {
  const Expected<std::uint64_t> n = count(std::string(section) + " cell count", tokenRoom());
  if (!n) return std::unexpected(n.error());
  const Expected<std::uint64_t> size = count(std::string(section) + " size", tokenRoom());
  if (!size) return std::unexpected(size.error());
  TextScanner peek = text_;
  if (equalsNoCase(peek.next(), "OFFSETS")) {  // version 5.1: OFFSETS then CONNECTIVITY
    text_ = peek;
    text_.next();  // the offsets' data type
    std::vector<std::uint64_t> offsets;
    offsets.reserve(static_cast<std::size_t>(*n));
    for (std::uint64_t k = 0; k < *n; ++k) {
      const Expected<std::uint64_t> o =
          count(std::string(section) + " offset", *size, "the connectivity size is");
      if (!o) return std::unexpected(o.error());
      if ((k == 0 && *o != 0) || (k > 0 && *o < offsets.back())) {
        return error(std::string(section) + ": offsets must start at 0 and not decrease");
      }
      offsets.push_back(*o);
    }
    if (!offsets.empty() && offsets.back() != *size) {
      return error(std::string(section) + ": last offset " + std::to_string(offsets.back()) +
                   " is not the connectivity size " + std::to_string(*size));
    }
    if (!equalsNoCase(text_.next(), "CONNECTIVITY")) {
      return error(std::string(section) + ": expected CONNECTIVITY after the offsets");
    }
    text_.next();  // the connectivity's data type
    for (std::size_t k = 1; k < offsets.size(); ++k) {
      cell_.clear();
      for (std::uint64_t j = offsets[k - 1]; j < offsets[k]; ++j) {
        const Expected<std::uint32_t> id = index(section);
        if (!id) return std::unexpected(id.error());
        cell_.push_back(*id);
      }
      addCell(kind, cell_);
    }
    return {};
  }
  if (*n > *size) {
    return error(std::string(section) + ": " + std::to_string(*n) + " cells cannot fit in size " +
                 std::to_string(*size));
  }
  if (kind == CellKind::Strips) mesh_.strips.reserve(mesh_.strips.size() + *size);
  std::uint64_t used = 0;
  for (std::uint64_t c = 0; c < *n; ++c) {
    const Expected<std::uint64_t> ids = count(std::string(section) + " point count", tokenRoom());
    if (!ids) return std::unexpected(ids.error());
    if (*ids >= *size - used) {  // the cell takes 1 + ids integers
      return error(std::string(section) + ": cell " + std::to_string(c) +
                   " goes past the declared size " + std::to_string(*size));
    }
    used += 1 + *ids;
    cell_.clear();
    for (std::uint64_t j = 0; j < *ids; ++j) {
      const Expected<std::uint32_t> id = index(section);
      if (!id) return std::unexpected(id.error());
      cell_.push_back(*id);
    }
    addCell(kind, cell_);
  }
  if (used != *size) {
    return error(std::string(section) + ": cells hold " + std::to_string(used) +
                 " integers, not the declared size " + std::to_string(*size));
  }
  return {};
}

void VtkParser::skipMetadata() {
  std::string_view line;
  text_.nextLine(line);  // rest of the METADATA line
  while (text_.nextLine(line)) {
    std::string_view rest = line;
    if (nextToken(rest).empty()) return;  // a blank line ends the block
  }
}

Expected<void> VtkParser::skipField() {
  text_.next();  // the field's name
  const Expected<std::uint64_t> arrays = count("FIELD array count", tokenRoom());
  if (!arrays) return std::unexpected(arrays.error());
  for (std::uint64_t a = 0; a < *arrays;) {
    const std::string_view arrayName = text_.next();
    if (arrayName.empty()) return error("file ends inside FIELD (truncated)");
    if (equalsNoCase(arrayName, "METADATA")) {
      skipMetadata();
      continue;
    }
    const Expected<std::uint64_t> components = count("FIELD component count", tokenRoom());
    if (!components) return std::unexpected(components.error());
    const Expected<std::uint64_t> tuples = count("FIELD tuple count", tokenRoom());
    if (!tuples) return std::unexpected(tuples.error());
    text_.next();  // the data type
    if (*components != 0 && *tuples > tokenRoom() / *components) {
      return error("FIELD array " + quoted(arrayName) + " holds more values than the file");
    }
    for (std::uint64_t k = 0; k < *components * *tuples; ++k) {
      if (text_.next().empty()) return error("file ends inside FIELD (truncated)");
    }
    ++a;
  }
  return {};
}

Expected<StripMesh> VtkParser::run() {
  std::string_view line;
  constexpr std::string_view kMagic = "# vtk DataFile Version";
  if (!text_.nextLine(line) || line.size() < kMagic.size() ||
      !equalsNoCase(line.substr(0, kMagic.size()), kMagic)) {
    return badInput(name_, lineRef(1), "not a legacy VTK file (expected '# vtk DataFile Version')");
  }
  if (!text_.nextLine(line)) return badInput(name_, lineRef(2), "file ends before the title");
  const std::string_view encoding = text_.next();
  if (equalsNoCase(encoding, "BINARY")) {
    return fail(ErrorCode::Unsupported, std::string(name_) + ": " + lineRef(text_.line()) +
                                            ": binary VTK is not supported (only ASCII)");
  }
  if (!equalsNoCase(encoding, "ASCII")) return error("expected ASCII, found " + quoted(encoding));
  if (!equalsNoCase(text_.next(), "DATASET")) return error("expected DATASET");
  const std::string_view dataset = text_.next();
  if (!equalsNoCase(dataset, "POLYDATA")) {
    return fail(ErrorCode::Unsupported, std::string(name_) + ": " + lineRef(text_.line()) +
                                            ": dataset " + quoted(dataset) +
                                            " is not supported (only POLYDATA)");
  }
  while (true) {
    const std::string_view keyword = text_.next();
    if (keyword.empty() || equalsNoCase(keyword, "POINT_DATA") ||
        equalsNoCase(keyword, "CELL_DATA")) {
      break;
    }
    Expected<void> r;
    if (equalsNoCase(keyword, "POINTS")) {
      r = points();
    } else if (equalsNoCase(keyword, "TRIANGLE_STRIPS")) {
      r = cells(CellKind::Strips, "TRIANGLE_STRIPS");
    } else if (equalsNoCase(keyword, "POLYGONS")) {
      r = cells(CellKind::Polygons, "POLYGONS");
    } else if (equalsNoCase(keyword, "LINES")) {
      r = cells(CellKind::Lines, "LINES");
    } else if (equalsNoCase(keyword, "VERTICES")) {
      r = cells(CellKind::Vertices, "VERTICES");
    } else if (equalsNoCase(keyword, "METADATA")) {
      skipMetadata();
    } else if (equalsNoCase(keyword, "FIELD")) {
      r = skipField();
    } else {
      return error("unexpected " + quoted(keyword));
    }
    if (!r) return std::unexpected(r.error());
  }
  if (haveIndex_ && maxIndex_ >= mesh_.vertices.size()) {
    return badInput(name_, lineRef(maxIndexLine_),
                    "point index " + std::to_string(maxIndex_) + " is past the end (" +
                        std::to_string(mesh_.vertices.size()) + " points)");
  }
  return std::move(mesh_);
}

// Calls fn(begin, end) for each strip of at least 3 indices.
template <class Fn>
void forEachStrip(const StripMesh& mesh, Fn&& fn) {
  const auto& s = mesh.strips;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= s.size(); ++i) {
    if (i == s.size() || s[i] == kRestart) {
      if (i - start >= 3) fn(start, i);
      start = i + 1;
    }
  }
}

}  // namespace

Expected<StripMesh> parseVtk(std::string_view data, std::string_view name) {
  return VtkParser(data, name).run();
}

}  // namespace detail

Expected<void> writeVtk(const StripMesh& mesh, const std::filesystem::path& path) {
  if (Expected<void> ok = detail::validateForWrite(mesh, path); !ok) return ok;
  std::uint64_t strips = 0;
  std::uint64_t stripIds = 0;
  detail::forEachStrip(mesh, [&](std::size_t begin, std::size_t end) {
    ++strips;
    stripIds += end - begin;
  });
  std::uint64_t polygons = 0;
  forEachFanOrLooseTriangle(mesh, [&](Triangle) { ++polygons; });

  Expected<detail::TmpFileWriter> out = detail::TmpFileWriter::open(path);
  if (!out) return std::unexpected(out.error());
  out->put("# vtk DataFile Version 3.0\ncontessa surface, units mm\nASCII\nDATASET POLYDATA\n");
  out->put("POINTS ");
  out->putUint(mesh.vertices.size());
  out->put(" float\n");
  for (const Vec3f& v : mesh.vertices) out->putXyzLine(v);
  if (strips > 0) {
    // Size = number of integers in the section: one count per cell plus every id.
    out->put("TRIANGLE_STRIPS ");
    out->putUint(strips);
    out->put(' ');
    out->putUint(strips + stripIds);
    out->put('\n');
    detail::forEachStrip(mesh, [&](std::size_t begin, std::size_t end) {
      out->putUint(end - begin);
      for (std::size_t i = begin; i < end; ++i) {
        out->put(' ');
        out->putUint(mesh.strips[i]);
      }
      out->put('\n');
    });
  }
  if (polygons > 0) {
    out->put("POLYGONS ");
    out->putUint(polygons);
    out->put(' ');
    out->putUint(polygons * 4);
    out->put('\n');
    forEachFanOrLooseTriangle(mesh, [&](Triangle t) {
      out->put("3 ");
      out->putUint(t.a);
      out->put(' ');
      out->putUint(t.b);
      out->put(' ');
      out->putUint(t.c);
      out->put('\n');
    });
  }
  return out->commit();
}

}  // namespace contessa::recon
