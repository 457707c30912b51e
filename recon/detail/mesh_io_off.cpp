// OFF reader (recon/mesh_io_off.hpp). Format: Geomview manual, "OFF files", ASCII form.
//
// Method: line-based rather than token-based. The grammar is a token stream, but the optional
// per-vertex normals/colours/texture coordinates and per-face colours make the number of
// tokens per record depend on header letters and, for colours, on the writer (3 or 4
// components); real files put one record per line, so each vertex is "the first 3 numbers
// of the next content line" and each face "a count and that many indices, then anything".
// Counts are checked against the bytes left before anything is reserved, so a header claiming
// billions of records costs nothing and fails at the first missing line.
#include <cstdint>
#include <string>
#include <vector>

#include "recon/detail/mesh_io_common.hpp"
#include "recon/mesh_io.hpp"
#include "recon/mesh_io_off.hpp"

namespace contessa::recon {
namespace {

// Lines without comments; blank ones skipped. Plain value over the borrowed text.
class ContentLines {
 public:
  explicit ContentLines(std::string_view text) : text_(text) {}

  // The next line with a token (its comment removed), or false at the end of the text.
  bool next(std::string_view& line) {
    std::string_view raw;
    while (text_.nextLine(raw)) {
      raw = raw.substr(0, raw.find('#'));
      std::string_view probe = raw;
      if (!detail::nextToken(probe).empty()) {
        line = raw;
        return true;
      }
    }
    return false;
  }
  [[nodiscard]] std::size_t line() const { return text_.line(); }
  [[nodiscard]] std::size_t remaining() const { return text_.remaining(); }

 private:
  detail::TextScanner text_;
};

// Header keywords: [ST][C][N][4][n]OFF (Geomview). 4 and n change the vertex dimension.
bool isOffKeyword(std::string_view k, bool& isSupported) {
  if (k.size() < 3 || k.substr(k.size() - 3) != "OFF") return false;
  std::string_view prefix = k.substr(0, k.size() - 3);
  if (prefix.starts_with("ST")) prefix.remove_prefix(2);
  if (prefix.starts_with("C")) prefix.remove_prefix(1);
  if (prefix.starts_with("N")) prefix.remove_prefix(1);
  isSupported = prefix.empty();
  if (prefix.starts_with("4")) prefix.remove_prefix(1);
  if (prefix.starts_with("n")) prefix.remove_prefix(1);
  return prefix.empty();
}

std::string count(std::uint64_t n, const char* what) { return std::to_string(n) + " " + what; }

}  // namespace

Expected<StripMesh> parseOff(std::string_view data, std::string_view name) {
  using detail::badInput;
  using detail::lineRef;
  ContentLines lines(data);
  std::string_view line;
  if (!lines.next(line)) return badInput(name, "", "empty file, expected the keyword 'OFF'");
  std::string_view rest = line;
  const std::string_view keyword = detail::nextToken(rest);
  bool isSupported = false;
  if (!isOffKeyword(keyword, isSupported)) {
    return badInput(name, lineRef(lines.line()),
                    "expected the keyword 'OFF', found " + detail::quoted(keyword));
  }
  if (!isSupported) {
    return fail(ErrorCode::Unsupported, std::string(name) + ": " + lineRef(lines.line()) + ": " +
                                            detail::quoted(keyword) +
                                            " (4D or n-dimensional OFF) is not supported");
  }
  std::string_view countsLine = rest;
  {
    std::string_view probe = rest;
    const std::string_view first = detail::nextToken(probe);
    if (first == "BINARY") {
      return fail(ErrorCode::Unsupported, std::string(name) + ": " + lineRef(lines.line()) +
                                              ": binary OFF is not supported");
    }
    if (first.empty() && !lines.next(countsLine)) {
      return badInput(name, lineRef(lines.line()), "file ends before the vertex and face counts");
    }
  }
  std::int64_t counts[3] = {0, 0, 0};
  std::size_t nCounts = 0;
  for (std::string_view t = detail::nextToken(countsLine); !t.empty();
       t = detail::nextToken(countsLine)) {
    if (nCounts == 3 || !detail::parseInt(t, counts[nCounts]) || counts[nCounts] < 0) {
      return badInput(name, lineRef(lines.line()),
                      "expected 'NVertices NFaces [NEdges]' (non-negative integers), found " +
                          detail::quoted(t));
    }
    ++nCounts;
  }
  if (nCounts < 2)
    return badInput(name, lineRef(lines.line()), "expected 'NVertices NFaces [NEdges]'");
  const auto nVertices = static_cast<std::uint64_t>(counts[0]);
  const auto nFaces = static_cast<std::uint64_t>(counts[1]);
  if (nVertices >= kRestart) {
    return badInput(name, lineRef(lines.line()),
                    "too many vertices (" + std::to_string(nVertices) + ")");
  }
  // Each record takes at least 2 bytes ("0\n"): larger counts cannot be in the file.
  const std::uint64_t maxRecords = lines.remaining() / 2 + 1;
  if (nVertices > maxRecords || nFaces > maxRecords || nVertices + nFaces > maxRecords) {
    return badInput(name, lineRef(lines.line()),
                    count(nVertices, "vertices and ") + count(nFaces, "faces") +
                        " cannot fit in the " + count(lines.remaining(), "bytes left"));
  }

  StripMesh mesh;
  mesh.vertices.reserve(static_cast<std::size_t>(nVertices));
  for (std::uint64_t v = 0; v < nVertices; ++v) {
    if (!lines.next(line)) {
      return badInput(name, lineRef(lines.line()),
                      "the file ends after " + count(v, "of ") + count(nVertices, "vertices"));
    }
    float c[3];
    for (float& value : c) {
      const std::string_view token = detail::nextToken(line);
      if (token.empty()) return badInput(name, lineRef(lines.line()), "vertex needs 3 coordinates");
      const detail::NumStatus status = detail::parseFloat(token, value);
      if (status != detail::NumStatus::Ok) {
        return badInput(name, lineRef(lines.line()),
                        "vertex coordinate " + detail::badNumberText(token, status));
      }
    }
    mesh.vertices.push_back({c[0], c[1], c[2]});
  }
  mesh.triangles.reserve(static_cast<std::size_t>(nFaces) * 3);
  for (std::uint64_t f = 0; f < nFaces; ++f) {
    if (!lines.next(line)) {
      return badInput(name, lineRef(lines.line()),
                      "the file ends after " + count(f, "of ") + count(nFaces, "faces"));
    }
    const std::string_view sizeToken = detail::nextToken(line);
    std::int64_t n = 0;
    if (!detail::parseInt(sizeToken, n) || n < 3) {
      return badInput(
          name, lineRef(lines.line()),
          "a face starts with its vertex count (at least 3), found " + detail::quoted(sizeToken));
    }
    std::uint32_t first = 0, prev = 0;
    for (std::int64_t k = 0; k < n; ++k) {
      const std::string_view token = detail::nextToken(line);
      std::int64_t index = 0;
      if (token.empty()) {
        return badInput(
            name, lineRef(lines.line()),
            "face has " + std::to_string(k) + " of its " + std::to_string(n) + " indices");
      }
      if (!detail::parseInt(token, index) || index < 0 ||
          static_cast<std::uint64_t>(index) >= nVertices) {
        return badInput(name, lineRef(lines.line()),
                        "face index " + detail::quoted(token) + " is not in [0, " +
                            std::to_string(nVertices) + ")");
      }
      const auto i = static_cast<std::uint32_t>(index);
      if (k == 0) {
        first = i;
      } else if (k >= 2) {  // fan: (v0, v[k-1], v[k])
        mesh.triangles.insert(mesh.triangles.end(), {first, prev, i});
      }
      prev = i;
    }
  }
  return mesh;
}

Expected<StripMesh> readOff(const std::filesystem::path& path) {
  Expected<std::string> bytes = detail::readFileCapped(path, kMaxMeshFileBytes);
  if (!bytes) return std::unexpected(bytes.error());
  return parseOff(*bytes, path.string());
}

}  // namespace contessa::recon
