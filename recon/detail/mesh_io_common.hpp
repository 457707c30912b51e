// Private helpers of recon/mesh_io.hpp shared by the per-format readers and writers:
// whole-file reading with a size cap, the temporary-file writer, a text tokenizer that counts
// lines, strict number parsing, little/big-endian loads and stores, and error messages.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <type_traits>

#include "platform/error.hpp"
#include "recon/strip_mesh.hpp"

namespace contessa::recon::detail {

// ---- per-format parsers and writers (recon/detail/mesh_io_<format>.cpp) ----
Expected<StripMesh> parsePly(std::string_view data, std::string_view name);
Expected<StripMesh> parseStl(std::string_view data, std::string_view name);
Expected<StripMesh> parseObj(std::string_view data, std::string_view name);
Expected<StripMesh> parseVtk(std::string_view data, std::string_view name);

// ---- errors ----

/// BadInput "<name>: <where>: <what>" (or "<name>: <what>" when `where` is empty).
std::unexpected<Error> badInput(std::string_view name, std::string_view where,
                                std::string_view what);
/// "line N".
std::string lineRef(std::size_t line);
/// "byte offset N".
std::string offsetRef(std::size_t offset);
/// A token from an untrusted file, quoted for a message: at most 40 bytes, non-printable bytes
/// as \xNN.
std::string quoted(std::string_view token);

// ---- files ----

/// Reads the whole file into memory. Io when it cannot be opened or read; BadInput when it is
/// larger than `maxBytes`.
Expected<std::string> readFileCapped(const std::filesystem::path& path, std::uint64_t maxBytes);

/// Checks a mesh before writing: every strip index (but kRestart) and every index of a
/// non-degenerate fan or loose triangle lies in the vertex array, and every vertex is finite.
Expected<void> validateForWrite(const StripMesh& mesh, const std::filesystem::path& path);

/// Buffered output to "<path>.tmp", renamed over `path` by commit(). Move-only. If destroyed
/// without a successful commit() the temporary file is closed and removed.
class TmpFileWriter {
 public:
  /// Creates (truncates) "<path>.tmp". Io on failure.
  static Expected<TmpFileWriter> open(const std::filesystem::path& path);

  TmpFileWriter(TmpFileWriter&& other) noexcept;
  TmpFileWriter& operator=(TmpFileWriter&& other) noexcept;
  TmpFileWriter(const TmpFileWriter&) = delete;
  TmpFileWriter& operator=(const TmpFileWriter&) = delete;
  ~TmpFileWriter();

  void put(std::string_view bytes);
  void put(char c);
  /// Decimal integer.
  void putUint(std::uint64_t value);
  /// Shortest decimal that parses back to exactly `value`.
  void putFloat(float value);
  /// "x y z\n", each as putFloat.
  void putXyzLine(const Vec3f& v);
  /// Raw little-endian bytes of an arithmetic value.
  template <class T>
  void putLe(T value);

  /// Flushes, closes and renames the file into place. Io on any write, close or rename error
  /// (the first one recorded); the temporary file is removed then.
  Expected<void> commit();

 private:
  TmpFileWriter(std::filesystem::path path, std::filesystem::path tmp, std::FILE* file);
  void flush();
  void discard();

  std::filesystem::path path_;
  std::filesystem::path tmp_;
  std::FILE* file_ = nullptr;
  std::string buffer_;
  int writeErrno_ = 0;
};

// ---- byte order ----

template <class T>
using UintOfSize = std::conditional_t<
    sizeof(T) == 1, std::uint8_t,
    std::conditional_t<sizeof(T) == 2, std::uint16_t,
                       std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>>;

/// Loads a T stored little-endian (or big-endian when `bigEndian`) at p; p needs sizeof(T) bytes.
template <class T>
T loadBytes(const char* p, bool bigEndian) {
  using U = UintOfSize<T>;
  U u{};
  std::memcpy(&u, p, sizeof(U));
  if ((std::endian::native == std::endian::big) != bigEndian) u = std::byteswap(u);
  return std::bit_cast<T>(u);
}

template <class T>
void TmpFileWriter::putLe(T value) {
  using U = UintOfSize<T>;
  U u = std::bit_cast<U>(value);
  if constexpr (std::endian::native == std::endian::big) u = std::byteswap(u);
  char bytes[sizeof(U)];
  std::memcpy(bytes, &u, sizeof(U));
  put(std::string_view(bytes, sizeof(U)));
}

// ---- text ----

/// Whitespace for every text format here: space, tab, CR, LF, FF, VT.
constexpr bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}

/// ASCII-only case-insensitive equality.
bool equalsNoCase(std::string_view a, std::string_view b);

/// Splits a line into whitespace-separated tokens: returns the next one (empty at the end) and
/// removes it from `rest`.
std::string_view nextToken(std::string_view& rest);

/// Tokens and lines over a text held in memory, counting lines (1-based). Plain value: copy it
/// to peek ahead.
class TextScanner {
 public:
  explicit TextScanner(std::string_view text) : text_(text) {}

  /// The next whitespace-separated token (may cross lines), or empty at the end of the text.
  std::string_view next();
  /// The next line from the current position, without its line break; false at the end.
  bool nextLine(std::string_view& line);
  /// Line of the last token or line returned.
  [[nodiscard]] std::size_t line() const { return tokenLine_; }
  /// Byte offset of the current position.
  [[nodiscard]] std::size_t position() const { return pos_; }
  /// Bytes left after the current position.
  [[nodiscard]] std::size_t remaining() const { return text_.size() - pos_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t currentLine_ = 1;
  std::size_t tokenLine_ = 1;
};

/// Result of a strict number parse: the whole token must be the number.
enum class NumStatus { Ok, Malformed, NotFinite, OutOfRange };

/// A float written in decimal (an optional leading '+' allowed). NotFinite for nan/inf,
/// OutOfRange for values beyond the float range (tiny values round to zero and are Ok).
NumStatus parseFloat(std::string_view token, float& out);
/// As parseFloat, for double (OutOfRange also for values below the double range).
NumStatus parseDouble(std::string_view token, double& out);
/// A decimal integer that fits int64 (an optional leading '+' allowed).
bool parseInt(std::string_view token, std::int64_t& out);

/// The message part for a bad coordinate token: "'x' is not a number", "... is not finite", "... is
/// out of range".
std::string badNumberText(std::string_view token, NumStatus status);

}  // namespace contessa::recon::detail
