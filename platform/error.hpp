// contessa::platform — the error type every file, device and OS boundary returns.
#pragma once

#include <expected>
#include <string>
#include <string_view>

namespace contessa {

/// What kind of failure an Error is. The command line maps these to exit codes
/// (DESIGN.md: 2 bad input, 3 device error).
enum class ErrorCode {
  BadInput,     ///< malformed or out-of-range data (file, contour, packet); exit 2
  Io,           ///< the OS refused a read/write/open; exit 2 (the input could not be had)
  Device,       ///< a device failed or vanished; exit 3
  Unsupported,  ///< valid but not handled by this build; exit 2
};

/// A failure with a human message that already carries its context
/// (file, byte offset, slice/contour/point index, device path).
/// Value type; cheap to move. Thread rules: none (plain data).
struct Error {
  ErrorCode code = ErrorCode::BadInput;
  std::string message;

  /// Returns a copy whose message is "<context>: <message>" (context first, like a path).
  [[nodiscard]] Error withContext(std::string_view context) const;
};

/// Shorthand for functions that return a value or an Error.
template <class T>
using Expected = std::expected<T, Error>;

/// Builds the unexpected value for `return fail(...)`.
[[nodiscard]] inline std::unexpected<Error> fail(ErrorCode code, std::string message) {
  return std::unexpected<Error>(Error{code, std::move(message)});
}

/// Exit code for an error, as DESIGN.md's command line specifies.
[[nodiscard]] int exitCodeFor(const Error& error);

}  // namespace contessa
