// Test helper: run the built `contessa` command and capture what it says.
#pragma once

#include <filesystem>
#include <string>

namespace contessa::test {

/// Exit code (-1 if it did not exit normally) and the captured output of one run.
struct CliRun {
  int exitCode = -1;
  std::string out, err;
};

/// Runs `<build>/bin/contessa <args>` through the shell (args are pasted as given).
CliRun runContessa(const std::string& args);

/// The whole file as bytes ("" if it cannot be read).
std::string slurp(const std::filesystem::path& path);

/// A file under the repository's fixtures/.
std::string fixture(const char* name);

}  // namespace contessa::test
