#include <doctest/doctest.h>

#include <fstream>
#include <string>

#include "recon/analytic_shapes.hpp"
#include "recon/contour_stack_io.hpp"
#include "support/paths.hpp"

using namespace contessa;
using namespace contessa::recon;

namespace {

std::string errorOf(std::string_view json) {
  std::vector<std::string> warnings;
  auto r = parseContourStack(json, "in.json", &warnings);
  REQUIRE_FALSE(r.has_value());
  CHECK(r.error().code == ErrorCode::BadInput);
  CHECK(r.error().message.rfind("in.json: ", 0) == 0);
  return r.error().message;
}

const char* kSquare = R"({"points":[[0,0],[1,0],[1,1],[0,1]]})";

std::string stackWith(const std::string& slices) {
  return R"({"format":"contessa-contours","version":1,"units":"mm","slices":[)" + slices + "]}";
}

}  // namespace

TEST_SUITE("recon") {
  TEST_CASE("a contour stack survives a write and a read exactly") {
    const RadialShape s = prostateShape();
    const ContourStack stack = sliceShape(s, slabCentres(s, 7), 33, 0.123);
    const auto dir = test::scratchDir("stack_io");
    REQUIRE(writeContourStack(stack, dir / "p.json").has_value());
    std::vector<std::string> warnings;
    auto back = readContourStack(dir / "p.json", &warnings);
    REQUIRE(back.has_value());
    CHECK(*back == stack);
    CHECK(warnings.empty());
  }

  TEST_CASE("bad stacks are refused with what and where") {
    CHECK(errorOf("{\"format\":").find("not valid JSON at byte") != std::string::npos);
    CHECK(errorOf("[1,2]").find("not a JSON object") != std::string::npos);
    CHECK(errorOf(R"({"format":"other","version":1,"units":"mm","slices":[]})").find("format") !=
          std::string::npos);
    CHECK(errorOf(R"({"format":"contessa-contours","version":2,"units":"mm","slices":[]})")
              .find("version") != std::string::npos);
    CHECK(errorOf(R"({"format":"contessa-contours","version":1,"units":"cm","slices":[]})")
              .find("units") != std::string::npos);
    CHECK(errorOf(stackWith("")).find("no slices") != std::string::npos);
    const std::string sq = kSquare;
    CHECK(errorOf(
              stackWith("{\"z\":1,\"contours\":[" + sq + "]},{\"z\":0,\"contours\":[" + sq + "]}"))
              .find("slice 1 (z = 0) is not above slice 0") != std::string::npos);
    CHECK(errorOf(
              stackWith("{\"z\":1,\"contours\":[" + sq + "]},{\"z\":1,\"contours\":[" + sq + "]}"))
              .find("slice 1") != std::string::npos);
    CHECK(errorOf(stackWith(R"({"z":0,"contours":[{"points":[[0,0],[1,0]]}]})"))
              .find("slice 0, contour 0") != std::string::npos);
    CHECK(errorOf(stackWith(R"({"z":0,"contours":[{"points":[[0,0],[1,0],[1,"x"]]}]})"))
              .find("slice 0, contour 0, point 2") != std::string::npos);
    CHECK(errorOf(stackWith(R"({"z":0,"contours":[{"points":[[0,0],[1,0],[1,1,1]]}]})"))
              .find("point 2") != std::string::npos);
    CHECK(errorOf(stackWith(R"({"z":0,"contours":[)" + sq +
                            R"(,{"points":[[0,0],[2,2],[2,0],[0,2]]}]})"))
              .find("slice 0, contour 1: contour crosses itself") != std::string::npos);
    CHECK(errorOf(stackWith(R"({"z":0,"contours":[{"points":[[0,0],[1e300,0],[0,1]]}]})"))
              .find("absurd") != std::string::npos);
    CHECK(errorOf(stackWith(R"({"z":"a","contours":[]})")).find("\"z\" must be a number") !=
          std::string::npos);
  }

  TEST_CASE("repeated points are dropped with a warning naming the contour") {
    std::vector<std::string> warnings;
    auto r = parseContourStack(
        stackWith(R"({"z":0,"contours":[{"points":[[0,0],[1,0],[1,0],[1,1],[0,1],[0,0]]}]})"),
        "in.json", &warnings);
    REQUIRE(r.has_value());
    CHECK(r->slices[0].contours[0].points.size() == 4);
    REQUIRE(warnings.size() == 1);
    CHECK(warnings[0].find("in.json: slice 0, contour 0") != std::string::npos);
  }

  TEST_CASE("arbitrary bytes never crash the stack reader") {
    const RadialShape s = sphereShape(5.0);
    const std::string good = contourStackToJson(sliceShape(s, slabCentres(s, 3), 8, 0.0));
    std::uint32_t seed = 12345;
    auto next = [&] { return seed = seed * 1664525U + 1013904223U; };
    for (int k = 0; k < 3000; ++k) {
      std::string m = good;
      const int edits = 1 + static_cast<int>(next() % 4);
      for (int e = 0; e < edits; ++e) {
        const std::size_t at = next() % m.size();
        switch (next() % 3) {
          case 0:
            m[at] = static_cast<char>(next() & 0xFF);
            break;
          case 1:
            m.erase(at, 1 + next() % 8);
            break;
          default:
            m.resize(at);
            break;
        }
        if (m.empty()) m.push_back('{');
      }
      std::vector<std::string> warnings;
      auto r = parseContourStack(m, "fuzz.json", &warnings);
      if (!r) CHECK(!r.error().message.empty());
    }
  }

  TEST_CASE("a missing file is an I/O error naming the path") {
    std::vector<std::string> warnings;
    auto r = readContourStack("/nonexistent/stack.json", &warnings);
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().code == ErrorCode::Io);
    CHECK(r.error().message.find("/nonexistent/stack.json") != std::string::npos);
  }
}
