// Frame segmentation (recon/segment*.hpp) on synthetic B-mode frames with a known truth, on
// the HC18 fetal-head subset in ../shared/data, and on inputs that must not crash.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <functional>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "recon/contour_ops.hpp"
#include "recon/segment.hpp"
#include "recon/segment_contour.hpp"
#include "recon/segment_frame.hpp"
#include "recon/segment_image.hpp"
#include "recon/segment_synthetic.hpp"
#include "support/paths.hpp"

using namespace contessa;
using namespace contessa::recon;

namespace {

constexpr double kPixelMm = 0.2;  // synthetic frames: 640 x 480 pixels = 128 x 96 mm

// An ellipse in pixel coordinates (centre, semi-axes, rotation).
struct Ellipse {
  double cx = 330.0, cy = 250.0, a = 120.0, b = 80.0, angleRad = 0.0;
  [[nodiscard]] bool contains(double col, double row) const {
    const double c = std::cos(angleRad), s = std::sin(angleRad);
    const double x = (col - cx) * c + (row - cy) * s, y = -(col - cx) * s + (row - cy) * c;
    return (x / a) * (x / a) + (y / b) * (y / b) <= 1.0;
  }
  // Dense boundary samples mapped to mm by the pose.
  [[nodiscard]] std::vector<Vec2> boundaryMm(const Mat4& pose, int n = 4000) const {
    std::vector<Vec2> out;
    const double c = std::cos(angleRad), s = std::sin(angleRad);
    for (int k = 0; k < n; ++k) {
      const double t = 2.0 * std::numbers::pi * k / n;
      const double x = a * std::cos(t), y = b * std::sin(t);
      const auto p = pose.apply(cx + x * c - y * s, cy + x * s + y * c, 0.0);
      out.push_back({p[0], p[1]});
    }
    return out;
  }
};

// Mean distance (mm) from the contours' points to the nearest of the truth's boundary samples.
double meanBoundaryDistanceMm(const SliceContours& s, const std::vector<Vec2>& truthMm) {
  double sum = 0.0;
  std::size_t n = 0;
  for (const Polygon& p : s.contours) {
    for (const Vec2& q : p.points) {
      double best = 1e300;
      for (const Vec2& t : truthMm) best = std::min(best, length(q - t));
      sum += best;
      ++n;
    }
  }
  return n > 0 ? sum / static_cast<double>(n) : 1e300;
}

// The output contract: every contour closed, simple, >= 3 points, at least minArea; no two
// contours of the slice share a point (edges neither cross nor touch).
void checkSliceContract(const SliceContours& s, double minAreaMm2) {
  for (std::size_t i = 0; i < s.contours.size(); ++i) {
    std::vector<Vec2> pts = s.contours[i].points;
    REQUIRE(pts.size() >= 3);
    CHECK(pts.front() != pts.back());
    CHECK(std::abs(signedArea(pts)) >= minAreaMm2);
    const auto ok = checkContour(pts, "contour " + std::to_string(i), nullptr);
    CHECK_MESSAGE(ok.has_value(), (ok ? std::string() : ok.error().message));
  }
  for (std::size_t i = 0; i < s.contours.size(); ++i) {
    for (std::size_t j = i + 1; j < s.contours.size(); ++j) {
      const auto& a = s.contours[i].points;
      const auto& b = s.contours[j].points;
      bool isMeeting = false;
      for (std::size_t p = 0; p < a.size() && !isMeeting; ++p) {
        for (std::size_t q = 0; q < b.size() && !isMeeting; ++q) {
          isMeeting = segmentsMeet(a[p], a[(p + 1) % a.size()], b[q], b[(q + 1) % b.size()]);
        }
      }
      CHECK_FALSE_MESSAGE(isMeeting, "contours " << i << " and " << j << " meet");
    }
  }
}

GrayImage speckleFrame(const std::function<bool(double, double)>& isInside, double target,
                       double background, double grainPx = 1.5, std::uint32_t seed = 1) {
  SpeckleFrameSpec spec;
  spec.targetGray = target;
  spec.backgroundGray = background;
  spec.grainPx = grainPx;
  spec.seed = seed;
  return renderSpeckleFrame(spec, isInside);
}

bool mentions(const Error& e, const std::string& text) {
  return e.message.find(text) != std::string::npos;
}

}  // namespace

TEST_SUITE("recon") {
  TEST_CASE(
      "segmenting a speckled ellipse recovers it with Dice >= 0.92 and a boundary within about a "
      "work pixel") {
    // Measured (Region / Radial): Dice 0.986 / 0.987, 0.981 / 0.984, 0.978 / 0.982,
    // 0.972 / 0.972, 0.974 / 0.962; mean distance of the contour points to the ellipse (mm,
    // frame pixels 0.2 mm, work pixels 0.4 mm) 0.28 / 0.26, 0.37 / 0.32, 0.44 / 0.36,
    // 0.55 / 0.54, 0.23 / 0.35. Speckle moves the visible boundary itself: the bounds are the
    // worse of the two plus about 30 %, so other noise draws pass too.
    struct Case {
      const char* name;
      double target, background, grainPx;
      Ellipse ellipse;
      double maxMeanDistanceMm;
    };
    const Case cases[] = {
        {"a dark cyst", 50, 140, 1.5, Ellipse{}, 0.35},
        {"a bright mass", 170, 70, 1.5, Ellipse{}, 0.5},
        {"coarse speckle", 50, 140, 3.0, Ellipse{}, 0.55},
        {"low contrast 90 vs 140", 90, 140, 1.5, Ellipse{}, 0.7},
        {"a small rotated ellipse", 60, 150, 1.5, Ellipse{300, 220, 60, 35, 0.6}, 0.45},
    };
    const Mat4 pose = Mat4::translation(-40.0, 15.0, 7.5) * Mat4::scale(kPixelMm, kPixelMm, 1.0);
    for (const Case& k : cases) {
      for (const auto boundary :
           {SegmentOptions::Boundary::Region, SegmentOptions::Boundary::Radial}) {
        const std::string name = k.name;
        CAPTURE(name);
        CAPTURE(boundary == SegmentOptions::Boundary::Region ? "Region" : "Radial");
        const auto inside = [&](double c, double r) { return k.ellipse.contains(c, r); };
        const GrayImage img = speckleFrame(inside, k.target, k.background, k.grainPx);
        SegmentOptions o;
        o.boundary = boundary;
        const auto centre = pose.apply(k.ellipse.cx, k.ellipse.cy, 0.0);
        o.seedMm = Vec2{centre[0], centre[1]};
        auto seg = Segmenter::create(o);
        REQUIRE(seg.has_value());
        const auto result = seg->segment(img.view(), pose);
        REQUIRE(result.has_value());
        CHECK(result->zMm == doctest::Approx(7.5));
        REQUIRE(result->contours.size() == 1);
        checkSliceContract(*result, o.minAreaMm2);
        CHECK(contourDice(*result, pose, maskWhere(img.width, img.height, inside)) >= 0.92);
        CHECK(meanBoundaryDistanceMm(*result, k.ellipse.boundaryMm(pose)) <= k.maxMeanDistanceMm);
        CHECK(seg->phase() == Segmenter::Phase::Tracking);
      }
    }
  }

  TEST_CASE(
      "the segmenter seeds at the image centre by default and tracks a still target without "
      "creeping") {
    const Ellipse e{320, 240, 100, 70, 0.0};
    const auto inside = [&](double c, double r) { return e.contains(c, r); };
    const GrayImage truth = maskWhere(640, 480, inside);
    auto seg = Segmenter::create(SegmentOptions{});
    REQUIRE(seg.has_value());
    const Mat4 pose = Mat4::scale(kPixelMm, kPixelMm, 1.0);
    for (std::uint32_t frame = 0; frame < 12; ++frame) {
      CAPTURE(frame);
      const GrayImage img =
          speckleFrame(inside, 50, 140, 1.5, 100 + frame);  // fresh speckle each frame
      const auto result = seg->segment(img.view(), pose);
      REQUIRE(result.has_value());
      REQUIRE(result->contours.size() == 1);
      CHECK(contourDice(*result, pose, truth) >= 0.95);  // no creep into the speckle over frames
    }
  }

  TEST_CASE("a seeded frame keeps only a region that holds or surrounds the seed") {
    const Mat4 pose = Mat4::scale(kPixelMm, kPixelMm, 1.0);
    SUBCASE(
        "a dark disc beside the seed is not the target: nothing, and the next frame is seeded "
        "again") {
      // Disc of radius 4 mm centred 8 mm below the image centre (the default seed).
      const auto inside = [](double c, double r) {
        return std::hypot(c - 320.0, r - 280.0) < 20.0;
      };
      auto seg = Segmenter::create(SegmentOptions{});
      REQUIRE(seg.has_value());
      const auto result = seg->segment(speckleFrame(inside, 50, 140).view(), pose);
      REQUIRE(result.has_value());
      CHECK(result->contours.empty());
      CHECK(seg->phase() == Segmenter::Phase::Seeking);
      // The seed on the disc finds it.
      SegmentOptions on;
      on.seedMm = Vec2{320.0 * kPixelMm, 280.0 * kPixelMm};
      auto seeded = Segmenter::create(on);
      REQUIRE(seeded.has_value());
      const auto found = seeded->segment(speckleFrame(inside, 50, 140).view(), pose);
      REQUIRE(found.has_value());
      REQUIRE(found->contours.size() == 1);
      CHECK(contourDice(*found, pose, maskWhere(640, 480, inside)) >= 0.9);
    }
    SUBCASE(
        "a dark ring around a small bright core surrounds the seed: it is the target, its core "
        "filled") {
      // Ring 1.5..12 mm around the centre; the core, inside the seed's 2 mm disc, as bright as
      // the background (a head's bright midline at the seed): the region does not hold the
      // seed's pixel but surrounds it.
      const auto ring = [](double c, double r) {
        const double d = std::hypot(c - 320.0, r - 240.0);
        return d > 7.5 && d < 60.0;
      };
      const auto disc = [](double c, double r) { return std::hypot(c - 320.0, r - 240.0) < 60.0; };
      auto seg = Segmenter::create(SegmentOptions{});
      REQUIRE(seg.has_value());
      const auto result = seg->segment(speckleFrame(ring, 50, 140).view(), pose);
      REQUIRE(result.has_value());
      REQUIRE(result->contours.size() == 1);
      CHECK(containsPoint(result->contours[0].points, Vec2{320.0 * kPixelMm, 240.0 * kPixelMm}));
      CHECK(contourDice(*result, pose, maskWhere(640, 480, disc)) >= 0.9);
    }
  }

  TEST_CASE(
      "segmenting a frame again with a given prior finds it and leaves the tracking state as it "
      "was") {
    // A breathing ellipse: frames 1..8 tracked by two segmenters, one of which also segments a
    // smaller earlier section with frames 1 and 2 as its prior (as contessa segment does for
    // the frames before the first one found); both must go on identically.
    const auto ellipse = [](int frame) {
      return Ellipse{320, 240, 60.0 + 5.0 * frame, 40.0 + 4.0 * frame, 0.0};
    };
    const auto image = [&](int frame) {
      const Ellipse e = ellipse(frame);
      return speckleFrame([&](double c, double r) { return e.contains(c, r); }, 50, 140, 1.5,
                          300 + static_cast<std::uint32_t>(frame));
    };
    const Mat4 pose = Mat4::scale(kPixelMm, kPixelMm, 1.0);
    auto plain = Segmenter::create(SegmentOptions{});
    auto revising = Segmenter::create(SegmentOptions{});
    REQUIRE(plain.has_value());
    REQUIRE(revising.has_value());
    SliceContours unused;
    CHECK(revising->segmentWithPrior(image(0).view(), pose, {}, {}, unused)
              .has_value());  // Seeking: nothing
    CHECK(unused.contours.empty());
    std::vector<SliceContours> got;
    for (int frame = 1; frame <= 8; ++frame) {
      CAPTURE(frame);
      const GrayImage img = image(frame);
      const auto a = plain->segment(img.view(), pose);
      const auto b = revising->segment(img.view(), pose);
      REQUIRE(a.has_value());
      REQUIRE(b.has_value());
      CHECK(*a == *b);
      got.push_back(*b);
      if (frame == 3) {
        SliceContours earlier;
        const GrayImage first = image(0);
        REQUIRE(
            revising
                ->segmentWithPrior(first.view(), pose, got[0].contours, got[1].contours, earlier)
                .has_value());
        const Ellipse e0 = ellipse(0);
        CHECK(contourDice(earlier, pose, maskWhere(640, 480, [&](double c, double r) {
                            return e0.contains(c, r);
                          })) >= 0.93);
        CHECK(revising->phase() == Segmenter::Phase::Tracking);
      }
    }
  }

  TEST_CASE(
      "segmenting a frame again with odd priors never crashes and leaves the tracking state as it "
      "was") {
    // Priors off the frame, degenerate, covering the whole frame, crossing themselves, with or
    // without the slice beyond: each call returns (contours or none), and the tracked sweep
    // goes on exactly as a segmenter's that never made those calls.
    const Ellipse e{320, 240, 90, 60, 0.0};
    const auto inside = [&](double c, double r) { return e.contains(c, r); };
    const Mat4 pose = Mat4::scale(kPixelMm, kPixelMm, 1.0);
    const auto poly = [](std::vector<Vec2> pts) { return Polygon{std::move(pts)}; };
    const std::vector<std::vector<Polygon>> priors = {
        {poly({{-500, -500}, {-490, -500}, {-490, -490}})},        // off the frame
        {poly({{10, 10}, {20, 20}, {30, 30}})},                    // zero area
        {poly({{-10, -10}, {200, -10}, {200, 200}, {-10, 200}})},  // the whole frame and more
        {poly({{40, 40}, {80, 80}, {80, 40}, {40, 80}})},          // a bow tie
        {poly({{60, 45}, {70, 45}, {70, 52}, {60, 52}}),
         poly({{62, 47}, {64, 47}, {64, 49}, {62, 49}})},  // with a hole
    };
    auto plain = Segmenter::create(SegmentOptions{});
    auto probed = Segmenter::create(SegmentOptions{});
    REQUIRE(plain.has_value());
    REQUIRE(probed.has_value());
    for (std::uint32_t frame = 0; frame < 6; ++frame) {
      CAPTURE(frame);
      const GrayImage img = speckleFrame(inside, 50, 140, 1.5, 500 + frame);
      const auto a = plain->segment(img.view(), pose);
      const auto b = probed->segment(img.view(), pose);
      REQUIRE(a.has_value());
      REQUIRE(b.has_value());
      CHECK(*a == *b);
      for (const auto& prior : priors) {
        for (const bool withOlder : {false, true}) {
          SliceContours out;
          const auto r = probed->segmentWithPrior(img.view(), pose, prior,
                                                  withOlder ? prior : std::vector<Polygon>{}, out);
          CHECK(r.has_value());
          if (r.has_value()) checkSliceContract(out, 2.0);
        }
      }
    }
  }

  TEST_CASE(
      "a segmented region that splits into two over consecutive frames gives two contours, and "
      "merges back") {
    // Two discs of radius 28 px whose centres move apart 10 px a frame (a peanut, then two
    // discs), then back together: 1 contour, 2 from frame 2 on (measured), 1 again at the end.
    auto seg = Segmenter::create(SegmentOptions{});
    REQUIRE(seg.has_value());
    const Mat4 pose = Mat4::scale(kPixelMm, kPixelMm, 1.0);
    for (int frame = 0; frame < 13; ++frame) {
      CAPTURE(frame);
      const double half = frame <= 6 ? 14.0 + 10.0 * frame : 74.0 - 10.0 * (frame - 6);
      const auto inside = [&](double c, double r) {
        return std::hypot(c - (320 - half), r - 240) <= 28 ||
               std::hypot(c - (320 + half), r - 240) <= 28;
      };
      const GrayImage img =
          speckleFrame(inside, 50, 150, 1.5, 7 + static_cast<std::uint32_t>(frame));
      const auto result = seg->segment(img.view(), pose);
      REQUIRE(result.has_value());
      checkSliceContract(*result, 2.0);
      CHECK(contourDice(*result, pose, maskWhere(640, 480, inside)) >=
            0.92);  // measured 0.927..0.964
      if (frame == 0 || frame == 12) CHECK(result->contours.size() == 1);
      if (frame >= 3 && frame <= 9) {
        REQUIRE(result->contours.size() == 2);
        // One contour around each disc centre.
        const auto left = pose.apply(320 - half, 240, 0), right = pose.apply(320 + half, 240, 0);
        const bool isLeftFirst = containsPoint(result->contours[0].points, {left[0], left[1]});
        CHECK(containsPoint(result->contours[isLeftFirst ? 0 : 1].points, {left[0], left[1]}));
        CHECK(containsPoint(result->contours[isLeftFirst ? 1 : 0].points, {right[0], right[1]}));
      }
    }
  }

  TEST_CASE("a segmented target does not leak into a same-gray neighbour behind a thin septum") {
    // Two dark regions 4 px apart (a septum of background gray between them): the radial
    // edges bound the tracked region, so it stays on its side frame after frame. Measured:
    // Region 0.980 mean / 0.974 worst, Radial 0.980 / 0.973 over 20 frames.
    const auto target = [](double c, double r) {
      return Ellipse{300, 240, 80, 60, 0.0}.contains(c, r);
    };
    const auto neighbour = [](double c, double r) { return std::hypot(c - 454, r - 240) <= 70; };
    const GrayImage truth = maskWhere(640, 480, target);
    const Mat4 pose = Mat4::scale(kPixelMm, kPixelMm, 1.0);
    for (const auto boundary :
         {SegmentOptions::Boundary::Region, SegmentOptions::Boundary::Radial}) {
      SegmentOptions o;
      o.boundary = boundary;
      o.seedMm = Vec2{300 * kPixelMm, 240 * kPixelMm};
      auto seg = Segmenter::create(o);
      REQUIRE(seg.has_value());
      for (std::uint32_t frame = 0; frame < 12; ++frame) {
        CAPTURE(frame);
        const GrayImage img =
            speckleFrame([&](double c, double r) { return target(c, r) || neighbour(c, r); }, 50,
                         140, 1.5, 50 + frame);
        const auto r = seg->segment(img.view(), pose);
        REQUIRE(r.has_value());
        REQUIRE(r->contours.size() == 1);
        CHECK(contourDice(*r, pose, truth) >= 0.95);
      }
    }
  }

  TEST_CASE("a segmented region that ends gives empty slices, not an error, until reset") {
    auto seg = Segmenter::create(SegmentOptions{});
    REQUIRE(seg.has_value());
    const Mat4 pose = Mat4::scale(kPixelMm, kPixelMm, 1.0);
    const auto disc = [](double radius) {
      return [radius](double c, double r) { return std::hypot(c - 320, r - 240) <= radius; };
    };
    for (const double radius : {60.0, 48.0, 36.0, 24.0}) {
      const auto result = seg->segment(speckleFrame(disc(radius), 50, 150).view(), pose);
      REQUIRE(result.has_value());
      CHECK(result->contours.size() == 1);
      CHECK(seg->trackedContours().size() == 1);
    }
    const GrayImage empty = speckleFrame([](double, double) { return false; }, 50, 150, 1.5, 3);
    auto ended = seg->segment(empty.view(), pose);
    REQUIRE(ended.has_value());
    CHECK(ended->contours.empty());
    CHECK(seg->trackedContours().empty());
    CHECK(seg->phase() == Segmenter::Phase::Ended);
    // Once ended, a target reappearing is not picked up by itself ...
    const GrayImage again = speckleFrame(disc(60), 50, 150, 1.5, 4);
    auto stillEnded = seg->segment(again.view(), pose);
    REQUIRE(stillEnded.has_value());
    CHECK(stillEnded->contours.empty());
    CHECK(seg->trackedContours().empty());
    // ... but after reset() it is seeded afresh.
    seg->reset();
    CHECK(seg->phase() == Segmenter::Phase::Seeking);
    auto found = seg->segment(again.view(), pose);
    REQUIRE(found.has_value());
    CHECK(found->contours.size() == 1);
  }

  TEST_CASE("threshold segmentation keeps the hole of a ring and drops specks under minAreaMm2") {
    // A ring (radii 40 and 20 px) at gray 200 on 30, with light noise, and a 2 x 2 px speck.
    const auto isRing = [](double c, double r) {
      const double d = std::hypot(c - 160, r - 120);
      return d <= 40 && d >= 20;
    };
    GrayImage img = maskWhere(320, 240, isRing);
    std::mt19937 rng(5);
    std::uniform_int_distribution<int> noise(-10, 10);
    for (auto& p : img.pixels) p = static_cast<std::uint8_t>((p != 0 ? 200 : 30) + noise(rng));
    for (int r = 20; r < 22; ++r) {
      for (int c = 20; c < 22; ++c) img.pixels[static_cast<std::size_t>(r * 320 + c)] = 220;
    }
    const Mat4 pose = Mat4::scale(0.5, 0.5, 1.0);  // the speck is 1 mm^2
    SUBCASE("an 8-bit window") {
      SegmentOptions o;
      o.mode = SegmentOptions::Mode::Threshold;
      o.windowBits = 8;
      o.windowLo = 100;
      o.windowHi = 255;
      auto seg = Segmenter::create(o);
      REQUIRE(seg.has_value());
      const auto result = seg->segment(img.view(), pose);
      REQUIRE(result.has_value());
      REQUIRE(result->contours.size() == 2);
      checkSliceContract(*result, o.minAreaMm2);
      const auto& a = result->contours[0].points;
      const auto& b = result->contours[1].points;
      const bool isAOuter = std::abs(signedArea(a)) > std::abs(signedArea(b));
      const auto& outer = isAOuter ? a : b;
      const auto& hole = isAOuter ? b : a;
      CHECK(containsPoint(outer, hole.front()));
      // Areas within 2 % of the discs (pi r^2 at 0.25 mm^2 a pixel).
      CHECK(std::abs(signedArea(outer)) == doctest::Approx(std::numbers::pi * 400.0).epsilon(0.02));
      CHECK(std::abs(signedArea(hole)) == doctest::Approx(std::numbers::pi * 100.0).epsilon(0.02));
      CHECK(contourDice(*result, pose, maskWhere(320, 240, isRing)) >= 0.98);
    }
    SUBCASE("the default 12-bit window 1250..4095 is gray 77.8..255") {
      SegmentOptions o;
      o.mode = SegmentOptions::Mode::Threshold;
      auto seg = Segmenter::create(o);
      REQUIRE(seg.has_value());
      const auto result = seg->segment(img.view(), pose);
      REQUIRE(result.has_value());
      CHECK(result->contours.size() == 2);
      GrayImage gray77(img);
      for (auto& p : gray77.pixels) p = 77;  // just below the window
      const auto none = seg->segment(gray77.view(), pose);
      REQUIRE(none.has_value());
      CHECK(none->contours.empty());
      for (auto& p : gray77.pixels) p = 78;  // just inside: the whole frame
      const auto all = seg->segment(gray77.view(), pose);
      REQUIRE(all.has_value());
      CHECK(all->contours.size() == 1);
    }
  }

  TEST_CASE("segmenting a frame with a tilted pose is an error naming the tilt") {
    const GrayImage img =
        speckleFrame([](double c, double r) { return std::hypot(c - 320, r - 240) < 50; }, 50, 150);
    auto seg = Segmenter::create(SegmentOptions{});
    REQUIRE(seg.has_value());
    Mat4 pose = Mat4::scale(kPixelMm, kPixelMm, 1.0);
    pose.m[8] = 0.01;  // z grows along the columns: a 2.9 degree tilt
    const auto r = seg->segment(img.view(), pose);
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().code == ErrorCode::BadInput);
    CHECK(mentions(r.error(), "tilts the image plane by 2.86"));
    CHECK(mentions(r.error(), "degrees"));
    CHECK(seg->phase() == Segmenter::Phase::Seeking);  // state unchanged
    CHECK_FALSE(framePlane(pose).has_value());
    // A tolerated tilt: contours in x, y, the z of the frame's centre.
    SegmentOptions tolerant;
    tolerant.maxTiltDeg = 3.0;
    auto lenient = Segmenter::create(tolerant);
    REQUIRE(lenient.has_value());
    const auto tilted = lenient->segment(img.view(), pose);
    REQUIRE(tilted.has_value());
    CHECK(tilted->contours.size() == 1);
    CHECK(tilted->zMm == doctest::Approx(0.01 * 319.5));
    pose.m[8] = 0.0;
    pose.m[5] = 0.0;  // rows map nowhere: singular
    CHECK_FALSE(seg->segment(img.view(), pose).has_value());
  }

  TEST_CASE(
      "segmenting empty images, bad strides, seeds off the frame or with bad options is an error") {
    auto seg = Segmenter::create(SegmentOptions{});
    REQUIRE(seg.has_value());
    const Mat4 pose = Mat4::identity();
    const std::vector<std::uint8_t> pixels(100, 0);
    CHECK_FALSE(seg->segment(ImageView{}, pose).has_value());
    CHECK_FALSE(seg->segment(ImageView{pixels.data(), 0, 10, 10}, pose).has_value());
    CHECK_FALSE(seg->segment(ImageView{pixels.data(), 10, 0, 10}, pose).has_value());
    const auto stride = seg->segment(ImageView{pixels.data(), 10, 10, 5}, pose);
    REQUIRE_FALSE(stride.has_value());
    CHECK(mentions(stride.error(), "stride"));
    const auto empty = seg->segment(ImageView{nullptr, 10, 10, 10}, pose);
    REQUIRE_FALSE(empty.has_value());
    CHECK(mentions(empty.error(), "empty image"));

    SegmentOptions off;
    off.seedMm = Vec2{50.0, 5.0};
    auto offSeg = Segmenter::create(off);
    REQUIRE(offSeg.has_value());
    const auto outside = offSeg->segment(ImageView{pixels.data(), 10, 10, 10}, pose);
    REQUIRE_FALSE(outside.has_value());
    CHECK(mentions(outside.error(), "outside"));

    SegmentOptions bad;
    bad.medianKernelPx = 4;
    CHECK_FALSE(Segmenter::create(bad).has_value());
    bad = SegmentOptions{};
    bad.windowLo = 300;
    bad.windowHi = 200;
    CHECK_FALSE(Segmenter::create(bad).has_value());
    bad = SegmentOptions{};
    bad.windowBits = 8;  // default window 1250..4095 does not fit 8 bits
    const auto window = Segmenter::create(bad);
    REQUIRE_FALSE(window.has_value());
    CHECK(mentions(window.error(), "window"));
    bad = SegmentOptions{};
    bad.minAreaMm2 = std::nan("");
    CHECK_FALSE(Segmenter::create(bad).has_value());
    bad = SegmentOptions{};
    bad.edgeShiftPerSpeckle = -0.5;
    const auto shift = Segmenter::create(bad);
    REQUIRE_FALSE(shift.has_value());
    CHECK(mentions(shift.error(), "edgeShiftPerSpeckle"));
    bad = SegmentOptions{};
    bad.edgeRimShiftPerSpeckle = 3.5;
    const auto rim = Segmenter::create(bad);
    REQUIRE_FALSE(rim.has_value());
    CHECK(mentions(rim.error(), "edgeRimShiftPerSpeckle"));
    // Shares in 0..1, named in the error.
    const std::pair<double SegmentOptions::*, const char*> shares[] = {
        {&SegmentOptions::mergeGapShare, "mergeGapShare"},
        {&SegmentOptions::downBeamBandCut, "downBeamBandCut"},
        {&SegmentOptions::concavityFillShare, "concavityFillShare"}};
    for (const auto& [member, name] : shares) {
      for (const double value : {-0.1, 1.5, std::nan("")}) {
        bad = SegmentOptions{};
        bad.*member = value;
        const auto refused = Segmenter::create(bad);
        REQUIRE_FALSE(refused.has_value());
        CHECK(mentions(refused.error(), name));
      }
    }
    // The edge level's dB span: 0 (off) or 10..200.
    for (const double value : {-1.0, 5.0, 250.0, std::nan("")}) {
      bad = SegmentOptions{};
      bad.edgeLevelRangeDb = value;
      const auto refused = Segmenter::create(bad);
      REQUIRE_FALSE(refused.has_value());
      CHECK(mentions(refused.error(), "edgeLevelRangeDb"));
    }
    for (const double value : {0.0, 10.0, 60.0, 200.0}) {
      SegmentOptions fine;
      fine.edgeLevelRangeDb = value;
      CHECK(Segmenter::create(fine).has_value());
    }
    // The rim from which the edge level applies in full: 0..20 dB.
    for (const double value : {-0.5, 25.0, std::nan("")}) {
      bad = SegmentOptions{};
      bad.edgeLevelRimDb = value;
      const auto refused = Segmenter::create(bad);
      REQUIRE_FALSE(refused.has_value());
      CHECK(mentions(refused.error(), "edgeLevelRimDb"));
    }
    for (const double value : {0.0, 2.0, 20.0}) {
      SegmentOptions fine;
      fine.edgeLevelRimDb = value;
      CHECK(Segmenter::create(fine).has_value());
    }
  }

  TEST_CASE("segmenting an all-black frame gives an empty result in every mode") {
    const std::vector<std::uint8_t> black(640 * 480, 0);
    for (const auto mode : {SegmentOptions::Mode::Ultrasound, SegmentOptions::Mode::Threshold}) {
      for (const auto boundary :
           {SegmentOptions::Boundary::Region, SegmentOptions::Boundary::Radial}) {
        SegmentOptions o;
        o.mode = mode;
        o.boundary = boundary;
        auto seg = Segmenter::create(o);
        REQUIRE(seg.has_value());
        const auto r =
            seg->segment(ImageView{black.data(), 640, 480, 640}, Mat4::scale(0.3, 0.3, 1.0));
        REQUIRE(r.has_value());
        CHECK(r->contours.empty());
        CHECK(seg->phase() == Segmenter::Phase::Seeking);
      }
    }
  }

  TEST_CASE(
      "segmenting odd sizes, noise and extreme frames never crashes and keeps the output "
      "contract") {
    std::mt19937 rng(11);
    const int sizes[][2] = {{1, 1},   {2, 3},   {3, 2},   {7, 5},
                            {16, 16}, {33, 17}, {200, 9}, {640, 480}};
    for (const auto& wh : sizes) {
      const int w = wh[0], h = wh[1];
      std::vector<std::uint8_t> pixels(static_cast<std::size_t>(w + 3) *
                                       static_cast<std::size_t>(h));
      for (int pattern = 0; pattern < 4; ++pattern) {
        for (int r = 0; r < h; ++r) {
          for (int c = 0; c < w + 3; ++c) {
            const int v = pattern == 0   ? static_cast<int>(rng() % 256)
                          : pattern == 1 ? 255
                          : pattern == 2 ? (c * 255) / std::max(1, w - 1)
                                         : ((c / 4 + r / 4) % 2) * 255;
            pixels[static_cast<std::size_t>(r * (w + 3) + c)] =
                static_cast<std::uint8_t>(std::clamp(v, 0, 255));
          }
        }
        for (const auto mode :
             {SegmentOptions::Mode::Ultrasound, SegmentOptions::Mode::Threshold}) {
          for (const auto boundary :
               {SegmentOptions::Boundary::Region, SegmentOptions::Boundary::Radial}) {
            SegmentOptions o;
            o.mode = mode;
            o.boundary = boundary;
            o.windowBits = 8;
            o.windowLo = 100;
            o.windowHi = 200;
            o.minAreaMm2 = 0.0;
            auto seg = Segmenter::create(o);
            REQUIRE(seg.has_value());
            for (int frame = 0; frame < 3; ++frame) {  // seeding, then tracking
              CAPTURE(w);
              CAPTURE(h);
              CAPTURE(pattern);
              const auto r =
                  seg->segment(ImageView{pixels.data(), w, h, w + 3}, Mat4::scale(0.1, 0.1, 1.0));
              REQUIRE(r.has_value());
              if (w * h <= 400 * 400) checkSliceContract(*r, 0.0);
            }
          }
        }
      }
    }
  }

  TEST_CASE("segmenting with random options, poses and pixel sizes never crashes") {
    std::mt19937 rng(23);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int trial = 0; trial < 60; ++trial) {
      CAPTURE(trial);
      const int w = 16 + static_cast<int>(rng() % 150), h = 16 + static_cast<int>(rng() % 120);
      const Ellipse e{unit(rng) * w, unit(rng) * h, 3.0 + unit(rng) * w / 2,
                      3.0 + unit(rng) * h / 2, unit(rng) * 3.0};
      SpeckleFrameSpec spec;
      spec.width = w;
      spec.height = h;
      spec.targetGray = unit(rng) * 255;
      spec.backgroundGray = unit(rng) * 255;
      spec.grainPx = unit(rng) * 3;
      spec.seed = static_cast<std::uint32_t>(trial);
      const GrayImage img =
          renderSpeckleFrame(spec, [&](double c, double r) { return e.contains(c, r); });
      SegmentOptions o;
      o.boundary =
          rng() % 2 == 0 ? SegmentOptions::Boundary::Region : SegmentOptions::Boundary::Radial;
      o.downsample = static_cast<int>(rng() % 9);
      o.medianKernelPx = 1 + 2 * static_cast<int>(rng() % 4);
      o.smoothSigmaPx = unit(rng) * 5;
      o.openingRadiusMm = unit(rng) * 2;
      o.closingRadiusMm = unit(rng) * 2;
      o.trackBandMm = 0.05 + unit(rng) * 10;
      o.minAreaMm2 = unit(rng) * 3;
      o.fillHoles = rng() % 2 == 0;
      o.edgeWidthMm = 0.1 + unit(rng) * 3;
      o.mergeGapShare = unit(rng);
      o.trendKeepsApproach = rng() % 2 == 0;
      const double pixelMm = std::pow(10.0, -4.0 + 7.0 * unit(rng));  // 1e-4 .. 1e3 mm
      const double a = unit(rng) * 6.3;
      Mat4 pose = Mat4::translation(unit(rng) * 100, unit(rng) * 100, unit(rng) * 10);
      pose.m[0] = pixelMm * std::cos(a);
      pose.m[1] = -pixelMm * std::sin(a);
      pose.m[4] = pixelMm * std::sin(a);
      pose.m[5] = pixelMm * std::cos(a);
      const auto seedMm = pose.apply(unit(rng) * (w - 1), unit(rng) * (h - 1), 0.0);
      o.seedMm = Vec2{seedMm[0], seedMm[1]};
      auto seg = Segmenter::create(o);
      REQUIRE(seg.has_value());
      for (int frame = 0; frame < 3; ++frame) {
        const auto r = seg->segment(img.view(), pose);
        REQUIRE_MESSAGE(r.has_value(), (r ? std::string() : r.error().message));
        checkSliceContract(*r, o.minAreaMm2);
      }
    }
  }

  TEST_CASE("segmented contours follow an in-plane rotated and shifted pose") {
    // The same frame under two poses: the contours must map to the same pixels.
    const Ellipse e{300, 260, 90, 60, 0.3};
    const auto inside = [&](double c, double r) { return e.contains(c, r); };
    const GrayImage img = speckleFrame(inside, 40, 150);
    const double a = 30.0 * std::numbers::pi / 180.0;
    Mat4 rotated = Mat4::scale(kPixelMm, kPixelMm, 1.0);
    rotated.m[0] = kPixelMm * std::cos(a);
    rotated.m[1] = -kPixelMm * std::sin(a);
    rotated.m[4] = kPixelMm * std::sin(a);
    rotated.m[5] = kPixelMm * std::cos(a);
    rotated.m[3] = 12.0;
    rotated.m[7] = -30.0;
    rotated.m[11] = -4.0;
    rotated.m[10] = 0.5;  // free: the plane's own z axis
    auto seg = Segmenter::create(SegmentOptions{});
    REQUIRE(seg.has_value());
    const auto r = seg->segment(img.view(), rotated);
    REQUIRE(r.has_value());
    CHECK(r->zMm == doctest::Approx(-4.0));
    REQUIRE(r->contours.size() == 1);
    CHECK(contourDice(*r, rotated, maskWhere(640, 480, inside)) >= 0.95);
    // The reuse overload gives the same answer when tracking from the same prior.
    auto seg2 = Segmenter::create(SegmentOptions{});
    SliceContours reused;
    REQUIRE(seg2->segment(img.view(), rotated, reused).has_value());
    CHECK(reused == *r);
  }

  TEST_CASE(
      "the segmentation's marching squares give one loop per component and keep diagonal "
      "neighbours apart") {
    LevelContourTracer tracer;
    std::vector<Vec2> points;
    std::vector<std::uint32_t> starts;
    SUBCASE("a disc's level set is within 0.05 px of the circle") {
      std::vector<float> v(64 * 64);
      for (int j = 0; j < 64; ++j) {
        for (int i = 0; i < 64; ++i)
          v[static_cast<std::size_t>(j * 64 + i)] =
              20.0F - static_cast<float>(std::hypot(i - 31.3, j - 30.6));
      }
      tracer.trace(v, 64, 64, points, starts);
      REQUIRE(starts.size() == 1);
      for (const Vec2& p : points)
        CHECK(std::hypot(p.x - 31.3, p.y - 30.6) == doctest::Approx(20.0).epsilon(0.0025));
    }
    SUBCASE("a checkerboard of single samples") {
      std::vector<float> v(9 * 9, -1.0F);
      for (int j = 2; j <= 6; ++j) {
        for (int i = 2; i <= 6; ++i)
          v[static_cast<std::size_t>(j * 9 + i)] = ((i + j) % 2 == 0) ? 1.0F : -1.0F;
      }
      tracer.trace(v, 9, 9, points, starts);
      SliceContours s;
      for (std::size_t k = 0; k < starts.size(); ++k) {
        const std::size_t end = k + 1 < starts.size() ? starts[k + 1] : points.size();
        s.contours.push_back(Polygon{
            {points.begin() + starts[k], points.begin() + static_cast<std::ptrdiff_t>(end)}});
      }
      CHECK(starts.size() == 13);  // saddles with mean < 0 keep the 13 inside samples apart
      checkSliceContract(s, 0.0);
    }
    SUBCASE("samples on the grid border count as outside") {
      std::vector<float> v(5 * 4, 1.0F);
      tracer.trace(v, 5, 4, points, starts);
      REQUIRE(starts.size() == 1);
      for (const Vec2& p : points) {
        CHECK(p.x > 0.0);
        CHECK(p.x < 4.0);
      }
    }
  }

  TEST_CASE(
      "segmentation masks: rasterized contours sample pixel centres and Dice compares masks") {
    const Mat4 pose = Mat4::translation(10.0, 20.0, 0.0) * Mat4::scale(0.5, 0.5, 1.0);
    // The square of pixel centres 2..5 x 3..6, drawn half a pixel out: 16 pixels.
    const Polygon sq{{{10.0 + 0.75, 20.0 + 1.25},
                      {10.0 + 2.75, 20.0 + 1.25},
                      {10.0 + 2.75, 20.0 + 3.25},
                      {10.0 + 0.75, 20.0 + 3.25}}};
    GrayImage m;
    rasterizeContours(std::span<const Polygon>(&sq, 1), pose, 10, 10, m);
    CHECK(std::count(m.pixels.begin(), m.pixels.end(), 255) == 16);
    CHECK(m.pixels[static_cast<std::size_t>(3 * 10 + 2)] == 255);
    CHECK(m.pixels[static_cast<std::size_t>(2 * 10 + 2)] == 0);
    CHECK(diceCoefficient(m.view(), m.view()) == doctest::Approx(1.0));
    GrayImage none;
    rasterizeContours({}, pose, 10, 10, none);
    CHECK(diceCoefficient(m.view(), none.view()) == doctest::Approx(0.0));
    CHECK(diceCoefficient(none.view(), none.view()) == doctest::Approx(1.0));
  }

  TEST_CASE(
      "segmenting HC18 fetal heads: Radial reaches Dice >= 0.75 each (0.88 mean), Region 0.6 "
      "(0.8)") {
    // Measured: 0.954 0.938 0.924 0.957 0.971 (mean 0.949). The Region boundary reaches
    // 0.921 0.666 0.897 0.846 0.932 (mean 0.852): the heads' insides are textured, not one
    // gray level, and parts of them fall on the fluid's side of the threshold. Region also
    // guards the seeded-frame rule: where the region only surrounds the seed (010: the
    // head's centre reads bright), it is still the target.
    const auto dir = test::sharedDataDir() / "hc18-subset";
    std::ifstream csv(dir / "training_set_pixel_size_and_HC.csv");
    REQUIRE(csv.good());
    std::string line;
    std::vector<std::pair<std::string, double>> sizes;
    while (std::getline(csv, line)) {
      std::stringstream ss(line);
      std::string name, px;
      if (std::getline(ss, name, ',') && std::getline(ss, px, ',') && name.size() > 3) {
        if (std::isdigit(static_cast<unsigned char>(px.front())))
          sizes.emplace_back(name, std::stod(px));
      }
    }
    for (const auto boundary :
         {SegmentOptions::Boundary::Radial, SegmentOptions::Boundary::Region}) {
      const bool isRadial = boundary == SegmentOptions::Boundary::Radial;
      CAPTURE(isRadial);
      double sum = 0.0;
      int count = 0;
      for (const char* id : {"000", "001", "002", "003", "010"}) {
        CAPTURE(id);
        const auto img = readGrayImage(dir / (std::string(id) + "_HC.png"));
        auto truth = readGrayImage(dir / (std::string(id) + "_HC_Annotation.png"));
        REQUIRE(img.has_value());
        REQUIRE(truth.has_value());
        const auto px = std::find_if(sizes.begin(), sizes.end(), [&](const auto& s) {
          return s.first == std::string(id) + "_HC.png";
        });
        REQUIRE(px != sizes.end());
        double sc = 0.0, sr = 0.0, n = 0.0;  // seed: the annotation's centroid
        for (int r = 0; r < truth->height; ++r) {
          for (int c = 0; c < truth->width; ++c) {
            if (truth->pixels[static_cast<std::size_t>(r * truth->width + c)] > 127) {
              sc += c;
              sr += r;
              n += 1.0;
            }
          }
        }
        REQUIRE(n > 0.0);
        SegmentOptions o;
        o.boundary = boundary;
        o.seedMm = Vec2{sc / n * px->second, sr / n * px->second};
        auto seg = Segmenter::create(o);
        REQUIRE(seg.has_value());
        const Mat4 pose = Mat4::scale(px->second, px->second, 1.0);
        const auto r = seg->segment(img->view(), pose);
        REQUIRE(r.has_value());
        for (auto& p : truth->pixels) p = p > 127 ? 255 : 0;
        const double dice = contourDice(*r, pose, *truth);
        CHECK(dice >= (isRadial ? 0.75 : 0.6));
        sum += dice;
        ++count;
      }
      CHECK(sum / count >= (isRadial ? 0.88 : 0.8));
    }
  }
}
