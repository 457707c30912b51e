// Aligning a sweep so the slices lie in planes z = const.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "acquire/sweep_alignment.hpp"

using namespace contessa;
using namespace contessa::acquire;

TEST_SUITE("acquire") {
  TEST_CASE("an axial stepper pose needs no alignment: coordinates stay the scanner's") {
    const Mat4 pose = Mat4::translation(3, 4, 12.5) * Mat4::scale(0.2, 0.2, 1);
    CHECK(sweepAlignment(pose) == Mat4::identity());
    CHECK(tiltFromAxialDeg(pose) == doctest::Approx(0.0));
  }

  TEST_CASE("a sagittal sweep is turned so its slices are axial, pixel sizes kept") {
    // Image x along world y, image y along world z: the plane x = 7.
    Mat4 pose;
    pose.m = {0, 0, 0, 7, 0.3, 0, 0, 1, 0, 0.3, 0, 2, 0, 0, 0, 1};
    CHECK(tiltFromAxialDeg(pose) == doctest::Approx(90.0));
    const double along[3] = {1, 0, 0};
    const Mat4 a = sweepAlignment(pose, along) * pose;
    CHECK(tiltFromAxialDeg(a) == doctest::Approx(0.0).epsilon(1e-9));
    const auto p0 = a.apply(0, 0, 0), p1 = a.apply(10, 0, 0), p2 = a.apply(0, 10, 0);
    CHECK(std::hypot(p1[0] - p0[0], p1[1] - p0[1]) == doctest::Approx(3.0));
    CHECK(std::hypot(p2[0] - p0[0], p2[1] - p0[1]) == doctest::Approx(3.0));
    CHECK(p1[2] == doctest::Approx(p0[2]));
    CHECK(p0[2] == doctest::Approx(7.0));  // z grows along +x, the sweep direction
  }

  TEST_CASE("a sweep running the other way flips the normal so z grows along it") {
    const Mat4 pose = Mat4::scale(0.2, 0.2, 1);
    const double down[3] = {0, 0, -1};
    const Mat4 r = sweepAlignment(pose, down);
    const Mat4 later = r * Mat4::translation(0, 0, -5);
    CHECK(later.apply(0, 0, 0)[2] == doctest::Approx(5.0));
    CHECK(tiltFromAxialDeg(r * pose) == doctest::Approx(0.0));
  }
}
