// contessa::platform — minimal logging to stderr. Not for real-time threads
// (it formats and writes); those count events and report them later.
#pragma once

#include <string_view>

namespace contessa::log {

/// Writes "contessa: warning: <message>\n" to stderr. Thread-safe (one write call).
void warn(std::string_view message);

/// Writes "contessa: <message>\n" to stderr. Thread-safe (one write call).
void info(std::string_view message);

/// Silences info() (warnings still print); for tests and --quiet. Call before threads start.
void setQuiet(bool quiet);

}  // namespace contessa::log
