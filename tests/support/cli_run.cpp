// Test helper: run the built command (see cli_run.hpp).
#include "support/cli_run.hpp"

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "support/paths.hpp"

namespace contessa::test {

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

CliRun runContessa(const std::string& args) {
  const auto dir = scratchDir("cli");
  const std::string cmd = (binaryDir() / "bin" / "contessa").string() + " " + args + " >" +
                          (dir / "out").string() + " 2>" + (dir / "err").string();
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(dir / "out");
  r.err = slurp(dir / "err");
  return r;
}

std::string fixture(const char* name) { return (sourceDir() / "fixtures" / name).string(); }

}  // namespace contessa::test
