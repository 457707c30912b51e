// PLY reader and writer. Format: Greg Turk, "The PLY Polygon File Format" (1994), header of
// `element`/`property` lines ending in `end_header`, then the elements in header order, as
// whitespace-separated ascii or packed binary (little or big endian) values.
//
// The reader walks every element generically (so unknown elements and properties are skipped
// by their declared types) and keeps only vertex x, y, z and the face index lists. Before any
// allocation, the element counts are checked against the bytes that follow the header: every
// item needs at least a known number of bytes, so a count the file cannot hold is an error.
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "recon/detail/mesh_io_common.hpp"
#include "recon/mesh_io.hpp"

namespace contessa::recon {
namespace detail {
namespace {

enum class PlyType : std::uint8_t { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };
enum class PlyEncoding : std::uint8_t { Ascii, BinaryLittle, BinaryBig };

bool plyTypeFromName(std::string_view s, PlyType& type) {
  struct Entry {
    std::string_view name;
    PlyType type;
  };
  constexpr Entry kTypes[] = {
      {"char", PlyType::Int8},      {"int8", PlyType::Int8},       {"uchar", PlyType::UInt8},
      {"uint8", PlyType::UInt8},    {"short", PlyType::Int16},     {"int16", PlyType::Int16},
      {"ushort", PlyType::UInt16},  {"uint16", PlyType::UInt16},   {"int", PlyType::Int32},
      {"int32", PlyType::Int32},    {"uint", PlyType::UInt32},     {"uint32", PlyType::UInt32},
      {"float", PlyType::Float32},  {"float32", PlyType::Float32}, {"double", PlyType::Float64},
      {"float64", PlyType::Float64}};
  for (const Entry& e : kTypes) {
    if (s == e.name) {
      type = e.type;
      return true;
    }
  }
  return false;
}

std::size_t plyTypeSize(PlyType t) {
  switch (t) {
    case PlyType::Int8:
    case PlyType::UInt8:
      return 1;
    case PlyType::Int16:
    case PlyType::UInt16:
      return 2;
    case PlyType::Int32:
    case PlyType::UInt32:
    case PlyType::Float32:
      return 4;
    case PlyType::Float64:
      return 8;
  }
  return 8;
}

bool isFloatType(PlyType t) { return t == PlyType::Float32 || t == PlyType::Float64; }

// Range of an integer type, for ascii values.
void intRange(PlyType t, std::int64_t& lo, std::int64_t& hi) {
  switch (t) {
    case PlyType::Int8:
      lo = -128, hi = 127;
      return;
    case PlyType::UInt8:
      lo = 0, hi = 255;
      return;
    case PlyType::Int16:
      lo = -32768, hi = 32767;
      return;
    case PlyType::UInt16:
      lo = 0, hi = 65535;
      return;
    case PlyType::Int32:
      lo = std::numeric_limits<std::int32_t>::min(), hi = std::numeric_limits<std::int32_t>::max();
      return;
    default:
      lo = 0, hi = std::numeric_limits<std::uint32_t>::max();
      return;
  }
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::Float32;     // scalar type, or the type of a list's items
  PlyType countType = PlyType::UInt8;  // lists only
  bool isList = false;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::size_t line = 0;
  std::vector<PlyProperty> properties;
};

// Reads the values of the body one at a time, ascii or binary, and words the errors.
class PlyBody {
 public:
  PlyBody(std::string_view data, std::string_view name, PlyEncoding encoding, TextScanner text)
      : data_(data), name_(name), encoding_(encoding), text_(text), pos_(text.position()) {}

  void setItem(const PlyElement& element, std::uint64_t item) {
    element_ = &element;
    item_ = item;
  }
  void setProperty(const PlyProperty& property) { property_ = &property; }

  // "<where>" of the last value read (or of the next one, in binary).
  [[nodiscard]] std::string where() const {
    return encoding_ == PlyEncoding::Ascii ? lineRef(text_.line()) : offsetRef(valueStart_);
  }

  std::unexpected<Error> error(std::string_view what) const {
    std::string full =
        element_->name + " " + std::to_string(item_) + ", property '" + property_->name + "': ";
    full += what;
    return badInput(name_, where(), full);
  }

  // One value of `type`, as double (every PLY type is exact in a double).
  Expected<double> read(PlyType type) {
    if (encoding_ == PlyEncoding::Ascii) {
      const std::string_view token = text_.next();
      if (token.empty()) return error("file ends here (truncated)");
      if (isFloatType(type)) {
        NumStatus status = NumStatus::Ok;
        double value = 0.0;
        if (type == PlyType::Float32) {
          float f = 0.0F;
          status = parseFloat(token, f);
          value = f;
        } else {
          status = parseDouble(token, value);
        }
        if (status != NumStatus::Ok) return error(badNumberText(token, status));
        return value;
      }
      std::int64_t value = 0;
      std::int64_t lo = 0;
      std::int64_t hi = 0;
      intRange(type, lo, hi);
      if (!parseInt(token, value)) return error(quoted(token) + " is not an integer");
      if (value < lo || value > hi) {
        return error(quoted(token) + " does not fit the declared type");
      }
      return static_cast<double>(value);
    }
    const std::size_t size = plyTypeSize(type);
    valueStart_ = pos_;
    if (data_.size() - pos_ < size) {
      return error("file ends here (truncated): needs " + std::to_string(size) + " bytes, " +
                   std::to_string(data_.size() - pos_) + " left");
    }
    const char* p = data_.data() + pos_;
    pos_ += size;
    const bool big = encoding_ == PlyEncoding::BinaryBig;
    switch (type) {
      case PlyType::Int8:
        return loadBytes<std::int8_t>(p, big);
      case PlyType::UInt8:
        return loadBytes<std::uint8_t>(p, big);
      case PlyType::Int16:
        return loadBytes<std::int16_t>(p, big);
      case PlyType::UInt16:
        return loadBytes<std::uint16_t>(p, big);
      case PlyType::Int32:
        return loadBytes<std::int32_t>(p, big);
      case PlyType::UInt32:
        return loadBytes<std::uint32_t>(p, big);
      case PlyType::Float32:
        return loadBytes<float>(p, big);
      case PlyType::Float64:
        return loadBytes<double>(p, big);
    }
    return 0.0;
  }

  // Skips `count` values of `type` without interpreting them.
  Expected<void> skip(PlyType type, std::uint64_t count) {
    if (encoding_ == PlyEncoding::Ascii) {
      for (std::uint64_t k = 0; k < count; ++k) {
        if (text_.next().empty()) return error("file ends here (truncated)");
      }
      return {};
    }
    valueStart_ = pos_;
    const std::uint64_t left = data_.size() - pos_;
    if (count > left / plyTypeSize(type)) {
      return error("file ends here (truncated): needs " + std::to_string(count) + " values of " +
                   std::to_string(plyTypeSize(type)) + " bytes, " + std::to_string(left) +
                   " bytes left");
    }
    pos_ += static_cast<std::size_t>(count * plyTypeSize(type));
    return {};
  }

 private:
  std::string_view data_;
  std::string_view name_;
  PlyEncoding encoding_;
  TextScanner text_;
  std::size_t pos_ = 0;         // binary read position
  std::size_t valueStart_ = 0;  // binary offset of the last value
  const PlyElement* element_ = nullptr;
  const PlyProperty* property_ = nullptr;
  std::uint64_t item_ = 0;
};

const PlyProperty* findProperty(const PlyElement& e, std::string_view name) {
  for (const PlyProperty& p : e.properties) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

}  // namespace

Expected<StripMesh> parsePly(std::string_view data, std::string_view name) {
  TextScanner text(data);
  std::string_view line;
  if (!text.nextLine(line) || line != "ply") {
    return badInput(name, lineRef(1), "not a PLY file (the first line must be 'ply')");
  }
  bool haveFormat = false;
  bool haveEnd = false;
  PlyEncoding encoding = PlyEncoding::Ascii;
  std::vector<PlyElement> elements;
  while (!haveEnd && text.nextLine(line)) {
    const std::string where = lineRef(text.line());
    std::string_view rest = line;
    const std::string_view keyword = nextToken(rest);
    if (keyword.empty() || keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "end_header") {
      haveEnd = true;
    } else if (keyword == "format") {
      const std::string_view kind = nextToken(rest);
      if (kind == "ascii") {
        encoding = PlyEncoding::Ascii;
      } else if (kind == "binary_little_endian") {
        encoding = PlyEncoding::BinaryLittle;
      } else if (kind == "binary_big_endian") {
        encoding = PlyEncoding::BinaryBig;
      } else {
        return badInput(name, where, "unknown format " + quoted(kind));
      }
      haveFormat = true;
    } else if (keyword == "element") {
      PlyElement e;
      e.name = std::string(nextToken(rest));
      std::int64_t count = -1;
      const std::string_view countText = nextToken(rest);
      if (e.name.empty() || !parseInt(countText, count) || count < 0) {
        return badInput(name, where, "bad element line (expected 'element NAME COUNT')");
      }
      e.count = static_cast<std::uint64_t>(count);
      e.line = text.line();
      elements.push_back(std::move(e));
    } else if (keyword == "property") {
      if (elements.empty()) return badInput(name, where, "property before any element");
      PlyProperty p;
      std::string_view type = nextToken(rest);
      if (type == "list") {
        p.isList = true;
        const std::string_view countType = nextToken(rest);
        if (!plyTypeFromName(countType, p.countType) || isFloatType(p.countType)) {
          return badInput(name, where, "bad list count type " + quoted(countType));
        }
        type = nextToken(rest);
      }
      if (!plyTypeFromName(type, p.type)) {
        return badInput(name, where, "unknown property type " + quoted(type));
      }
      p.name = std::string(nextToken(rest));
      if (p.name.empty()) return badInput(name, where, "property without a name");
      elements.back().properties.push_back(std::move(p));
    } else {
      return badInput(name, where, "unexpected header line starting with " + quoted(keyword));
    }
  }
  if (!haveEnd) return badInput(name, "", "file ends inside the header (no 'end_header')");
  if (!haveFormat) return badInput(name, "", "header has no 'format' line");

  // Find the elements we keep and check their properties.
  const PlyElement* vertexElement = nullptr;
  const PlyElement* faceElement = nullptr;
  const PlyProperty* faceList = nullptr;
  const PlyProperty* xyz[3] = {nullptr, nullptr, nullptr};
  for (const PlyElement& e : elements) {
    const std::string where = lineRef(e.line);
    if (e.name == "vertex") {
      if (vertexElement != nullptr) return badInput(name, where, "second 'vertex' element");
      vertexElement = &e;
      constexpr std::string_view kAxes[3] = {"x", "y", "z"};
      for (int a = 0; a < 3; ++a) {
        xyz[a] = findProperty(e, kAxes[a]);
        if (xyz[a] == nullptr || xyz[a]->isList || !isFloatType(xyz[a]->type)) {
          return badInput(
              name, where,
              "vertex element needs a float or double property '" + std::string(kAxes[a]) + "'");
        }
      }
      if (e.count >= kRestart) {
        return badInput(name, where, "too many vertices (" + std::to_string(e.count) + ")");
      }
    } else if (e.name == "face") {
      if (faceElement != nullptr) return badInput(name, where, "second 'face' element");
      faceElement = &e;
      faceList = findProperty(e, "vertex_indices");
      if (faceList == nullptr) faceList = findProperty(e, "vertex_index");
      if (faceList == nullptr || !faceList->isList || isFloatType(faceList->type)) {
        return badInput(name, where, "face element needs an integer list 'vertex_indices'");
      }
    }
  }
  if (vertexElement == nullptr) return badInput(name, "", "header declares no 'vertex' element");

  // Every item needs some minimum number of bytes: check each count against what is left
  // before allocating anything (a face needs its count and 3 indices).
  const bool isAscii = encoding == PlyEncoding::Ascii;
  std::uint64_t left =
      text.remaining() + (isAscii ? 1 : 0);  // the last ascii value may end the file
  for (const PlyElement& e : elements) {
    std::uint64_t minBytes = 0;
    for (const PlyProperty& p : e.properties) {
      if (isAscii) {
        minBytes += &p == faceList ? 8 : 2;
      } else if (p.isList) {
        minBytes += plyTypeSize(p.countType) + (&p == faceList ? 3 * plyTypeSize(p.type) : 0);
      } else {
        minBytes += plyTypeSize(p.type);
      }
    }
    if (minBytes == 0) continue;
    if (e.count > left / minBytes) {
      return badInput(name, lineRef(e.line),
                      "element '" + e.name + "' declares " + std::to_string(e.count) +
                          " items of at least " + std::to_string(minBytes) + " bytes, but only " +
                          std::to_string(text.remaining()) +
                          " bytes follow the header (truncated, or a wrong count)");
    }
    left -= e.count * minBytes;
  }

  StripMesh mesh;
  const auto vertexCount = static_cast<std::uint32_t>(vertexElement->count);
  mesh.vertices.reserve(vertexCount);
  if (faceElement != nullptr)
    mesh.triangles.reserve(static_cast<std::size_t>(faceElement->count) * 3);
  PlyBody body(data, name, encoding, text);
  for (const PlyElement& e : elements) {
    if (e.properties.empty()) continue;
    const bool isVertex = &e == vertexElement;
    for (std::uint64_t item = 0; item < e.count; ++item) {
      body.setItem(e, item);
      float coords[3] = {0.0F, 0.0F, 0.0F};
      for (const PlyProperty& p : e.properties) {
        body.setProperty(p);
        if (p.isList) {
          const Expected<double> count = body.read(p.countType);
          if (!count) return std::unexpected(count.error());
          if (*count < 0) return body.error("negative list length");
          const auto n = static_cast<std::uint64_t>(*count);
          if (&p != faceList) {
            if (Expected<void> r = body.skip(p.type, n); !r) return std::unexpected(r.error());
            continue;
          }
          if (n < 3)
            return body.error("a face needs at least 3 vertices, this one has " +
                              std::to_string(n));
          // Fan-triangulate the polygon as it streams in: (v0, v[k-1], v[k]).
          std::uint32_t first = 0;
          std::uint32_t prev = 0;
          for (std::uint64_t k = 0; k < n; ++k) {
            const Expected<double> index = body.read(p.type);
            if (!index) return std::unexpected(index.error());
            if (*index < 0 || *index >= static_cast<double>(vertexCount)) {
              return body.error("vertex index " +
                                std::to_string(static_cast<std::int64_t>(*index)) +
                                " is out of range (" + std::to_string(vertexCount) + " vertices)");
            }
            const auto i = static_cast<std::uint32_t>(*index);
            if (k == 0) {
              first = i;
            } else if (k >= 2) {
              mesh.triangles.insert(mesh.triangles.end(), {first, prev, i});
            }
            prev = i;
          }
        } else if (isVertex && (&p == xyz[0] || &p == xyz[1] || &p == xyz[2])) {
          const Expected<double> value = body.read(p.type);
          if (!value) return std::unexpected(value.error());
          const auto f = static_cast<float>(*value);
          if (!std::isfinite(f)) {
            return body.error(std::isfinite(*value) ? "coordinate is out of the float range"
                                                    : "coordinate is not finite");
          }
          coords[&p == xyz[0] ? 0 : (&p == xyz[1] ? 1 : 2)] = f;
        } else if (Expected<void> r = body.skip(p.type, 1); !r) {
          return std::unexpected(r.error());
        }
      }
      if (isVertex) mesh.vertices.push_back({coords[0], coords[1], coords[2]});
    }
  }
  return mesh;
}

}  // namespace detail

Expected<void> writePly(const StripMesh& mesh, const std::filesystem::path& path) {
  if (Expected<void> ok = detail::validateForWrite(mesh, path); !ok) return ok;
  if (mesh.vertices.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    return fail(ErrorCode::Unsupported, path.string() + ": " +
                                            std::to_string(mesh.vertices.size()) +
                                            " vertices do not fit PLY 'int' indices");
  }
  const std::size_t faces = triangleCount(mesh);
  Expected<detail::TmpFileWriter> out = detail::TmpFileWriter::open(path);
  if (!out) return std::unexpected(out.error());
  out->put("ply\nformat binary_little_endian 1.0\ncomment contessa surface, units mm\n");
  out->put("element vertex ");
  out->putUint(mesh.vertices.size());
  out->put("\nproperty float x\nproperty float y\nproperty float z\nelement face ");
  out->putUint(faces);
  out->put("\nproperty list uchar int vertex_indices\nend_header\n");
  for (const Vec3f& v : mesh.vertices) {
    out->putLe(v.x);
    out->putLe(v.y);
    out->putLe(v.z);
  }
  forEachTriangle(mesh, [&](Triangle t) {
    out->putLe(std::uint8_t{3});
    out->putLe(static_cast<std::int32_t>(t.a));
    out->putLe(static_cast<std::int32_t>(t.b));
    out->putLe(static_cast<std::int32_t>(t.c));
  });
  return out->commit();
}

}  // namespace contessa::recon
