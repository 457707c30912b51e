// SweepSegmenter on phantom sweeps against their exact ground truth: the backward walk over
// the sweep's first slices (and the frames before them), refineSweep's second pass, a tracked
// section whose loop is not star-shaped about its centroid, a section that two merged into
// (SegmentOptions::capMergedParts), sections about to merge (SegmentOptions::approachReachMm), a
// tip that shrinks faster than the track band reaches, and a section that must not shrink itself
// away. The thresholds are regression guards a little under the levels measured (README "Revising
// the sweep's first slices", "A second pass around the filtered slices", "A band no path fits",
// "Capping merged parts", "Reaching towards a closing gap", "Sweeps of other slice counts and pixel
// sizes").
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "phantom/phantom.hpp"
#include "recon/region_overlap.hpp"
#include "recon/segment.hpp"
#include "recon/segment_concavity.hpp"
#include "recon/segment_edge_level.hpp"
#include "recon/segment_refine.hpp"
#include "recon/segment_sweep.hpp"
#include "recon/slice_median.hpp"
#include "support/error_text.hpp"
#include "support/stack_surfaces.hpp"

using namespace contessa;

namespace {

phantom::PhantomOptions sweep(const char* shape, std::uint64_t seed, bool randomPhase) {
  phantom::PhantomOptions o;
  o.shape = shape;
  o.width = 352;
  o.height = 288;
  o.seed = seed;
  o.bmode.randomPhase = randomPhase;
  return o;
}

// The same sweep with pixels of `pixelMm` over the same 70.4 x 57.6 mm field (352 x 288 at
// the default 0.2 mm; 469 x 384 at 0.15, 235 x 192 at 0.3).
phantom::PhantomOptions atPixelSize(phantom::PhantomOptions o, double pixelMm) {
  o.pixelMm = pixelMm;
  o.width = static_cast<int>(std::lround(352 * 0.2 / pixelMm));
  o.height = static_cast<int>(std::lround(288 * 0.2 / pixelMm));
  return o;
}

// Speckle contrast alone: no capsule, specular echoes or shadows, the organ at `organDb`.
phantom::PhantomOptions speckleOnly(const char* shape, std::uint64_t seed, double organDb) {
  phantom::PhantomOptions o = sweep(shape, seed, false);
  o.bmode.capsuleEchogenicityDb = 0.0;
  o.bmode.specularDb = -80.0;
  o.bmode.shadowDb = 0.0;
  o.bmode.organEchogenicityDb = organDb;
  return o;
}

struct Segmented {
  std::vector<recon::SliceContours> perFrame;    // one per frame, as contessa segment places them
  std::vector<std::size_t> replaces, revised;    // each revision's replaces and slices.size()
  std::vector<recon::KeptFrame> frames;          // the frames (SweepSegmenter only)
  std::optional<recon::SweepSegmenter> sweeper;  // after finish()
};

// The sweep through a SweepSegmenter (`isWalked`) or a plain Segmenter, each revision put in
// place of the slices it replaces, as contessa segment and the bench do (finish() after the
// last frame). At most `maxFrames` frames (a sweep cut short).
Segmented segmentSweep(const phantom::PhantomOptions& o, bool isWalked,
                       const recon::SegmentOptions& so = {}, std::size_t maxFrames = 1000) {
  auto src = phantom::PhantomSource::open(o);
  REQUIRE_MESSAGE(src.has_value(), test::errorText(src));
  auto seg = recon::Segmenter::create(so);
  REQUIRE(seg.has_value());
  Segmented out;
  acquire::Frame f;
  recon::SliceContours s;
  if (!isWalked) {
    for (std::size_t k = 0; k < maxFrames && src->next(f).value_or(false); ++k) {
      REQUIRE(seg->segment(f.view(), f.pose, s).has_value());
      out.perFrame.push_back(s);
    }
    return out;
  }
  recon::SweepSegmenter& sweeper = out.sweeper.emplace(std::move(*seg));
  recon::SweepRevision revision;
  const auto put = [&] {
    if (revision.slices.empty()) return;
    out.replaces.push_back(revision.replaces);
    out.revised.push_back(revision.slices.size());
    REQUIRE(recon::placeRevision(revision, out.perFrame));
  };
  for (std::size_t k = 0; k < maxFrames && src->next(f).value_or(false); ++k) {
    REQUIRE(sweeper.next(f.view(), f.pose, s, revision).has_value());
    put();
    out.perFrame.push_back(s);
    recon::keepFrame(f.view(), f.pose, out.frames.emplace_back());
  }
  sweeper.finish(revision);
  put();
  return out;
}

// The mean Dice of frames [begin, end) against the truth.
double meanDice(const std::vector<recon::SliceContours>& perFrame, const recon::ContourStack& truth,
                std::size_t begin, std::size_t end) {
  double sum = 0.0;
  for (std::size_t k = begin; k < end; ++k)
    sum += recon::regionOverlap(perFrame[k], truth.slices[k], 0.2).dice;
  return sum / static_cast<double>(end - begin);
}

// Median across slices (unless `filter` is false), then both stacks' surfaces compared.
test::StackSurfaceScore scoreSurface(std::vector<recon::SliceContours> perFrame,
                                     const recon::ContourStack& truthStack, bool filter = true) {
  if (filter) recon::medianAcrossSlices(perFrame);
  recon::ContourStack got, truth;
  for (std::size_t k = 0; k < perFrame.size(); ++k) {
    if (!perFrame[k].contours.empty()) got.slices.push_back(perFrame[k]);
    if (!truthStack.slices[k].contours.empty()) truth.slices.push_back(truthStack.slices[k]);
  }
  return test::compareStackSurfaces(got, truth);
}

// A SweepSegmenter at default settings but SegmentOptions::lostAreaShare.
recon::SweepSegmenter sweeperWithLostShare(double share) {
  recon::SegmentOptions so;
  so.lostAreaShare = share;
  auto seg = recon::Segmenter::create(so);
  REQUIRE(seg.has_value());
  return recon::SweepSegmenter(std::move(*seg));
}

recon::ContourStack truthOf(const phantom::PhantomOptions& o) {
  auto src = phantom::PhantomSource::open(o);
  REQUIRE(src.has_value());
  return src->truth();
}

// The sweep `o` segmented with `so` (walked) and refined by refineSweep; `n` frames expected.
std::vector<recon::SliceContours> refinedSweep(const phantom::PhantomOptions& o,
                                               const recon::SegmentOptions& so, std::size_t n) {
  Segmented walked = segmentSweep(o, true, so);
  REQUIRE(walked.perFrame.size() == n);
  std::vector<recon::SliceContours> slices = walked.perFrame;
  const auto r = recon::refineSweep(walked.sweeper->segmenter(), walked.frames, slices);
  REQUIRE_MESSAGE(r.has_value(), test::errorText(r));
  return slices;
}

// The sections' areas summed over the sweep against the truth's (regionOverlap at 0.2 mm).
double summedAreaRatio(const std::vector<recon::SliceContours>& slices,
                       const recon::ContourStack& truth) {
  double got = 0.0, want = 0.0;
  for (std::size_t k = 0; k < slices.size() && k < truth.slices.size(); ++k) {
    const recon::RegionOverlap ov = recon::regionOverlap(slices[k], truth.slices[k], 0.2);
    got += ov.areaAMm2;
    want += ov.areaBMm2;
  }
  return got / want;
}

}  // namespace

TEST_SUITE("phantom") {
  TEST_CASE(
      "the sweep's first slices are segmented again backwards with the slices after them as "
      "prior") {
    // The baseband image model, prostate draw 6: the seeded first section takes a spike of the
    // shadow below it and bright speckle bites 2.5-4 mm notches into the bottom of the next
    // two, which search freely and have no shape prior. Measured: the first four frames' mean
    // Dice 0.925 -> 0.946, surface Hausdorff 2.41 -> 1.48 mm.
    const phantom::PhantomOptions o = sweep("prostate", 6, true);
    const recon::ContourStack truth = truthOf(o);
    const Segmented walked = segmentSweep(o, true);
    const Segmented plain = segmentSweep(o, false);
    REQUIRE(walked.perFrame.size() == truth.slices.size());
    // The gland shows on the first frame: one revision, of the first four slices, none recovered.
    REQUIRE(walked.replaces.size() == 1);
    CHECK(walked.replaces[0] == recon::SweepSegmenter::kReviseFrames);
    CHECK(walked.revised[0] == recon::SweepSegmenter::kReviseFrames);
    const double diceWalked = meanDice(walked.perFrame, truth, 0, 4);
    const double dicePlain = meanDice(plain.perFrame, truth, 0, 4);
    MESSAGE("first four frames' Dice ", diceWalked, " against ", dicePlain);
    CHECK(diceWalked > dicePlain + 0.015);
    // Frames after the revised ones are the plain segmenter's.
    CHECK(meanDice(walked.perFrame, truth, 4, truth.slices.size()) ==
          doctest::Approx(meanDice(plain.perFrame, truth, 4, truth.slices.size())).epsilon(1e-9));
    const test::StackSurfaceScore withWalk = scoreSurface(walked.perFrame, truth);
    const test::StackSurfaceScore without = scoreSurface(plain.perFrame, truth);
    MESSAGE("surface Hausdorff ", withWalk.hausdorffMm, " against ", without.hausdorffMm, " mm");
    CHECK(withWalk.hausdorffMm < without.hausdorffMm - 0.5);
    CHECK(withWalk.volumeRatio == doctest::Approx(1.0).epsilon(0.03));
  }

  TEST_CASE("frames before the first one found are recovered and put before it") {
    // The branching tube's tip is too small to seed on for the first frames of draw 5: the walk
    // goes on past the first slice and recovers frames the seed missed.
    const phantom::PhantomOptions o = sweep("tube-split", 5, false);
    const recon::ContourStack truth = truthOf(o);
    const Segmented walked = segmentSweep(o, true);
    const Segmented plain = segmentSweep(o, false);
    REQUIRE(walked.replaces.size() == 1);
    const std::size_t recovered = walked.revised[0] - walked.replaces[0];
    const auto firstFound = [](const std::vector<recon::SliceContours>& s) {
      return static_cast<std::size_t>(
          std::find_if(s.begin(), s.end(),
                       [](const recon::SliceContours& c) { return !c.contours.empty(); }) -
          s.begin());
    };
    MESSAGE("first frame found ", firstFound(plain.perFrame), ", recovered ", recovered);
    CHECK(recovered >= 1);
    CHECK(firstFound(walked.perFrame) + recovered == firstFound(plain.perFrame));
    const std::size_t from = firstFound(walked.perFrame);
    CHECK(meanDice(walked.perFrame, truth, from, from + recovered) > 0.7);
  }

  TEST_CASE("a sweep too short for the whole walk is walked when it ends, over what it found") {
    // The tube draw 5 cut after four frames: its tip is missed on frame 0, found on frames 1-3
    // (three slices), so finish() revises the first of them and recovers frame 0 — what the
    // walk over the first slices found before this session needed three slices for.
    const phantom::PhantomOptions o = sweep("tube-split", 5, false);
    const recon::ContourStack truth = truthOf(o);
    const Segmented cut = segmentSweep(o, true, {}, 4);
    REQUIRE(cut.perFrame.size() == 4);
    REQUIRE(cut.replaces.size() == 1);
    CHECK(cut.replaces[0] == 1);  // all but the last two of the three slices found
    CHECK(cut.revised[0] == 2);   // and the one frame before them recovered
    CHECK_FALSE(cut.perFrame[0].contours.empty());
    CHECK(meanDice(cut.perFrame, truth, 0, 4) > 0.8);
    // Two slices found: nothing to walk over (a false start could be all there is).
    const Segmented tooShort = segmentSweep(o, true, {}, 3);
    CHECK(tooShort.replaces.empty());
    CHECK(tooShort.perFrame[0].contours.empty());
  }

  TEST_CASE(
      "a torus whose frames go blank mid-sweep is found again, both of its parts, on the next "
      "frame") {
    // The lying torus draw 5 with frames 9-11 blanked (flat gray: a probe lifted off the skin)
    // while it is in two parts: lost at full size, it is looked for with its last contours
    // (both parts) as the prior and found again on frame 12. Measured (the sweep as tracked):
    // Dice 0.93-0.96 on frames 12-17 (two parts), 0.80-0.95 to the end; with lostAreaShare
    // 0 the target has ended and every later frame is empty.
    const phantom::PhantomOptions o = sweep("torus", 5, false);
    for (const double share : {0.5, 0.0}) {
      CAPTURE(share);
      auto src = phantom::PhantomSource::open(o);
      REQUIRE(src.has_value());
      recon::SweepSegmenter sweeper = sweeperWithLostShare(share);
      std::vector<recon::SliceContours> perFrame;
      recon::SweepRevision revision;
      recon::SliceContours s;
      acquire::Frame f;
      while (src->next(f).value_or(false)) {
        if (perFrame.size() >= 9 && perFrame.size() <= 11)
          std::fill(f.pixels.begin(), f.pixels.end(), std::uint8_t{100});
        REQUIRE(sweeper.next(f.view(), f.pose, s, revision).has_value());
        REQUIRE(recon::placeRevision(revision, perFrame));
        perFrame.push_back(s);
      }
      sweeper.finish(revision);
      REQUIRE(recon::placeRevision(revision, perFrame));
      REQUIRE(perFrame.size() == src->truth().slices.size());
      for (std::size_t k = 9; k <= 11; ++k) CHECK(perFrame[k].contours.empty());
      if (share == 0.0) {
        for (std::size_t k = 12; k < perFrame.size(); ++k) CHECK(perFrame[k].contours.empty());
        continue;
      }
      for (std::size_t k = 12; k < perFrame.size(); ++k) {
        CAPTURE(k);
        CHECK(perFrame[k].contours.size() == src->truth().slices[k].contours.size());
        CHECK(recon::regionOverlap(perFrame[k], src->truth().slices[k], 0.2).dice > 0.75);
      }
      CHECK(meanDice(perFrame, src->truth(), 12, perFrame.size()) > 0.9);
    }
  }

  TEST_CASE("a target lost or ended before the whole walk is walked over what it found") {
    // The tube draw 5's first four frames (its tip missed on frame 0, found on 1-3), then a
    // black frame one spacing on: the target vanished after three slices tracked, at its
    // largest section so far, so it is lost (looked for again as it was) — or, with
    // lostAreaShare 0, ended; either way next() walks over the three slices found,
    // recovering frame 0.
    for (const double share : {0.5, 0.0}) {
      CAPTURE(share);
      const phantom::PhantomOptions o = sweep("tube-split", 5, false);
      auto src = phantom::PhantomSource::open(o);
      REQUIRE(src.has_value());
      recon::SweepSegmenter sweeper = sweeperWithLostShare(share);
      recon::SweepRevision revision;
      recon::SliceContours s;
      acquire::Frame f;
      std::size_t found = 0;
      for (int k = 0; k < 4; ++k) {
        REQUIRE(src->next(f).value_or(false));
        REQUIRE(sweeper.next(f.view(), f.pose, s, revision).has_value());
        CHECK(revision.slices.empty());
        found += s.contours.empty() ? 0 : 1;
      }
      REQUIRE(found == 3);
      std::fill(f.pixels.begin(), f.pixels.end(), std::uint8_t{0});
      Mat4 next = f.pose;
      next.m[11] += src->poseOf(1).at(2, 3) - src->poseOf(0).at(2, 3);  // one spacing on in z
      REQUIRE(sweeper.next(f.view(), next, s, revision).has_value());
      CHECK(s.contours.empty());
      CHECK(sweeper.segmenter().phase() ==
            (share > 0.0 ? recon::Segmenter::Phase::Lost : recon::Segmenter::Phase::Ended));
      CHECK(revision.replaces == 1);
      REQUIRE(revision.slices.size() == 2);  // frame 0 recovered, frame 1 revised
      CHECK(recon::regionOverlap(revision.slices[0], src->truth().slices[0], 0.2).dice > 0.7);
      sweeper.finish(revision);  // the walk happened: nothing more
      CHECK(revision.slices.empty());
    }
  }

  TEST_CASE(
      "a tracked section whose loop is not star-shaped about its centroid is tracked, not sought "
      "afresh") {
    // The baseband image model, lying torus draw 10: where its two sections merge, the merged
    // section's loop keeps a notch at the waist, its radii about the centroid jump further
    // between two rays than a star's path may, and no path fitted the band around it; the part
    // counted as lost and the free search that replaced it took the shadow below, frame after
    // frame (7.7 mm, +20% volume). Its band is now bridged (measured: 1.43 mm, +1.1%).
    const phantom::PhantomOptions o = sweep("torus", 10, true);
    const recon::ContourStack truth = truthOf(o);
    const Segmented walked = segmentSweep(o, true);
    const test::StackSurfaceScore score = scoreSurface(walked.perFrame, truth);
    MESSAGE("surface Hausdorff ", score.hausdorffMm, " mm, volume ratio ", score.volumeRatio);
    CHECK(score.hausdorffMm < 2.5);
    CHECK(score.volumeRatio == doctest::Approx(1.0).epsilon(0.05));
    const std::size_t last = truth.slices.size();
    CHECK(meanDice(walked.perFrame, truth, last - 5, last) > 0.85);
  }

  TEST_CASE(
      "a section that two sections merged into is capped by them and does not take the shadow "
      "below") {
    // The baseband image model without a capsule, lying torus draw 5: where its two sections
    // merge, the merged part has no trend; held only by the track band it took the shadow
    // under one of them (measured: 3.82 mm uncapped, 2.00 mm capped by the merging sections).
    phantom::PhantomOptions o = sweep("torus", 5, true);
    o.bmode.capsuleEchogenicityDb = 0.0;
    // Both without the reach towards a closing gap (approachReachMm), with which this draw no
    // longer needs the cap (1.91 mm either way).
    const recon::ContourStack truth = truthOf(o);
    recon::SegmentOptions caps;
    caps.approachReachMm = 0.0;
    recon::SegmentOptions uncapped = caps;
    uncapped.capMergedParts = false;
    const test::StackSurfaceScore capped =
        scoreSurface(segmentSweep(o, true, caps).perFrame, truth);
    const test::StackSurfaceScore free =
        scoreSurface(segmentSweep(o, true, uncapped).perFrame, truth);
    MESSAGE("surface Hausdorff ", capped.hausdorffMm, " against ", free.hausdorffMm, " mm");
    CHECK(capped.hausdorffMm < free.hausdorffMm - 1.0);
    CHECK(capped.hausdorffMm < 2.5);
  }

  TEST_CASE("sections about to merge may reach towards each other as fast as their gap closes") {
    // Lying torus draw 10: the two sections' gap closes ever faster before they merge (on slice
    // 18), the trend read off the two frames before lags, and the band bit their inner tips
    // short on the last slices before the merge, where the surface's largest distance sat
    // (measured: 1.82 mm without the reach, 1.48 mm with it; slices 15-17 Dice 0.888 -> 0.913).
    const phantom::PhantomOptions o = sweep("torus", 10, false);
    const recon::ContourStack truth = truthOf(o);
    REQUIRE(truth.slices.size() == 24);
    REQUIRE(truth.slices[17].contours.size() == 2);
    REQUIRE(truth.slices[18].contours.size() == 1);
    recon::SegmentOptions noReach;
    noReach.approachReachMm = 0.0;
    const Segmented reaching = segmentSweep(o, true);
    const Segmented held = segmentSweep(o, true, noReach);
    REQUIRE(reaching.perFrame.size() == 24);
    REQUIRE(held.perFrame.size() == 24);
    const test::StackSurfaceScore withReach = scoreSurface(reaching.perFrame, truth);
    const test::StackSurfaceScore without = scoreSurface(held.perFrame, truth);
    MESSAGE("surface Hausdorff ", withReach.hausdorffMm, " mm reaching, ", without.hausdorffMm,
            " mm not");
    CHECK(withReach.hausdorffMm < without.hausdorffMm - 0.25);
    CHECK(withReach.hausdorffMm < 1.7);
    CHECK(withReach.volumeRatio == doctest::Approx(1.0).epsilon(0.05));
    const double diceWith = meanDice(reaching.perFrame, truth, 15, 18);
    const double diceWithout = meanDice(held.perFrame, truth, 15, 18);
    MESSAGE("slices 15-17 Dice ", diceWith, " reaching, ", diceWithout, " not");
    CHECK(diceWith > diceWithout + 0.01);
  }

  TEST_CASE(
      "a section shrinking towards the sweep's last tip faster than the track band follows it") {
    // The gland swept in 16 slices instead of 24 (2 mm apart): its last section is a third of
    // the one before's area, 4.5 mm in from it, while the trend was clamped at the track band's
    // 3 mm, which held it 1.5 mm too wide (Dice 0.80 on that slice, surface 1.99 mm); since the
    // shrinking trend may reach twice the band 0.886 and 1.46 mm (measured).
    phantom::PhantomOptions o = sweep("prostate", 6, false);
    o.frames = 16;
    const recon::ContourStack truth = truthOf(o);
    const Segmented walked = segmentSweep(o, true);
    REQUIRE(truth.slices.size() == 16);
    REQUIRE(walked.perFrame.size() == 16);
    const test::StackSurfaceScore score = scoreSurface(walked.perFrame, truth);
    const double lastDice = meanDice(walked.perFrame, truth, 15, 16);
    MESSAGE("surface Hausdorff ", score.hausdorffMm, " mm, last slice Dice ", lastDice);
    CHECK(lastDice > 0.85);
    CHECK(score.hausdorffMm < 1.7);
    CHECK(score.volumeRatio == doctest::Approx(1.0).epsilon(0.05));
  }

  TEST_CASE("a tracked section does not shrink itself away where the sweep's pixels differ") {
    // The baseband model at 0.15 mm pixels (469 x 384), tube draw 5: a rule tried in the first
    // 2026-12-22 session (the tip's quadratic area trend) read a bite on slice 8 as a tip
    // shrinking ever faster, and each slice's smaller section fed the next prediction until
    // the tube was lost on slice 11 (Dice 0.39, 22.8 mm). Measured without it: 0.924, 1.42 mm.
    const phantom::PhantomOptions o = atPixelSize(sweep("tube-split", 5, true), 0.15);
    REQUIRE(o.width == 469);
    const recon::ContourStack truth = truthOf(o);
    const Segmented walked = segmentSweep(o, true);
    REQUIRE(walked.perFrame.size() == truth.slices.size());
    REQUIRE(truth.slices.size() == 24);
    const test::StackSurfaceScore score = scoreSurface(walked.perFrame, truth);
    MESSAGE("surface Hausdorff ", score.hausdorffMm, " mm, volume ratio ", score.volumeRatio);
    CHECK(score.hausdorffMm < 2.0);
    CHECK(score.volumeRatio == doctest::Approx(1.0).epsilon(0.05));
    CHECK(meanDice(walked.perFrame, truth, 8, 16) > 0.8);  // 0.86 measured; 0.2 when lost
  }

  TEST_CASE("frames of 0.3 mm pixels are segmented on 0.4 mm cells, as 0.2 mm frames are") {
    // The branching tube at 0.3 mm pixels (235 x 192), draw 6, through the second pass. Shrunk
    // by 2 to 0.6 mm cells (SegmentOptions::downsample 2, the automatic grid before the fourth
    // 2026-12-25 session) its sections read a sixth small in volume; on the automatic grid's
    // 4/3 (0.4 mm cells, as every rule was measured on) they are right.
    const phantom::PhantomOptions o = atPixelSize(sweep("tube-split", 6, false), 0.3);
    REQUIRE(o.height == 192);
    const recon::ContourStack truth = truthOf(o);
    const std::size_t n = truth.slices.size();
    REQUIRE(n == 24);
    recon::SegmentOptions byTwo;
    byTwo.downsample = 2;
    const std::vector<recon::SliceContours> grid = refinedSweep(o, {}, n);
    const std::vector<recon::SliceContours> halved = refinedSweep(o, byTwo, n);
    const test::StackSurfaceScore score = scoreSurface(grid, truth, false);
    const test::StackSurfaceScore before = scoreSurface(halved, truth, false);
    const double dice = meanDice(grid, truth, 0, n), diceBefore = meanDice(halved, truth, 0, n);
    MESSAGE("0.4 mm cells: Dice ", dice, ", surface ", score.hausdorffMm, " mm, volume ratio ",
            score.volumeRatio, "; 0.6 mm cells: ", diceBefore, ", ", before.hausdorffMm, " mm, ",
            before.volumeRatio);
    CHECK(dice > 0.92);
    CHECK(score.hausdorffMm < 2.0);
    CHECK(score.volumeRatio == doctest::Approx(1.0).epsilon(0.05));
    CHECK(before.volumeRatio < 0.9);
    CHECK(diceBefore < dice - 0.05);
  }

  TEST_CASE("the second pass segments each slice again around its filtered slice") {
    // The baseband image model, branching tube draw 10: bites of bright speckle into the right
    // branch's bottom and a spur left where the tube split are carried over several frames by
    // the tracking, which the median does not take out. Measured: mean Dice 0.937 -> 0.954,
    // surface Hausdorff 1.64 -> 1.10 mm.
    const phantom::PhantomOptions o = sweep("tube-split", 10, true);
    const recon::ContourStack truth = truthOf(o);
    Segmented walked = segmentSweep(o, true);
    REQUIRE(walked.perFrame.size() == truth.slices.size());
    REQUIRE(walked.frames.size() == truth.slices.size());
    std::vector<recon::SliceContours> filtered = walked.perFrame;
    recon::medianAcrossSlices(filtered);
    std::vector<recon::SliceContours> refined = walked.perFrame;
    recon::Segmenter& segmenter = walked.sweeper->segmenter();
    const recon::Segmenter::Phase phase = segmenter.phase();
    const auto r = recon::refineSweep(segmenter, walked.frames, refined);
    REQUIRE_MESSAGE(r.has_value(), test::errorText(r));
    CHECK(segmenter.phase() == phase);
    const std::size_t n = truth.slices.size();
    const double diceRefined = meanDice(refined, truth, 0, n);
    const double diceFiltered = meanDice(filtered, truth, 0, n);
    MESSAGE("mean Dice ", diceRefined, " against ", diceFiltered);
    CHECK(diceRefined > diceFiltered + 0.008);
    const test::StackSurfaceScore withPass = scoreSurface(refined, truth, false);
    const test::StackSurfaceScore without = scoreSurface(filtered, truth, false);
    MESSAGE("surface Hausdorff ", withPass.hausdorffMm, " against ", without.hausdorffMm, " mm");
    CHECK(withPass.hausdorffMm < without.hausdorffMm - 0.3);
    CHECK(withPass.volumeRatio == doctest::Approx(1.0).epsilon(0.03));
    // Every frame keeps its parts; the sweep's first and last slices are not segmented again
    // (and no median window reaches past them): only their shallow concavities are filled and
    // they are placed at the edge level (all the way: the capsule is a bright rim).
    for (std::size_t k = 0; k < n; ++k)
      CHECK(refined[k].contours.size() == truth.slices[k].contours.size());
    std::vector<recon::SliceContours> ends = {filtered.front(), filtered.back()};
    const recon::SegmentOptions defaults;
    recon::fillShallowConcavities(ends, defaults.concavityFillShare);
    const recon::EdgeLevelOptions level = recon::edgeLevelOptionsOf(defaults);
    const auto first = recon::placeAtEdgeLevel(walked.frames.front().image.view(),
                                               walked.frames.front().pose, ends[0], level);
    const auto last = recon::placeAtEdgeLevel(walked.frames.back().image.view(),
                                              walked.frames.back().pose, ends[1], level);
    REQUIRE(first.has_value());
    REQUIRE(last.has_value());
    CHECK((*first != 0.0 || *last != 0.0));  // the ends were moved
    CHECK(refined.front() == ends.front());
    CHECK(refined.back() == ends.back());
  }

  TEST_CASE("the second pass's edge level takes a dark organ's sections out to the truth") {
    // The branching tube with its organ echoes at -20 dB (the default -3): the strongest
    // gradient of the log-compressed boundary lies inside it by more than the speckle-size
    // shifts make up (measured on this draw, summed over the sweep: area ratio 0.857 without
    // the edge level, 0.981 with it; mean Dice 0.920 and 0.975; surface 0.68 mm, volume
    // ratio 1.000 with it).
    phantom::PhantomOptions o = sweep("tube-split", 5, false);
    o.bmode.organEchogenicityDb = -20.0;
    const recon::ContourStack truth = truthOf(o);
    const std::size_t n = truth.slices.size();
    recon::SegmentOptions off;
    off.edgeLevelRangeDb = 0.0;
    const std::vector<recon::SliceContours> placed = refinedSweep(o, {}, n);
    Segmented base = segmentSweep(o, true, off);  // its frames are read below
    REQUIRE(base.perFrame.size() == n);
    std::vector<recon::SliceContours> unplaced = base.perFrame;
    const auto step4 = recon::refineSweep(base.sweeper->segmenter(), base.frames, unplaced);
    REQUIRE_MESSAGE(step4.has_value(), test::errorText(step4));
    const double withLevel = summedAreaRatio(placed, truth),
                 without = summedAreaRatio(unplaced, truth);
    const double diceWith = meanDice(placed, truth, 0, n),
                 diceWithout = meanDice(unplaced, truth, 0, n);
    MESSAGE("area ratio ", withLevel, " against ", without, ", mean Dice ", diceWith, " against ",
            diceWithout);
    CHECK(without < 0.9);
    CHECK(std::abs(withLevel - 1.0) < 0.03);
    CHECK(diceWith > diceWithout + 0.02);
    for (std::size_t k = 0; k < n; ++k)
      CHECK(placed[k].contours.size() == unplaced[k].contours.size());
    const test::StackSurfaceScore score = scoreSurface(placed, truth, false);
    MESSAGE("surface Hausdorff ", score.hausdorffMm, " mm, volume ratio ", score.volumeRatio);
    CHECK(score.hausdorffMm < 1.2);
    CHECK(score.volumeRatio == doctest::Approx(1.0).epsilon(0.05));

    // A share of the level: with edgeLevelRimDb at 4/3 of the sweep's median rim, every slice
    // read is moved by half its distance from where step 4 left it.
    const recon::EdgeLevelOptions level = recon::edgeLevelOptionsOf(off);
    std::vector<recon::EdgeLevelReading> readings(n);
    std::vector<double> rims;
    for (std::size_t k = 0; k < n; ++k) {
      if (unplaced[k].contours.empty()) continue;
      recon::EdgeLevelOptions on = level;
      on.rangeDb = recon::SegmentOptions{}.edgeLevelRangeDb;
      const auto reading =
          recon::readEdgeLevel(base.frames[k].image.view(), base.frames[k].pose, unplaced[k], on);
      REQUIRE(reading.has_value());
      readings[k] = *reading;
      if (reading->votes > 0) rims.push_back(reading->rimDb);
    }
    REQUIRE(rims.size() > n / 2);
    std::nth_element(rims.begin(), rims.begin() + static_cast<std::ptrdiff_t>(rims.size() / 2),
                     rims.end());
    const double rim = rims[rims.size() / 2];
    MESSAGE("median rim ", rim, " dB");
    CHECK(rim > recon::SegmentOptions{}.edgeLevelRimDb);  // the capsule: all of the level
    recon::SegmentOptions half;
    half.edgeLevelRimDb = rim * 4.0 / 3.0;
    const double weight = recon::edgeLevelWeight(rim, half.edgeLevelRimDb);
    CHECK(weight == doctest::Approx(0.5));
    const std::vector<recon::SliceContours> halfway = refinedSweep(o, half, n);
    std::size_t moved = 0;
    for (std::size_t k = 0; k < n; ++k) {
      recon::SliceContours want = unplaced[k];
      if (readings[k].votes > 0)
        moved +=
            recon::offsetSliceRegion(want, weight * readings[k].distanceMm, level.minAreaMm2) != 0.0
                ? 1
                : 0;
      CHECK(halfway[k] == want);
    }
    CHECK(moved > n / 2);
  }

  TEST_CASE("a part whose band fits no closed path is kept while its inside reads as target") {
    // The lying torus, speckle contrast alone at -6 dB, draw 5: on frame 7, the first after
    // the split, the left half's prior (one half of the section that parted) is so far from
    // star-shaped about its centroid that no closed path fits its band, while its inside
    // reads as target. Dropped as ended, it was missing for the rest of the sweep (one part
    // of two on frames 7-17, mean Dice 0.58); bounded by the band instead (a starless part),
    // both parts are followed to their merge.
    const phantom::PhantomOptions o = speckleOnly("torus", 5, -6.0);
    const recon::ContourStack truth = truthOf(o);
    const Segmented walked = segmentSweep(o, true);
    REQUIRE(walked.perFrame.size() == truth.slices.size());
    for (std::size_t k = 7; k < 18; ++k) {
      CAPTURE(k);
      REQUIRE(truth.slices[k].contours.size() == 2);
      CHECK(walked.perFrame[k].contours.size() == 2);
    }
    const double dice = meanDice(walked.perFrame, truth, 7, 18);
    MESSAGE("mean Dice of frames 7-17: ", dice);
    CHECK(dice > 0.85);
  }

  TEST_CASE("the edge level leaves a sweep without a bright rim where the second pass put it") {
    // Speckle contrast alone (no capsule, specular echoes or shadows) with the organ at
    // -10 dB: no bright rim (the sweep's median rim 0.92 dB on this draw), so the bright level
    // would be the largest value of a noisy plateau and the level would read outwards.
    // Measured on this draw, summed over the sweep: area ratio 0.983 as left, 1.082 with the
    // level applied whatever the rim (edgeLevelRimDb 0).
    const phantom::PhantomOptions o = speckleOnly("tube-split", 5, -10.0);
    const recon::ContourStack truth = truthOf(o);
    const std::size_t n = truth.slices.size();
    recon::SegmentOptions off, always;
    off.edgeLevelRangeDb = 0.0;
    always.edgeLevelRimDb = 0.0;
    const std::vector<recon::SliceContours> left = refinedSweep(o, {}, n);
    CHECK(left == refinedSweep(o, off, n));
    const std::vector<recon::SliceContours> moved = refinedSweep(o, always, n);
    const double asLeft = summedAreaRatio(left, truth), whatever = summedAreaRatio(moved, truth);
    MESSAGE("area ratio ", asLeft, " as left, ", whatever, " with the level whatever the rim");
    CHECK(std::abs(asLeft - 1.0) < 0.04);
    CHECK(whatever > asLeft + 0.04);
  }

  TEST_CASE("the second pass refuses frames it cannot segment and keeps the filtered slices") {
    const phantom::PhantomOptions o = sweep("prostate", 5, false);
    Segmented walked = segmentSweep(o, true, {}, 8);
    REQUIRE(walked.perFrame.size() == 8);
    std::vector<recon::SliceContours> filtered = walked.perFrame;
    recon::medianAcrossSlices(filtered);
    recon::Segmenter& segmenter = walked.sweeper->segmenter();
    // Each refusal below names what is wrong, and every slice is as the median left it.
    const auto checkRefused = [&](std::span<const recon::KeptFrame> frames,
                                  const std::string& what) {
      std::vector<recon::SliceContours> got = walked.perFrame;
      const auto r = recon::refineSweep(segmenter, frames, got);
      REQUIRE_FALSE(r.has_value());
      CHECK(r.error().code == ErrorCode::BadInput);
      CHECK_MESSAGE(test::errorText(r).find(what) != std::string::npos, test::errorText(r));
      REQUIRE(got.size() == filtered.size());
      for (std::size_t k = 0; k < got.size(); ++k) CHECK(got[k] == filtered[k]);
    };
    // One frame fewer than slices.
    checkRefused(std::span<const recon::KeptFrame>(walked.frames.data(), 7),
                 "7 frames for 8 slices");
    // A slice with contours whose frame's pixels were let go.
    std::vector<recon::KeptFrame> frames = walked.frames;
    frames[3] = recon::KeptFrame{};
    checkRefused(frames, "frame 3 has contours but no pixels");
    // A frame whose pixels do not fill its size.
    frames = walked.frames;
    frames[2].image.pixels.resize(frames[2].image.pixels.size() / 2);
    checkRefused(frames, "frame 2 holds");
    // A frame the segmenter refuses while segmenting it again (tilted 17 degrees about x, out of
    // the sweep's plane).
    frames = walked.frames;
    Mat4 tilt;
    tilt.m[5] = tilt.m[10] = std::cos(0.3);
    tilt.m[9] = std::sin(0.3);
    tilt.m[6] = -tilt.m[9];
    frames[4].pose = tilt * frames[4].pose;
    checkRefused(frames, "frame 4");
    // The last frame tilted: not segmented again (an end), so the edge level refuses it, and
    // every slice is as step 4 left it (the same sweep refined without the edge level).
    frames = walked.frames;
    frames.back().pose = tilt * frames.back().pose;
    std::vector<recon::SliceContours> got = walked.perFrame;
    const auto r = recon::refineSweep(segmenter, frames, got);
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().code == ErrorCode::BadInput);
    CHECK_MESSAGE(test::errorText(r).find("frame 7") != std::string::npos, test::errorText(r));
    CHECK_MESSAGE(test::errorText(r).find("edge level") != std::string::npos, test::errorText(r));
    recon::SegmentOptions off;
    off.edgeLevelRangeDb = 0.0;
    Segmented unplaced = segmentSweep(o, true, off, 8);
    REQUIRE(unplaced.perFrame == walked.perFrame);
    std::vector<recon::SliceContours> step4 = unplaced.perFrame;
    const auto fine = recon::refineSweep(unplaced.sweeper->segmenter(), unplaced.frames, step4);
    REQUIRE_MESSAGE(fine.has_value(), test::errorText(fine));
    CHECK(got == step4);
  }

  TEST_CASE("in threshold mode the second pass is the median across slices alone") {
    const phantom::PhantomOptions o = sweep("prostate", 5, false);
    recon::SegmentOptions so;
    so.mode = recon::SegmentOptions::Mode::Threshold;
    so.windowBits = 8;
    so.windowLo = 0;
    so.windowHi = 100;  // the gland and its shadow, one loop a frame
    so.minAreaMm2 = 20.0;
    so.openingRadiusMm = 1.0;
    so.closingRadiusMm = 1.0;
    Segmented walked = segmentSweep(o, true, so, 10);
    REQUIRE(walked.perFrame.size() == 10);
    std::vector<recon::SliceContours> filtered = walked.perFrame;
    recon::medianAcrossSlices(filtered);
    std::size_t changed = 0;  // the median does change this sweep (8 of its 10 slices)
    for (std::size_t k = 0; k < filtered.size(); ++k)
      changed += filtered[k] == walked.perFrame[k] ? 0 : 1;
    REQUIRE(changed >= 4);
    std::vector<recon::SliceContours> slices = walked.perFrame;
    REQUIRE(recon::refineSweep(walked.sweeper->segmenter(), walked.frames, slices).has_value());
    for (std::size_t k = 0; k < slices.size(); ++k) CHECK(slices[k] == filtered[k]);
  }
}
