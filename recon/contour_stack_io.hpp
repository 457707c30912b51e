// contessa::recon — the contour stack file (.json), DESIGN.md "Formats":
//   {"format":"contessa-contours","version":1,"units":"mm",
//    "slices":[{"z":<mm>,"contours":[{"points":[[x,y],...]}, ...]}, ...]}
// Contours are closed (last point not repeated), any orientation. Slices sorted by z.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "platform/error.hpp"
#include "recon/geometry.hpp"

namespace contessa::recon {

/// Parses and validates a contour stack from memory. `sourceName` (usually the path) starts
/// every error message, followed by the slice, contour and point index at fault. Rejects:
/// malformed JSON (with byte offset), wrong format/version/units, an empty stack, slices out
/// of order or at the same z, non-finite or absurd coordinates, contours with fewer than 3
/// distinct points, zero area or self-crossings. Repeated consecutive points are dropped with a
/// warning appended to `warnings` (when non-null). Safe on any input (fuzz target); reentrant.
[[nodiscard]] Expected<ContourStack> parseContourStack(std::string_view json,
                                                       std::string_view sourceName,
                                                       std::vector<std::string>* warnings);

/// Reads a file (at most 1 GiB) and parses it as above. ErrorCode::Io when it cannot be read.
[[nodiscard]] Expected<ContourStack> readContourStack(const std::filesystem::path& path,
                                                      std::vector<std::string>* warnings);

/// Checks a stack built in memory with the same rules as the reader (and cleans repeated
/// points). `sourceName` prefixes messages.
[[nodiscard]] Expected<void> validateContourStack(ContourStack& stack, std::string_view sourceName,
                                                  std::vector<std::string>* warnings);

/// Serialises a stack (shortest round-trip decimal numbers, one contour per line).
[[nodiscard]] std::string contourStackToJson(const ContourStack& stack);

/// Writes the stack to `path` (via a temporary file renamed into place).
[[nodiscard]] Expected<void> writeContourStack(const ContourStack& stack,
                                               const std::filesystem::path& path);

}  // namespace contessa::recon
