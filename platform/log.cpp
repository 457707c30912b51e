#include "platform/log.hpp"

#include <unistd.h>
#include <atomic>
#include <string>

namespace contessa::log {
namespace {
std::atomic<bool> gQuiet{false};

void emit(std::string_view prefix, std::string_view message) {
  std::string line;
  line.reserve(prefix.size() + message.size() + 12);
  line.append("contessa: ").append(prefix).append(message).push_back('\n');
  // One write() so concurrent lines do not interleave.
  const ssize_t ignored = ::write(STDERR_FILENO, line.data(), line.size());
  (void)ignored;
}
}  // namespace

void warn(std::string_view message) { emit("warning: ", message); }
void info(std::string_view message) {
  if (!gQuiet.load(std::memory_order_relaxed)) emit("", message);
}
void setQuiet(bool quiet) { gQuiet.store(quiet, std::memory_order_relaxed); }

}  // namespace contessa::log
