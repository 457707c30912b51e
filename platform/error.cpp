#include "platform/error.hpp"

namespace contessa {

Error Error::withContext(std::string_view context) const {
  Error e = *this;
  e.message = std::string(context) + ": " + message;
  return e;
}

int exitCodeFor(const Error& error) { return error.code == ErrorCode::Device ? 3 : 2; }

}  // namespace contessa
