// Segmenter: one B-mode (or CT-like) frame -> the target's closed contours in mm.
//
// Ultrasound mode, on the working image (the frame shrunk by area averages to cells of about
// 0.4 mm, by 2 at most — workGridOf; when tracking, only the box the band allows around the
// prior):
//  1. Speckle reduction: a 3x3 median (removes speckle spots) then a Gaussian: the level image
//     I. Measured alternatives (bench synthetic set, not kept): a bilateral stage after the
//     median left Dice unchanged (0.958..0.960 vs 0.959) for +0.4 ms a frame, a bilateral
//     instead of the Gaussian lost (0.924), a 5x5 median cost 0.4 ms for nothing (0.968 vs
//     0.970).
//  2. Edge enhancement: radial bas-relief (Y. J. Liu et al., "Computerised prostate boundary
//     estimation of ultrasound images using radial bas-relief method", Med. Biol. Eng.
//     Comput. 35, 1997) — the image against its copy shifted along the ray from a centre, here
//     the mean over edgeWidthMm inside a radius minus that outside, scored relative to the
//     local level (segment_radial.cpp: over multiplicative speckle a ratio is the constant
//     false-alarm edge measure; +0.015 synthetic, +0.03 HC18 against the plain difference).
//  3. Boundary extraction, first frame: the closed star-shaped path of strongest radial edges
//     around the seed (dynamic programming over rays x radii, both polarities) is the prior.
//     When that path hugs the seed's disc (a tip section thinner than the disc), the search
//     is repeated from a disc half as wide and kept if its step is at least as strong.
//     On a small star (a tip) a ray pointing down the beam then reaches at most
//     maxSeedDepthRatio times as far as its mirror image pointing up (the acoustic shadow
//     under a small dark tip is as dark as the tip: the seed's star took both, and the band
//     and trend held that leak).
//     Its inside and a ring around it give the target's and the background's means, T is
//     their midpoint, and the Gaussian is widened until both sides' noise is below
//     contrast / minContrastToNoise. (A seed-disc median against Otsu's other class put T
//     inside the speckle of bright backgrounds and the region leaked: 0.864 against 0.959.)
//     Later frames: the previous contours are the prior; each outer loop's star is searched
//     within trackBandMm of its radii around its centroid (outward down the beam by
//     downBeamBandCut less: the acoustic shadow below a dark target is as dark as it; where
//     no path fits that band — a loop not star-shaped about its centroid, whose radii jump
//     further between two rays than a path may — its outer bound is raised until one does,
//     bridging the notch, rather than the part counting as lost), and the means inside and
//     around the prior pull T along (thresholdAdaptRate) while they
//     still differ by minContrast. A loop whose star shows no edge while its centroid reads
//     as background and a fifth of its inside still as target has split around it: the band
//     alone bounds it and each new part gets its own star (lying torus, 18 phantom draws:
//     Dice 0.82 -> 0.89; one draw of ten had ended there).
//  4. Region: pixels on the target's side of T, within trackBandMm of the prior and within
//     edgeWidthMm of a part's star (the envelope: a region cannot follow a thin septum into a
//     same-gray neighbour: 0.70 -> 0.96 Dice in a touching-neighbour experiment), opened,
//     4-connected; the components lying >= minPriorOverlap inside the prior and on average
//     >= 0.2 contrast past T (a speckle pocket barely crosses it) are the target — a target
//     that splits gives several, one that ends none. On the seeded frame only a component
//     holding or surrounding the seed counts (a shadow or pocket beside a tip too small to
//     show is not the target: the next frame is seeded again). A component just below
//     another one, within its columns, is its acoustic shadow and is dropped (dropShadows).
//     Parts closer than twice trackBandMm (its disc at most 32 px) are bridged: the gap
//     between their stars joins the envelope, so parts that merge become one. Parts whose
//     gap reads as target (mergeGapShare of the samples between their centres) are joined
//     wider: their stars' closing by a disc of three trackBandMm joins the band too, since
//     a merge moves the boundary further in one frame than the band reaches. Then closing
//     and hole filling.
//     Each part's boundary is then re-found within refineBandMm (down the beam by
//     downBeamBandCut less) on the base-sigma image (a widened Gaussian drags a thin bright
//     rim's edge inwards), and a smaller part whose step is under half the largest part's is
//     dropped (a shadow or speckle pocket beside it), and the boundaries move towards the
//     bright side by edgeShiftPerSpeckle times the
//     speckle size the first frame shows, when its speckle is log-compressed. The result is
//     traced once as tracked (the next prior) and once moved reportShiftPerSpeckle further.
//     While tracking, a part followed one to one from the two frames before is held to the
//     shape prior (segment_shape_prior.cpp, trendBandMm): its region's boundary before the
//     refinement and its refined edge after stay within 1 mm of the prior moved by the part's
//     trend (each ray's sector area extrapolated from the two frames before, smoothed over
//     34 degrees; a shrink may reach twice the whole part's) and by its displacement and uniform
//     growth (fitted robustly to the refined edge; the growth, trendFollowsGrowth, keeps a wrong
//     trend from feeding itself; a part that came nearer another one is not predicted to retreat
//     towards it, trendKeepsApproach, and may reach further towards it the faster their gap closes,
//     approachReachMm); a part split off one prior loop is capped at that loop's radii
//     plus 1 mm, one that two or more prior loops merged into at theirs (capMergedParts,
//     segment_shape_prior.cpp's mergeCapFor). Measured
//     over six phantom speckle draws: prostate surface Hausdorff 3.3 -> 1.2 mm at default settings,
//     10.2 -> 1.7 mm noisy, 7.5 -> 1.9 mm at lower contrast; volume -4.3 -> -3.7%.
//     Radial: the stars themselves; a part whose mean step is under minContrast has ended.
//     Every star (segment_radial.cpp): radii placed at the plain difference's maximum over
//     half the edge width (the ratio that chose the path peaks on the dark side), then each
//     the median of 17 rays (speckle-cluster notches). Measured over six phantom speckle draws
//     per setting (with the shift): prostate Dice 0.923 -> 0.952, Hausdorff 3.9 -> 3.4 mm,
//     volume -9.1 -> -4.4%; all 24 shape and setting pairs 0.642 -> 0.714; HC18 unchanged;
//     usgra 0.417 -> 0.558.
//     (Radial bas-relief walls against region growth — pixels where I leaves the target's
//     side along the ray too fast — were tried: -0.045 HC18, -0.05 usgra, +0.001 on the
//     synthetic sweep; removed.)
//  5. Sub-pixel contours: marching squares (segment_contour.hpp). Region: on |side (I - T)|
//     with the selection's sign (where they agree the loops sit where the smoothed intensity
//     crosses T), clamped to +-contrast / 2 and blurred by 1 px against speckle-scale
//     wiggles. Radial: on the radial distance to the union of the stars (radii smoothed over 5
//     rays). Loops under minAreaMm2 are dropped; the tracer's loops never cross or touch,
//     whatever the field.
// Threshold mode: the window on the gray levels (F = depth into the window, sub-pixel by
// interpolation), opening and closing, every loop above minAreaMm2 kept, holes included.
//
// Memory: every cv::Mat and vector is a member sized by the first frame; later frames of that
// size reuse them through region-of-interest views.
//
// Files: this one (API, frame set-up, speckle reduction, threshold mode, the ultrasound
// frame's flow), segment_stars.cpp (star searches, the Region stage), segment_shape_prior.cpp
// (the prior across frames), detail/segment_impl.hpp (the state they share).
#include "recon/segment.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <new>
#include <string>

#include "recon/contour_ops.hpp"
#include "recon/detail/segment_impl.hpp"

namespace contessa::recon {
using namespace segment_detail;

namespace {

// The lag-1 correlation's width of noise-free log-compressed speckle over the width its lag-2
// to lag-1 ratio reads (measured on the phantom: 0.79 and 0.75 along rows and columns at the
// default point-spread function, 0.75 and 0.78 at the coarse one).
constexpr double kSpeckleRatioScale = 0.77;

// The speckle size of a log-compressed B-mode frame (mm; 0 for a frame that is not one): from
// the covariances of pixels one and two apart over the frame's middle half, along rows and
// along columns. For speckle of a Gaussian point-spread function of width s (pixels) the
// correlation at a lag of k pixels is exp(-k^2 / (4 s^2)). The geometric mean of the two
// widths, in mm.
double speckleSizeMm(ImageView image, const FramePlane& plane) {
  const int x0 = image.width / 4, x1 = 3 * image.width / 4, y0 = image.height / 4,
            y1 = 3 * image.height / 4;
  double sum = 0.0, sum2 = 0.0;
  std::size_t n = 0;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const double v = image.at(x, y);
      sum += v;
      sum2 += v * v;
      ++n;
    }
  }
  if (n < 16) return 0.0;
  const double mean = sum / static_cast<double>(n);
  const double var = sum2 / static_cast<double>(n) - mean * mean;
  if (!(var > 1.0)) return 0.0;  // a flat frame has no speckle to measure
  // cov[axis][lag - 1]: summed products of pixels `lag` apart along rows (axis 0) and columns
  // (axis 1), over count[axis][lag - 1] pairs.
  double m3 = 0.0, cov[2][2] = {};
  std::size_t count[2][2] = {};
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const double v = image.at(x, y) - mean;
      m3 += v * v * v;
      for (int lag = 1; lag <= 2; ++lag) {
        if (x + lag < x1) {
          cov[0][lag - 1] += v * (image.at(x + lag, y) - mean);
          ++count[0][lag - 1];
        }
        if (y + lag < y1) {
          cov[1][lag - 1] += v * (image.at(x, y + lag) - mean);
          ++count[1][lag - 1];
        }
      }
    }
  }
  // Log-compressed speckle is skewed to the dark side (log-Rayleigh: skewness -1.1), envelope
  // (linear) speckle to the bright side (Rayleigh: +0.63). Only the former shows the dark-side
  // bias that edgeShiftPerSpeckle undoes: a linear frame gets no shift (0).
  if (m3 / static_cast<double>(n) / (var * std::sqrt(var)) >= 0.0) return 0.0;
  // Uncorrelated noise (electronic, a noise floor under full gain compensation) adds to the
  // variance but not to the covariances: the lag-1 correlation alone read the speckle half
  // its size on the phantom's noisy sweeps (and every shift with it). The ratio of the lag-2
  // to the lag-1 covariance does not see it: exp(-3 / (4 s^2)) for a Gaussian; log-compressed
  // speckle decays faster than a Gaussian near lag 0, so that width is scaled by
  // kSpeckleRatioScale to the lag-1 width of noise-free speckle.
  const auto width = [&](int axis) {
    const double r1 = cov[axis][0] / static_cast<double>(std::max<std::size_t>(count[axis][0], 1));
    const double r2 = cov[axis][1] / static_cast<double>(std::max<std::size_t>(count[axis][1], 1));
    const double q = std::clamp(r1 > 0.0 ? r2 / r1 : 0.0, 0.01, 0.99);
    return std::sqrt(3.0 / (4.0 * -std::log(q)));
  };
  return kSpeckleRatioScale * std::sqrt(width(0) * plane.colMm * width(1) * plane.rowMm);
}

// The net area of loops as tracked (outer loops one way round, holes the other: a pose that
// mirrors the image turns both), mm².
double netAreaMm2(const std::vector<Polygon>& loops) {
  double area = 0.0;
  for (const Polygon& p : loops) area += signedArea(p.points);
  return std::abs(area);
}

}  // namespace

// Maps the prior into work pixels and sets roi to its box grown by marginPx; false when the
// prior has left the frame.
bool Segmenter::Impl::priorInFrame(const FramePlane& work, double marginPx) {
  priorPx.resize(priorMm.size());
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (std::size_t i = 0; i < priorMm.size(); ++i) {
    std::vector<Vec2>& pts = priorPx[i].points;
    pts.clear();
    for (const Vec2& q : priorMm[i].points) {
      const Vec2 p = work.toPixel(q);
      pts.push_back(p);
      x0 = std::min(x0, p.x);
      y0 = std::min(y0, p.y);
      x1 = std::max(x1, p.x);
      y1 = std::max(y1, p.y);
    }
  }
  olderPx.resize(olderMm.size());
  for (std::size_t i = 0; i < olderMm.size(); ++i) {
    olderPx[i].points.clear();
    for (const Vec2& q : olderMm[i].points) olderPx[i].points.push_back(work.toPixel(q));
  }
  const double w = smooth.cols, h = smooth.rows;
  if (!(x1 >= 0.0 && y1 >= 0.0 && x0 <= w - 1 && y0 <= h - 1)) return false;
  const auto lo = [&](double v) {
    return static_cast<int>(std::floor(std::max(v - marginPx, 0.0)));
  };
  const auto hi = [&](double v, double limit) {
    return static_cast<int>(std::ceil(std::min(v + marginPx, limit)));
  };
  const int u0 = lo(x0), v0 = lo(y0), u1 = hi(x1, w - 1), v1 = hi(y1, h - 1);
  roi = cv::Rect(u0, v0, u1 - u0 + 1, v1 - v0 + 1) & cv::Rect(0, 0, smooth.cols, smooth.rows);
  return !roi.empty();
}

// Median then Gaussian over roi, reading enough surroundings that roi is exact.
void Segmenter::Impl::reduceSpeckle(const cv::Mat& work8) {
  const int k = options.medianKernelPx;
  const int margin = static_cast<int>(std::ceil(4.0 * sigma)) + 2 + k / 2;
  const cv::Rect rg = grown(roi, margin, work8.size()), rm = grown(roi, 2 * margin, work8.size());
  cv::Mat med = median8(rm);
  if (k >= 3 && rm.width >= k && rm.height >= k) {
    cv::medianBlur(work8(rm), med, k);
  } else {
    work8(rm).copyTo(med);
  }
  med.convertTo(float32(rm), CV_32F);
  cv::Mat out = smooth(rg);
  if (sigma > 0.0) {
    cv::GaussianBlur(float32(rg), out, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
  } else {
    float32(rg).copyTo(out);
  }
  smoothedRect = rg;
}

bool Segmenter::Impl::thresholdFrame(const cv::Mat& work8, const FramePlane& work) {
  const double pixelMm = work.pixelMm();
  const double maxValue = std::ldexp(1.0, options.windowBits) - 1.0;
  const double lo = options.windowLo * 255.0 / maxValue - 0.5;
  const double hi = options.windowHi * 255.0 / maxValue + 0.5;
  for (int v = 0; v < work8.rows; ++v) {
    const std::uint8_t* p = work8.ptr<std::uint8_t>(v);
    float* f = smooth.ptr<float>(v);
    std::uint8_t* s = selected.ptr<std::uint8_t>(v);
    for (int u = 0; u < work8.cols; ++u) {
      const double depth = std::min(p[u] - lo, hi - p[u]);
      f[u] = static_cast<float>(depth);
      s[u] = depth > 0.0 ? 255 : 0;
    }
  }
  morph(selected, cv::MORPH_OPEN, radiusPx(options.openingRadiusMm, pixelMm), openDisc);
  morph(selected, cv::MORPH_CLOSE, radiusPx(options.closingRadiusMm, pixelMm), closeDisc);
  buildField(smooth);
  return true;
}

// First frame: widen the Gaussian until the level image's deviation inside or around the prior
// (which shrinks about as 1 / sigma over speckle) is below contrast / minContrastToNoise, so
// speckle pockets do not bridge the threshold; the sigma found is kept while tracking.
void Segmenter::Impl::adaptSmoothing(double noise) {
  if (options.minContrastToNoise <= 0.0 || noise * options.minContrastToNoise <= contrast) return;
  const double maxSigma = std::max(4.0 * options.smoothSigmaPx, 2.0);
  const double wanted = std::max(sigma, 0.5) * noise * options.minContrastToNoise / contrast;
  sigma = std::min(maxSigma, wanted);
  // The base-sigma image is kept as `fine`, over all that reduceSpeckle smoothed (refineStars
  // reads the boundary's place off it, and its rays reach past roi).
  smooth(smoothedRect).copyTo(fine(smoothedRect));
  // Only roi is read from here on; float32 holds the whole first frame.
  cv::Mat out = smooth(roi);
  cv::GaussianBlur(float32(roi), out, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
}

bool Segmenter::Impl::ultrasoundFrame(const cv::Mat& work8, const FramePlane& work, Vec2 seedWork) {
  const bool isRadial = options.boundary == SegmentOptions::Boundary::Radial;
  foundEdge = 0.0;
  const double pixelMm = work.pixelMm();
  double margin = options.trackBandMm / pixelMm + 3.0;
  if (isRadial) margin += options.edgeWidthMm / pixelMm + 1.0;
  const bool isFirst = phase != Phase::Tracking;
  if (isFirst || !isRadial) {
    sigma = options.smoothSigmaPx;  // Region re-estimates its smoothing on every frame
  }
  if (!isFirst && !priorInFrame(work, margin)) {
    return false;
  }
  // Region's early tracked frames may search freely from each part's centroid (below), out to
  // twice the part's size, and take those stars as the prior: the whole frame is smoothed, so
  // neither search nor region reads pixels left from an earlier frame.
  if (!isFirst && !isRadial && trackedFrames < kFreeSearchFrames)
    roi = cv::Rect(0, 0, smooth.cols, smooth.rows);
  reduceSpeckle(work8);
  if (isFirst) {
    // The seed's star (strongest radial edges around it) is the first frame's prior.
    seedPx = seedWork;
    if (!seedStar(work, seedWork)) return false;
    if (isRadial) {
      starField(std::span<const StarRegion>(stars.data(), starCount), smooth.cols, smooth.rows,
                field);
      return true;
    }
    priorMm.assign(1, starPolygonMm(stars.front(), work));
    if (!priorInFrame(work, margin)) return false;
    starlessParts.clear();
  } else if (!isRadial) {
    // Region: the parts are tracked in a band around the prior; when that loses every part
    // (the band's weaker edges), each is sought again from its centroid with the free search
    // of the first frame and the threshold re-estimated from those stars.
    // The free search is also tried when the band found parts: a prior that came out small
    // (a first frame at the organ's tip) would otherwise hold the boundary inside the band.
    trackStars(work);
    const std::size_t trackedCount = starCount;
    const double trackedEdge = meanStarEdge();
    const bool hasStarless = !starlessParts.empty();
    const bool early = trackedFrames < kFreeSearchFrames;  // before the part may have split
    if (trackedCount == 0 || (early && !hasStarless)) {
      trackedStars.assign(stars.begin(), stars.begin() + static_cast<std::ptrdiff_t>(trackedCount));
      if (reseedStars(work) &&
          (trackedCount == 0 ||
           (starCount == trackedCount && meanStarEdge() > kFreeSearchGain * trackedEdge))) {
        priorMm.clear();
        for (std::size_t i = 0; i < starCount; ++i)
          priorMm.push_back(starPolygonMm(stars[i], work));
        starlessParts.clear();  // indices into the old priorMm; the new stars bound every part
        foundEdge = meanStarEdge();
        return regionFrame(work, true);
      }
      // The free search only ever adds stars, so `stars` is long enough to take them back.
      std::copy(trackedStars.begin(), trackedStars.end(), stars.begin());
      starCount = trackedCount;
    }
    if (trackedCount == 0 && !hasStarless) return false;
    foundEdge = trackedEdge;  // 0 for starless parts only
    return regionFrame(work, false);
  } else {
    trackStars(work);
    foundEdge = meanStarEdge();
    if (isRadial) {
      if (starCount == 0) return false;  // every part ended
      starField(std::span<const StarRegion>(stars.data(), starCount), smooth.cols, smooth.rows,
                field);
      return true;
    }
    if (starCount == 0 && starlessParts.empty()) return false;
  }
  return regionFrame(work, isFirst);
}

Segmenter::Segmenter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Segmenter::Segmenter(Segmenter&&) noexcept = default;
Segmenter& Segmenter::operator=(Segmenter&&) noexcept = default;
Segmenter::~Segmenter() = default;

Expected<Segmenter> Segmenter::create(const SegmentOptions& o) {
  const auto bad = [](const std::string& what) {
    return fail(ErrorCode::BadInput, "segment options: " + what);
  };
  const auto isNonNegative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  const auto isPositive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (o.mode != SegmentOptions::Mode::Ultrasound && o.mode != SegmentOptions::Mode::Threshold)
    return bad("unknown mode");
  if (o.boundary != SegmentOptions::Boundary::Region &&
      o.boundary != SegmentOptions::Boundary::Radial) {
    return bad("unknown boundary");
  }
  if (o.seedMm && !(std::isfinite(o.seedMm->x) && std::isfinite(o.seedMm->y)))
    return bad("seedMm is not finite");
  if (o.windowBits < 8 || o.windowBits > 16)
    return bad("windowBits " + std::to_string(o.windowBits) + " is not in 8..16");
  const int maxValue = (1 << o.windowBits) - 1;
  if (o.windowLo < 0 || o.windowHi > maxValue || o.windowLo > o.windowHi) {
    return bad("window " + std::to_string(o.windowLo) + ".." + std::to_string(o.windowHi) +
               " is not within 0.." + std::to_string(maxValue) + " with lo <= hi (windowBits " +
               std::to_string(o.windowBits) + ")");
  }
  if (!isNonNegative(o.minAreaMm2)) return bad("minAreaMm2 must be finite and >= 0");
  if (o.downsample < 0 || o.downsample > 8)
    return bad("downsample " + std::to_string(o.downsample) + " is not in 0..8");
  if (o.medianKernelPx < 1 || o.medianKernelPx > 7 || o.medianKernelPx % 2 == 0) {
    return bad("medianKernelPx " + std::to_string(o.medianKernelPx) + " is not 1, 3, 5 or 7");
  }
  if (!isNonNegative(o.smoothSigmaPx) || o.smoothSigmaPx > 20.0)
    return bad("smoothSigmaPx must be in 0..20");
  if (!isPositive(o.seedRadiusMm)) return bad("seedRadiusMm must be > 0");
  if (!isNonNegative(o.minContrast)) return bad("minContrast must be finite and >= 0");
  if (!isNonNegative(o.minContrastToNoise))
    return bad("minContrastToNoise must be finite and >= 0");
  if (!isNonNegative(o.openingRadiusMm)) return bad("openingRadiusMm must be finite and >= 0");
  if (!isNonNegative(o.closingRadiusMm)) return bad("closingRadiusMm must be finite and >= 0");
  if (!isPositive(o.trackBandMm)) return bad("trackBandMm must be > 0");
  if (!(o.downBeamBandCut >= 0.0 && o.downBeamBandCut <= 1.0))
    return bad("downBeamBandCut must be in 0..1");
  if (!(o.minPriorOverlap > 0.0 && o.minPriorOverlap <= 1.0))
    return bad("minPriorOverlap must be in (0, 1]");
  if (!(o.thresholdAdaptRate >= 0.0 && o.thresholdAdaptRate <= 1.0))
    return bad("thresholdAdaptRate must be in 0..1");
  if (!(std::isfinite(o.maxRadiusMm) && o.maxRadiusMm > o.seedRadiusMm))
    return bad("maxRadiusMm must exceed seedRadiusMm");
  if (!isNonNegative(o.maxSeedDepthRatio)) return bad("maxSeedDepthRatio must be finite and >= 0");
  if (!isPositive(o.edgeWidthMm)) return bad("edgeWidthMm must be > 0");
  if (!(o.maxTiltDeg >= 0.0 && o.maxTiltDeg <= 10.0)) return bad("maxTiltDeg must be in 0..10");
  if (!(o.edgeShiftPerSpeckle >= 0.0 && o.edgeShiftPerSpeckle <= 3.0))
    return bad("edgeShiftPerSpeckle must be in 0..3");
  if (!(o.edgeRimShiftPerSpeckle >= 0.0 && o.edgeRimShiftPerSpeckle <= 3.0))
    return bad("edgeRimShiftPerSpeckle must be in 0..3");
  if (!(o.reportShiftPerSpeckle >= 0.0 && o.reportShiftPerSpeckle <= 1.0))
    return bad("reportShiftPerSpeckle must be in 0..1");
  if (!isNonNegative(o.trendBandMm)) return bad("trendBandMm must be finite and >= 0");
  if (!(o.mergeGapShare >= 0.0 && o.mergeGapShare <= 1.0))
    return bad("mergeGapShare must be in 0..1");
  if (!isNonNegative(o.approachReachMm)) return bad("approachReachMm must be finite and >= 0");
  if (!(o.concavityFillShare >= 0.0 && o.concavityFillShare <= 1.0))
    return bad("concavityFillShare must be in 0..1");
  if (!(o.lostAreaShare >= 0.0 && o.lostAreaShare <= 1.0))
    return bad("lostAreaShare must be in 0..1");
  if (!(o.edgeLevelRangeDb == 0.0 || (o.edgeLevelRangeDb >= 10.0 && o.edgeLevelRangeDb <= 200.0)))
    return bad("edgeLevelRangeDb must be 0 (off) or in 10..200");
  if (!(o.edgeLevelRimDb >= 0.0 && o.edgeLevelRimDb <= 20.0))
    return bad("edgeLevelRimDb must be in 0..20");
  auto impl = std::make_unique<Impl>();
  impl->options = o;
  return Segmenter(std::move(impl));
}

Expected<SliceContours> Segmenter::segment(ImageView image, const Mat4& pose) {
  SliceContours out;
  if (auto r = segment(image, pose, out); !r) return std::unexpected(std::move(r.error()));
  return out;
}

Expected<void> Segmenter::segment(ImageView image, const Mat4& pose, SliceContours& out) {
  Impl& s = *impl_;
  const auto size = [&] {
    return std::to_string(image.width) + " x " + std::to_string(image.height);
  };
  if (image.pixels == nullptr || image.width <= 0 || image.height <= 0) {
    return fail(ErrorCode::BadInput, "segment: empty image (" + size() + ")");
  }
  if (image.width > kMaxSide || image.height > kMaxSide) {
    return fail(ErrorCode::BadInput, "segment: image " + size() + " exceeds " +
                                         std::to_string(kMaxSide) + " pixels a side");
  }
  if (image.strideBytes < image.width) {
    return fail(ErrorCode::BadInput, "segment: stride " + std::to_string(image.strideBytes) +
                                         " bytes is less than the width " +
                                         std::to_string(image.width));
  }
  auto plane = framePlane(pose, s.options.maxTiltDeg);
  if (!plane) return std::unexpected(plane.error().withContext("segment"));
  const bool isThreshold = s.options.mode == SegmentOptions::Mode::Threshold;
  const WorkGrid grid =
      workGridOf(image.width, image.height, plane->pixelMm(), s.options.downsample, isThreshold);
  const int w = grid.width, h = grid.height;
  const FramePlane work = plane->coarser(grid.factorX, grid.factorY);

  // The seed in work pixels (checked before any state changes).
  Vec2 seedWork{0.5 * (w - 1), 0.5 * (h - 1)};
  if (!isThreshold && s.phase == Phase::Seeking && s.options.seedMm) {
    const Vec2 seedPx = plane->toPixel(*s.options.seedMm);
    if (!(seedPx.x >= -0.5 && seedPx.y >= -0.5 && seedPx.x <= image.width - 0.5 &&
          seedPx.y <= image.height - 0.5)) {
      return fail(ErrorCode::BadInput, "segment: seed (" + fmt(s.options.seedMm->x) + ", " +
                                           fmt(s.options.seedMm->y) + ") mm lies outside the " +
                                           size() + " frame");
    }
    seedWork = work.toPixel(*s.options.seedMm);  // may fall in the cropped remainder: clamped
    seedWork = {std::clamp(seedWork.x, 0.0, w - 1.0), std::clamp(seedWork.y, 0.0, h - 1.0)};
  }

  const double zMm = pose.apply(0.5 * (image.width - 1), 0.5 * (image.height - 1), 0.0)[2];
  if (!isThreshold && s.phase == Phase::Ended) {
    out.zMm = zMm;
    out.contours.clear();
    s.trackedMm.clear();
    return {};
  }
  if (!isThreshold && s.speckleMm < 0.0) s.speckleMm = speckleSizeMm(image, *plane);
  // A lost target is looked for as if this frame followed its last slice (every part; with
  // Region boundaries each free to search from its centroid, as on a track's first frames);
  // the statistics it was tracked with come back should nothing be found (refineSweep's
  // segmentWithPrior uses them).
  const bool wasLost = !isThreshold && s.phase == Phase::Lost;
  const Impl::TargetStats stats = s.targetStats();
  if (wasLost) {
    s.phase = Phase::Tracking;
    s.trackedFrames = 0;
    s.priorMm = s.lostMm;  // copies into the vectors a lost frame left: their memory reused
    s.lastMm = s.lostMm;
    s.olderMm = s.lostMm;
  }
  const auto stayLost = [&] {
    s.phase = Phase::Lost;
    s.restore(s.lostStats);
  };
  try {
    s.run(image, work, grid, seedWork, isThreshold, out);
  } catch (const cv::Exception& e) {
    // Not expected for checked input; reported instead of thrown (the prior is kept).
    out.contours.clear();
    s.trackedMm.clear();
    if (wasLost) stayLost();
    return fail(ErrorCode::BadInput, std::string("segment: OpenCV failed: ") + e.what());
  } catch (const std::bad_alloc&) {
    out.contours.clear();
    s.trackedMm.clear();
    if (wasLost) stayLost();
    return fail(ErrorCode::BadInput, "segment: out of memory for a " + size() + " frame");
  }
  out.zMm = zMm;
  // A lost target counts as found again only with edges like those it was seeded with: speckle
  // where it was, searched as freely, can pass the tracking's weaker test (a starless region,
  // or stars of half the seeded step). The stars read are those the region was grown from
  // (foundEdge), not the refined ones, whose count and sum refinement may leave apart.
  if (wasLost && !out.contours.empty() &&
      !(s.foundEdge >= kLostEdgeFraction * s.lostStats.seedEdge)) {
    out.contours.clear();
    s.trackedMm.clear();
  }
  if (!isThreshold) {
    if (!out.contours.empty()) {
      s.phase = Phase::Tracking;
      // The frame before the prior (the shape prior's trend): the previous result, not
      // priorMm, which the free search may have replaced by its stars.
      std::swap(s.olderMm, s.lastMm);
      s.lastMm = s.trackedMm;
      s.priorMm = s.trackedMm;
      const double area = netAreaMm2(s.trackedMm);
      s.largestAreaMm2 = s.trackedFrames == 0 ? area : std::max(s.largestAreaMm2, area);
      ++s.trackedFrames;
      if (s.trackedFrames >= kMinTrackedFrames) {  // a lost target found again for good
        s.lostMm.clear();
        s.lostFrames = 0;
      }
    } else {
      // A target tracked over several frames that vanishes has ended — unless it vanished at
      // nearly full size (lost: looked for again as it was, up to kMaxLostFrames frames); one
      // lost after a frame or two (a sweep starting at the organ's tip, a false start on
      // speckle) is sought again, unless it was a lost target found again (lost again).
      const std::size_t trackedBefore = s.trackedFrames;
      s.trackedFrames = 0;
      if (wasLost || !s.lostMm.empty()) {
        // (A target found again and gone within kMinTrackedFrames is lost again; only the
        // frames searched count.)
        if (!wasLost || ++s.lostFrames < kMaxLostFrames) {
          stayLost();
          if (wasLost) return {};  // prior, last and older keep their memory for the next try
        } else {
          s.phase = Phase::Ended;  // looked for long enough
          s.restore(s.lostStats);  // not what this frame's free search re-estimated
          s.lostMm.clear();
        }
      } else if (s.phase == Phase::Tracking && trackedBefore >= kMinTrackedFrames) {
        const bool isLost = s.options.lostAreaShare > 0.0 && !s.lastMm.empty() &&
                            netAreaMm2(s.lastMm) >= s.options.lostAreaShare * s.largestAreaMm2;
        if (isLost) {
          s.restore(stats);  // this frame's search found nothing: not what was tracked
          s.lostStats = stats;
          s.lostFrames = 0;
          std::swap(s.lostMm, s.lastMm);  // lastMm is cleared below
        }
        s.phase = isLost ? Phase::Lost : Phase::Ended;
      } else {
        s.phase = Phase::Seeking;
      }
      s.priorMm.clear();
      s.olderMm.clear();
      s.lastMm.clear();
    }
  }
  return {};
}

// One frame after the checks: shrink, segment, trace into `out`'s contours.
void Segmenter::Impl::run(ImageView image, const FramePlane& work, const WorkGrid& grid,
                          Vec2 seedWork, bool isThreshold, SliceContours& out) {
  const int w = grid.width, h = grid.height;

  // Shrink by area averages (block averages for a whole factor; the remainder is cropped).
  const cv::Mat src(image.height, image.width, CV_8U, const_cast<std::uint8_t*>(image.pixels),
                    static_cast<std::size_t>(image.strideBytes));
  if (!grid.isFrame()) {
    cv::resize(src(cv::Rect(0, 0, grid.cropWidth, grid.cropHeight)), shrunk8, cv::Size(w, h), 0.0,
               0.0, cv::INTER_AREA);
  }
  const cv::Mat& work8 = grid.isFrame() ? src : shrunk8;  // src is only read
  prepare(w, h);

  reportShiftPx = 0.0;
  frame8 = image;
  frameGrid = grid;
  const bool hasRegion =
      isThreshold ? thresholdFrame(work8, work) : ultrasoundFrame(work8, work, seedWork);
  const std::size_t loops = hasRegion ? traceField(work, out.contours) : 0;
  out.contours.resize(loops);
  if (isThreshold) return;
  // The state keeps the boundary as found; the result is moved by reportShiftPerSpeckle
  // (field = radial distance to the stars in px: adding the shift moves every radius).
  trackedMm.resize(loops);
  std::copy(out.contours.begin(), out.contours.end(), trackedMm.begin());
  if (loops > 0 && reportShiftPx != 0.0) {
    for (float& f : field) f += static_cast<float>(reportShiftPx);
    out.contours.resize(traceField(work, out.contours));
  }
}

// Traces `field` (padded work grid) into `loops` in mm, reusing their memory; returns how many
// loops of at least minAreaMm2 were written (the first ones of `loops`; later ones are spare).
std::size_t Segmenter::Impl::traceField(const FramePlane& work, std::vector<Polygon>& loops) {
  // Padded grid sample (i, j) is work pixel (i - 1, j - 1).
  const int w = smooth.cols, h = smooth.rows;
  const LevelContourTracer::Window window{roi.x, roi.y, roi.x + roi.width + 1,
                                          roi.y + roi.height + 1};
  tracer.trace(field, w + 2, h + 2, loopPoints, loopStarts, window);
  std::size_t used = 0;
  for (std::size_t k = 0; k < loopStarts.size(); ++k) {
    const std::size_t begin = loopStarts[k];
    const std::size_t end = k + 1 < loopStarts.size() ? loopStarts[k + 1] : loopPoints.size();
    if (used == loops.size()) loops.emplace_back();
    std::vector<Vec2>& pts = loops[used].points;
    pts.clear();
    for (std::size_t i = begin; i < end; ++i)
      pts.push_back(work.toMm(loopPoints[i] - Vec2{1.0, 1.0}));
    if (pts.size() >= 3 && std::abs(signedArea(pts)) >= options.minAreaMm2) ++used;
  }
  return used;
}

Expected<void> Segmenter::segmentWithPrior(ImageView image, const Mat4& pose,
                                           std::span<const Polygon> priorMm,
                                           std::span<const Polygon> olderMm, SliceContours& out) {
  Impl& s = *impl_;
  if (s.options.mode != SegmentOptions::Mode::Ultrasound || s.phase == Phase::Seeking ||
      priorMm.empty()) {
    out.contours.clear();
    s.trackedMm.clear();
    out.zMm = pose.apply(0.5 * (image.width - 1), 0.5 * (image.height - 1), 0.0)[2];
    return {};
  }
  // The tracking state, kept aside while the frame is segmented as if it followed priorMm.
  Impl::Tracking kept = s.takeTracking();
  s.phase = Phase::Tracking;
  s.trackedFrames = kFreeSearchFrames;  // no free search: the prior is a settled slice
  s.priorMm.assign(priorMm.begin(), priorMm.end());
  s.olderMm.assign(olderMm.begin(), olderMm.end());
  s.lastMm = s.priorMm;
  auto result = segment(image, pose, out);
  s.putTracking(std::move(kept));
  return result;
}

void Segmenter::reset() {
  impl_->phase = Phase::Seeking;
  impl_->speckleMm = -1.0;
  impl_->trackedFrames = 0;
  impl_->largestAreaMm2 = 0.0;
  impl_->lostMm.clear();
  impl_->lostFrames = 0;
  impl_->priorMm.clear();
  impl_->olderMm.clear();
  impl_->lastMm.clear();
}

Segmenter::Phase Segmenter::phase() const { return impl_->phase; }

std::span<const Polygon> Segmenter::trackedContours() const { return impl_->trackedMm; }

const SegmentOptions& Segmenter::options() const { return impl_->options; }

void setSegmentationThreads(int count) { cv::setNumThreads(count >= 1 ? count : -1); }

}  // namespace contessa::recon
