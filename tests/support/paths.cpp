#include "support/paths.hpp"

#include <atomic>
#include <string>
#include <unistd.h>

namespace contessa::test {

std::filesystem::path sourceDir() { return CONTESSA_SOURCE_DIR; }
std::filesystem::path binaryDir() { return CONTESSA_BINARY_DIR; }
std::filesystem::path sharedDataDir() { return sourceDir().parent_path() / "shared" / "data"; }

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
