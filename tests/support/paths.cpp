#include "support/paths.hpp"

#include <unistd.h>
#include <atomic>
#include <cstdio>
#include <string>

namespace contessa::test {

std::filesystem::path sourceDir() { return CONTESSA_SOURCE_DIR; }
std::filesystem::path binaryDir() { return CONTESSA_BINARY_DIR; }
std::filesystem::path sharedDataDir() {
  const auto dir = sourceDir().parent_path() / "shared" / "data";
  static const bool reported = [&] {
    if (!std::filesystem::exists(dir)) {
      std::fprintf(stderr,
                   "contessa tests: %s not found: the real-data tests need ../shared/data beside "
                   "the repository (CI lays it out there)\n",
                   dir.string().c_str());
    }
    return true;
  }();
  (void)reported;
  return dir;
}

std::filesystem::path scratchDir(const char* name) {
  static std::atomic<int> counter{0};
  const auto dir = binaryDir() / "test-scratch" /
                   (std::string(name) + "-" + std::to_string(::getpid()) + "-" +
                    std::to_string(counter.fetch_add(1)));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace contessa::test
