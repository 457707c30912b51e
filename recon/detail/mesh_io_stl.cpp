// STL reader and writer. Format: 3D Systems, "StereoLithography Interface Specification"
// (1989). Binary: 80-byte header, uint32 little-endian triangle count, then per triangle
// 12 floats (normal, three vertices) and a uint16 attribute, 50 bytes. ASCII:
// `solid NAME` (`facet normal nx ny nz` `outer loop` 3x`vertex x y z` `endloop` `endfacet`)*
// `endsolid NAME`.
//
// STL stores a triangle soup; the reader merges vertices with bit-identical coordinates (after
// folding -0 into +0) through a hash map so the result is indexed. Binary is told from ASCII by
// the size the count implies (many binary files start their header with "solid" too).
#include <cmath>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "recon/detail/mesh_io_common.hpp"
#include "recon/mesh_io.hpp"

namespace contessa::recon {
namespace detail {
namespace {

constexpr std::size_t kHeaderBytes = 80;
constexpr std::size_t kPrefixBytes = kHeaderBytes + 4;
constexpr std::size_t kTriangleBytes = 50;

struct VertexKey {
  std::uint32_t x = 0;
  std::uint32_t y = 0;
  std::uint32_t z = 0;
  friend constexpr bool operator==(const VertexKey&, const VertexKey&) = default;
};

struct VertexKeyHash {
  std::size_t operator()(const VertexKey& k) const {
    std::uint64_t h = 0x9E3779B97F4A7C15ULL;
    for (const std::uint32_t v : {k.x, k.y, k.z}) {
      h ^= v + 0x9E3779B97F4A7C15ULL + (h << 6U) + (h >> 2U);
      h *= 0xBF58476D1CE4E5B9ULL;
    }
    return static_cast<std::size_t>(h ^ (h >> 31U));
  }
};

// Builds the indexed mesh from a stream of triangle corners.
class VertexMerger {
 public:
  explicit VertexMerger(std::size_t expectedTriangles) {
    index_.reserve(expectedTriangles);
    mesh_.vertices.reserve(expectedTriangles);
    mesh_.triangles.reserve(expectedTriangles * 3);
  }
  void add(Vec3f v) {
    v = {v.x + 0.0F, v.y + 0.0F, v.z + 0.0F};  // -0 + 0 == +0: one key for both zeros
    const VertexKey key{std::bit_cast<std::uint32_t>(v.x), std::bit_cast<std::uint32_t>(v.y),
                        std::bit_cast<std::uint32_t>(v.z)};
    const auto [it, isNew] =
        index_.try_emplace(key, static_cast<std::uint32_t>(mesh_.vertices.size()));
    if (isNew) mesh_.vertices.push_back(v);
    mesh_.triangles.push_back(it->second);
  }
  StripMesh take() { return std::move(mesh_); }

 private:
  std::unordered_map<VertexKey, std::uint32_t, VertexKeyHash> index_;
  StripMesh mesh_;
};

Expected<StripMesh> parseBinary(std::string_view data, std::string_view name) {
  if (data.size() < kPrefixBytes) {
    return badInput(name, "",
                    "file is " + std::to_string(data.size()) +
                        " bytes, shorter than the 84-byte binary STL header");
  }
  const auto count = loadBytes<std::uint32_t>(data.data() + kHeaderBytes, false);
  const std::size_t room = (data.size() - kPrefixBytes) / kTriangleBytes;
  if (count > room) {
    return badInput(name, offsetRef(kHeaderBytes),
                    "triangle count " + std::to_string(count) + " needs " +
                        std::to_string(kPrefixBytes + std::uint64_t{count} * kTriangleBytes) +
                        " bytes, but the file has " + std::to_string(data.size()));
  }
  VertexMerger merger(count);
  for (std::size_t t = 0; t < count; ++t) {
    const std::size_t base = kPrefixBytes + t * kTriangleBytes;
    for (std::size_t corner = 0; corner < 3; ++corner) {
      float c[3];
      for (std::size_t a = 0; a < 3; ++a) {
        const std::size_t offset = base + 12 + corner * 12 + a * 4;
        c[a] = loadBytes<float>(data.data() + offset, false);
        if (!std::isfinite(c[a])) {
          return badInput(name, offsetRef(offset),
                          "triangle " + std::to_string(t) + ": coordinate is not finite");
        }
      }
      merger.add({c[0], c[1], c[2]});
    }
  }
  return merger.take();
}

Expected<StripMesh> parseAscii(std::string_view data, std::string_view name) {
  TextScanner text(data);
  // Checks that the next token is `word` (case-insensitive).
  const auto expect = [&](std::string_view word) -> Expected<void> {
    const std::string_view token = text.next();
    if (token.empty()) {
      return badInput(name, lineRef(text.line()),
                      "file ends where '" + std::string(word) + "' was expected (truncated)");
    }
    if (!equalsNoCase(token, word)) {
      return badInput(name, lineRef(text.line()),
                      "expected '" + std::string(word) + "', found " + quoted(token));
    }
    return {};
  };
  std::string_view rest;
  // Each triangle takes far more than 64 bytes; reserve from that bound.
  VertexMerger merger(data.size() / 64);
  bool inSolid = false;
  std::size_t facet = 0;
  while (true) {
    const std::string_view keyword = text.next();
    if (keyword.empty()) break;
    const std::string where = lineRef(text.line());
    if (!inSolid) {
      if (!equalsNoCase(keyword, "solid")) {
        return badInput(name, where, "expected 'solid', found " + quoted(keyword));
      }
      text.nextLine(rest);  // the solid's name
      inSolid = true;
    } else if (equalsNoCase(keyword, "endsolid")) {
      text.nextLine(rest);
      inSolid = false;
    } else if (equalsNoCase(keyword, "facet")) {
      if (Expected<void> r = expect("normal"); !r) return std::unexpected(r.error());
      for (int a = 0; a < 3; ++a) {  // the stored normal: must be a number, may be anything
        const std::string_view token = text.next();
        double ignored = 0.0;
        if (parseDouble(token, ignored) == NumStatus::Malformed) {
          return badInput(name, lineRef(text.line()),
                          "facet " + std::to_string(facet) + ": normal " +
                              badNumberText(token, NumStatus::Malformed));
        }
      }
      if (Expected<void> r = expect("outer"); !r) return std::unexpected(r.error());
      if (Expected<void> r = expect("loop"); !r) return std::unexpected(r.error());
      for (int corner = 0; corner < 3; ++corner) {
        if (Expected<void> r = expect("vertex"); !r) return std::unexpected(r.error());
        float c[3];
        for (float& value : c) {
          const std::string_view token = text.next();
          const NumStatus status = parseFloat(token, value);
          if (status != NumStatus::Ok) {
            return badInput(name, lineRef(text.line()),
                            "facet " + std::to_string(facet) + ": vertex coordinate " +
                                badNumberText(token, status));
          }
        }
        merger.add({c[0], c[1], c[2]});
      }
      if (Expected<void> r = expect("endloop"); !r) return std::unexpected(r.error());
      if (Expected<void> r = expect("endfacet"); !r) return std::unexpected(r.error());
      ++facet;
    } else {
      return badInput(name, where, "expected 'facet' or 'endsolid', found " + quoted(keyword));
    }
  }
  if (inSolid) return badInput(name, "", "file ends before 'endsolid' (truncated)");
  return merger.take();
}

bool looksAscii(std::string_view data) {
  std::size_t i = 0;
  while (i < data.size() && isSpace(data[i])) ++i;
  if (data.size() - i < 5 || !equalsNoCase(data.substr(i, 5), "solid")) return false;
  // A binary header may start with "solid" as well: look for the first keyword after the name.
  TextScanner text(data.substr(i));
  std::string_view line;
  text.next();
  text.nextLine(line);
  const std::string_view next = text.next();
  return equalsNoCase(next, "facet") || equalsNoCase(next, "endsolid");
}

}  // namespace

Expected<StripMesh> parseStl(std::string_view data, std::string_view name) {
  if (data.size() >= kPrefixBytes) {
    const auto count = loadBytes<std::uint32_t>(data.data() + kHeaderBytes, false);
    if (kPrefixBytes + std::uint64_t{count} * kTriangleBytes == data.size()) {
      return parseBinary(data, name);
    }
  }
  return looksAscii(data) ? parseAscii(data, name) : parseBinary(data, name);
}

}  // namespace detail

Expected<void> writeStl(const StripMesh& mesh, const std::filesystem::path& path) {
  if (Expected<void> ok = detail::validateForWrite(mesh, path); !ok) return ok;
  const std::size_t count = triangleCount(mesh);
  if (count > 0xFFFFFFFFU) {
    return fail(ErrorCode::Unsupported,
                path.string() + ": " + std::to_string(count) + " triangles do not fit binary STL");
  }
  Expected<detail::TmpFileWriter> out = detail::TmpFileWriter::open(path);
  if (!out) return std::unexpected(out.error());
  // The header must not start with "solid" (readers would take the file for ASCII).
  std::string header = "contessa binary STL surface, units mm";
  header.resize(detail::kHeaderBytes, '\0');
  out->put(header);
  out->putLe(static_cast<std::uint32_t>(count));
  const auto& v = mesh.vertices;
  forEachTriangle(mesh, [&](Triangle t) {
    const Vec3 a = toVec3(v[t.a]);
    const Vec3 b = toVec3(v[t.b]);
    const Vec3 c = toVec3(v[t.c]);
    // Counter-clockwise seen from outside: (b-a) x (c-a) points outward.
    Vec3 n = cross(b - a, c - a);
    const double len = length(n);
    n = len > 0.0 ? n * (1.0 / len) : Vec3{};
    for (const Vec3f p : {toVec3f(n), v[t.a], v[t.b], v[t.c]}) {
      out->putLe(p.x);
      out->putLe(p.y);
      out->putLe(p.z);
    }
    out->putLe(std::uint16_t{0});
  });
  return out->commit();
}

}  // namespace contessa::recon
