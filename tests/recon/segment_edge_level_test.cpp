// The edge level: a dark target's sections drawn inside its blurred, log-compressed boundary
// move out to it at any contrast, holes shrink as outer boundaries grow, bright targets and a
// range of 0 are left alone, and bad frames and poses are errors that leave the slice as it was.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "platform/mat4.hpp"
#include "recon/contour_ops.hpp"
#include "recon/segment.hpp"
#include "recon/segment_edge_level.hpp"

using namespace contessa;
using namespace contessa::recon;

namespace {

constexpr double kPixelMm = 0.2;
constexpr int kSide = 160;  // 32 mm
constexpr double kRangeDb = 50.0;

// pixel (col, row) -> mm (0.2 col - 16, 0.2 row - 16) on z = 3.
Mat4 pose() { return Mat4::translation(-16.0, -16.0, 3.0) * Mat4::scale(kPixelMm, kPixelMm, 1.0); }

double normalCdf(double x) { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }

// A speckle-free B-mode image seen through `p` (pixel -> mm): echo power `innerDb` (relative to
// the tissue's 1) within radius `outer` mm of the origin and outside radius `hole` mm (0: no
// hole), blurred across the boundaries by a Gaussian of `blurMm`, log-compressed over kRangeDb
// to gray (tissue at 200); optionally a bright rim outside the outer boundary.
std::vector<std::uint8_t> image(double innerDb, double outer, double hole, double blurMm,
                                const Mat4& p = pose(), double rimDb = 0.0, double rimMm = 0.0) {
  std::vector<std::uint8_t> px(static_cast<std::size_t>(kSide) * kSide);
  const double inner = std::pow(10.0, innerDb / 10.0);
  for (int row = 0; row < kSide; ++row) {
    for (int col = 0; col < kSide; ++col) {
      const auto mm = p.apply(col, row, 0.0);
      const double r = std::hypot(mm[0], mm[1]);
      // The share of the target's power at this point: inside `outer`, outside `hole`.
      double share = normalCdf((outer - r) / blurMm);
      if (hole > 0.0) share -= normalCdf((hole - r) / blurMm);
      // A bright rim of `rimDb` over the tissue from `outer` to `outer` + `rimMm`.
      const double rimShare =
          rimMm > 0.0 ? normalCdf((outer + rimMm - r) / blurMm) - normalCdf((outer - r) / blurMm)
                      : 0.0;
      const double power = share * inner + rimShare * std::pow(10.0, rimDb / 10.0) +
                           std::max(0.0, 1.0 - share - rimShare);
      const double gray = 200.0 + 10.0 * std::log10(power) * 255.0 / kRangeDb;
      px[static_cast<std::size_t>(row) * kSide + col] =
          static_cast<std::uint8_t>(std::clamp(std::lround(gray), 0L, 255L));
    }
  }
  return px;
}

Polygon circle(double radius, bool clockwise = false) {
  Polygon p;
  for (int k = 0; k < 200; ++k) {
    const double t = 2.0 * std::numbers::pi * (clockwise ? -k : k) / 200.0;
    p.points.push_back(Vec2{std::cos(t), std::sin(t)} * radius);
  }
  return p;
}

// The mean distance of the points from the centre.
double meanRadius(const Polygon& p) {
  double sum = 0.0;
  for (const Vec2& q : p.points) sum += length(q);
  return sum / static_cast<double>(p.points.size());
}

EdgeLevelOptions options() {
  EdgeLevelOptions o;
  o.rangeDb = kRangeDb;
  return o;
}

}  // namespace

TEST_CASE("a dark disc drawn inside its blurred boundary moves out to it at any contrast") {
  for (const double innerDb : {-3.0, -10.0, -20.0}) {
    CAPTURE(innerDb);
    const std::vector<std::uint8_t> px = image(innerDb, 5.0, 0.0, 0.35);
    const ImageView view{px.data(), kSide, kSide, kSide};
    SliceContours slice;
    slice.zMm = 3.0;
    slice.contours.push_back(circle(4.5, true));  // any orientation in
    const auto moved = placeAtEdgeLevel(view, pose(), slice, options());
    REQUIRE(moved.has_value());
    CHECK(*moved == doctest::Approx(0.5).epsilon(0.15));
    REQUIRE(slice.contours.size() == 1);
    CHECK(signedArea(slice.contours[0].points) > 0.0);  // outer: counter-clockwise out
    CHECK(std::abs(meanRadius(slice.contours[0]) - 5.0) < 0.08);
    CHECK(slice.zMm == 3.0);
  }
}

TEST_CASE("the reading tells a bright rim from a plain step and leaves the slice as it was") {
  SliceContours slice;
  slice.contours.push_back(circle(4.6));
  const SliceContours before = slice;
  // A plain step: the bright level is the plateau's, nothing above it.
  const std::vector<std::uint8_t> plain = image(-10.0, 5.0, 0.0, 0.35);
  const auto a =
      readEdgeLevel(ImageView{plain.data(), kSide, kSide, kSide}, pose(), slice, options());
  REQUIRE(a.has_value());
  CHECK(slice == before);
  CHECK(a->votes == 200);
  CHECK(a->distanceMm == doctest::Approx(0.4).epsilon(0.2));
  CHECK(std::abs(a->rimDb) < 0.3);
  // A capsule of +6 dB, 0.4 mm thick, less blurred: the rim stands out (the
  // plateau is read from 1.1 mm outside the contour, here beyond the rim's blur).
  const std::vector<std::uint8_t> rim = image(-10.0, 5.0, 0.0, 0.2, pose(), 6.0, 0.4);
  const auto b =
      readEdgeLevel(ImageView{rim.data(), kSide, kSide, kSide}, pose(), slice, options());
  REQUIRE(b.has_value());
  CHECK(slice == before);
  CHECK(b->votes == 200);
  CHECK(b->rimDb > SegmentOptions{}.edgeLevelRimDb);  // the sweep would get the whole level
  CHECK(b->distanceMm > 0.1);
  CHECK(b->distanceMm < 0.8);
  // Nothing read: a range of 0, an empty slice, a bright target.
  EdgeLevelOptions off = options();
  off.rangeDb = 0.0;
  const auto c = readEdgeLevel(ImageView{plain.data(), kSide, kSide, kSide}, pose(), slice, off);
  REQUIRE(c.has_value());
  CHECK(c->votes == 0);
  CHECK(c->distanceMm == 0.0);
  const auto d = readEdgeLevel(ImageView{plain.data(), kSide, kSide, kSide}, pose(),
                               SliceContours{}, options());
  REQUIRE(d.has_value());
  CHECK(d->votes == 0);
  const std::vector<std::uint8_t> bright = image(10.0, 5.0, 0.0, 0.35);
  const auto e =
      readEdgeLevel(ImageView{bright.data(), kSide, kSide, kSide}, pose(), slice, options());
  REQUIRE(e.has_value());
  CHECK(e->votes == 0);
  CHECK(e->distanceMm == 0.0);
  CHECK(e->rimDb == 0.0);
}

TEST_CASE("the region offset moves the whole slice and refuses what it cannot do") {
  SliceContours slice;
  slice.zMm = 2.0;
  slice.contours.push_back(circle(4.0, true));
  slice.contours.push_back(circle(1.5));  // a hole, either orientation in
  SliceContours grown = slice;
  CHECK(offsetSliceRegion(grown, 0.5, 0.0) == 0.5);
  REQUIRE(grown.contours.size() == 2);
  CHECK(grown.zMm == 2.0);
  for (const Polygon& p : grown.contours) {
    const double r = meanRadius(p);
    CHECK((std::abs(r - 4.5) < 0.02 || std::abs(r - 1.0) < 0.02));
    CHECK((signedArea(p.points) > 0.0) == (r > 3.0));  // outer counter-clockwise, hole not
  }
  // Left alone: no distance, not finite, an empty slice, an inward distance taking the part.
  for (const double d : {0.0, 1e-6, std::numeric_limits<double>::quiet_NaN(),
                         std::numeric_limits<double>::infinity()}) {
    SliceContours same = slice;
    CHECK(offsetSliceRegion(same, d, 0.0) == 0.0);
    CHECK(same == slice);
  }
  SliceContours empty;
  CHECK(offsetSliceRegion(empty, 0.5, 0.0) == 0.0);
  SliceContours small;
  small.contours.push_back(circle(0.8));
  const SliceContours smallBefore = small;
  CHECK(offsetSliceRegion(small, -0.9, 0.0) == 0.0);
  CHECK(small == smallBefore);
}

TEST_CASE("a contour outside the boundary moves in, and a hole shrinks as the outer grows") {
  const std::vector<std::uint8_t> px = image(-10.0, 8.0, 3.0, 0.35);
  const ImageView view{px.data(), kSide, kSide, kSide};
  SliceContours slice;
  slice.contours.push_back(circle(7.6));         // 0.4 mm inside the outer boundary
  slice.contours.push_back(circle(3.4, false));  // the hole, 0.4 mm into the target
  const auto moved = placeAtEdgeLevel(view, pose(), slice, options());
  REQUIRE(moved.has_value());
  CHECK(*moved == doctest::Approx(0.4).epsilon(0.2));
  REQUIRE(slice.contours.size() == 2);
  const auto outer = std::max_element(
      slice.contours.begin(), slice.contours.end(),
      [](const Polygon& a, const Polygon& b) { return meanRadius(a) < meanRadius(b); });
  const auto hole =
      outer == slice.contours.begin() ? slice.contours.begin() + 1 : slice.contours.begin();
  CHECK(std::abs(meanRadius(*outer) - 8.0) < 0.1);
  CHECK(std::abs(meanRadius(*hole) - 3.0) < 0.1);
  CHECK(signedArea(outer->points) > 0.0);
  CHECK(signedArea(hole->points) < 0.0);

  // Drawn 0.4 mm outside instead: moved in.
  SliceContours wide;
  wide.contours.push_back(circle(8.4));
  wide.contours.push_back(circle(2.6));
  const auto back = placeAtEdgeLevel(view, pose(), wide, options());
  REQUIRE(back.has_value());
  CHECK(*back == doctest::Approx(-0.4).epsilon(0.2));
  REQUIRE(wide.contours.size() == 2);
  const double r0 = meanRadius(wide.contours[0]), r1 = meanRadius(wide.contours[1]);
  CHECK(std::abs(std::max(r0, r1) - 8.0) < 0.1);
  CHECK(std::abs(std::min(r0, r1) - 3.0) < 0.1);
}

TEST_CASE("the boundary is found the same through flipped and anisotropic poses") {
  // Rows running up (y flipped), and pixels 0.2 x 0.3 mm, the disc at -10 dB drawn 0.5 mm in.
  const Mat4 flipped = Mat4::translation(-16.0, 16.0, 3.0) * Mat4::scale(kPixelMm, -kPixelMm, 1.0);
  const Mat4 wide = Mat4::translation(-16.0, -24.0, 3.0) * Mat4::scale(kPixelMm, 0.3, 1.0);
  for (const Mat4& p : {flipped, wide}) {
    const std::vector<std::uint8_t> px = image(-10.0, 5.0, 0.0, 0.35, p);
    SliceContours slice;
    slice.contours.push_back(circle(4.5));
    const auto moved =
        placeAtEdgeLevel(ImageView{px.data(), kSide, kSide, kSide}, p, slice, options());
    REQUIRE(moved.has_value());
    CHECK(*moved == doctest::Approx(0.5).epsilon(0.2));
    REQUIRE(slice.contours.size() == 1);
    CHECK(std::abs(meanRadius(slice.contours[0]) - 5.0) < 0.1);
  }
}

TEST_CASE("an inward shift that would take a small part away leaves the slice alone") {
  // A large dark disc drawn 0.5 mm outside its boundary and a small one (0.4 mm) beside it.
  std::vector<std::uint8_t> px = image(-10.0, 5.0, 0.0, 0.35);
  SliceContours slice;
  slice.contours.push_back(circle(5.5));
  Polygon small = circle(0.4);
  for (Vec2& q : small.points) q = q + Vec2{10.0, 10.0};
  slice.contours.push_back(small);
  const SliceContours before = slice;
  const auto moved =
      placeAtEdgeLevel(ImageView{px.data(), kSide, kSide, kSide}, pose(), slice, options());
  REQUIRE(moved.has_value());
  CHECK(*moved == 0.0);
  CHECK(slice == before);
  // Without the small part the large one moves in.
  slice.contours.pop_back();
  const auto alone =
      placeAtEdgeLevel(ImageView{px.data(), kSide, kSide, kSide}, pose(), slice, options());
  REQUIRE(alone.has_value());
  CHECK(*alone == doctest::Approx(-0.5).epsilon(0.2));
}

TEST_CASE("a disc cut by the frame's edge and poses far off the frame are read safely") {
  // The disc's centre 2 mm inside the frame's left edge: only what lies on the frame is read.
  const Mat4 shifted = Mat4::translation(-2.0, -16.0, 3.0) * Mat4::scale(kPixelMm, kPixelMm, 1.0);
  const std::vector<std::uint8_t> px = image(-10.0, 5.0, 0.0, 0.35, shifted);
  const ImageView view{px.data(), kSide, kSide, kSide};
  SliceContours slice;
  slice.contours.push_back(circle(4.5));
  const auto moved = placeAtEdgeLevel(view, shifted, slice, options());
  REQUIRE(moved.has_value());
  CHECK(*moved == doctest::Approx(0.5).epsilon(0.2));
  // Translations and pixel sizes that put the slice 1e12 pixels away: left alone, no overflow.
  for (const Mat4& far : {Mat4::translation(1e12, 0.0, 3.0) * Mat4::scale(kPixelMm, kPixelMm, 1.0),
                          Mat4::scale(1e-10, 1e-10, 1.0)}) {
    SliceContours s;
    s.contours.push_back(circle(4.5));
    const SliceContours before = s;
    const auto r = placeAtEdgeLevel(view, far, s, options());
    REQUIRE(r.has_value());
    CHECK(*r == 0.0);
    CHECK(s == before);
  }
}

TEST_CASE("bright targets, a range of 0 and slices without a step are left alone") {
  SliceContours slice;
  slice.contours.push_back(circle(4.5));
  const SliceContours before = slice;
  // A bright disc (+10 dB) on darker tissue.
  const std::vector<std::uint8_t> bright = image(10.0, 5.0, 0.0, 0.35);
  const ImageView brightView{bright.data(), kSide, kSide, kSide};
  auto r = placeAtEdgeLevel(brightView, pose(), slice, options());
  REQUIRE(r.has_value());
  CHECK(*r == 0.0);
  CHECK(slice == before);
  // Off.
  const std::vector<std::uint8_t> dark = image(-10.0, 5.0, 0.0, 0.35);
  const ImageView darkView{dark.data(), kSide, kSide, kSide};
  EdgeLevelOptions off = options();
  off.rangeDb = 0.0;
  r = placeAtEdgeLevel(darkView, pose(), slice, off);
  REQUIRE(r.has_value());
  CHECK(*r == 0.0);
  CHECK(slice == before);
  // A uniform frame: no step anywhere.
  const std::vector<std::uint8_t> flat(static_cast<std::size_t>(kSide) * kSide, 120);
  r = placeAtEdgeLevel(ImageView{flat.data(), kSide, kSide, kSide}, pose(), slice, options());
  REQUIRE(r.has_value());
  CHECK(*r == 0.0);
  CHECK(slice == before);
  // A slice off the frame, and an empty one.
  SliceContours far;
  Polygon away = circle(2.0);
  for (Vec2& q : away.points) q = q + Vec2{500.0, 0.0};
  far.contours.push_back(away);
  const SliceContours farBefore = far;
  r = placeAtEdgeLevel(darkView, pose(), far, options());
  REQUIRE(r.has_value());
  CHECK(far == farBefore);
  SliceContours empty;
  r = placeAtEdgeLevel(darkView, pose(), empty, options());
  REQUIRE(r.has_value());
  CHECK(empty.contours.empty());
}

TEST_CASE("contours nesting refuses are left alone; non-finite options are errors") {
  const std::vector<std::uint8_t> px = image(-10.0, 5.0, 0.0, 0.35);
  const ImageView view{px.data(), kSide, kSide, kSide};
  SliceContours two;
  two.contours.push_back(Polygon{{Vec2{0.0, 0.0}, Vec2{1.0, 0.0}}});  // two points
  SliceContours crossing;
  crossing.contours.push_back(circle(4.5));
  Polygon other = circle(4.5);
  for (Vec2& q : other.points) q = q + Vec2{1.0, 0.0};
  crossing.contours.push_back(other);
  for (SliceContours* s : {&two, &crossing}) {
    const SliceContours before = *s;
    const auto r = placeAtEdgeLevel(view, pose(), *s, options());
    REQUIRE(r.has_value());
    CHECK(*r == 0.0);
    CHECK(*s == before);
  }
  SliceContours slice;
  slice.contours.push_back(circle(4.5));
  for (const double bad : {std::numeric_limits<double>::infinity(), std::nan("")}) {
    EdgeLevelOptions o = options();
    o.rangeDb = bad;
    const auto r = placeAtEdgeLevel(view, pose(), slice, o);
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().code == ErrorCode::BadInput);
    CHECK(r.error().message.find("finite") != std::string::npos);
  }
}

TEST_CASE("a frame without pixels and a pose off a plane are errors; the slice is unchanged") {
  SliceContours slice;
  slice.contours.push_back(circle(4.5));
  const SliceContours before = slice;
  auto r = placeAtEdgeLevel(ImageView{}, pose(), slice, options());
  REQUIRE_FALSE(r.has_value());
  CHECK(r.error().code == ErrorCode::BadInput);
  CHECK(slice == before);
  const std::vector<std::uint8_t> px = image(-10.0, 5.0, 0.0, 0.35);
  Mat4 singular = pose();
  singular.m[0] = 0.0;
  singular.m[4] = 0.0;  // the column axis gone
  r = placeAtEdgeLevel(ImageView{px.data(), kSide, kSide, kSide}, singular, slice, options());
  REQUIRE_FALSE(r.has_value());
  CHECK(r.error().code == ErrorCode::BadInput);
  CHECK(r.error().message.find("edge level") != std::string::npos);
  CHECK(slice == before);
}
