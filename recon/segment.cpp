// Segmenter: one B-mode (or CT-like) frame -> the target's closed contours in mm.
//
// Ultrasound mode, on the working image (the frame shrunk by block averages; when tracking,
// only the box the band allows around the prior):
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
//     Its inside and a ring around it give the target's and the background's means, T is
//     their midpoint, and the Gaussian is widened until both sides' noise is below
//     contrast / minContrastToNoise. (A seed-disc median against Otsu's other class put T
//     inside the speckle of bright backgrounds and the region leaked: 0.864 against 0.959.)
//     Later frames: the previous contours are the prior; each outer loop's star is searched
//     within trackBandMm of its radii around its centroid, and the means inside and around
//     the prior pull T along (thresholdAdaptRate) while they still differ by minContrast.
//  4. Region: pixels on the target's side of T, within trackBandMm of the prior and within
//     edgeWidthMm of a part's star (the envelope: a region cannot follow a thin septum into a
//     same-gray neighbour: 0.70 -> 0.96 Dice in a touching-neighbour experiment), opened,
//     4-connected; the components lying >= minPriorOverlap inside the prior and on average
//     >= 0.2 contrast past T (a speckle pocket barely crosses it) are the target — a target
//     that splits gives several, one that ends none. Then closing and hole filling.
//     Each part's boundary is then re-found within refineBandMm on the base-sigma image (a
//     widened Gaussian drags a thin bright rim's edge inwards), and a smaller part whose step
//     is under half the largest part's is dropped (a shadow or speckle pocket beside it).
//     Radial: the stars themselves; a part whose mean step is under minContrast has ended.
//     Every star (segment_radial.cpp): radii placed at the plain difference's maximum over
//     half the edge width (the ratio that chose the path peaks on the dark side), then each
//     the median of 17 rays (speckle-cluster notches). Measured over six phantom speckle draws
//     per setting: prostate Dice 0.923 -> 0.935, Hausdorff 3.9 -> 3.5 mm; all 24 shape and
//     setting pairs 0.642 -> 0.681; HC18 unchanged; usgra 0.417 -> 0.558.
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
#include "recon/segment.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <new>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "recon/contour_ops.hpp"
#include "recon/segment_contour.hpp"
#include "recon/segment_frame.hpp"
#include "recon/segment_image.hpp"
#include "recon/segment_radial.hpp"

namespace contessa::recon {
namespace {

// Frames a target must be tracked before losing it means it ended (see segment()).
constexpr std::size_t kMinTrackedFrames = 3;
// A tracked part goes on while its edge keeps this fraction of the seeded edge's strength.
constexpr double kTrackedEdgeFraction = 0.2;
// A re-seeded part (Region) goes on while its freely searched edge keeps this fraction of the
// seeded one; speckle left where a target ended reads well under it.
constexpr double kReseedEdgeFraction = 0.5;
// Region: least mean boundary step of a part, as a fraction of the strongest part's.
constexpr double kMinPartEdgeFraction = 0.5;
// Region parts under this fraction of the largest one are specks, not branches.
constexpr double kMinPartFraction = 0.1;
// Region tracking switches to the free search when its edges are this much stronger.
constexpr double kFreeSearchGain = 1.1;
// ... during this many frames after seeding (a first prior at the organ's tip is small; later
// a stronger free edge around a part that splits would merge its branches again).
constexpr std::size_t kFreeSearchFrames = 4;


constexpr int kMaxSide = 16384;
constexpr int kMaxMorphRadiusPx = 32;  // larger radii are clamped (cost grows with r^2)
constexpr float kSignFloor = 1e-2F;    // least |F|: no sample of the level image is 0
constexpr int kRadialRays = 256;       // rays per Radial part (1.4 degrees apart)
constexpr double kMinDepth = 0.2;      // a component's mean depth past T, x contrast
constexpr double kFieldSigmaPx = 1.0;  // Region: blur of the final level image

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

int radiusPx(double mm, double pixelMm) {
  return static_cast<int>(std::clamp(std::round(mm / pixelMm), 0.0, static_cast<double>(kMaxMorphRadiusPx)));
}

// Circular binomial [1 4 6 4 1] / 16 smoothing of a star's radii (sigma 1 ray): the path's
// ray-to-ray jitter on speckle, not its shape.
void smoothRadii(std::vector<double>& r, std::vector<double>& scratch) {
  const std::size_t n = r.size();
  if (n < 5) return;
  scratch = r;
  const std::vector<double>& in = scratch;
  for (std::size_t k = 0; k < n; ++k) {
    r[k] = (in[(k + n - 2) % n] + 4.0 * in[(k + n - 1) % n] + 6.0 * in[k] + 4.0 * in[(k + 1) % n] + in[(k + 2) % n]) / 16.0;
  }
}

cv::Rect grown(const cv::Rect& r, int by, cv::Size bounds) {
  return cv::Rect(r.x - by, r.y - by, r.width + 2 * by, r.height + 2 * by) & cv::Rect(cv::Point(0, 0), bounds);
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

}  // namespace

struct Segmenter::Impl {
  SegmentOptions options;
  Phase phase = Phase::Seeking;
  std::size_t trackedFrames = 0;  // frames in a row with a tracked target
  // The prior: the previous result and the statistics it was found with.
  std::vector<Polygon> priorMm;
  double threshold = 0.0;
  double contrast = 0.0;
  double seedEdge = 0.0;  // the seeded star's mean radial step (gray levels)
  double edgeSum = 0.0;   // summed mean radial steps of the current stars
  std::vector<StarRegion> trackedStars;  // the band-tracked stars while the free search is tried
  float side = 1.0F;          // +1: target brighter than its background, -1: darker
  float edgePolarity = 1.0F;  // the seed star's: +1 brighter inside its boundary, -1 darker
  double sigma = 0.0;  // the Gaussian's sigma (px): smoothSigmaPx, raised by the first frame

  // Frame-sized scratch; each frame works on views of `roi`.
  cv::Rect roi;
  cv::Mat shrunk8, median8, float32, smooth, fine;
  cv::Mat candidate, selected, temp8, band8, guard8, labels, padded8, stats, centroids;
  Disc openDisc, closeDisc, bandDisc, guardDisc;
  GrayImage priorMask;
  std::vector<Polygon> priorPx;  // the prior in this frame's work pixels
  std::vector<float> field;
  std::vector<int> labelHits;
  std::vector<double> labelDepth;
  std::vector<std::uint8_t> labelKeep;
  RadialBoundaryFinder radialFinder;
  RadialBoundary radialBoundary;
  std::vector<StarRegion> stars;  // the first starCount are this frame's (the rest: spare memory)
  std::size_t starCount = 0;
  RadialBoundary narrowBoundary;  // seedStar: the search from a narrower disc
  std::vector<double> partEdges;  // refineStars: each star's mean radial step
  std::vector<double> partAreas;  // refineStars: each star's part area (work px)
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
  // The radial search around `centre` within bandPx of the loop's radii (into radialBoundary).
  void searchAroundLoop(std::span<const Vec2> loop, Vec2 centre, double bandPx, std::span<const float> image,
                        RadialSearch& search) {
    loopRadii(loop, centre, kRadialRays, bandHigh);
    bandLow.resize(bandHigh.size());
    for (std::size_t k = 0; k < bandHigh.size(); ++k) {
      bandLow[k] = std::max(1.0, bandHigh[k] - bandPx);
      bandHigh[k] += bandPx;
    }
    search.centrePx = centre;
    search.lowPx = bandLow;
    search.highPx = bandHigh;
    radialFinder.find(image, smooth.cols, smooth.rows, smooth.cols, search, radialBoundary);
  }
  // A star's boundary as a polygon in mm.
  static Polygon starPolygonMm(const StarRegion& star, const FramePlane& work) {
    Polygon loop;
    for (std::size_t k = 0; k < star.radiusPx.size(); ++k) {
      const double theta = 2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(star.radiusPx.size());
      loop.points.push_back(work.toMm(star.centrePx + Vec2{std::cos(theta), std::sin(theta)} * star.radiusPx[k]));
    }
    return loop;
  }
  bool refineStars(const FramePlane& work, const cv::Mat& selection);
  void clearStars() {
    starCount = 0;
    edgeSum = 0.0;
  }
  void addStar(Vec2 centre) {
    edgeSum += radialBoundary.meanEdge;
    if (starCount == stars.size()) stars.emplace_back();
    StarRegion& star = stars[starCount++];
    star.centrePx = centre;
    star.radiusPx = radialBoundary.radiusPx;
    smoothRadii(star.radiusPx, radiiScratch);
  }

  void prepare(int w, int h) {
    for (cv::Mat* m : {&candidate, &selected, &temp8, &band8, &guard8}) {
      m->create(h, w, CV_8U);  // continuous: created whole, never as a view
      std::fill(m->data, m->data + m->total(), std::uint8_t{0});  // views read their surroundings
    }
    for (cv::Mat* m : {&float32, &smooth, &fine}) m->create(h, w, CV_32F);
    median8.create(h, w, CV_8U);
    labels.create(h, w, CV_32S);
    padded8.create(h + 2, w + 2, CV_8U);
    roi = cv::Rect(0, 0, w, h);
  }

  void morph(cv::Mat view, int op, int radius, Disc& disc) {
    if (radius <= 0) return;
    cv::Mat scratch = temp8(roi);
    cv::morphologyEx(view, scratch, op, disc.of(radius), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    scratch.copyTo(view);
  }

  // Background of selected(roi) not 4-connected to the roi's border is a hole: filled.
  void fillHoles() {
    cv::Mat pad = padded8(cv::Rect(0, 0, roi.width + 2, roi.height + 2));
    for (int v = 0; v < pad.rows; ++v) std::fill(pad.ptr<std::uint8_t>(v), pad.ptr<std::uint8_t>(v) + pad.cols, std::uint8_t{255});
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
      float* out = field.data() + static_cast<std::size_t>(v + 1) * static_cast<std::size_t>(pw) + 1;
      for (int u = roi.x; u < roi.x + roi.width; ++u) {
        const float magnitude = std::max(std::abs(f[u]), kSignFloor);
        out[u] = s[u] != 0 ? magnitude : -magnitude;
      }
    }
  }

  // Clamps the field to +-limit and blurs it by kFieldSigmaPx over roi: speckle-scale wiggles
  // of the boundary average out, loops stay valid (the tracer runs on whatever comes out).
  void smoothField(double limit) {
    const int pw = smooth.cols + 2, ph = smooth.rows + 2;
    const cv::Rect box = grown(cv::Rect(roi.x + 1, roi.y + 1, roi.width, roi.height), 3, cv::Size(pw, ph));
    const float l = static_cast<float>(std::max(limit, 1.0));
    for (int v = box.y; v < box.y + box.height; ++v) {
      float* row = field.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(pw);
      for (int u = box.x; u < box.x + box.width; ++u) row[u] = std::clamp(row[u], -l, l);
    }
    cv::Mat view = cv::Mat(ph, pw, CV_32F, field.data())(box);
    fieldScratch.create(ph, pw, CV_32F);
    cv::Mat blurred = fieldScratch(cv::Rect(0, 0, box.width, box.height));
    cv::GaussianBlur(view, blurred, cv::Size(0, 0), kFieldSigmaPx, kFieldSigmaPx, cv::BORDER_REPLICATE);
    blurred.copyTo(view);
  }

  bool priorInFrame(const FramePlane& work, double marginPx);
  void reduceSpeckle(const cv::Mat& work8);
  void adaptSmoothing(double noise);
  bool thresholdFrame(const cv::Mat& work8, const FramePlane& work);
  bool ultrasoundFrame(const cv::Mat& work8, const FramePlane& work, Vec2 seedWork);
  bool regionFrame(const FramePlane& work, bool isFirst);
  [[nodiscard]] RadialSearch radialSearch(const FramePlane& work) const;
  bool seedStar(const FramePlane& work, Vec2 seedWork);
  void trackStars(const FramePlane& work);
  void run(ImageView image, const FramePlane& work, int factor, Vec2 seedWork, bool isThreshold, SliceContours& out);
};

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
  const double w = smooth.cols, h = smooth.rows;
  if (!(x1 >= 0.0 && y1 >= 0.0 && x0 <= w - 1 && y0 <= h - 1)) return false;
  const auto lo = [&](double v) { return static_cast<int>(std::floor(std::max(v - marginPx, 0.0))); };
  const auto hi = [&](double v, double limit) { return static_cast<int>(std::ceil(std::min(v + marginPx, limit))); };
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
  // Kept as `fine` over all of rg (refineStars reads the boundary's place off it, and its rays
  // reach past roi) before adaptSmoothing may widen `smooth`.
  out.copyTo(fine(rg));
}

bool Segmenter::Impl::thresholdFrame(const cv::Mat& work8, const FramePlane& work) {
  const double pixelMm = std::sqrt(work.colMm * work.rowMm);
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
// (which shrinks about as 1 / sigma over speckle) is below contrast / minContrastToNoise, so speckle
// pockets do not bridge the threshold; the sigma found is kept while tracking.
void Segmenter::Impl::adaptSmoothing(double noise) {
  if (options.minContrastToNoise <= 0.0 || noise * options.minContrastToNoise <= contrast) return;
  const double maxSigma = std::max(4.0 * options.smoothSigmaPx, 2.0);
  const double wanted = std::max(sigma, 0.5) * noise * options.minContrastToNoise / contrast;
  sigma = std::min(maxSigma, wanted);
  // Only roi is read from here on; float32 holds the whole first frame.
  cv::Mat out = smooth(roi);
  cv::GaussianBlur(float32(roi), out, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
}

bool Segmenter::Impl::ultrasoundFrame(const cv::Mat& work8, const FramePlane& work, Vec2 seedWork) {
  const bool isRadial = options.boundary == SegmentOptions::Boundary::Radial;
  const double pixelMm = std::sqrt(work.colMm * work.rowMm);
  double margin = options.trackBandMm / pixelMm + 3.0;
  if (isRadial) margin += options.edgeWidthMm / pixelMm + 1.0;
  const bool isFirst = phase != Phase::Tracking;
  if (isFirst || !isRadial) {
    sigma = options.smoothSigmaPx;  // Region re-estimates its smoothing on every frame
  }
  if (!isFirst && !priorInFrame(work, margin)) {
    return false;
  }
  reduceSpeckle(work8);
  if (isFirst) {
    // The seed's star (strongest radial edges around it) is the first frame's prior.
    if (!seedStar(work, seedWork)) return false;
    if (isRadial) {
      starField(std::span<const StarRegion>(stars.data(), starCount), smooth.cols, smooth.rows, field);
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
    const double trackedEdge = trackedCount > 0 ? edgeSum / static_cast<double>(trackedCount) : 0.0;
    const bool hasStarless = !starlessParts.empty();
    const bool early = trackedFrames < kFreeSearchFrames;  // before the part may have split
    if (trackedCount == 0 || (early && !hasStarless)) {
      trackedStars.assign(stars.begin(), stars.begin() + static_cast<std::ptrdiff_t>(trackedCount));
      if (reseedStars(work) && (trackedCount == 0 || (starCount == trackedCount &&
                                                      edgeSum / static_cast<double>(starCount) > kFreeSearchGain * trackedEdge))) {
        priorMm.clear();
        for (std::size_t i = 0; i < starCount; ++i) priorMm.push_back(starPolygonMm(stars[i], work));
        return regionFrame(work, true);
      }
      // The free search only ever adds stars, so `stars` is long enough to take them back.
      std::copy(trackedStars.begin(), trackedStars.end(), stars.begin());
      starCount = trackedCount;
    }
    if (trackedCount == 0 && !hasStarless) return false;
    return regionFrame(work, false);
  } else {
    trackStars(work);
    if (isRadial) {
      if (starCount == 0) return false;  // every part ended
      starField(std::span<const StarRegion>(stars.data(), starCount), smooth.cols, smooth.rows, field);
      return true;
    }
    if (starCount == 0 && starlessParts.empty()) return false;
  }
  return regionFrame(work, isFirst);
}

bool Segmenter::Impl::regionFrame(const FramePlane& work, bool isFirst) {
  const cv::Rect r = roi;
  const double pixelMm = std::sqrt(work.colMm * work.rowMm);
  // Statistics inside the prior and in a ring around it (past a 2-pixel guard), within the
  // band the boundary may move in.
  rasterizeContours(priorMm, work.pose, smooth.cols, smooth.rows, priorMask);
  const cv::Mat prior = cv::Mat(smooth.rows, smooth.cols, CV_8U, priorMask.pixels.data())(r);
  const int bandRadius = std::max(1, radiusPx(options.trackBandMm, pixelMm));
  cv::dilate(prior, band8(r), bandDisc.of(bandRadius), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::dilate(prior, guard8(r), guardDisc.of(2), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  double sumIn = 0.0, sumIn2 = 0.0, nIn = 0.0, sumOut = 0.0, sumOut2 = 0.0, nOut = 0.0;
  for (int v = 0; v < r.height; ++v) {
    const std::uint8_t* pr = prior.ptr<std::uint8_t>(v);
    const std::uint8_t* guard = guard8.ptr<std::uint8_t>(r.y + v) + r.x;
    const std::uint8_t* bd = band8.ptr<std::uint8_t>(r.y + v) + r.x;
    const float* sm = smooth.ptr<float>(r.y + v) + r.x;
    for (int u = 0; u < r.width; ++u) {
      if (pr[u] != 0) {
        sumIn += sm[u];
        sumIn2 += static_cast<double>(sm[u]) * sm[u];
        nIn += 1.0;
      } else if (guard[u] == 0 && bd[u] != 0) {
        sumOut += sm[u];
        sumOut2 += static_cast<double>(sm[u]) * sm[u];
        nOut += 1.0;
      }
    }
  }
  if (nIn <= 0.0) return false;  // the prior left the frame
  const double mIn = sumIn / nIn, mOut = nOut > 0.0 ? sumOut / nOut : mIn;
  if (isFirst) {
    contrast = std::abs(mIn - mOut);
    if (contrast < options.minContrast) return false;
    side = mIn > mOut ? 1.0F : -1.0F;
    threshold = 0.5 * (mIn + mOut);
    // Speckle is multiplicative: the brighter side is the noisier one, and both must be clean.
    const double noiseIn = std::sqrt(std::max(0.0, sumIn2 / nIn - mIn * mIn));
    const double noiseOut = nOut > 0.0 ? std::sqrt(std::max(0.0, sumOut2 / nOut - mOut * mOut)) : 0.0;
    adaptSmoothing(std::max(noiseIn, noiseOut));
  } else if (side * (mIn - mOut) >= options.minContrast) {
    const double rate = options.thresholdAdaptRate;
    threshold += rate * (0.5 * (mIn + mOut) - threshold);
    contrast += rate * (std::abs(mIn - mOut) - contrast);
  }

  // The envelope: within edgeWidthMm of a part's star (the strongest radial edges bound the
  // region, so it cannot follow a thin septum into a neighbour), or within the band of a
  // part that has no star.
  const float envelopeMargin = static_cast<float>(std::max(1.0, options.edgeWidthMm / pixelMm));
  starField(std::span<const StarRegion>(stars.data(), starCount), smooth.cols, smooth.rows, envelope, envelopeMargin + 1.0);
  const bool hasStarless = !starlessParts.empty();
  if (hasStarless) {
    starlessMm.resize(starlessParts.size());
    for (std::size_t i = 0; i < starlessParts.size(); ++i) starlessMm[i] = priorMm[starlessParts[i]];
    rasterizeContours(starlessMm, work.pose, smooth.cols, smooth.rows, starlessMask);
    const cv::Mat m(smooth.rows, smooth.cols, CV_8U, starlessMask.pixels.data());
    cv::Mat view = m(r);
    cv::dilate(view, temp8(r), bandDisc.of(bandRadius), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    temp8(r).copyTo(view);
  }
  // The candidate mask: the target's side of T, within the band and the envelope.
  const float t = static_cast<float>(threshold);
  const std::size_t pw = static_cast<std::size_t>(smooth.cols) + 2;
  for (int v = 0; v < r.height; ++v) {
    const float* s = smooth.ptr<float>(r.y + v) + r.x;
    const std::uint8_t* bd = band8.ptr<std::uint8_t>(r.y + v) + r.x;
    std::uint8_t* c = candidate.ptr<std::uint8_t>(r.y + v) + r.x;
    const float* env = envelope.data() + static_cast<std::size_t>(r.y + v + 1) * pw + static_cast<std::size_t>(r.x + 1);
    const std::uint8_t* sl =
        hasStarless ? starlessMask.pixels.data() + static_cast<std::size_t>(r.y + v) * (pw - 2) + static_cast<std::size_t>(r.x) : nullptr;
    for (int u = 0; u < r.width; ++u) {
      const bool isInEnvelope = env[u] > -envelopeMargin || (sl != nullptr && sl[u] != 0);
      c[u] = side * (s[u] - t) > 0.0F && bd[u] != 0 && isInEnvelope ? 255 : 0;
    }
  }

  // Opening, components, selection, closing, holes.
  cv::Mat cand = candidate(r), sel = selected(r), lab = labels(r);
  morph(cand, cv::MORPH_OPEN, radiusPx(options.openingRadiusMm, pixelMm), openDisc);
  const int n = cv::connectedComponentsWithStats(cand, lab, stats, centroids, 4, CV_32S);
  labelHits.assign(static_cast<std::size_t>(n), 0);
  labelKeep.assign(static_cast<std::size_t>(n), 0);
  // Components lying at least minPriorOverlap inside the prior, and on average at least
  // kMinDepth x contrast past the threshold (a speckle pocket barely crosses it; the target's
  // inside lies contrast / 2 past it), continue the target.
  labelDepth.assign(static_cast<std::size_t>(n), 0.0);
  for (int v = 0; v < r.height; ++v) {
    const int* l = lab.ptr<int>(v);
    const std::uint8_t* p = prior.ptr<std::uint8_t>(v);
    const float* sm = smooth.ptr<float>(r.y + v) + r.x;
    for (int u = 0; u < r.width; ++u) {
      const auto k = static_cast<std::size_t>(l[u]);
      labelHits[k] += p[u] != 0 ? 1 : 0;
      labelDepth[k] += side * (sm[u] - t);
    }
  }
  bool isAny = false;
  for (int i = 1; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (labelHits[k] > 0 && labelHits[k] >= options.minPriorOverlap * area &&
        labelDepth[k] >= kMinDepth * contrast * area) {
      labelKeep[k] = 1;
      isAny = true;
    }
  }
  if (!isAny) return false;
  for (int v = 0; v < r.height; ++v) {
    const int* l = lab.ptr<int>(v);
    std::uint8_t* s = sel.ptr<std::uint8_t>(v);
    for (int u = 0; u < r.width; ++u) s[u] = labelKeep[static_cast<std::size_t>(l[u])] != 0 ? 255 : 0;
  }
  morph(sel, cv::MORPH_CLOSE, radiusPx(options.closingRadiusMm, pixelMm), closeDisc);
  if (options.fillHoles) fillHoles();
  // The region decides which parts there are; each part's boundary is then the strongest
  // radial edge within refineBandMm of the region's (a threshold crossing sits inside the
  // true edge where a bright interface blurs into the target).
  if (options.fillHoles && options.refineBandMm > 0.0 && refineStars(work, sel)) {
    starField(std::span<const StarRegion>(stars.data(), starCount), smooth.cols, smooth.rows, field);
    return true;
  }

  // The level image: F = side * (I - T), its sign forced to the selection.
  for (int v = r.y; v < r.y + r.height; ++v) {
    float* s = smooth.ptr<float>(v);
    for (int u = r.x; u < r.x + r.width; ++u) s[u] = side * (s[u] - t);
  }
  buildField(smooth);
  smoothField(0.5 * contrast);
  return true;
}

RadialSearch Segmenter::Impl::radialSearch(const FramePlane& work) const {
  const double pixelMm = std::sqrt(work.colMm * work.rowMm);
  RadialSearch search;
  search.angles = kRadialRays;
  search.stepPx = 0.5;
  search.edgeHalfWidthPx = std::max(1.0, options.edgeWidthMm / pixelMm);
  search.maxJumpPx = 1.5;
  return search;
}

// The strongest closed radial-edge path around the seed, both polarities tried (a dark cyst,
// a bright rim): stars = {it}, side = its polarity. False when its edge is under minContrast.
bool Segmenter::Impl::seedStar(const FramePlane& work, Vec2 seedWork) {
  const int w = smooth.cols, h = smooth.rows;
  const double pixelMm = std::sqrt(work.colMm * work.rowMm);
  const std::span<const float> image(smooth.ptr<float>(0), static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  RadialSearch search = radialSearch(work);
  search.centrePx = seedWork;
  search.minRadiusPx = std::max(1.0, options.seedRadiusMm / pixelMm);
  search.maxRadiusPx = options.maxRadiusMm / pixelMm;
  search.polarity = 0.0F;  // both: a dark cyst, a bright rim
  radialFinder.find(image, w, h, w, search, radialBoundary);
  // A path that hugs the seed's disc says the target may be thinner than the disc (a section
  // at an organ's tip): the search is repeated from a disc half as wide, and its path kept
  // when its step is at least as strong. Large targets keep the wide disc (inner structures
  // of a fetal head outscore its skull from a 1 mm disc).
  if (radialBoundary.isFound && search.minRadiusPx >= 2.0) {
    const double innermost = *std::min_element(radialBoundary.radiusPx.begin(), radialBoundary.radiusPx.end());
    if (innermost <= search.minRadiusPx + 1.0) {
      RadialSearch narrower = search;
      narrower.minRadiusPx = std::max(1.0, 0.5 * search.minRadiusPx);
      radialFinder.find(image, w, h, w, narrower, narrowBoundary);
      if (narrowBoundary.isFound && narrowBoundary.meanEdge >= radialBoundary.meanEdge) {
        std::swap(radialBoundary, narrowBoundary);
      }
    }
  }
  clearStars();
  if (!radialBoundary.isFound) return false;
  side = edgePolarity = radialBoundary.polarity;
  addStar(seedWork);
  const double bestEdge = radialBoundary.meanEdge;
  contrast = bestEdge;
  seedEdge = bestEdge;
  return bestEdge >= options.minContrast;
}

// Tracking: each outer prior loop is a part, whose star is searched within trackBandMm of its
// radii around its centroid. A part whose path's mean step is under minContrast has ended; one
// that is not star-shaped about its centroid goes to starlessParts (Region bounds it by the
// band alone; Radial ends it).
void Segmenter::Impl::trackStars(const FramePlane& work) {
  const int w = smooth.cols, h = smooth.rows;
  const double pixelMm = std::sqrt(work.colMm * work.rowMm);
  const std::span<const float> image(smooth.ptr<float>(0), static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  const double bandPx = std::max(1.0, options.trackBandMm / pixelMm);
  RadialSearch search = radialSearch(work);
  search.polarity = edgePolarity;
  clearStars();
  starlessParts.clear();
  for (std::size_t i = 0; i < priorPx.size(); ++i) {
    const std::vector<Vec2>& loop = priorPx[i].points;
    int depth = 0;  // loops around this one: odd = a hole
    for (std::size_t j = 0; j < priorPx.size(); ++j) {
      if (j != i && containsPoint(priorPx[j].points, loop.front())) ++depth;
    }
    if (depth % 2 == 1) continue;
    const Vec2 centre = areaCentroid(loop);
    if (!containsPoint(loop, centre) || !roi.contains(cv::Point(static_cast<int>(centre.x), static_cast<int>(centre.y)))) {
      starlessParts.push_back(i);
      continue;
    }
    searchAroundLoop(loop, centre, bandPx, image, search);
    // A tracked edge is judged against the one that was seeded (smoothing and the band make
    // it read lower than the free search did), with minContrast / 4 as the floor.
    if (radialBoundary.isFound && radialBoundary.meanEdge >= std::max(0.25 * options.minContrast, kTrackedEdgeFraction * seedEdge)) {
      addStar(centre);
    }
  }
}

// Region tracking: each outer prior loop whose centroid lies inside it is sought again from
// that centroid (free radial search of the seed's polarity, out to twice the loop's largest
// radius plus the band); parts whose edge falls under minContrast / 4 have ended.
bool Segmenter::Impl::reseedStars(const FramePlane& work) {
  const int w = smooth.cols, h = smooth.rows;
  const double pixelMm = std::sqrt(work.colMm * work.rowMm);
  const std::span<const float> image(smooth.ptr<float>(0), static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  RadialSearch search = radialSearch(work);
  search.polarity = edgePolarity;
  clearStars();
  for (std::size_t i = 0; i < priorPx.size(); ++i) {
    const std::vector<Vec2>& loop = priorPx[i].points;
    int depth = 0;
    for (std::size_t j = 0; j < priorPx.size(); ++j) {
      if (j != i && containsPoint(priorPx[j].points, loop.front())) ++depth;
    }
    if (depth % 2 == 1) continue;
    const Vec2 centre = areaCentroid(loop);
    if (!containsPoint(loop, centre) || centre.x < 0 || centre.y < 0 || centre.x > w - 1 || centre.y > h - 1) continue;
    double reach = 0.0;
    for (const Vec2& q : loop) reach = std::max(reach, length(q - centre));
    search.centrePx = centre;
    search.minRadiusPx = std::max(1.0, std::min(options.seedRadiusMm / pixelMm, 0.5 * reach));
    search.maxRadiusPx = std::min(options.maxRadiusMm / pixelMm, 2.0 * reach + options.trackBandMm / pixelMm);
    radialFinder.find(image, w, h, w, search, radialBoundary);
    if (radialBoundary.isFound && radialBoundary.meanEdge >= std::max(0.25 * options.minContrast, kReseedEdgeFraction * seedEdge)) {
      addStar(centre);
    }
  }
  return starCount > 0;
}

// Stars around every selected part (see regionFrame); false (nothing changed that matters)
// when a part is not star-shaped around its centroid or shows no edge.
bool Segmenter::Impl::refineStars(const FramePlane& work, const cv::Mat& selection) {
  const int w = smooth.cols, h = smooth.rows;
  const double pixelMm = std::sqrt(work.colMm * work.rowMm);
  cv::Mat copy = selection.clone();
  std::vector<std::vector<cv::Point>> parts;
  cv::findContours(copy, parts, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE, cv::Point(roi.x, roi.y));
  // The parts are decided on `smooth` (its sigma widened against speckle); where each boundary
  // lies is read off `fine`, the median image at the base sigma only: a wide Gaussian drags
  // the strongest edge of a thin bright rim (a capsule) inwards.
  const cv::Mat& level = sigma > options.smoothSigmaPx ? fine : smooth;
  const std::span<const float> image(level.ptr<float>(0), static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  RadialSearch search = radialSearch(work);
  search.polarity = side;
  const double bandPx = std::max(1.0, options.refineBandMm / pixelMm);
  clearStars();
  partEdges.clear();
  partAreas.clear();
  std::vector<Vec2> loop;
  // Specks beside the target (a tenth of the largest part or less) are dropped, not refined.
  double largest = 0.0;
  for (const std::vector<cv::Point>& part : parts) largest = std::max(largest, std::abs(cv::contourArea(part)));
  for (const std::vector<cv::Point>& part : parts) {
    const double area = std::abs(cv::contourArea(part));
    if (area * pixelMm * pixelMm < options.minAreaMm2 || area < kMinPartFraction * largest) continue;
    loop.clear();
    for (const cv::Point& q : part) loop.push_back(Vec2{q.x + 0.5, q.y + 0.5});
    const Vec2 centre = areaCentroid(loop);
    if (!containsPoint(loop, centre)) return false;
    searchAroundLoop(loop, centre, bandPx, image, search);
    if (!radialBoundary.isFound) return false;
    addStar(centre);
    partEdges.push_back(radialBoundary.meanEdge);
    partAreas.push_back(area);
  }
  // A smaller part whose boundary shows less than kMinPartEdgeFraction of the largest part's
  // step is a dark patch beside the target (a shadow, a speckle pocket), not a branch of it.
  // The largest part is the reference (a speck's strong rim must not outrank the target).
  std::size_t main = 0;
  for (std::size_t i = 1; i < starCount; ++i) {
    if (partAreas[i] > partAreas[main]) main = i;
  }
  const double reference = starCount > 0 ? partEdges[main] : 0.0;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < starCount; ++i) {
    if (i != main && partEdges[i] < kMinPartEdgeFraction * reference) continue;
    if (kept != i) std::swap(stars[kept], stars[i]);
    ++kept;
  }
  starCount = kept;
  return starCount > 0;
}

Segmenter::Segmenter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Segmenter::Segmenter(Segmenter&&) noexcept = default;
Segmenter& Segmenter::operator=(Segmenter&&) noexcept = default;
Segmenter::~Segmenter() = default;

Expected<Segmenter> Segmenter::create(const SegmentOptions& o) {
  const auto bad = [](const std::string& what) { return fail(ErrorCode::BadInput, "segment options: " + what); };
  const auto isNonNegative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  const auto isPositive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (o.mode != SegmentOptions::Mode::Ultrasound && o.mode != SegmentOptions::Mode::Threshold) return bad("unknown mode");
  if (o.boundary != SegmentOptions::Boundary::Region && o.boundary != SegmentOptions::Boundary::Radial) {
    return bad("unknown boundary");
  }
  if (o.seedMm && !(std::isfinite(o.seedMm->x) && std::isfinite(o.seedMm->y))) return bad("seedMm is not finite");
  if (o.windowBits < 8 || o.windowBits > 16) return bad("windowBits " + std::to_string(o.windowBits) + " is not in 8..16");
  const int maxValue = (1 << o.windowBits) - 1;
  if (o.windowLo < 0 || o.windowHi > maxValue || o.windowLo > o.windowHi) {
    return bad("window " + std::to_string(o.windowLo) + ".." + std::to_string(o.windowHi) + " is not within 0.." +
               std::to_string(maxValue) + " with lo <= hi (windowBits " + std::to_string(o.windowBits) + ")");
  }
  if (!isNonNegative(o.minAreaMm2)) return bad("minAreaMm2 must be finite and >= 0");
  if (o.downsample < 0 || o.downsample > 8) return bad("downsample " + std::to_string(o.downsample) + " is not in 0..8");
  if (o.medianKernelPx < 1 || o.medianKernelPx > 7 || o.medianKernelPx % 2 == 0) {
    return bad("medianKernelPx " + std::to_string(o.medianKernelPx) + " is not 1, 3, 5 or 7");
  }
  if (!isNonNegative(o.smoothSigmaPx) || o.smoothSigmaPx > 20.0) return bad("smoothSigmaPx must be in 0..20");
  if (!isPositive(o.seedRadiusMm)) return bad("seedRadiusMm must be > 0");
  if (!isNonNegative(o.minContrast)) return bad("minContrast must be finite and >= 0");
  if (!isNonNegative(o.minContrastToNoise)) return bad("minContrastToNoise must be finite and >= 0");
  if (!isNonNegative(o.openingRadiusMm)) return bad("openingRadiusMm must be finite and >= 0");
  if (!isNonNegative(o.closingRadiusMm)) return bad("closingRadiusMm must be finite and >= 0");
  if (!isPositive(o.trackBandMm)) return bad("trackBandMm must be > 0");
  if (!(o.minPriorOverlap > 0.0 && o.minPriorOverlap <= 1.0)) return bad("minPriorOverlap must be in (0, 1]");
  if (!(o.thresholdAdaptRate >= 0.0 && o.thresholdAdaptRate <= 1.0)) return bad("thresholdAdaptRate must be in 0..1");
  if (!(std::isfinite(o.maxRadiusMm) && o.maxRadiusMm > o.seedRadiusMm)) return bad("maxRadiusMm must exceed seedRadiusMm");
  if (!isPositive(o.edgeWidthMm)) return bad("edgeWidthMm must be > 0");
  if (!(o.maxTiltDeg >= 0.0 && o.maxTiltDeg <= 10.0)) return bad("maxTiltDeg must be in 0..10");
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
  const auto size = [&] { return std::to_string(image.width) + " x " + std::to_string(image.height); };
  if (image.pixels == nullptr || image.width <= 0 || image.height <= 0) {
    return fail(ErrorCode::BadInput, "segment: empty image (" + size() + ")");
  }
  if (image.width > kMaxSide || image.height > kMaxSide) {
    return fail(ErrorCode::BadInput, "segment: image " + size() + " exceeds " + std::to_string(kMaxSide) + " pixels a side");
  }
  if (image.strideBytes < image.width) {
    return fail(ErrorCode::BadInput, "segment: stride " + std::to_string(image.strideBytes) +
                                         " bytes is less than the width " + std::to_string(image.width));
  }
  auto plane = framePlane(pose, s.options.maxTiltDeg);
  if (!plane) return std::unexpected(plane.error().withContext("segment"));
  const bool isThreshold = s.options.mode == SegmentOptions::Mode::Threshold;
  const int requested = s.options.downsample > 0 ? s.options.downsample : (isThreshold ? 1 : 2);
  const int factor = std::max(1, std::min({requested, image.width, image.height}));
  const int w = image.width / factor, h = image.height / factor;
  const FramePlane work = plane->coarser(factor);

  // The seed in work pixels (checked before any state changes).
  Vec2 seedWork{0.5 * (w - 1), 0.5 * (h - 1)};
  if (!isThreshold && s.phase == Phase::Seeking && s.options.seedMm) {
    const Vec2 seedPx = plane->toPixel(*s.options.seedMm);
    if (!(seedPx.x >= -0.5 && seedPx.y >= -0.5 && seedPx.x <= image.width - 0.5 && seedPx.y <= image.height - 0.5)) {
      return fail(ErrorCode::BadInput, "segment: seed (" + fmt(s.options.seedMm->x) + ", " +
                                           fmt(s.options.seedMm->y) + ") mm lies outside the " + size() + " frame");
    }
    seedWork = work.toPixel(*s.options.seedMm);  // may fall in the cropped remainder: clamped
    seedWork = {std::clamp(seedWork.x, 0.0, w - 1.0), std::clamp(seedWork.y, 0.0, h - 1.0)};
  }

  const double zMm = pose.apply(0.5 * (image.width - 1), 0.5 * (image.height - 1), 0.0)[2];
  if (!isThreshold && s.phase == Phase::Ended) {
    out.zMm = zMm;
    out.contours.clear();
    return {};
  }
  try {
    s.run(image, work, factor, seedWork, isThreshold, out);
  } catch (const cv::Exception& e) {
    // Not expected for checked input; reported instead of thrown (the prior is kept).
    out.contours.clear();
    return fail(ErrorCode::BadInput, std::string("segment: OpenCV failed: ") + e.what());
  } catch (const std::bad_alloc&) {
    out.contours.clear();
    return fail(ErrorCode::BadInput, "segment: out of memory for a " + size() + " frame");
  }
  out.zMm = zMm;
  if (!isThreshold) {
    if (!out.contours.empty()) {
      s.phase = Phase::Tracking;
      s.priorMm = out.contours;
      ++s.trackedFrames;
    } else {
      // A target tracked over several frames that vanishes has ended; one lost after a frame
      // or two (a sweep starting at the organ's tip, a false start on speckle) is sought again.
      s.phase = s.phase == Phase::Tracking && s.trackedFrames >= kMinTrackedFrames ? Phase::Ended : Phase::Seeking;
      s.trackedFrames = 0;
      s.priorMm.clear();
    }
  }
  return {};
}

// One frame after the checks: shrink, segment, trace into `out`'s contours.
void Segmenter::Impl::run(ImageView image, const FramePlane& work, int factor, Vec2 seedWork, bool isThreshold,
                          SliceContours& out) {
  const int w = image.width / factor, h = image.height / factor;

  // Shrink by block averages (the exact integer factor: the remainder is cropped).
  const cv::Mat src(image.height, image.width, CV_8U, const_cast<std::uint8_t*>(image.pixels),
                    static_cast<std::size_t>(image.strideBytes));
  if (factor > 1) {
    cv::resize(src(cv::Rect(0, 0, w * factor, h * factor)), shrunk8, cv::Size(w, h), 0.0, 0.0, cv::INTER_AREA);
  }
  const cv::Mat& work8 = factor > 1 ? shrunk8 : src;  // src is only read
  prepare(w, h);

  const bool hasRegion = isThreshold ? thresholdFrame(work8, work) : ultrasoundFrame(work8, work, seedWork);
  std::size_t used = 0;  // out's polygons are overwritten in place: their memory is reused
  if (hasRegion) {
    // Padded grid sample (i, j) is work pixel (i - 1, j - 1).
    const LevelContourTracer::Window window{roi.x, roi.y, roi.x + roi.width + 1, roi.y + roi.height + 1};
    tracer.trace(field, w + 2, h + 2, loopPoints, loopStarts, window);
    for (std::size_t k = 0; k < loopStarts.size(); ++k) {
      const std::size_t begin = loopStarts[k];
      const std::size_t end = k + 1 < loopStarts.size() ? loopStarts[k + 1] : loopPoints.size();
      if (used == out.contours.size()) out.contours.emplace_back();
      std::vector<Vec2>& pts = out.contours[used].points;
      pts.clear();
      for (std::size_t i = begin; i < end; ++i) pts.push_back(work.toMm(loopPoints[i] - Vec2{1.0, 1.0}));
      if (pts.size() >= 3 && std::abs(signedArea(pts)) >= options.minAreaMm2) ++used;
    }
  }
  out.contours.resize(used);
}

void Segmenter::reset() {
  impl_->phase = Phase::Seeking;
  impl_->trackedFrames = 0;
  impl_->priorMm.clear();
}

Segmenter::Phase Segmenter::phase() const { return impl_->phase; }

const SegmentOptions& Segmenter::options() const { return impl_->options; }

void setSegmentationThreads(int count) { cv::setNumThreads(count >= 1 ? count : -1); }

}  // namespace contessa::recon
