// Tests for gl/camera: views look where they say, the box fills the picture, depth holds it.
#include "gl/camera.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <vector>

using namespace contessa;

namespace {

// Clip-space position of a point (orthographic: w stays 1).
std::array<double, 3> clip(const gl::Camera& cam, recon::Vec3 p) {
  const auto e = cam.view.apply(p.x, p.y, p.z);
  return cam.projection.apply(e[0], e[1], e[2]);
}

}  // namespace

TEST_SUITE("gl") {
  TEST_CASE("Each view puts the box in the picture, the near side nearer") {
    gl::Bounds box;
    box.extend({-20, -10, 0});
    box.extend({20, 10, 50});
    for (const auto view : {gl::View::Iso, gl::View::Front, gl::View::Side, gl::View::Top}) {
      const auto cam = gl::fitCamera(box, view, 1.0);
      for (int corner = 0; corner < 8; ++corner) {
        const recon::Vec3 p{(corner & 1) ? 20.0 : -20.0, (corner & 2) ? 10.0 : -10.0,
                            (corner & 4) ? 50.0 : 0.0};
        const auto c = clip(cam, p);
        CHECK(std::abs(c[0]) <= 1.0);
        CHECK(std::abs(c[1]) <= 1.0);
        CHECK(std::abs(c[2]) < 1.0);
      }
    }
    // Front looks along +y with z up: the top of the box is up, y = -10 is nearer than y = +10.
    const auto front = gl::fitCamera(box, gl::View::Front, 1.0);
    CHECK(clip(front, {0, 0, 50})[1] > clip(front, {0, 0, 0})[1]);
    CHECK(clip(front, {0, -10, 25})[2] < clip(front, {0, 10, 25})[2]);
    // Top looks down: z = 50 is nearest.
    const auto top = gl::fitCamera(box, gl::View::Top, 1.0);
    CHECK(clip(top, {0, 0, 50})[2] < clip(top, {0, 0, 0})[2]);
  }

  TEST_CASE("The longer projected side fills the picture less the margin") {
    gl::Bounds box;
    box.extend({-10, -10, 0});
    box.extend({10, 10, 60});
    const auto cam = gl::fitCamera(box, gl::View::Front, 1.0, 0.05);
    // Front: the 60 mm height is the longer side; 0.9 of the picture.
    CHECK(cam.halfHeightMm == doctest::Approx(30.0 / 0.9));
    CHECK(cam.pixelsPerMm(540) == doctest::Approx(540 * 0.9 / 60.0));
    // A wide picture keeps the height.
    const auto wide = gl::fitCamera(box, gl::View::Front, 2.0, 0.05);
    CHECK(wide.halfHeightMm == doctest::Approx(30.0 / 0.9));
  }

  TEST_CASE("Framing the points themselves is tighter than their box, and still holds them") {
    // Points on a sphere of radius 10: their box's corners stick out in the iso view.
    std::vector<recon::Vec3f> pts;
    for (int i = 0; i < 64; ++i) {
      for (int j = 1; j < 32; ++j) {
        const double th = 2 * 3.14159265358979 * i / 64, ph = 3.14159265358979 * j / 32;
        pts.push_back(recon::toVec3f({10 * std::sin(ph) * std::cos(th),
                                      10 * std::sin(ph) * std::sin(th), 10 * std::cos(ph)}));
      }
    }
    gl::Bounds box;
    for (const auto& p : pts) box.extend(p);
    const auto loose = gl::fitCamera(box, gl::View::Iso, 1.0);
    const auto tight = gl::fitCamera(pts, gl::View::Iso, 1.0);
    CHECK(tight.halfHeightMm < 0.8 * loose.halfHeightMm);
    CHECK(tight.halfHeightMm == doctest::Approx(10.0 / 0.92).epsilon(0.01));
    for (const auto& p : pts) {
      const auto c = clip(tight, recon::toVec3(p));
      CHECK(std::abs(c[0]) <= 1.0);
      CHECK(std::abs(c[1]) <= 1.0);
    }
  }

  TEST_CASE("View names parse; others are refused") {
    CHECK(gl::parseView("side").value() == gl::View::Side);
    auto bad = gl::parseView("oblique");
    REQUIRE_FALSE(bad.has_value());
    CHECK(bad.error().message.find("oblique") != std::string::npos);
    gl::Bounds empty;
    CHECK(empty.isEmpty());
    CHECK(gl::fitCamera(empty, gl::View::Iso, 1.0).halfHeightMm > 0.0);
  }

}  // TEST_SUITE
