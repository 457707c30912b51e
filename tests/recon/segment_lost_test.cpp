// A tracked target that vanishes at nearly full size is lost, not ended (Segmenter::Phase::Lost,
// SegmentOptions::lostAreaShare): looked for again with its last contours as the prior.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "recon/contour_ops.hpp"
#include "recon/segment.hpp"
#include "recon/segment_synthetic.hpp"

using namespace contessa;
using namespace contessa::recon;

namespace {

constexpr double kPixelMm = 0.2;  // 640 x 480 synthetic frames: 128 x 96 mm

// A dark disc of 50 px about (cx, 240) in speckle (gray 50 in 150), or plain speckle.
GrayImage discFrame(double cx, std::uint32_t seed) {
  SpeckleFrameSpec spec;
  spec.targetGray = 50.0;
  spec.backgroundGray = 150.0;
  spec.seed = seed;
  return renderSpeckleFrame(
      spec, [cx](double c, double r) { return std::hypot(c - cx, r - 240) <= 50.0; });
}
GrayImage blankFrame(std::uint32_t seed) {
  SpeckleFrameSpec spec;
  spec.targetGray = 50.0;
  spec.backgroundGray = 150.0;
  spec.seed = seed;
  return renderSpeckleFrame(spec, [](double, double) { return false; });
}

const Mat4 kPose = Mat4::scale(kPixelMm, kPixelMm, 1.0);

// A segmenter seeded at (230, 240) px that has tracked the disc drifting 30 px a frame from
// there over four frames (its last contours in `last`), then lost it on a blank frame.
Segmenter lostAfterFour(double lostAreaShare, std::vector<Polygon>& last,
                        const Mat4& pose = kPose) {
  SegmentOptions o;
  const auto seed = pose.apply(230, 240, 0);
  o.seedMm = Vec2{seed[0], seed[1]};
  o.lostAreaShare = lostAreaShare;
  auto seg = Segmenter::create(o);
  REQUIRE(seg.has_value());
  for (int k = 0; k < 4; ++k) {
    const auto r = seg->segment(discFrame(230 + 30 * k, 10 + k).view(), pose);
    REQUIRE(r.has_value());
    REQUIRE(r->contours.size() == 1);
    last.assign(seg->trackedContours().begin(), seg->trackedContours().end());
  }
  const auto gone = seg->segment(blankFrame(3).view(), pose);  // the probe lifted
  REQUIRE(gone.has_value());
  CHECK(gone->contours.empty());
  return std::move(*seg);
}

// The x of the area centroid of a result's single contour, px.
double centreXPx(const SliceContours& s) {
  REQUIRE(s.contours.size() == 1);
  return areaCentroid(s.contours[0].points).x / kPixelMm;
}

}  // namespace

TEST_SUITE("recon") {
  TEST_CASE(
      "a tracked target that vanishes at full size is lost and looked for again as it was last "
      "tracked; with a share of 0 it has ended") {
    // After four frames the disc sits at (320, 240): the seed given, 90 px away, lies outside
    // it, so only the last contours as the prior can find it again.
    for (const double share : {0.5, 0.0}) {
      CAPTURE(share);
      std::vector<Polygon> last;
      Segmenter seg = lostAfterFour(share, last);
      CHECK(seg.phase() == (share > 0.0 ? Segmenter::Phase::Lost : Segmenter::Phase::Ended));
      auto gone = seg.segment(blankFrame(4).view(), kPose);  // nothing there: still lost
      REQUIRE(gone.has_value());
      CHECK(gone->contours.empty());
      CHECK(seg.phase() == (share > 0.0 ? Segmenter::Phase::Lost : Segmenter::Phase::Ended));
      // Lost or ended, the second pass can still segment a frame with a prior (the threshold
      // and polarity the target was tracked with are kept).
      const GrayImage back = discFrame(320, 20);
      SliceContours withPrior;
      REQUIRE(seg.segmentWithPrior(back.view(), kPose, last, last, withPrior).has_value());
      CHECK(withPrior.contours.size() == 1);
      const auto found = seg.segment(back.view(), kPose);
      REQUIRE(found.has_value());
      if (share > 0.0) {
        CHECK(seg.phase() == Segmenter::Phase::Tracking);
        CHECK(centreXPx(*found) == doctest::Approx(320).epsilon(0.02));
      } else {
        CHECK(found->contours.empty());
      }
    }
  }

  TEST_CASE(
      "while a target is lost, the second pass's calls, errors and a short comeback leave it "
      "lost where it was; reset() seeks again; after eight frames it has ended") {
    std::vector<Polygon> last;
    Segmenter seg = lostAfterFour(0.5, last);
    REQUIRE(seg.phase() == Segmenter::Phase::Lost);
    // segmentWithPrior on a blank frame with another prior (a disc at (450, 240)) finds
    // nothing and changes nothing of what is looked for.
    std::vector<Polygon> elsewhere = last;
    for (Polygon& p : elsewhere)
      for (Vec2& q : p.points) q.x += 130 * kPixelMm;
    SliceContours other;
    REQUIRE(seg.segmentWithPrior(blankFrame(5).view(), kPose, elsewhere, elsewhere, other));
    CHECK(seg.phase() == Segmenter::Phase::Lost);
    // A frame the pose check refuses: an error, still lost.
    Mat4 tilted = kPose;
    tilted.m[8] = 0.5;  // the third row gains an x term: not a plane z = const
    CHECK_FALSE(seg.segment(blankFrame(6).view(), tilted).has_value());
    CHECK(seg.phase() == Segmenter::Phase::Lost);
    // Found again where it was lost (not at the other prior) ...
    auto r = seg.segment(discFrame(320, 21).view(), kPose);
    REQUIRE(r.has_value());
    CHECK(centreXPx(*r) == doctest::Approx(320).epsilon(0.02));
    // ... and gone again after one frame: lost again (not sought afresh at the seed), and
    // found again as it was.
    REQUIRE(seg.segment(blankFrame(7).view(), kPose).has_value());
    CHECK(seg.phase() == Segmenter::Phase::Lost);
    r = seg.segment(discFrame(320, 22).view(), kPose);
    REQUIRE(r.has_value());
    CHECK(centreXPx(*r) == doctest::Approx(320).epsilon(0.02));
    // reset(): sought afresh at the seed.
    seg.reset();
    CHECK(seg.phase() == Segmenter::Phase::Seeking);
    // Looked for on eight frames after the one where it vanished, then ended.
    std::vector<Polygon> last2;
    Segmenter seg2 = lostAfterFour(0.5, last2);
    // (Plain speckle where it was: nothing taken for it, though the free search from its
    // centroid finds regions there that the tracking's own edge test would pass.)
    for (int k = 0; k < 7; ++k) {
      const auto none = seg2.segment(blankFrame(30 + k).view(), kPose);
      REQUIRE(none.has_value());
      CHECK(none->contours.empty());
      CHECK(seg2.phase() == Segmenter::Phase::Lost);
    }
    REQUIRE(seg2.segment(blankFrame(40).view(), kPose).has_value());
    CHECK(seg2.phase() == Segmenter::Phase::Ended);
    // Ended so, it keeps what the target was tracked with (not what the searches on speckle
    // re-estimated): the second pass still finds the disc with its last contours as prior.
    SliceContours withPrior;
    REQUIRE(seg2.segmentWithPrior(discFrame(320, 41).view(), kPose, last2, last2, withPrior));
    CHECK(centreXPx(withPrior) == doctest::Approx(320).epsilon(0.02));
  }

  TEST_CASE("a pose that mirrors the image loses a target as one that does not") {
    // Mirrored in x, every contour comes out the other way round (negative signed areas).
    std::vector<Polygon> last;
    const Mat4 mirrored = Mat4::scale(-kPixelMm, kPixelMm, 1.0);
    const Segmenter seg = lostAfterFour(0.5, last, mirrored);
    CHECK(seg.phase() == Segmenter::Phase::Lost);
  }

  TEST_CASE("the lost share is validated") {
    SegmentOptions o;
    for (const double bad : {-0.1, 1.5}) {
      o.lostAreaShare = bad;
      CHECK_FALSE(Segmenter::create(o).has_value());
    }
  }
}
