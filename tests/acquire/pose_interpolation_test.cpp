// Interpolating tracker poses between samples (translation linear, rotation slerp).
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "acquire/pose_interpolation.hpp"

using namespace contessa;
using namespace contessa::acquire;

namespace {
Mat4 rotZ(double a, double tx) {
  Mat4 m;
  m.m = {std::cos(a), -std::sin(a), 0, tx, std::sin(a), std::cos(a), 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  return m;
}
}  // namespace

TEST_SUITE("acquire") {
  TEST_CASE("a pose halfway between two samples has half the rotation and the mean translation") {
    const std::vector<TimedPose> p = {{1.0, rotZ(0.0, 10.0)},
                                      {2.0, rotZ(std::numbers::pi / 2, 20.0)}};
    const auto m = interpolatePose(p, 1.5);
    REQUIRE(m.has_value());
    const Mat4 want = rotZ(std::numbers::pi / 4, 15.0);
    for (std::size_t i = 0; i < 16; ++i) CHECK(m->m[i] == doctest::Approx(want.m[i]).epsilon(1e-9));
  }

  TEST_CASE("times outside the samples give no pose unless within the slack") {
    const std::vector<TimedPose> p = {{1.0, rotZ(0.0, 10.0)}, {2.0, rotZ(0.5, 20.0)}};
    CHECK_FALSE(interpolatePose(p, 0.5).has_value());
    CHECK_FALSE(interpolatePose(p, 2.5).has_value());
    const auto near = interpolatePose(p, 2.05, 0.1);
    REQUIRE(near.has_value());
    CHECK(near->at(0, 3) == doctest::Approx(20.0));
    CHECK_FALSE(interpolatePose({}, 1.0).has_value());
    CHECK(interpolatePose(p, 1.0)->at(0, 3) == doctest::Approx(10.0));
  }

  TEST_CASE("slerp takes the short way round and keeps the rotation orthonormal") {
    const std::vector<TimedPose> p = {{0.0, rotZ(3.0, 0.0)},
                                      {1.0, rotZ(-3.0, 0.0)}};  // 0.28 rad apart via pi
    const auto m = interpolatePose(p, 0.5);
    REQUIRE(m.has_value());
    CHECK(std::abs(std::atan2(m->at(1, 0), m->at(0, 0))) ==
          doctest::Approx(std::numbers::pi).epsilon(1e-9));
    CHECK(m->at(0, 0) * m->at(0, 0) + m->at(1, 0) * m->at(1, 0) == doctest::Approx(1.0));
  }
}
