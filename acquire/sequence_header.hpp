// contessa::acquire — the header of a PLUS sequence metafile (FORMATS.md): parsed lines,
// then the typed geometry of the pixel data.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "platform/error.hpp"
#include "platform/mat4.hpp"

namespace contessa::acquire {

/// One `Key = Value` line as written (key and value trimmed), with its 1-based line number.
struct HeaderLine {
  std::string key;
  std::string value;
  std::size_t line = 0;
};

/// The header split into global keys and per-frame fields. Plain data.
struct SequenceHeader {
  std::vector<HeaderLine>
      globals;  ///< in file order; a repeated key keeps its last value in find()
  std::map<std::uint64_t, std::vector<HeaderLine>> frameFields;  ///< frame index -> its fields
  std::uint64_t headerBytes = 0;  ///< bytes up to and including the ElementDataFile line
  std::vector<std::string> warnings;

  /// The last global with this key (case-insensitive), if any.
  [[nodiscard]] const HeaderLine* find(std::string_view key) const;
  /// The field `name` (case-insensitive) of frame `index`, if any.
  [[nodiscard]] const HeaderLine* frameField(std::uint64_t index, std::string_view name) const;
};

/// Element types of MetaIO.
enum class ElementType { UChar, Char, UShort, Short, UInt, Int, Float, Double };

/// The typed meaning of the global keys. Plain data.
struct SequenceLayout {
  int width = 0;
  int height = 0;
  std::uint64_t frames = 0;
  int channels = 1;
  ElementType elementType = ElementType::UChar;
  int bytesPerElement = 1;
  bool isBigEndian = false;
  bool isCompressed = false;
  std::optional<std::uint64_t> compressedBytes;  ///< CompressedDataSize
  bool isLocal = true;                           ///< ElementDataFile = LOCAL
  std::string dataFile;  ///< otherwise: the file name (relative to the header's folder)
  double spacingMm[3] = {1.0, 1.0, 1.0};  ///< ElementSpacing
  std::string defaultTransformName;       ///< DefaultFrameTransformName, may be empty

  [[nodiscard]] std::uint64_t frameBytes() const {
    return static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height) *
           static_cast<std::uint64_t>(channels) * static_cast<std::uint64_t>(bytesPerElement);
  }
};

/// Parses the header at the start of `bytes` (the whole .mhd, or the start of an .mha up to
/// and past its ElementDataFile line). `name` (a path) prefixes every message.
/// Tolerated with a warning, as PLUS does: repeated keys, lines without '=', per-frame fields
/// of frames beyond DimSize. Errors (BadInput): no ObjectType/ElementDataFile line, a
/// Seq_Frame key without an index. Reentrant.
[[nodiscard]] Expected<SequenceHeader> parseSequenceHeader(std::string_view bytes,
                                                           std::string_view name);

/// The pixel layout the header describes. Errors: BadInput (missing or non-numeric DimSize,
/// unknown ElementType, sizes that do not fit), Unsupported (NDims other than 3, channels
/// other than 1 or 3, ElementDataFile lists or patterns). Reentrant.
[[nodiscard]] Expected<SequenceLayout> layoutOf(const SequenceHeader& header,
                                                std::string_view name);

/// Parses one finite number (a Timestamp, say); nothing unless the whole text is one.
[[nodiscard]] std::optional<double> parseNumber(std::string_view text);

/// Parses 16 whitespace-separated numbers (a row-major 4x4 transform); nothing when there are
/// not exactly 16 finite numbers.
[[nodiscard]] std::optional<Mat4> parseMatrix16(std::string_view text);

}  // namespace contessa::acquire
