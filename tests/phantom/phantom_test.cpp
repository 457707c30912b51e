#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "acquire/frame.hpp"
#include "phantom/phantom.hpp"
#include "recon/geometry.hpp"

using contessa::Mat4;
using contessa::acquire::Frame;
using contessa::phantom::kFrameIntervalNs;
using contessa::phantom::PhantomOptions;
using contessa::phantom::PhantomSource;
using contessa::recon::SliceContours;
using contessa::recon::Vec2;

namespace {

PhantomOptions optionsFor(const char* shape, std::uint64_t seed = 1) {
  PhantomOptions o;
  o.shape = shape;
  o.seed = seed;
  return o;
}

PhantomSource openOrFail(const PhantomOptions& o) {
  auto src = PhantomSource::open(o);
  REQUIRE_MESSAGE(src.has_value(), (src ? std::string() : src.error().message));
  return std::move(*src);
}

std::vector<Frame> readAll(PhantomSource& src) {
  std::vector<Frame> frames;
  Frame f;
  while (true) {
    auto more = src.next(f);
    REQUIRE(more.has_value());
    if (!*more) break;
    frames.push_back(f);
  }
  return frames;
}

// A truth point mapped back to pixel coordinates through the frame's pose (scale + shift).
Vec2 toPixel(const Mat4& pose, Vec2 p) {
  return {(p.x - pose.at(0, 3)) / pose.at(0, 0), (p.y - pose.at(1, 3)) / pose.at(1, 1)};
}

// Even-odd scanline fill of a slice's contours at pixel centres: 1 inside, 0 outside.
std::vector<std::uint8_t> insideMask(const SliceContours& slice, const Mat4& pose, int width,
                                     int height) {
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(width) * static_cast<std::size_t>(height),
                                 0);
  std::vector<double> crossings;
  for (int r = 0; r < height; ++r) {
    crossings.clear();
    for (const auto& poly : slice.contours) {
      const std::size_t n = poly.points.size();
      for (std::size_t i = 0; i < n; ++i) {
        const Vec2 a = toPixel(pose, poly.points[i]), b = toPixel(pose, poly.points[(i + 1) % n]);
        if ((a.y <= r) != (b.y <= r))
          crossings.push_back(a.x + (r - a.y) / (b.y - a.y) * (b.x - a.x));
      }
    }
    std::sort(crossings.begin(), crossings.end());
    for (std::size_t i = 0; i + 1 < crossings.size(); i += 2) {
      const int c0 = std::max(0, static_cast<int>(std::ceil(crossings[i])));
      const int c1 = std::min(width - 1, static_cast<int>(std::floor(crossings[i + 1])));
      for (int c = c0; c <= c1; ++c) mask[static_cast<std::size_t>(r * width + c)] = 1;
    }
  }
  return mask;
}

// Gradient magnitude (Sobel) of the image smoothed by a 7 x 7 box (1.4 mm at 0.2 mm pixels, about
// two speckle grains), so speckle does not swamp the organ's edge.
std::vector<double> smoothedGradient(const Frame& f) {
  const int w = f.width, h = f.height;
  auto px = [&](int c, int r) {
    c = std::clamp(c, 0, w - 1);
    r = std::clamp(r, 0, h - 1);
    return static_cast<double>(f.pixels[static_cast<std::size_t>(r * f.strideBytes + c)]);
  };
  std::vector<double> smooth(static_cast<std::size_t>(w * h));
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      double s = 0.0;
      for (int dr = -3; dr <= 3; ++dr) {
        for (int dc = -3; dc <= 3; ++dc) s += px(c + dc, r + dr);
      }
      smooth[static_cast<std::size_t>(r * w + c)] = s / 49.0;
    }
  }
  auto sm = [&](int c, int r) {
    return smooth[static_cast<std::size_t>(std::clamp(r, 0, h - 1) * w + std::clamp(c, 0, w - 1))];
  };
  std::vector<double> grad(smooth.size());
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const double gx = sm(c + 1, r - 1) + 2 * sm(c + 1, r) + sm(c + 1, r + 1) - sm(c - 1, r - 1) -
                        2 * sm(c - 1, r) - sm(c - 1, r + 1);
      const double gy = sm(c - 1, r + 1) + 2 * sm(c, r + 1) + sm(c + 1, r + 1) - sm(c - 1, r - 1) -
                        2 * sm(c, r - 1) - sm(c + 1, r - 1);
      grad[static_cast<std::size_t>(r * w + c)] = std::hypot(gx, gy) / 8.0;
    }
  }
  return grad;
}

const char* const kShapes[] = {"prostate", "tube-split", "torus"};

}  // namespace

TEST_SUITE("phantom") {
  TEST_CASE("The same seed gives byte-identical frames and another seed gives different ones") {
    for (const char* shape : kShapes) {
      CAPTURE(shape);
      PhantomSource a = openOrFail(optionsFor(shape, 7));
      PhantomSource b = openOrFail(optionsFor(shape, 7));
      PhantomSource c = openOrFail(optionsFor(shape, 8));
      const auto fa = readAll(a), fb = readAll(b), fc = readAll(c);
      REQUIRE(fa.size() == fb.size());
      REQUIRE(fa.size() == fc.size());
      for (std::size_t k = 0; k < fa.size(); ++k) {
        CAPTURE(k);
        CHECK(fa[k].pixels == fb[k].pixels);
        CHECK(fa[k].pixels != fc[k].pixels);
        CHECK(fa[k].pose == fc[k].pose);  // the seed moves speckle, not geometry
      }
      CHECK(a.truth() == c.truth());
      // Frames of one sweep differ from each other too (each has its own speckle).
      CHECK(fa[0].pixels != fa[1].pixels);
    }
  }

  TEST_CASE("Frames come with the documented count, size, index, timestamp and pose") {
    PhantomOptions o = optionsFor("prostate");
    o.width = 200;
    o.height = 160;
    o.pixelMm = 0.25;
    o.frames = 9;
    PhantomSource src = openOrFail(o);
    CHECK(src.frameCountHint() == 9);
    CHECK(src.truth().slices.size() == 9);
    CHECK(src.describe().find("prostate") != std::string::npos);
    CHECK(src.warnings().empty());
    const auto frames = readAll(src);
    REQUIRE(frames.size() == 9);
    Frame extra;
    auto more = src.next(extra);
    REQUIRE(more.has_value());
    CHECK_FALSE(*more);  // stays at the end
    for (std::size_t k = 0; k < frames.size(); ++k) {
      CAPTURE(k);
      const Frame& f = frames[k];
      CHECK(f.width == 200);
      CHECK(f.height == 160);
      CHECK(f.strideBytes == 200);
      CHECK(f.pixels.size() == 200U * 160U);
      CHECK(f.index == k);
      CHECK(f.hasTimestamp);
      CHECK(f.timestampNs == static_cast<std::int64_t>(k) * kFrameIntervalNs);
      CHECK(f.hasPose);
      CHECK(f.isValid);
      CHECK(f.pose == src.poseOf(k));
      // Pixel pitch on the diagonal, no rotation, plane z = the truth slice's z.
      CHECK(f.pose.at(0, 0) == doctest::Approx(0.25));
      CHECK(f.pose.at(1, 1) == doctest::Approx(0.25));
      CHECK(f.pose.at(0, 1) == 0.0);
      CHECK(f.pose.at(1, 0) == 0.0);
      CHECK(f.pose.apply(13.0, 17.0, 0.0)[2] == src.truth().slices[k].zMm);
      // One pixel right is +x by a pitch; one row down is +y (deeper) by a pitch.
      const auto p0 = f.pose.apply(10.0, 10.0, 0.0), p1 = f.pose.apply(11.0, 11.0, 0.0);
      CHECK(p1[0] - p0[0] == doctest::Approx(0.25));
      CHECK(p1[1] - p0[1] == doctest::Approx(0.25));
    }
    for (std::size_t k = 1; k < frames.size(); ++k) {
      CHECK(src.truth().slices[k].zMm > src.truth().slices[k - 1].zMm);
    }
  }

  TEST_CASE(
      "Every truth contour lies inside the image, with a margin, mapped back through its pose") {
    for (const char* shape : kShapes) {
      CAPTURE(shape);
      PhantomSource src = openOrFail(optionsFor(shape));
      const PhantomOptions& o = src.options();
      CHECK(src.shapeScale() > 0.0);
      CHECK(src.shapeScale() <= 1.0);
      // maxFillFraction 0.8 leaves 10 % each side; 9 % allows for the box sampling.
      const double marginX = 0.09 * (o.width - 1), marginY = 0.09 * (o.height - 1);
      double minCol = 1e9, maxCol = -1e9, minRow = 1e9, maxRow = -1e9;
      REQUIRE(src.truth().slices.size() == o.frames);
      for (std::size_t k = 0; k < o.frames; ++k) {
        const auto& slice = src.truth().slices[k];
        CAPTURE(k);
        CHECK(slice.zMm == src.poseOf(k).at(2, 3));
        CHECK_FALSE(slice.contours.empty());  // the end frames still cut the shape
        for (const auto& poly : slice.contours) {
          CHECK(poly.points.size() >= 3);
          for (const Vec2 p : poly.points) {
            const Vec2 q = toPixel(src.poseOf(k), p);
            minCol = std::min(minCol, q.x);
            maxCol = std::max(maxCol, q.x);
            minRow = std::min(minRow, q.y);
            maxRow = std::max(maxRow, q.y);
          }
        }
      }
      CHECK(minCol >= marginX);
      CHECK(maxCol <= o.width - 1 - marginX);
      CHECK(minRow >= marginY);
      CHECK(maxRow <= o.height - 1 - marginY);
      // Centred laterally and at about half the depth (the xy box's centre on the image centre).
      CHECK(0.5 * (minCol + maxCol) == doctest::Approx(0.5 * (o.width - 1)).epsilon(0.02));
      CHECK(0.5 * (minRow + maxRow) == doctest::Approx(0.5 * (o.height - 1)).epsilon(0.02));
    }
  }

  TEST_CASE(
      "The prostate is shrunk to fit the field of view and keeps its true size in a larger one") {
    PhantomSource fitted = openOrFail(optionsFor("prostate"));
    CHECK(fitted.shapeScale() < 1.0);  // ~50 mm wide gland, 51.2 mm field
    PhantomOptions o = optionsFor("prostate");
    o.pixelMm = 0.4;  // 102 mm field
    o.frames = 4;
    PhantomSource wide = openOrFail(o);
    CHECK(wide.shapeScale() == 1.0);
    PhantomSource tube = openOrFail(optionsFor("tube-split"));
    CHECK(tube.shapeScale() == 1.0);
  }

  TEST_CASE("The organ is visible: darker inside than outside, with an edge along the truth") {
    // Stated margins, with their reasons. Inside: organ scatterers at -3 dB amplitude and 70 %
    // of the density (-4.5 dB in power) plus ~3 dB of shadow from the upper capsule: about
    // -7.5 dB, ~38 gray levels at 50 dB over 255, less the shadow that also darkens the outside
    // below the organ: ~25 measured. Over a sweep (tens of thousands of pixels of ~28-level
    // speckle spread) we require 15; frame by frame (fewer pixels) 8. Edge: the bright capsule
    // against the dark inside; the mean smoothed gradient on the truth curve must beat the
    // frames' mean gradient by 1.5x (~1.8 measured).
    constexpr double kMinContrastGray = 15.0;
    constexpr double kMinFrameContrastGray = 8.0;
    constexpr double kMinEdgeRatio = 1.5;
    for (const char* shape : kShapes) {
      CAPTURE(shape);
      PhantomSource src = openOrFail(optionsFor(shape, 3));
      const auto frames = readAll(src);
      double insideSum = 0.0, outsideSum = 0.0, edgeSum = 0.0, gradSum = 0.0;
      std::size_t insideCount = 0, outsideCount = 0, edgeCount = 0, gradCount = 0;
      for (std::size_t k = 0; k < frames.size(); ++k) {
        const Frame& f = frames[k];
        const auto& slice = src.truth().slices[k];
        const auto mask = insideMask(slice, f.pose, f.width, f.height);
        double frameInside = 0.0, frameOutside = 0.0;
        std::size_t frameInsideCount = 0;
        for (std::size_t i = 0; i < mask.size(); ++i) {
          if (mask[i] != 0) {
            frameInside += f.pixels[i];
            ++frameInsideCount;
          } else {
            frameOutside += f.pixels[i];
          }
        }
        // Every frame with a cross-section of >= 400 pixels (~20 speckle grains) shows it.
        if (frameInsideCount >= 400) {
          CAPTURE(k);
          CHECK(frameOutside / static_cast<double>(mask.size() - frameInsideCount) -
                    frameInside / static_cast<double>(frameInsideCount) >=
                kMinFrameContrastGray);
        }
        insideSum += frameInside;
        insideCount += frameInsideCount;
        outsideSum += frameOutside;
        outsideCount += mask.size() - frameInsideCount;
        const auto grad = smoothedGradient(f);
        for (const double g : grad) gradSum += g;
        gradCount += grad.size();
        for (const auto& poly : slice.contours) {
          for (const Vec2 p : poly.points) {
            const Vec2 q = toPixel(f.pose, p);
            const auto c = static_cast<int>(std::lround(q.x)),
                       r = static_cast<int>(std::lround(q.y));
            edgeSum += grad[static_cast<std::size_t>(r * f.width + c)];
            ++edgeCount;
          }
        }
      }
      REQUIRE(insideCount > 1000);
      const double insideMean = insideSum / static_cast<double>(insideCount);
      const double outsideMean = outsideSum / static_cast<double>(outsideCount);
      const double edgeMean = edgeSum / static_cast<double>(edgeCount);
      const double gradMean = gradSum / static_cast<double>(gradCount);
      MESSAGE(std::string(shape), ": inside ", insideMean, ", outside ", outsideMean,
              ", edge gradient ", edgeMean, " vs mean ", gradMean);
      CHECK(outsideMean - insideMean >= kMinContrastGray);
      CHECK(edgeMean >= kMinEdgeRatio * gradMean);
    }
  }

  TEST_CASE("An unknown shape or an out-of-range option is rejected naming what is wrong") {
    SUBCASE("unknown shape lists the valid names") {
      auto src = PhantomSource::open(optionsFor("banana"));
      REQUIRE_FALSE(src.has_value());
      CHECK(src.error().code == contessa::ErrorCode::BadInput);
      const std::string& m = src.error().message;
      CHECK(m.find("banana") != std::string::npos);
      for (const auto name : contessa::phantom::phantomShapeNames()) {
        CHECK(m.find(std::string(name)) != std::string::npos);
      }
    }
    SUBCASE("bad geometry and image knobs") {
      PhantomOptions o;
      std::string field;
      SUBCASE("width") {
        o.width = 8;
        field = "width";
      }
      SUBCASE("height") {
        o.height = 5000;
        field = "height";
      }
      SUBCASE("pixel") {
        o.pixelMm = -1.0;
        field = "pixelMm";
      }
      SUBCASE("frames") {
        o.frames = 0;
        field = "frames";
      }
      SUBCASE("fill") {
        o.maxFillFraction = 1.5;
        field = "maxFillFraction";
      }
      SUBCASE("tgc") {
        o.bmode.tgcFraction = 2.0;
        field = "tgcFraction";
      }
      SUBCASE("psf") {
        o.bmode.lateralSigmaMm = std::nan("");
        field = "lateralSigmaMm";
      }
      auto src = PhantomSource::open(o);
      REQUIRE_FALSE(src.has_value());
      CHECK(src.error().code == contessa::ErrorCode::BadInput);
      CHECK(src.error().message.find(field) != std::string::npos);
    }
  }

  TEST_CASE("The torus has slices of 2 contours and the tube split slices of 1 and of 2") {
    auto countsOf = [](const char* shape) {
      PhantomSource src = openOrFail(optionsFor(shape));
      std::vector<std::size_t> counts;
      for (const auto& s : src.truth().slices) counts.push_back(s.contours.size());
      return counts;
    };
    const auto torus = countsOf("torus");
    CHECK(std::count(torus.begin(), torus.end(), 2U) > 0);
    CHECK(torus.front() == 1);  // the ring's bottom and top are one blob each
    CHECK(torus.back() == 1);
    const auto tube = countsOf("tube-split");
    CHECK(std::count(tube.begin(), tube.end(), 1U) > 0);
    CHECK(std::count(tube.begin(), tube.end(), 2U) > 0);
    CHECK(std::all_of(tube.begin(), tube.end(), [](std::size_t n) { return n == 1 || n == 2; }));
    const auto prostate = countsOf("prostate");
    CHECK(std::all_of(prostate.begin(), prostate.end(), [](std::size_t n) { return n == 1; }));
  }

}  // TEST_SUITE
