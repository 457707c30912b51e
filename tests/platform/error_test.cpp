#include <doctest/doctest.h>

#include "platform/error.hpp"

using namespace contessa;

TEST_SUITE("platform") {
  TEST_CASE("an error with context puts the context first") {
    const Error e{ErrorCode::BadInput, "slice 3: too few points"};
    CHECK(e.withContext("stack.json").message == "stack.json: slice 3: too few points");
    CHECK(e.withContext("x").code == ErrorCode::BadInput);
  }
  TEST_CASE("device errors exit with 3, everything else with 2") {
    CHECK(exitCodeFor(Error{ErrorCode::Device, ""}) == 3);
    CHECK(exitCodeFor(Error{ErrorCode::BadInput, ""}) == 2);
    CHECK(exitCodeFor(Error{ErrorCode::Io, ""}) == 2);
    CHECK(exitCodeFor(Error{ErrorCode::Unsupported, ""}) == 2);
  }
  TEST_CASE("fail() builds an unexpected error") {
    const Expected<int> r = fail(ErrorCode::Io, "cannot open");
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().code == ErrorCode::Io);
    CHECK(r.error().message == "cannot open");
  }
}
