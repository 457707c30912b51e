// Segmentation of phantom sweeps against their exact ground truth (per-slice Dice and
// boundary distance; the surface built from the segmented contours against the one built from
// the true contours), at the default image settings and at harder ones. The thresholds are
// regression guards a little under the levels measured (README "Measured", six speckle draws:
// prostate 0.93-0.97 at default-like settings, tube 0.86 on this draw).
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "phantom/phantom.hpp"
#include "recon/contour_ops.hpp"
#include "recon/region_overlap.hpp"
#include "recon/segment.hpp"
#include "recon/slice_median.hpp"
#include "support/error_text.hpp"
#include "support/stack_surfaces.hpp"

using namespace contessa;

namespace {

struct SweepScore {
  double meanDice = 0.0;
  std::size_t slicesWithExtraParts = 0;    // more contours than the truth
  std::vector<std::size_t> contourCounts;  // per slice
  double meanBoundaryMm = 0.0;             // over slices where both have contours
  std::size_t slicesWithContours = 0;
  double areaRatio = 0.0;  // segmented over true area, summed over the sweep
};

SweepScore scoreSweep(const phantom::PhantomOptions& o, const recon::SegmentOptions& so = {}) {
  auto src = phantom::PhantomSource::open(o);
  REQUIRE_MESSAGE(src.has_value(), test::errorText(src));
  auto seg = recon::Segmenter::create(so);
  REQUIRE(seg.has_value());
  SweepScore s;
  std::size_t n = 0, nb = 0;
  double gotArea = 0.0, trueArea = 0.0;
  acquire::Frame f;
  for (std::size_t k = 0; src->next(f).value_or(false); ++k) {
    auto got = seg->segment(f.view(), f.pose);
    REQUIRE_MESSAGE(got.has_value(), test::errorText(got));
    const recon::RegionOverlap ov = recon::regionOverlap(*got, src->truth().slices[k], 0.2);
    s.meanDice += ov.dice;
    gotArea += ov.areaAMm2;
    trueArea += ov.areaBMm2;
    ++n;
    if (std::isfinite(ov.meanBoundaryMm) && !got->contours.empty()) {
      s.meanBoundaryMm += ov.meanBoundaryMm;
      ++nb;
    }
    s.slicesWithContours += got->contours.empty() ? 0 : 1;
    s.slicesWithExtraParts += got->contours.size() > src->truth().slices[k].contours.size() ? 1 : 0;
    s.contourCounts.push_back(got->contours.size());
  }
  s.meanDice /= static_cast<double>(std::max<std::size_t>(n, 1));
  s.meanBoundaryMm /= static_cast<double>(std::max<std::size_t>(nb, 1));
  s.areaRatio = trueArea > 0.0 ? gotArea / trueArea : 0.0;
  return s;
}

// The sweep segmented, both stacks built into surfaces: the Hausdorff distance (mm) between
// them and the segmented surface's volume over the true one's.
struct SurfaceScore {
  double hausdorffMm = 0.0;
  double volumeRatio = 0.0;
};

// `medianHalfWindow` > 0: the segmented stack goes through medianAcrossSlices first, as in
// contessa segment.
SurfaceScore scoreSurface(const phantom::PhantomOptions& o, const recon::SegmentOptions& so = {},
                          std::size_t medianHalfWindow = 0) {
  auto src = phantom::PhantomSource::open(o);
  REQUIRE_MESSAGE(src.has_value(), test::errorText(src));
  auto seg = recon::Segmenter::create(so);
  REQUIRE(seg.has_value());
  recon::ContourStack got, truth;
  acquire::Frame f;
  for (std::size_t k = 0; src->next(f).value_or(false); ++k) {
    auto s = seg->segment(f.view(), f.pose);
    REQUIRE_MESSAGE(s.has_value(), test::errorText(s));
    if (!s->contours.empty()) got.slices.push_back(*s);
    if (!src->truth().slices[k].contours.empty()) truth.slices.push_back(src->truth().slices[k]);
  }
  recon::medianAcrossSlices(got.slices, recon::SliceMedianOptions{medianHalfWindow, so.minAreaMm2});
  const test::StackSurfaceScore score = test::compareStackSurfaces(got, truth);
  return {score.hausdorffMm, score.volumeRatio};
}

phantom::PhantomOptions sweep(const char* shape) {
  phantom::PhantomOptions o;
  o.shape = shape;
  o.width = 352;
  o.height = 288;
  o.seed = 5;
  return o;
}

// A sweep of `shape` on speckle draw `seed` without the phantom's bright capsule (plain
// interfaces with their specular echoes and shadows).
phantom::PhantomOptions noCapsule(const char* shape, std::uint64_t seed) {
  phantom::PhantomOptions o = sweep(shape);
  o.seed = seed;
  o.bmode.capsuleEchogenicityDb = 0.0;
  return o;
}

// The sweep segmented with the default options: the returned contours' area summed over the
// sweep, over that of the contours as tracked (before reportShiftPerSpeckle).
double reportGrowth(const phantom::PhantomOptions& o) {
  auto src = phantom::PhantomSource::open(o);
  REQUIRE(src.has_value());
  auto seg = recon::Segmenter::create({});
  REQUIRE(seg.has_value());
  double returned = 0.0, tracked = 0.0;
  acquire::Frame f;
  recon::SliceContours s;
  while (src->next(f).value_or(false)) {
    REQUIRE(seg->segment(f.view(), f.pose, s).has_value());
    for (const recon::Polygon& c : s.contours) returned += std::abs(recon::signedArea(c.points));
    for (const recon::Polygon& c : seg->trackedContours())
      tracked += std::abs(recon::signedArea(c.points));
  }
  REQUIRE(tracked > 0.0);
  return returned / tracked;
}

// The first frame's segmented area over its true area (the seeded frame: no prior yet).
double firstSliceAreaRatio(const phantom::PhantomOptions& o, const recon::SegmentOptions& so) {
  auto src = phantom::PhantomSource::open(o);
  REQUIRE(src.has_value());
  auto seg = recon::Segmenter::create(so);
  REQUIRE(seg.has_value());
  acquire::Frame f;
  REQUIRE(src->next(f).value_or(false));
  auto got = seg->segment(f.view(), f.pose);
  REQUIRE_MESSAGE(got.has_value(), test::errorText(got));
  const recon::RegionOverlap ov = recon::regionOverlap(*got, src->truth().slices[0], 0.2);
  REQUIRE(ov.areaBMm2 > 0.0);
  return ov.areaAMm2 / ov.areaBMm2;
}

}  // namespace

TEST_SUITE("phantom") {
  TEST_CASE(
      "the prostate phantom is segmented on every frame, its boundary within 2 mm on average") {
    SUBCASE("default image settings") {
      const SweepScore s = scoreSweep(sweep("prostate"));
      CHECK(s.slicesWithContours == 24);
      CHECK(s.meanDice >= 0.93);
      CHECK(s.meanBoundaryMm <= 1.0);
      CHECK(s.areaRatio == doctest::Approx(1.0).epsilon(0.06));
    }
    SUBCASE("lower gain") {
      phantom::PhantomOptions o = sweep("prostate");
      o.bmode.backgroundGray = 80.0;
      CHECK(scoreSweep(o).meanDice >= 0.93);
    }
    SUBCASE("another speckle draw") {
      phantom::PhantomOptions o = sweep("prostate");
      o.seed = 2;
      CHECK(scoreSweep(o).meanDice >= 0.93);
    }
    SUBCASE("denser scatterers") {
      phantom::PhantomOptions o = sweep("prostate");
      o.bmode.organDensity = 0.6;
      o.bmode.tissueDensity = 0.9;
      CHECK(scoreSweep(o).meanDice >= 0.93);
    }
  }

  TEST_CASE("the branching tube phantom is followed through its split") {
    const SweepScore s = scoreSweep(sweep("tube-split"));
    CHECK(s.meanDice >= 0.8);
    CHECK(s.slicesWithContours >= 18);
  }

  TEST_CASE("a sweep starting at a tip too small to show is not seeded on the shadow below it") {
    // Coarse point-spread function, draw 6: the first section (18 mm^2) does not read dark,
    // the shadow column under it does; seeded there, the whole sweep followed the shadow
    // (Dice 0.00 on every slice, measured). The seed marks the target: frames whose region
    // misses it are seeded again until the tube shows (measured 0.755).
    phantom::PhantomOptions o = sweep("tube-split");
    o.seed = 6;
    o.bmode.axialSigmaMm = 0.4;
    o.bmode.lateralSigmaMm = 0.9;
    const SweepScore s = scoreSweep(o);
    CHECK(s.meanDice >= 0.7);
    CHECK(s.slicesWithContours >= 20);
  }

  TEST_CASE("the acoustic shadow below the gland's last section is not taken for a part of it") {
    // Draw 8: the shadow under the last (smallest) section reads as dark as the gland and
    // lies inside the previous, larger section, so the region takes it as a second part.
    // (Draw 1, used before, no longer does: its last tracked star used to find no path in its
    // band and the free search that replaced it let the region take the shadow.)
    phantom::PhantomOptions o = sweep("prostate");
    o.seed = 8;
    recon::SegmentOptions keep;
    keep.dropShadows = false;
    const SweepScore dropped = scoreSweep(o);
    const SweepScore kept = scoreSweep(o, keep);
    CHECK(kept.slicesWithExtraParts >= 1);
    CHECK(dropped.slicesWithExtraParts == 0);
    CHECK(dropped.meanDice > kept.meanDice);
  }

  TEST_CASE(
      "the lying torus is followed through its split into two sections and their merge back into "
      "one") {
    // Draw 6 lost the target where its section parts in two (the centroid then lies in the
    // hole: no edge around it); draw 4 kept two parts three slices past the merge (the stars
    // cannot reach across the gap; the bridge between them lets the region join).
    for (const unsigned seed : {4U, 6U}) {
      CAPTURE(seed);
      phantom::PhantomOptions o = sweep("torus");
      o.seed = seed;
      const SweepScore s = scoreSweep(o);
      CHECK(s.meanDice >= 0.8);  // measured 0.83 and 0.85 (the first, 32 mm^2 section is missed)
      CHECK(s.slicesWithContours >= 23);
      REQUIRE(s.contourCounts.size() == 24);
      // Truth: two sections on slices 6-17, one on 18-23. Draw 4 keeps a speckle pocket in
      // the hole as a third part on one slice (slice 7, measured), where a part is not
      // star-shaped and the region's own boundary stands.
      std::size_t two = 0;
      for (std::size_t k = 7; k <= 16; ++k) two += s.contourCounts[k] == 2 ? 1 : 0;
      CHECK(two >= 9);
      for (std::size_t k = 21; k <= 23; ++k) CHECK(s.contourCounts[k] == 1);
    }
  }

  TEST_CASE(
      "the lying torus's two sections are joined on the slice where they merge, not a slice late") {
    // Draw 5: the sections are 6.4 mm apart on slice 17 and one section with a 4.4 mm waist on
    // slice 18, further than the band around the prior reaches; unjoined, slice 18 kept two
    // parts and slice 19 a notch where the gap had been (the surface's largest distance).
    // Both without the reach towards a closing gap (approachReachMm), which on this draw
    // merges the sections on slice 18 by itself (over six draws per setting the join still
    // counts: without it the baseband torus 1.52 -> 1.75 mm, lower contrast 1.64 -> 2.27).
    phantom::PhantomOptions o = sweep("torus");
    recon::SegmentOptions joins;
    joins.approachReachMm = 0.0;
    recon::SegmentOptions unjoined = joins;
    unjoined.mergeGapShare = 0.0;
    const SweepScore joined = scoreSweep(o, joins);
    const SweepScore apart = scoreSweep(o, unjoined);
    REQUIRE(joined.contourCounts.size() == 24);
    REQUIRE(apart.contourCounts.size() == 24);
    CHECK(apart.contourCounts[18] == 2);
    CHECK(joined.contourCounts[18] == 1);
    for (std::size_t k = 7; k <= 17; ++k) CHECK(joined.contourCounts[k] == 2);  // no early join
    const SurfaceScore withJoin = scoreSurface(o, joins, 2);
    const SurfaceScore withoutJoin = scoreSurface(o, unjoined, 2);
    MESSAGE("surface Hausdorff ", withJoin.hausdorffMm, " mm joined, ", withoutJoin.hausdorffMm,
            " mm not");
    CHECK(withJoin.hausdorffMm < withoutJoin.hausdorffMm - 0.5);
    CHECK(withJoin.volumeRatio == doctest::Approx(1.0).epsilon(0.05));
  }

  TEST_CASE("sections approaching each other are not predicted to retreat towards each other") {
    // Torus draw 10: before the merge the left section's inner tip, missed on one frame, read
    // as a retreat that the trend carried on: its area fell to 68% of the truth's over three
    // slices, and the surface's largest distance sat there.
    phantom::PhantomOptions o = sweep("torus");
    o.seed = 10;
    recon::SegmentOptions plainTrend;
    plainTrend.trendKeepsApproach = false;
    const SurfaceScore keeps = scoreSurface(o, {}, 2);
    const SurfaceScore plain = scoreSurface(o, plainTrend, 2);
    MESSAGE("surface Hausdorff ", keeps.hausdorffMm, " mm keeping the approach, ",
            plain.hausdorffMm, " mm not");
    CHECK(keeps.hausdorffMm < plain.hausdorffMm - 0.5);
    CHECK(keeps.volumeRatio == doctest::Approx(1.0).epsilon(0.05));
  }

  TEST_CASE(
      "the speckle-size shifts move a dark target's boundary out to the truth on log-compressed "
      "sweeps") {
    recon::SegmentOptions none;
    none.edgeShiftPerSpeckle = 0.0;
    none.edgeRimShiftPerSpeckle = 0.0;
    none.reportShiftPerSpeckle = 0.0;
    recon::SegmentOptions plain = none;
    plain.edgeShiftPerSpeckle = recon::SegmentOptions{}.edgeShiftPerSpeckle;
    recon::SegmentOptions withRim = plain;
    withRim.edgeRimShiftPerSpeckle = recon::SegmentOptions{}.edgeRimShiftPerSpeckle;
    const SweepScore unshifted = scoreSweep(sweep("prostate"), none);
    const SweepScore shifted = scoreSweep(sweep("prostate"), plain);
    const SweepScore rim = scoreSweep(sweep("prostate"), withRim);
    // Unshifted the gland reads 8% small in area summed over the sweep (boundaries 0.5 mm
    // inside); shifted by a speckle size 5%; with the capsule's rim shift 2% (measured 0.918,
    // 0.947 and 0.977).
    CHECK(unshifted.areaRatio < 0.93);
    CHECK(shifted.areaRatio > unshifted.areaRatio + 0.02);
    CHECK(rim.areaRatio > shifted.areaRatio + 0.015);
    CHECK(rim.areaRatio < 1.02);
    CHECK(shifted.meanDice > unshifted.meanDice);
    CHECK(rim.meanDice > shifted.meanDice);
  }

  TEST_CASE(
      "a part split off one prior loop is capped by it and does not leak into the shadow below") {
    // Torus draw 6: where the section parts in two, the left part's region ran 4 mm down into
    // the shadow under it (measured through SweepSegmenter: surface Hausdorff 4.7 mm uncapped,
    // 2.1 mm capped).
    phantom::PhantomOptions o = sweep("torus");
    o.seed = 6;
    recon::SegmentOptions uncapped;
    uncapped.capSplitParts = false;
    const SurfaceScore capped = scoreSurface(o);
    const SurfaceScore free = scoreSurface(o, uncapped);
    MESSAGE("surface Hausdorff ", capped.hausdorffMm, " mm capped, ", free.hausdorffMm,
            " mm uncapped");
    CHECK(capped.hausdorffMm < 3.0);
    CHECK(free.hausdorffMm > capped.hausdorffMm + 1.0);
    CHECK(capped.volumeRatio == doctest::Approx(1.0).epsilon(0.05));
  }

  TEST_CASE(
      "the report shift moves the result only: the tracked contours are those of a sweep without "
      "it") {
    // The branching tube (4 mm sections), where the found boundary's last 0.1 mm inside is
    // 5% of the area. Each frame's tracked contours with the shift are the result without it
    // (the prior, band and trend never see the shift), and the result grows by about its
    // perimeter times half a speckle size (0.1 mm on the phantom).
    recon::SegmentOptions off;
    off.reportShiftPerSpeckle = 0.0;
    const recon::SegmentOptions on;
    REQUIRE(on.reportShiftPerSpeckle > 0.0);
    auto a = phantom::PhantomSource::open(sweep("tube-split"));
    auto b = phantom::PhantomSource::open(sweep("tube-split"));
    REQUIRE(a.has_value());
    REQUIRE(b.has_value());
    auto segOff = recon::Segmenter::create(off);
    auto segOn = recon::Segmenter::create(on);
    REQUIRE(segOff.has_value());
    REQUIRE(segOn.has_value());
    acquire::Frame fa, fb;
    recon::SliceContours plain, moved;
    double plainArea = 0.0, movedArea = 0.0, trueArea = 0.0;
    std::size_t found = 0;
    for (std::size_t k = 0; a->next(fa).value_or(false) && b->next(fb).value_or(false); ++k) {
      REQUIRE(segOff->segment(fa.view(), fa.pose, plain).has_value());
      REQUIRE(segOn->segment(fb.view(), fb.pose, moved).has_value());
      const std::span<const recon::Polygon> tracked = segOn->trackedContours();
      REQUIRE(tracked.size() == plain.contours.size());
      for (std::size_t i = 0; i < tracked.size(); ++i)
        CHECK(tracked[i].points == plain.contours[i].points);
      if (plain.contours.empty()) continue;
      ++found;
      CHECK(moved.contours.size() == plain.contours.size());
      const recon::RegionOverlap ovPlain = recon::regionOverlap(plain, a->truth().slices[k], 0.2);
      const recon::RegionOverlap ovMoved = recon::regionOverlap(moved, b->truth().slices[k], 0.2);
      plainArea += ovPlain.areaAMm2;
      movedArea += ovMoved.areaAMm2;
      trueArea += ovPlain.areaBMm2;
    }
    REQUIRE(found >= 10);
    MESSAGE("area over the truth's: ", plainArea / trueArea, " without the shift, ",
            movedArea / trueArea, " with it");
    CHECK(movedArea > plainArea * 1.02);
    CHECK(std::abs(movedArea / trueArea - 1.0) < std::abs(plainArea / trueArea - 1.0));
  }

  TEST_CASE(
      "the report shift fades out where a dark target's speckle is cut at gray 0 (low gain)") {
    // Gain 80: 27% of the tube's inside at the floor, which lifts its mean and the threshold
    // with it; the boundary then reads on the truth without the shift (measured over six
    // draws: volume +0.6%, and +6.3% with the full shift).
    phantom::PhantomOptions low = sweep("tube-split");
    low.bmode.backgroundGray = 80.0;
    const double atDefault = reportGrowth(sweep("tube-split"));
    const double atLow = reportGrowth(low);
    MESSAGE("returned over tracked area: ", atDefault, " at default gain, ", atLow, " at gain 80");
    CHECK(atDefault > 1.02);
    CHECK(atLow - 1.0 < 0.3 * (atDefault - 1.0));
    const SweepScore score = scoreSweep(low);
    CHECK(score.areaRatio == doctest::Approx(1.0).epsilon(0.04));
  }

  TEST_CASE(
      "the speckle size, and the shifts in its units, do not shrink under uncorrelated noise") {
    // A -25 dB noise floor under full gain compensation adds variance but no covariance: the
    // lag-1 correlation alone read the speckle half its size there, and every shift with it
    // (measured: returned over tracked area 1.050 at default settings, 1.027 noisy with the
    // lag-1 estimate; 1.050 and 1.049 now). The lag-2 over lag-1 ratio reads the same speckle
    // in both.
    phantom::PhantomOptions noisy = sweep("tube-split");
    noisy.bmode.noiseDb = -25.0;
    noisy.bmode.tgcFraction = 1.0;
    const double atDefault = reportGrowth(sweep("tube-split"));
    const double atNoisy = reportGrowth(noisy);
    MESSAGE("returned over tracked area: ", atDefault, " at default settings, ", atNoisy, " noisy");
    CHECK(atNoisy - 1.0 > 0.75 * (atDefault - 1.0));
    CHECK(atNoisy - 1.0 < 1.5 * (atDefault - 1.0));
  }

  TEST_CASE("the rim shift leaves a boundary without a bright rim where the plain shift puts it") {
    // No capsule, a plain 6 dB step: the rim ratio reads about -0.25, under the rim shift's
    // start (-0.2), so the extra shift adds nothing.
    phantom::PhantomOptions o = sweep("prostate");
    o.bmode.capsuleEchogenicityDb = 0.0;
    o.bmode.specularDb = 6.0;
    o.bmode.organEchogenicityDb = -6.0;
    recon::SegmentOptions plain;
    plain.edgeRimShiftPerSpeckle = 0.0;
    const SweepScore withRim = scoreSweep(o);
    const SweepScore without = scoreSweep(o, plain);
    CHECK(withRim.areaRatio == doctest::Approx(without.areaRatio).epsilon(0.01));
    CHECK(withRim.meanDice >= 0.95);
  }

  TEST_CASE("the seed's star does not take the acoustic shadow under a small tip") {
    // No capsule: the shadow under the tube's 2.4 mm tip is as dark as the tip, and a seed
    // star around both held the leak through the sweep (measured on this draw with the
    // plain Segmenter: Dice 0.83 against 0.73, area 0.93 against 1.25 of the truth's).
    const phantom::PhantomOptions o = noCapsule("tube-split", 7);
    recon::SegmentOptions anyDepth;
    anyDepth.maxSeedDepthRatio = 0.0;
    const SweepScore limited = scoreSweep(o);
    const SweepScore unlimited = scoreSweep(o, anyDepth);
    MESSAGE("Dice ", limited.meanDice, " against ", unlimited.meanDice, "; area ratio ",
            limited.areaRatio, " against ", unlimited.areaRatio);
    CHECK(limited.meanDice >= 0.8);
    CHECK(unlimited.meanDice < limited.meanDice - 0.08);
    CHECK(limited.areaRatio == doctest::Approx(1.0).epsilon(0.1));
    CHECK(unlimited.areaRatio > 1.15);
  }

  TEST_CASE(
      "the seed's star of a flat tip reaches no further down than up: the shadow under it stays "
      "out") {
    // The lying torus's first section is a flat ellipse (13 x 4.5 mm) with its shadow, as
    // dark as it, right below; with down-rays reaching 1.5 times their mirror images up, the
    // seeded section took the shadow's top (+84% area on this draw), and the surface's
    // largest distance to the truth sat there (measured on this draw: 3.0 mm against 2.1).
    phantom::PhantomOptions o = sweep("torus");
    o.seed = 9;
    // The rule alone: the band's cut down the beam (downBeamBandCut, at 0.5) kept the older
    // ratio's leak from the surface too (2.1 mm both), so it is off on both sides here.
    recon::SegmentOptions even0;
    even0.downBeamBandCut = 0.0;
    recon::SegmentOptions older = even0;
    older.maxSeedDepthRatio = 1.5;
    const double even = firstSliceAreaRatio(o, even0);
    const double longer = firstSliceAreaRatio(o, older);
    MESSAGE("first section's area over the truth's: ", even, " against ", longer);
    CHECK(even == doctest::Approx(1.0).epsilon(0.3));
    CHECK(longer > even + 0.3);
    const SurfaceScore withEven = scoreSurface(o, even0);
    const SurfaceScore withLonger = scoreSurface(o, older);
    MESSAGE("surface Hausdorff ", withEven.hausdorffMm, " against ", withLonger.hausdorffMm, " mm");
    CHECK(withEven.hausdorffMm < withLonger.hausdorffMm - 0.5);
  }

  TEST_CASE(
      "a tip seeded below its middle, reaching 4 mm up, is still a tip: its shadow stays out") {
    // The baseband image model at lower contrast: the gland's first section (about 13 x 6 mm)
    // is seeded below its middle and its star reaches 4.1 mm up, over the two seed discs a
    // tip was once bounded by; the star took the shadow below it (Dice 0.27 on that slice),
    // and the band and the trend held the leak for ten slices (surface 9.2 mm from the truth,
    // measured on this draw through contessa segment's whole chain; 4.1 mm since). Here, the
    // plain Segmenter: first section 1.27 against 2.46 of the truth's area without the limit,
    // Dice over the sweep 0.94 against 0.86.
    phantom::PhantomOptions o = sweep("prostate");
    o.seed = 10;
    o.bmode.randomPhase = true;
    o.bmode.organEchogenicityDb = -1.5;
    recon::SegmentOptions anyDepth;
    anyDepth.maxSeedDepthRatio = 0.0;
    const double limited = firstSliceAreaRatio(o, {});
    const double unlimited = firstSliceAreaRatio(o, anyDepth);
    MESSAGE("first section's area over the truth's: ", limited, " against ", unlimited);
    CHECK(limited > 0.7);
    CHECK(limited < 1.5);
    CHECK(unlimited > limited + 1.0);
    const SweepScore withLimit = scoreSweep(o);
    const SweepScore without = scoreSweep(o, anyDepth);
    MESSAGE("Dice ", withLimit.meanDice, " against ", without.meanDice, "; area ratio ",
            withLimit.areaRatio, " against ", without.areaRatio);
    CHECK(withLimit.meanDice >= 0.92);
    CHECK(withLimit.meanDice > without.meanDice + 0.02);
  }

  TEST_CASE("the band's cut down the beam keeps a tracked section out of the shadow below it") {
    // The baseband image model without a capsule: under the branching tube lies its shadow, as
    // dark as the tube, and the bottom interface's echo breaks up along the curved surface;
    // with the whole band down the beam the tracked star stepped into the shadow and the band
    // followed it (draw 6: 8.2 mm, +39% volume, against 4.5 mm, +6% with the default cut;
    // over six draws, median 6.6 -> 4.2 mm).
    phantom::PhantomOptions o = noCapsule("tube-split", 6);
    o.bmode.randomPhase = true;
    recon::SegmentOptions wholeBand;
    wholeBand.downBeamBandCut = 0.0;
    const SurfaceScore cut = scoreSurface(o, {}, 2);
    const SurfaceScore whole = scoreSurface(o, wholeBand, 2);
    MESSAGE("surface Hausdorff ", cut.hausdorffMm, " against ", whole.hausdorffMm,
            " mm; volume ratio ", cut.volumeRatio, " against ", whole.volumeRatio);
    CHECK(cut.hausdorffMm < whole.hausdorffMm - 2.0);
    CHECK(std::abs(cut.volumeRatio - 1.0) < std::abs(whole.volumeRatio - 1.0) - 0.2);
  }

  TEST_CASE("the median across slices takes out a branch's bite lasting a frame or two") {
    // The branching tube, draw 10: on one frame past the split a branch is half lost (Dice
    // 0.79 there) and comes back on the next; the surface's largest distance to the truth sat
    // there. Over five slices the median keeps what lasts three or more.
    phantom::PhantomOptions o = sweep("tube-split");
    o.seed = 10;
    const SurfaceScore filtered = scoreSurface(o, {}, 2);
    const SurfaceScore plain = scoreSurface(o, {}, 0);
    MESSAGE("surface Hausdorff ", filtered.hausdorffMm, " against ", plain.hausdorffMm,
            " mm; volume ratio ", filtered.volumeRatio, " against ", plain.volumeRatio);
    CHECK(filtered.hausdorffMm < plain.hausdorffMm - 0.5);
    CHECK(filtered.volumeRatio == doctest::Approx(plain.volumeRatio).epsilon(0.02));
  }

  TEST_CASE(
      "the shape prior follows a section that grows faster than the trend of the frames before") {
    // No capsule, and the seed's star free to take the shadow under the tip
    // (maxSeedDepthRatio 0, which alone now prevents this leak on this draw): the seeded tip
    // comes out too large, the next frames shrink, and a trend read off them would shrink
    // each frame further while the gland grows (measured on this draw: Dice 0.48 over the
    // sweep without the growth term, 0.89 with it).
    // The band's cut down the beam is off too (downBeamBandCut 0): after a seeded tip that
    // took the shadow, a section growing down the beam regrows less of the band a frame
    // (Dice 0.73 over this sweep with a cut of 0.5).
    const phantom::PhantomOptions o = noCapsule("prostate", 7);
    recon::SegmentOptions withGrowth;
    withGrowth.maxSeedDepthRatio = 0.0;
    withGrowth.downBeamBandCut = 0.0;
    recon::SegmentOptions fixedTrend = withGrowth;
    fixedTrend.trendFollowsGrowth = false;
    const SweepScore grows = scoreSweep(o, withGrowth);
    const SweepScore fixed = scoreSweep(o, fixedTrend);
    CHECK(grows.meanDice >= 0.85);
    CHECK(fixed.meanDice < grows.meanDice - 0.2);
    CHECK(grows.areaRatio == doctest::Approx(1.0).epsilon(0.12));
  }

  TEST_CASE(
      "the shape prior across frames keeps the prostate surface near the truth where speckle and "
      "shadows pull") {
    // Without the prior (trendBandMm 0) the boundary leaks into the shadow beside the gland's
    // tips and speckle clusters bite notches; measured on this draw: 1.2 mm with the prior,
    // 3.7 mm without; with noise at depth 1.6 against 10.6 mm (six draws: README "Measured").
    recon::SegmentOptions none;
    none.trendBandMm = 0.0;
    const SurfaceScore with = scoreSurface(sweep("prostate"));
    const SurfaceScore without = scoreSurface(sweep("prostate"), none);
    CHECK(with.hausdorffMm <= 1.5);
    CHECK(without.hausdorffMm > with.hausdorffMm + 1.0);
    CHECK(with.volumeRatio == doctest::Approx(1.0).epsilon(0.05));
    phantom::PhantomOptions noisy = sweep("prostate");
    noisy.bmode.noiseDb = -25.0;
    noisy.bmode.tgcFraction = 1.0;
    const SurfaceScore noisyWith = scoreSurface(noisy);
    const SurfaceScore noisyWithout = scoreSurface(noisy, none);
    CHECK(noisyWith.hausdorffMm <= 2.0);
    CHECK(noisyWithout.hausdorffMm > 2.0 * noisyWith.hausdorffMm);
    CHECK(noisyWith.volumeRatio == doctest::Approx(1.0).epsilon(0.06));
  }
}
