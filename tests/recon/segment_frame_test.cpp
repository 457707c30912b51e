// The work grid frames are segmented on (recon/segment_frame.hpp): its size and factors for
// each pixel size, and the coarser plane's map from cells to the pixels they average.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "recon/segment_frame.hpp"

using namespace contessa;
using namespace contessa::recon;

TEST_SUITE("segment") {
  TEST_CASE(
      "the automatic work grid shrinks ultrasound frames to about 0.4 mm cells, by 2 at most") {
    // 0.2 mm pixels (the bench's sweeps) and finer: by 2 exactly, the odd remainder cropped.
    for (const double px : {0.2, 0.199, 0.1, 0.05}) {
      const WorkGrid g = workGridOf(353, 289, px, 0, false);
      CHECK(g.width == 176);
      CHECK(g.height == 144);
      CHECK(g.cropWidth == 352);
      CHECK(g.cropHeight == 288);
      CHECK(g.factorX == 2.0);
      CHECK(g.factorY == 2.0);
      CHECK_FALSE(g.isFrame());
    }
    // 0.3 mm pixels: 4/3 (0.4 mm cells) — by 2 they read 0.6 mm, where the tube's sections
    // came out a quarter small in area.
    const WorkGrid g3 = workGridOf(235, 192, 0.3, 0, false);
    CHECK(g3.width == 176);
    CHECK(g3.height == 144);
    CHECK(g3.cropWidth == 235);
    CHECK(g3.cropHeight == 192);
    CHECK(g3.factorX == doctest::Approx(235.0 / 176.0));
    CHECK(g3.factorY == doctest::Approx(4.0 / 3.0));
    CHECK(g3.factorX * 0.3 == doctest::Approx(0.4).epsilon(0.01));
    // 0.4 mm and coarser: the frame itself.
    for (const double px : {0.4, 0.39, 0.8}) {
      const WorkGrid g = workGridOf(200, 100, px, 0, false);
      CHECK(g.isFrame());
      CHECK(g.width == 200);
      CHECK(g.height == 100);
    }
    // A pixel size that is not finite and positive counts as fine.
    for (const double px : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN()})
      CHECK(workGridOf(100, 100, px, 0, false).factorX == 2.0);
  }

  TEST_CASE("a requested work grid is a whole factor; threshold mode keeps the frame") {
    const WorkGrid g = workGridOf(235, 192, 0.3, 3, false);
    CHECK(g.factorX == 3.0);
    CHECK(g.factorY == 3.0);
    CHECK(g.width == 78);
    CHECK(g.height == 64);
    CHECK(g.cropWidth == 234);
    CHECK(g.cropHeight == 192);
    CHECK(workGridOf(235, 192, 0.3, 0, true).isFrame());
    CHECK(workGridOf(235, 192, 0.1, 2, true).factorX == 2.0);
    // Never more than the frame's shorter side; a 1 x 1 frame stays one cell.
    const WorkGrid thin = workGridOf(40, 3, 0.2, 8, false);
    CHECK(thin.factorX == 3.0);
    CHECK(thin.height == 1);
    const WorkGrid dot = workGridOf(1, 1, 0.3, 0, false);
    CHECK(dot.width == 1);
    CHECK(dot.height == 1);
    CHECK(dot.isFrame());
  }

  TEST_CASE("a coarser plane maps each cell to the centre of the pixels it averages") {
    const Mat4 pose = Mat4::translation(-20.0, 5.0, 3.0) * Mat4::scale(0.3, 0.25, 1.0);
    const auto plane = framePlane(pose);
    REQUIRE(plane.has_value());
    const double fx = 4.0 / 3.0, fy = 1.5;
    const FramePlane work = plane->coarser(fx, fy);
    CHECK(work.colMm == doctest::Approx(0.4));
    CHECK(work.rowMm == doctest::Approx(0.375));
    CHECK(work.zMm == plane->zMm);
    // Cell (u, v) covers pixels [u fx, (u + 1) fx) x [v fy, (v + 1) fy): centre (u + 0.5) fx - 0.5.
    for (const Vec2 cell : {Vec2{0.0, 0.0}, Vec2{2.0, 3.0}, Vec2{175.0, 143.0}}) {
      const Vec2 pixel{(cell.x + 0.5) * fx - 0.5, (cell.y + 0.5) * fy - 0.5};
      const Vec2 a = work.toMm(cell), b = plane->toMm(pixel);
      CHECK(a.x == doctest::Approx(b.x));
      CHECK(a.y == doctest::Approx(b.y));
      const Vec2 back = work.toPixel(a);
      CHECK(back.x == doctest::Approx(cell.x));
      CHECK(back.y == doctest::Approx(cell.y));
    }
    // A whole factor as before: cell (1, 1) of 2 x 2 blocks is the centre of pixels 2..3.
    const Vec2 c = plane->coarser(2.0).toMm({1.0, 1.0}), d = plane->toMm({2.5, 2.5});
    CHECK(c.x == doctest::Approx(d.x));
    CHECK(c.y == doctest::Approx(d.y));
    // The grid's own map from cells to frame pixels is the same.
    const WorkGrid g = workGridOf(235, 192, 0.3, 0, false);
    const FramePlane cells = plane->coarser(g.factorX, g.factorY);
    for (const Vec2 cell : {Vec2{0.0, 0.0}, Vec2{17.25, 99.5}, Vec2{175.0, 143.0}}) {
      const Vec2 a = cells.toMm(cell), b = plane->toMm(g.framePixelOf(cell));
      CHECK(a.x == doctest::Approx(b.x));
      CHECK(a.y == doctest::Approx(b.y));
    }
    // Factors under 1 or not finite count as 1.
    const FramePlane same = plane->coarser(0.5, std::numeric_limits<double>::infinity());
    CHECK(same.colMm == doctest::Approx(plane->colMm));
    CHECK(same.rowMm == doctest::Approx(plane->rowMm));
  }
}
