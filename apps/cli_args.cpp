#include "apps/cli_args.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace contessa::app {

std::optional<std::string> Args::get(const std::string& name) const {
  const auto it = options.find(name);
  if (it == options.end()) return std::nullopt;
  return it->second;
}

Expected<Args> parseArgs(const std::vector<std::string>& argv,
                         const std::set<std::string>& withValue,
                         const std::set<std::string>& plainFlags) {
  Args out;
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a.size() > 1 && a[0] == '-') {
      if (withValue.count(a) > 0) {
        if (i + 1 >= argv.size())
          return fail(ErrorCode::BadInput, "option " + a + " needs a value");
        out.options[a] = argv[++i];
      } else if (plainFlags.count(a) > 0) {
        out.flags.insert(a);
      } else {
        return fail(ErrorCode::BadInput, "unknown option " + a);
      }
    } else {
      out.positional.push_back(a);
    }
  }
  return out;
}

Expected<double> parseNumber(const std::string& text, const std::string& name, double lo,
                             double hi) {
  double v = 0.0;
  const auto* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, v);
  if (r.ec != std::errc() || r.ptr != end || !std::isfinite(v)) {
    return fail(ErrorCode::BadInput, name + ": '" + text + "' is not a number");
  }
  if (v < lo || v > hi) {
    return fail(ErrorCode::BadInput, name + ": " + text + " is outside [" + std::to_string(lo) +
                                         ", " + std::to_string(hi) + "]");
  }
  return v;
}

Expected<Size2> parseSize(const std::string& text, const std::string& name, int maxSide) {
  int w = 0, h = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%dx%d%c", &w, &h, &tail) != 2) {
    return fail(ErrorCode::BadInput, name + ": expected WxH (e.g. 512x512), got '" + text + "'");
  }
  if (w < 1 || h < 1 || w > maxSide || h > maxSide) {
    return fail(ErrorCode::BadInput, name + ": " + text + " is outside 1x1.." +
                                         std::to_string(maxSide) + "x" + std::to_string(maxSide));
  }
  return Size2{w, h};
}

Expected<void> ensureParent(const std::filesystem::path& path) {
  const auto parent = path.parent_path();
  if (parent.empty()) return {};
  std::error_code ec;
  std::filesystem::create_directories(parent, ec);
  if (ec)
    return fail(ErrorCode::Io, parent.string() + ": cannot create folder (" + ec.message() + ")");
  return {};
}

}  // namespace contessa::app
