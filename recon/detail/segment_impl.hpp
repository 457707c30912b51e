// contessa::recon — the Segmenter's state and stages (private). Shared by segment.cpp (the
// public API, frame set-up, speckle reduction, threshold mode, the ultrasound frame's flow)
// and segment_stars.cpp (the radial star searches and the Region stage). segment.cpp's
// opening comment describes the method. OpenCV types appear here, as in every segment* file
// (STYLE.md), and nowhere else in recon/.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "recon/contour_ops.hpp"
#include "recon/segment.hpp"
#include "recon/segment_contour.hpp"
#include "recon/segment_frame.hpp"
#include "recon/segment_image.hpp"
#include "recon/segment_radial.hpp"

namespace contessa::recon {
namespace segment_detail {

// Frames a target must be tracked before losing it means it ended (see segment()).
constexpr std::size_t kMinTrackedFrames = 3;
// A lost target (Segmenter::Phase::Lost) is looked for on at most this many frames after the
// one where it vanished, then it has ended (a flat-ended target is not looked for all sweep).
constexpr std::size_t kMaxLostFrames = 8;
// A lost target is found again only where its stars' mean edge keeps this fraction of the
// seeded one (above kReseedEdgeFraction: the search is as free as a re-seed, and no trend holds
// it).
constexpr double kLostEdgeFraction = 0.6;
// A tracked part goes on while its edge keeps this fraction of the seeded edge's strength.
constexpr double kTrackedEdgeFraction = 0.2;
// A re-seeded part (Region) goes on while its freely searched edge keeps this fraction of the
// seeded one; speckle left where a target ended reads well under it.
constexpr double kReseedEdgeFraction = 0.5;
// Region: least mean boundary step of a smaller part, as a fraction of the largest part's.
constexpr double kMinPartEdgeFraction = 0.5;
// A component starting within this distance below another one's bottom, under it, is its
// acoustic shadow (mm; SegmentOptions::dropShadows). 2 and 4 mm gave the same results.
constexpr double kShadowGapMm = 2.0;
// The rim ratio (Impl::rimRatio) a plain blurred step reads on the phantom (-0.2 to -0.3):
// the rim shift starts there and is whole at 0.
constexpr double kPlainRim = -0.2;
// A tracked loop without an edge around its background-reading centroid has split (not
// ended) when at least this share of its inside still reads as target (Impl::targetShare;
// the lying torus's split reads 0.38; speckle where a target ended, smoothed, seldom crosses T).
constexpr double kMinSplitTargetShare = 0.2;
// Region parts under this fraction of the largest one are specks, not branches.
constexpr double kMinPartFraction = 0.1;
// Region tracking switches to the free search when its edges are this much stronger.
constexpr double kFreeSearchGain = 1.1;
// ... during this many frames after seeding (a first prior at the organ's tip is small; later
// a stronger free edge around a part that splits would merge its branches again).
constexpr std::size_t kFreeSearchFrames = 4;
// Region: joined parts (SegmentOptions::mergeGapShare) are closed by a disc of this many
// trackBandMm (measured on the lying torus, six speckle draws: surface Hausdorff 1.87 and
// 2.46 mm on two of them at 2, 1.61 and 1.43 mm at 3).
constexpr double kJoinBands = 3.0;
// ... and their gap is judged on at least this many samples.
constexpr int kMinJoinSamples = 6;
// trendKeepsApproach: the rays within this angle of the way to the nearer part (degrees).
constexpr double kApproachRayDeg = 80.0;
// ... and a part has come nearer when the least distance shrank by more than this (px).
constexpr double kApproachMinPx = 0.5;
// approachReachMm: the band reaches this many times the gap's closing beyond the prior (1:
// no better on the lower-contrast and baseband torus; a fixed reach bit a spur into the
// mid-sweep sections, whose gap closes by under a pixel a slice).
constexpr double kApproachReachPerClosure = 2.0;

constexpr int kMaxSide = 16384;
constexpr int kMaxMorphRadiusPx = 32;  // larger radii are clamped (cost grows with r^2)
constexpr float kSignFloor = 1e-2F;    // least |F|: no sample of the level image is 0
// A seed star reaching less than this many seed radii up is a tip (maxSeedDepthRatio). 2.5
// against 2 (second 2026-12-24 session): the baseband lower-contrast gland's first section
// (11-15 mm wide, 6 mm tall, seeded below its middle) reached 4.0-4.1 mm up on two draws of
// sixteen, took its shadow and held it for ten slices (surface Hausdorff 14.0 and 9.2 mm ->
// 1.06 and 4.06). Elsewhere the bench's rows move by at most 0.001 Dice and 0.01 mm but the
// weak-specular and bright-organ ones (README: "The seed star's depth limit"); 2.5 to 5 give
// the same numbers (the prostate's first sections reach at most 4.4 mm up, the tube's and
// the torus's 2.2).
constexpr double kSmallSeedDiscs = 2.5;
constexpr int kRadialRays = 256;       // rays per Radial part (1.4 degrees apart)
constexpr double kMinDepth = 0.2;      // a component's mean depth past T, x contrast
constexpr double kFieldSigmaPx = 1.0;  // Region: blur of the final level image
// reportShiftPerSpeckle fades out for dark targets whose pixels sit at the 8-bit floor (gray
// <= kFloorGray): full up to kFloorShareFull of the target's pixels, none from
// kFloorShareNoBias (measured on the phantom's branching tube: 3-5% of the inside at the
// floor at default gain, 10% at gain 100, 27% at gain 80, where the boundary already reads
// on the truth without the shift: +0.6% volume).
constexpr int kFloorGray = 2;
constexpr double kFloorShareFull = 0.05;
constexpr double kFloorShareNoBias = 0.25;

inline std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

inline int radiusPx(double mm, double pixelMm) {
  return static_cast<int>(
      std::clamp(std::round(mm / pixelMm), 0.0, static_cast<double>(kMaxMorphRadiusPx)));
}

// Circular binomial [1 4 6 4 1] / 16 smoothing of a star's radii (sigma 1 ray): the path's
// ray-to-ray jitter on speckle, not its shape.
inline void smoothRadii(std::vector<double>& r, std::vector<double>& scratch) {
  const std::size_t n = r.size();
  if (n < 5) return;
  scratch = r;
  const std::vector<double>& in = scratch;
  for (std::size_t k = 0; k < n; ++k) {
    r[k] = (in[(k + n - 2) % n] + 4.0 * in[(k + n - 1) % n] + 6.0 * in[k] + 4.0 * in[(k + 1) % n] +
            in[(k + 2) % n]) /
           16.0;
  }
}

// cos and sin of the kRadialRays ray angles (2 pi k / kRadialRays), computed once; the image's
// x is cos, its y (down the beam) sin.
struct RayDirections {
  std::array<double, kRadialRays> cos{}, sin{};
  RayDirections() {
    for (int k = 0; k < kRadialRays; ++k) {
      const double theta = 2.0 * std::numbers::pi * k / kRadialRays;
      cos[static_cast<std::size_t>(k)] = std::cos(theta);
      sin[static_cast<std::size_t>(k)] = std::sin(theta);
    }
  }
};

inline const RayDirections& rayDirections() {
  static const RayDirections directions;  // thread-safe initialisation, no allocation
  return directions;
}

// Raises each entry of the circular sequence `values` to max over j of (values[j] - jump x the
// circular distance from j): the least sequence at or above it that changes by at most `jump`
// (>= 0) between neighbours. Two passes each way round the circle, O(n), no allocation.
inline void raiseToLipschitz(std::span<double> values, double jump) {
  const std::size_t n = values.size();
  if (n < 2) return;
  for (std::size_t i = 1; i < 2 * n; ++i)
    values[i % n] = std::max(values[i % n], values[(i - 1) % n] - jump);
  for (std::size_t i = 2 * n - 1; i-- > 0;)
    values[i % n] = std::max(values[i % n], values[(i + 1) % n] - jump);
}

inline cv::Rect grown(const cv::Rect& r, int by, cv::Size bounds) {
  return cv::Rect(r.x - by, r.y - by, r.width + 2 * by, r.height + 2 * by) &
         cv::Rect(cv::Point(0, 0), bounds);
}

// An elliptical structuring element (a digital disc), rebuilt only when the radius changes.
struct Disc {
  cv::Mat kernel;
  int radius = -1;
  const cv::Mat& of(int r) {
    if (r != radius) {
      kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
      radius = r;
    }
    return kernel;
  }
};

}  // namespace segment_detail

struct Segmenter::Impl {
  // What a target was seeded and tracked with, kept aside while a frame is segmented that may
  // not change it (segmentWithPrior; a lost target's frames that find nothing).
  struct TargetStats {
    double threshold = 0.0, contrast = 0.0, seedEdge = 0.0, sigma = 0.0;
    float side = 1.0F, edgePolarity = 1.0F;
  };
  [[nodiscard]] TargetStats targetStats() const {
    return {threshold, contrast, seedEdge, sigma, side, edgePolarity};
  }
  void restore(const TargetStats& t) {
    threshold = t.threshold;
    contrast = t.contrast;
    seedEdge = t.seedEdge;
    sigma = t.sigma;
    side = t.side;
    edgePolarity = t.edgePolarity;
  }

  // The tracking state segmentWithPrior keeps aside while it segments a frame as if it
  // followed another prior: the phase and frame counts, the contours the next frame is tracked
  // from (and a lost target's), and the statistics they were found with.
  struct Tracking {
    Phase phase = Phase::Seeking;
    std::size_t trackedFrames = 0;
    double largestAreaMm2 = 0.0;
    std::vector<Polygon> lostMm, priorMm, lastMm, olderMm;
    TargetStats stats, lostStats;
    std::size_t lostFrames = 0;
  };
  // Moves the tracking state out (the contour lists left empty; the rest unchanged).
  [[nodiscard]] Tracking takeTracking() {
    Tracking t{phase,
               trackedFrames,
               largestAreaMm2,
               std::move(lostMm),
               std::move(priorMm),
               std::move(lastMm),
               std::move(olderMm),
               targetStats(),
               lostStats,
               lostFrames};
    lostMm.clear();
    priorMm.clear();
    lastMm.clear();
    olderMm.clear();
    return t;
  }
  // Puts a state takeTracking() gave back.
  void putTracking(Tracking&& t) {
    phase = t.phase;
    trackedFrames = t.trackedFrames;
    largestAreaMm2 = t.largestAreaMm2;
    lostMm = std::move(t.lostMm);
    priorMm = std::move(t.priorMm);
    lastMm = std::move(t.lastMm);
    olderMm = std::move(t.olderMm);
    restore(t.stats);
    lostStats = t.lostStats;
    lostFrames = t.lostFrames;
  }

  SegmentOptions options;
  Phase phase = Phase::Seeking;
  std::size_t trackedFrames = 0;  // frames in a row with a tracked target
  double largestAreaMm2 = 0.0;    // the largest net area tracked in this run of frames
  // A lost target (Phase::Lost, or found again for fewer than kMinTrackedFrames frames): its
  // last contours (each frame's prior), what it was tracked with, and the frames looked at.
  std::vector<Polygon> lostMm;
  TargetStats lostStats;
  std::size_t lostFrames = 0;
  // The prior: the previous result and the statistics it was found with.
  std::vector<Polygon> priorMm;
  double threshold = 0.0;
  double contrast = 0.0;
  double seedEdge = 0.0;  // the seeded star's mean radial step (gray levels)
  double edgeSum = 0.0;   // summed mean radial steps of the current stars
  // Tracking: the mean radial step of the stars this frame's region grew from.
  double foundEdge = 0.0;
  std::vector<StarRegion> trackedStars;  // the band-tracked stars while the free search is tried
  float side = 1.0F;                     // +1: target brighter than its background, -1: darker
  double speckleMm = -1.0;               // speckle size of the sweep (first frame; < 0: not yet)
  cv::Rect smoothedRect;                 // where reduceSpeckle wrote `smooth` this frame
  float edgePolarity = 1.0F;  // the seed star's: +1 brighter inside its boundary, -1 darker
  double sigma = 0.0;         // the Gaussian's sigma (px): smoothSigmaPx, raised by the first frame

  // Frame-sized scratch; each frame works on views of `roi`.
  cv::Rect roi;
  cv::Mat shrunk8, median8, float32, smooth, fine;
  cv::Mat candidate, selected, temp8, band8, guard8, bridge8, join8, labels, padded8, stats,
      centroids;
  segment_detail::Disc openDisc, closeDisc, bandDisc, guardDisc, bridgeDisc, joinDisc;
  cv::Mat pairCanvas, pairClosed;  // joinParts' canvas around two stars, and its closing
  GrayImage priorMask;
  std::vector<Polygon> priorPx;    // the prior in this frame's work pixels
  std::vector<Polygon> lastMm;     // tracking: the previous frame's contours (as found)
  std::vector<Polygon> olderMm;    // tracking: the contours of the frame before that
  std::vector<Polygon> trackedMm;  // this frame's contours as found (before reportShiftPx)
  double reportShiftPx = 0.0;      // this frame's result shift (field units: work px; 0: none)
  ImageView frame8{};              // this frame as given (run(): borrowed for the call)
  WorkGrid frameGrid;              // this frame's work grid (run())
  std::vector<Polygon> olderPx;    // ... in this frame's work pixels
  // The shape prior's band of each star (segment_shape_prior.cpp): radii (px) per ray.
  struct TrendBand {
    std::vector<double> lowPx, highPx;
    bool isSet = false;
    bool isCapOnly = false;  // a part split from one prior loop: only capped by that loop's reach
  };
  std::vector<TrendBand> trendBands;                     // parallel to stars
  std::vector<double> priorRadii, olderRadii, rayTrend;  // trendBandFor: radii about a centre (px)
  std::vector<double> motionDiff, motionScratch;         // applyShapePrior: radial differences
  std::vector<Vec2> partCentres;  // refineStars: every part's centroid (work px)
  std::vector<float> field;
  std::vector<int> labelHits;
  std::vector<double> labelDepth;
  std::vector<std::uint8_t> labelKeep;
  std::vector<std::uint8_t>
      labelAtSeed;  // regionFrame, seeded frame: the component holds or surrounds the seed
  std::vector<std::uint8_t> labelSides;  // markSeededComponents: the sides of the seed each is on
  Vec2 seedPx;                           // the seed in work pixels (seeded frame)
  RadialBoundaryFinder radialFinder;
  RadialBoundary radialBoundary;
  std::vector<StarRegion> stars;  // the first starCount are this frame's (the rest: spare memory)
  std::size_t starCount = 0;
  RadialBoundary narrowBoundary;           // seedStar: the search from a narrower disc
  std::vector<double> partEdges;           // refineStars: each star's mean radial step
  std::vector<double> partAreas;           // refineStars: each star's part area (work px)
  std::vector<std::size_t> starlessParts;  // prior loops without a star (tracking)
  std::vector<Polygon> starlessMm;
  std::vector<float> envelope;  // Region: the stars' radial distance field (padded like field)
  GrayImage starlessMask;
  std::vector<double> radiiScratch;
  std::vector<double> bandLow, bandHigh;
  cv::Mat fieldScratch;
  LevelContourTracer tracer;
  std::vector<Vec2> loopPoints;
  std::vector<std::uint32_t> loopStarts;

  // Appends radialBoundary as a star around `centre`, reusing a spare entry's memory.
  bool reseedStars(const FramePlane& work);
  // The radial search around `centre` within bandPx of the loop's radii (outward down the beam
  // by downBeamBandCut less; into radialBoundary);
  // with `hold`, each radius is first held to that shape prior's band (a leak of the region
  // would otherwise carry the search band with it).
  // When no closed path fits the band, the band's outer bound is raised to its least upper
  // envelope that changes by at most search.maxJumpPx from ray to ray and the search is run
  // again, so a path always exists: a loop not star-shaped about the centre (the merged torus
  // section's notch at its waist) has radii that jump further between two rays than a path
  // may, its two sides' bands need not meet, and the part counted as lost — the free search
  // that replaced it leaked into the shadow below (baseband torus draw 10: 7.7 mm). The notch
  // is bridged instead. Raised on every search, the bound let a branch just past the tube's
  // split leak (lower contrast, draw 7: 3.1 -> 3.7 mm), so it is only the fallback.
  void searchAroundLoop(std::span<const Vec2> loop, Vec2 centre, double bandPx,
                        std::span<const float> image, RadialSearch& search,
                        const TrendBand* hold = nullptr) {
    loopRadii(loop, centre, segment_detail::kRadialRays, bandHigh);
    bandLow.resize(bandHigh.size());
    const segment_detail::RayDirections& ray = segment_detail::rayDirections();
    for (std::size_t k = 0; k < bandHigh.size(); ++k) {
      const double r =
          hold != nullptr ? std::clamp(bandHigh[k], hold->lowPx[k], hold->highPx[k]) : bandHigh[k];
      bandLow[k] = std::max(1.0, r - bandPx);
      // Outward down the beam (+y, sin > 0) by less: SegmentOptions::downBeamBandCut.
      bandHigh[k] = r + bandPx * (1.0 - options.downBeamBandCut * std::max(0.0, ray.sin[k]));
    }
    search.centrePx = centre;
    search.lowPx = bandLow;
    search.highPx = bandHigh;
    radialFinder.find(image, smooth.cols, smooth.rows, smooth.cols, search, radialBoundary);
    if (!radialBoundary.isFound) {
      segment_detail::raiseToLipschitz(bandHigh, search.maxJumpPx);
      radialFinder.find(image, smooth.cols, smooth.rows, smooth.cols, search, radialBoundary);
    }
  }
  // A star's boundary as a polygon in mm.
  static Polygon starPolygonMm(const StarRegion& star, const FramePlane& work) {
    Polygon loop;
    for (std::size_t k = 0; k < star.radiusPx.size(); ++k) {
      const double theta = 2.0 * std::numbers::pi * static_cast<double>(k) /
                           static_cast<double>(star.radiusPx.size());
      loop.points.push_back(
          work.toMm(star.centrePx + Vec2{std::cos(theta), std::sin(theta)} * star.radiusPx[k]));
    }
    return loop;
  }
  bool refineStars(const FramePlane& work, const cv::Mat& selection, bool isTracking);
  // Region: join8(r) = 255 within the joined pairs' closings (SegmentOptions::mergeGapShare;
  // reads `envelope`, `smooth`); false when no pair is joined (join8 then untouched).
  bool joinParts(const cv::Rect& r, int bandRadius);
  // trendKeepsApproach: the prior loop `self` came nearer another prior loop than loop
  // `olderSelf` of the frame before was to any other of its loops; `towards` is then the
  // nearest other prior vertex and `closedPx` how much nearer (work px; 0 when false).
  bool isApproaching(std::size_t self, std::size_t olderSelf, Vec2& towards,
                     double& closedPx) const;
  // The shape prior (segment_shape_prior.cpp). trendBandFor: the band a part about
  // `centrePx` is held to, from the prior and the frame before it; false (band not set) when
  // the part is not followed one to one or trendBandMm is 0; a part split off one prior loop
  // gets splitCapFor's cap instead (band.isCapOnly); mergeCapFor: the cap of a part whose
  // region `loop` holds two or more prior loops' centroids (false when it holds fewer or
  // trendBandMm is 0), for a part trendBandFor left unbound. applyShapePrior: the bands applied to
  // the first starCount stars.
  bool splitCapFor(std::span<const Vec2> prior, Vec2 centrePx, const FramePlane& work,
                   TrendBand& band);
  bool trendBandFor(Vec2 centrePx, std::span<const Vec2> partCentresPx, const FramePlane& work,
                    TrendBand& band);
  bool mergeCapFor(std::span<const Vec2> loop, Vec2 centrePx, const FramePlane& work,
                   TrendBand& band);
  void applyShapePrior(const FramePlane& work);
  void clearStars() {
    starCount = 0;
    edgeSum = 0.0;
  }
  // The current stars' mean radial step (gray levels); 0 without stars.
  double meanStarEdge() const {
    return starCount > 0 ? edgeSum / static_cast<double>(starCount) : 0.0;
  }
  // Moves every star's radii towards the bright side by edgeShiftPerSpeckle speckle sizes,
  // plus up to edgeRimShiftPerSpeckle more where the star's boundary shows a bright rim (see
  // SegmentOptions); `polarity` > 0: the target is the bright side (segment_stars.cpp).
  void shiftStars(const FramePlane& work, float polarity);
  // How much brighter (polarity < 0; darker for polarity > 0) the first edgeWidthMm outside
  // `star` reads than the next 1.5 edge widths, over its step from inside to that far ring
  // (segment_stars.cpp); kPlainRim (no rim shift) when the step is not positive.
  double rimRatio(const StarRegion& star, const cv::Mat& level, double edgePx,
                  float polarity) const;

  void addStar(Vec2 centre) {
    edgeSum += radialBoundary.meanEdge;
    if (starCount == stars.size()) stars.emplace_back();
    StarRegion& star = stars[starCount++];
    star.centrePx = centre;
    star.radiusPx = radialBoundary.radiusPx;
    segment_detail::smoothRadii(star.radiusPx, radiiScratch);
  }

  void prepare(int w, int h) {
    for (cv::Mat* m : {&candidate, &selected, &temp8, &band8, &guard8, &bridge8, &join8}) {
      m->create(h, w, CV_8U);  // continuous: created whole, never as a view
      std::fill(m->data, m->data + m->total(), std::uint8_t{0});  // views read their surroundings
    }
    for (cv::Mat* m : {&float32, &smooth, &fine}) m->create(h, w, CV_32F);
    median8.create(h, w, CV_8U);
    labels.create(h, w, CV_32S);
    padded8.create(h + 2, w + 2, CV_8U);
    roi = cv::Rect(0, 0, w, h);
  }

  void morph(cv::Mat view, int op, int radius, segment_detail::Disc& disc) {
    if (radius <= 0) return;
    cv::Mat scratch = temp8(roi);
    cv::morphologyEx(view, scratch, op, disc.of(radius), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT,
                     cv::Scalar(0));
    scratch.copyTo(view);
  }

  // Background of selected(roi) not 4-connected to the roi's border is a hole: filled.
  void fillHoles() {
    cv::Mat pad = padded8(cv::Rect(0, 0, roi.width + 2, roi.height + 2));
    for (int v = 0; v < pad.rows; ++v)
      std::fill(pad.ptr<std::uint8_t>(v), pad.ptr<std::uint8_t>(v) + pad.cols, std::uint8_t{255});
    cv::Mat sel = selected(roi);
    cv::bitwise_not(sel, pad(cv::Rect(1, 1, roi.width, roi.height)));
    cv::floodFill(pad, cv::Point(0, 0), cv::Scalar(0), nullptr, cv::Scalar(0), cv::Scalar(0), 4);
    cv::bitwise_or(sel, pad(cv::Rect(1, 1, roi.width, roi.height)), sel);
  }

  // `field` ((w + 2) x (h + 2), -1 outside roi): the level image's magnitude with the
  // selection's sign. Where they agree that is the level image itself (the loop sits where it
  // crosses 0); where the selection overrides it (a cut leak, a filled hole) the loop passes
  // midway between pixels of similar magnitude, and stays there when smoothField blurs.
  void buildField(const cv::Mat& level) {
    const int pw = level.cols + 2;
    field.assign(static_cast<std::size_t>(pw) * static_cast<std::size_t>(level.rows + 2), -1.0F);
    for (int v = roi.y; v < roi.y + roi.height; ++v) {
      const float* f = level.ptr<float>(v);
      const std::uint8_t* s = selected.ptr<std::uint8_t>(v);
      float* out =
          field.data() + static_cast<std::size_t>(v + 1) * static_cast<std::size_t>(pw) + 1;
      for (int u = roi.x; u < roi.x + roi.width; ++u) {
        const float magnitude = std::max(std::abs(f[u]), segment_detail::kSignFloor);
        out[u] = s[u] != 0 ? magnitude : -magnitude;
      }
    }
  }

  // Clamps the field to +-limit and blurs it by kFieldSigmaPx over roi: speckle-scale wiggles
  // of the boundary average out, loops stay valid (the tracer runs on whatever comes out).
  void smoothField(double limit) {
    const int pw = smooth.cols + 2, ph = smooth.rows + 2;
    const cv::Rect box = segment_detail::grown(
        cv::Rect(roi.x + 1, roi.y + 1, roi.width, roi.height), 3, cv::Size(pw, ph));
    const float l = static_cast<float>(std::max(limit, 1.0));
    for (int v = box.y; v < box.y + box.height; ++v) {
      float* row = field.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(pw);
      for (int u = box.x; u < box.x + box.width; ++u) row[u] = std::clamp(row[u], -l, l);
    }
    cv::Mat view = cv::Mat(ph, pw, CV_32F, field.data())(box);
    fieldScratch.create(ph, pw, CV_32F);
    cv::Mat blurred = fieldScratch(cv::Rect(0, 0, box.width, box.height));
    cv::GaussianBlur(view, blurred, cv::Size(0, 0), segment_detail::kFieldSigmaPx,
                     segment_detail::kFieldSigmaPx, cv::BORDER_REPLICATE);
    blurred.copyTo(view);
  }

  bool priorInFrame(const FramePlane& work, double marginPx);
  void reduceSpeckle(const cv::Mat& work8);
  void adaptSmoothing(double noise);
  bool thresholdFrame(const cv::Mat& work8, const FramePlane& work);
  bool ultrasoundFrame(const cv::Mat& work8, const FramePlane& work, Vec2 seedWork);
  bool regionFrame(const FramePlane& work, bool isFirst);
  void dropShadowComponents(int n, double gapPx);
  void markSeededComponents(int n);
  double targetShare(std::span<const Vec2> loop, Vec2 centre) const;
  static cv::Point nearestPixel(Vec2 p);
  // Whether work pixel nearest p (inside smoothedRect) reads on the target's side of T.
  bool readsAsTarget(Vec2 p) const;
  [[nodiscard]] RadialSearch radialSearch(const FramePlane& work) const;
  bool seedStar(const FramePlane& work, Vec2 seedWork);
  void trackStars(const FramePlane& work);
  std::size_t traceField(const FramePlane& work, std::vector<Polygon>& loops);
  // The share (0..1) of frame pixels at the 8-bit floor (<= kFloorGray) inside the stars.
  double floorShare() const;
  void run(ImageView image, const FramePlane& work, const WorkGrid& grid, Vec2 seedWork,
           bool isThreshold, SliceContours& out);
};

}  // namespace contessa::recon
