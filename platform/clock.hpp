// contessa::platform — the steady clock every stage measures with.
#pragma once

#include <chrono>
#include <cstdint>

namespace contessa {

/// Monotonic time in nanoseconds (CLOCK_MONOTONIC via steady_clock). Any thread; no allocation.
[[nodiscard]] inline std::int64_t steadyNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace contessa
