// Test helper: the message of a failed std::expected, empty for a value. For *_MESSAGE
// assertions: doctest evaluates their message on success too (with -s / --success), where
// calling error() on a value would be undefined behaviour.
#pragma once

#include <string>

namespace contessa::test {

template <class Expected>
std::string errorText(const Expected& e) {
  return e.has_value() ? std::string() : e.error().message;
}

}  // namespace contessa::test
