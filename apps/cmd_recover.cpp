// `contessa recover RECORDING.mhd`: finishes a recording cut off by a crash or power loss.
#include <cstdio>

#include "acquire/sequence_writer.hpp"
#include "apps/cli_args.hpp"
#include "apps/commands.hpp"

namespace contessa::app {

int runRecover(const std::vector<std::string>& argv) {
  auto parsed = parseArgs(argv, {}, {});
  if (!parsed || parsed->positional.size() != 1) {
    std::fprintf(stderr, "contessa recover: %s\n",
                 parsed ? "expected one header (the .mhd a cut-off recording left; for NAME.mha it "
                          "is NAME.mha.part.mhd)"
                        : parsed.error().message.c_str());
    return 2;
  }
  auto rep = acquire::recoverRecording(parsed->positional[0]);
  if (!rep) {
    std::fprintf(stderr, "contessa recover: %s\n", rep.error().message.c_str());
    return exitCodeFor(rep.error());
  }
  std::printf("%s: recovered %llu whole frames (%llu bytes of a cut-off frame dropped)\n",
              parsed->positional[0].c_str(), static_cast<unsigned long long>(rep->frames),
              static_cast<unsigned long long>(rep->bytesDropped));
  return 0;
}

}  // namespace contessa::app
