// contessa command line — the argument parser and the output-path helper shared by the commands.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "platform/error.hpp"

namespace contessa::app {

/// Parsed arguments of one command: positionals in order, options by name ("--out", "-o").
struct Args {
  std::vector<std::string> positional;
  std::map<std::string, std::string> options;
  std::set<std::string> flags;

  [[nodiscard]] std::optional<std::string> get(const std::string& name) const;
  [[nodiscard]] bool has(const std::string& flag) const { return flags.count(flag) > 0; }
};

/// Splits argv (after the command word). `withValue` lists options that take a value,
/// `plainFlags` options that do not. Unknown options and missing values are BadInput errors.
[[nodiscard]] Expected<Args> parseArgs(const std::vector<std::string>& argv,
                                       const std::set<std::string>& withValue,
                                       const std::set<std::string>& plainFlags);

/// Parses a finite number in [lo, hi] for option `name`; BadInput naming the option otherwise.
[[nodiscard]] Expected<double> parseNumber(const std::string& text, const std::string& name,
                                           double lo, double hi);

/// A picture or frame size "WxH" (e.g. 512x512) for option `name`, each side in [1, maxSide].
struct Size2 {
  int width = 0;
  int height = 0;
};
[[nodiscard]] Expected<Size2> parseSize(const std::string& text, const std::string& name,
                                        int maxSide);

/// Creates the folder `path` goes into, like `mkdir -p` (nothing for a bare file name).
/// Errors: Io naming the folder and the OS reason.
[[nodiscard]] Expected<void> ensureParent(const std::filesystem::path& path);

}  // namespace contessa::app
