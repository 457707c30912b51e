// readEdgeLevel, offsetSliceRegion, placeAtEdgeLevel (segment_edge_level.hpp): a dark target's
// sections moved to the edge level.
//
// Why: a B-mode image is the echo power blurred by the point-spread function, then
// log-compressed to gray. Where a dark target (mean power P_in) meets brighter tissue (P_out)
// the blurred power at the true boundary is their mean, (P_in + P_out) / 2, so the boundary's
// gray is the log of that mean: 3 dB under the bright side when the contrast is high, half-way
// only when it is low. The segmentation's strongest gradient sits near the geometric mean
// instead, inside the target by a share of the blur that grows with the contrast; the
// speckle-size shifts (SegmentOptions::edgeShiftPerSpeckle and the two after it) make that up
// at the contrast they were measured at (-3 dB) but not at others: the phantom's branching
// tube read -13% in volume with its organ echoes at -20 dB, -8% at -10 dB. The same level
// holds where a bright rim lies just outside (a capsule, a specular echo centred on the
// interface): the rim is the bright side.
//
// The rule: the frame is smoothed over the slice's box (a 3x3 median and a Gaussian of one
// pixel, as the profiles were measured); the dark level is the mean gray inside the sections
// (eroded by kInsideMarginMm); each boundary point's profile runs along the outward normal
// kProfileMm either way every kStepMm, averaged over the points within kSectorMm of arc
// (speckle); its bright level is the averaged profile's largest value from kPeakInsideMm inside
// to kPeakReachMm outside, and its offset where the profile, walking in from that value, falls
// under the level 10 log10((P_in + P_bright) / 2) (in gray: rangeDb / 255 dB a level). The
// slice's distance is the median offset over all its points (one distance: the sections of a
// frame share its gain, contrast and blur; each point's own offset follows its speckle).
//
// Measured (scratch harness of contessa_bench_acquire's sweeps, draws 5-10, the second pass's
// output with and without this step; README "The edge level"). Placing each point at its own
// offset (smoothed along the contour) was noisier: prostate default 0.84 -> 1.09 mm. Placing
// every frame's result at segment() time instead of here read the tube's and the torus's
// volumes 1.4-3 points smaller at default settings (each frame's boundary lies where its own
// speckle put the gradient, so its profiles are aligned on that speckle) and the torus 1.16 ->
// 1.36 mm. Averaging all of a slice's profiles into one before finding the crossing read the
// volumes 1-3 points smaller (the bright levels of points with and without a rim mixed). Read
// with 50 dB, sweeps compressed to 40 or 60 dB give mean volumes 0.4-2.4 points off those read
// with the right span, Hausdorff distances within 0.03 mm.
//
// The rim (EdgeLevelReading::rimDb): where no bright rim lies outside the boundary, the
// largest value of the averaged profile is a noisy speckle plateau's, above its mean, and the
// level reads outwards: with speckle contrast alone (no capsule, specular echoes or shadows)
// the tube's and torus's volumes read +11.8% / +10.8% at -10 dB (+2.3% / +2.3% left where the
// second pass put them), +9.7% / +9.0% at -20 dB (-5.7% / -2.4%). Taking the plateau's mean
// as the bright level instead still read +6.8% / +6.5% at -10 dB and took the capsule sweeps
// 0.2 mm inwards (tube -0.2% -> -9.1%); crossing rules other than the first walking in (the
// crossing nearest the boundary, the count of samples under the level) changed nothing; profiles
// averaged in echo power instead of gray read 1.5 points less. So each slice reports how far its
// bright level stands above the plateau beyond (from kPlateauFromMm outside), and refineSweep
// applies the level in the share the sweep's median rim gives (segment_refine.hpp): per sweep,
// as slices' rims spread (phantom draws 1-8: capsule sweeps 2.4-5.7 dB, 1.8-4.3 with a coarse
// PSF, specular echoes without
// a capsule 1.5-3.9 (1.0-2.1 in the baseband model), plain speckle 0.4-1.6).
#include "recon/segment_edge_level.hpp"

#include <polyclipping/clipper.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include "recon/contour_ops.hpp"
#include "recon/detail/bilinear.hpp"
#include "recon/detail/clipper_paths.hpp"
#include "recon/detail/median.hpp"
#include "recon/nesting.hpp"
#include "recon/segment_frame.hpp"

namespace contessa::recon {

namespace {

namespace cl = ClipperLib;

constexpr double kProfileMm = 1.5;        // the profile reaches this far either side
constexpr double kStepMm = 0.05;          // ... sampled this often
constexpr int kProfileSamples = 61;       // 2 kProfileMm / kStepMm + 1
constexpr double kSectorMm = 0.6;         // profiles averaged over this much arc either side
constexpr double kPeakInsideMm = 0.3;     // the bright level is sought from this far inside ...
constexpr double kPeakReachMm = 1.0;      // ... to this far outside (a 1 mm capsule's peak)
constexpr double kPlateauFromMm = 1.1;    // the rim: the bright level over the profile beyond
constexpr double kMaxShiftMm = 1.0;       // a point's offset and the slice's distance
constexpr double kInsideMarginMm = 0.6;   // the dark level: the inside eroded by this much
constexpr double kArcToleranceMm = 0.01;  // the offset's round joins: chord error
constexpr double kMaxErodePx = 32.0;      // the inside's erosion, at most (cost grows with r^2)

static_assert(kProfileSamples == static_cast<int>(2.0 * kProfileMm / kStepMm + 1.5));
static_assert(kPeakReachMm < kPlateauFromMm && kPlateauFromMm < kProfileMm);

using Profile = std::array<double, kProfileSamples>;

// x rounded to an int after clamping to [lo, hi] (both well inside int's range): no overflow
// from coordinates far off the frame.
int clampedRound(double x, double lo, double hi) {
  return static_cast<int>(std::lround(std::clamp(x, lo, hi)));
}

}  // namespace

Expected<EdgeLevelReading> readEdgeLevel(ImageView frame, const Mat4& pose,
                                         const SliceContours& slice,
                                         const EdgeLevelOptions& options) {
  if (frame.pixels == nullptr || frame.width <= 0 || frame.height <= 0 ||
      frame.strideBytes < frame.width) {
    return fail(ErrorCode::BadInput,
                "edge level: the frame has no pixels or a stride under "
                "its width");
  }
  auto plane = framePlane(pose, options.maxTiltDeg);
  if (!plane) return std::unexpected(plane.error().withContext("edge level"));
  if (!std::isfinite(options.rangeDb) || !std::isfinite(options.minStepGray) ||
      !std::isfinite(options.minAreaMm2)) {
    return fail(ErrorCode::BadInput,
                "edge level: rangeDb, minStepGray and minAreaMm2 must be "
                "finite");
  }
  if (options.rangeDb <= 0.0 || slice.contours.empty()) return EdgeLevelReading{};

  // The contours nested, outer ones counter-clockwise and holes clockwise (the outward normal
  // of the region is then on each one's right); a slice nestContours refuses (fewer than 3
  // points, a coordinate off Clipper's grid, contours that cross) is left alone.
  auto nested = nestContours(slice, "edge level");
  if (!nested) return EdgeLevelReading{};
  const std::vector<NestedContour>& loops = *nested;

  // The slice's box in pixels, grown by the profile's reach, smoothed.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double minX = kInf, minY = kInf, maxX = -kInf, maxY = -kInf;
  for (const NestedContour& loop : loops) {
    for (const Vec2& q : loop.points) {
      const Vec2 px = plane->toPixel(q);
      minX = std::min(minX, px.x);
      minY = std::min(minY, px.y);
      maxX = std::max(maxX, px.x);
      maxY = std::max(maxY, px.y);
    }
  }
  const double margin = (kProfileMm + 0.5) / std::min(plane->colMm, plane->rowMm) + 3.0;
  if (!(std::isfinite(minX - margin) && std::isfinite(maxX + margin) &&
        std::isfinite(minY - margin) && std::isfinite(maxY + margin)))
    return EdgeLevelReading{};
  // Clamped to the frame in double before any cast (poses far off the frame, tiny pixels).
  const double w = frame.width, h = frame.height;
  const int left = clampedRound(std::floor(minX - margin), 0.0, w);
  const int top = clampedRound(std::floor(minY - margin), 0.0, h);
  const int right = clampedRound(std::ceil(maxX + margin) + 1.0, 0.0, w);
  const int bottom = clampedRound(std::ceil(maxY + margin) + 1.0, 0.0, h);
  const cv::Rect box(left, top, std::max(0, right - left), std::max(0, bottom - top));
  if (box.width < 3 || box.height < 3) return EdgeLevelReading{};  // off the frame
  const cv::Mat source(frame.height, frame.width, CV_8U, const_cast<std::uint8_t*>(frame.pixels),
                       static_cast<std::size_t>(frame.strideBytes));
  cv::Mat median, smooth;
  cv::medianBlur(source(box), median, 3);
  median.convertTo(smooth, CV_32F);
  cv::GaussianBlur(smooth, smooth, cv::Size(0, 0), 1.0);
  const auto sampleMm = [&](Vec2 mm) {
    const Vec2 px = plane->toPixel(mm);
    return static_cast<double>(detail::sampleBilinear(
        std::span<const float>(smooth.ptr<float>(), smooth.step1() * smooth.rows), smooth.cols,
        smooth.rows, static_cast<int>(smooth.step1()), px.x - box.x, px.y - box.y));
  };

  // The dark level: the mean gray inside the region, eroded by kInsideMarginMm (not eroded
  // where that leaves nothing).
  cv::Mat inside = cv::Mat::zeros(box.size(), CV_8U);
  std::vector<std::vector<cv::Point>> rings(loops.size());
  for (std::size_t i = 0; i < loops.size(); ++i) {
    for (const Vec2& q : loops[i].points) {
      // Points off the box are clamped to just outside it: the mask is read inside the box.
      const Vec2 px = plane->toPixel(q);
      rings[i].emplace_back(clampedRound(px.x - box.x, -1.0, box.width + 1.0),
                            clampedRound(px.y - box.y, -1.0, box.height + 1.0));
    }
  }
  cv::fillPoly(inside, rings, cv::Scalar(255));  // even-odd: holes stay empty
  const int erodeX = clampedRound(kInsideMarginMm / plane->colMm, 0.0, kMaxErodePx);
  const int erodeY = clampedRound(kInsideMarginMm / plane->rowMm, 0.0, kMaxErodePx);
  const int erodePx = std::max(erodeX, erodeY);
  cv::Mat eroded;
  if (erodePx > 0) {
    cv::erode(
        inside, eroded,
        cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * erodeX + 1, 2 * erodeY + 1)));
  }
  const cv::Mat& core = erodePx > 0 && cv::countNonZero(eroded) > 0 ? eroded : inside;
  if (cv::countNonZero(core) == 0) return EdgeLevelReading{};
  const double darkGray = cv::mean(smooth, core)[0];

  // Each point's offset.
  const double dbPerGray = options.rangeDb / 255.0;
  const auto toPower = [&](double gray) { return std::pow(10.0, 0.1 * dbPerGray * gray); };
  const int firstPeak = static_cast<int>(std::lround((kProfileMm - kPeakInsideMm) / kStepMm));
  const int lastPeak = static_cast<int>(std::lround((kProfileMm + kPeakReachMm) / kStepMm));
  const int outsideFrom = static_cast<int>(std::lround((kProfileMm + 0.5) / kStepMm));
  const int plateauFrom = static_cast<int>(std::lround((kProfileMm + kPlateauFromMm) / kStepMm));
  std::vector<double> offsets, rims;
  double outsideSum = 0.0;
  std::size_t outsideCount = 0;
  std::vector<Profile> profiles;
  std::vector<double> arc;
  for (const NestedContour& loop : loops) {
    const std::vector<Vec2>& p = loop.points;
    const std::size_t n = p.size();
    profiles.resize(n);
    arc.assign(n + 1, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2 tangent = p[(i + 1) % n] - p[(i + n - 1) % n];
      const double len = length(tangent);
      const Vec2 normal = len > 0.0 ? Vec2{tangent.y / len, -tangent.x / len} : Vec2{0.0, 0.0};
      for (int q = 0; q < kProfileSamples; ++q)
        profiles[i][static_cast<std::size_t>(q)] =
            sampleMm(p[i] + normal * (-kProfileMm + kStepMm * q));
      for (int q = outsideFrom; q < kProfileSamples; ++q) {
        outsideSum += profiles[i][static_cast<std::size_t>(q)];
        ++outsideCount;
      }
      arc[i + 1] = arc[i] + length(p[(i + 1) % n] - p[i]);
    }
    const double perimeter = arc[n];
    if (!(perimeter > 0.0)) continue;
    const auto apart = [&](std::size_t a, std::size_t b) {
      const double d = std::abs(arc[a] - arc[b]);
      return std::min(d, perimeter - d);
    };
    for (std::size_t i = 0; i < n; ++i) {
      // The profiles of the points within kSectorMm of arc either side, averaged.
      Profile mean = profiles[i];
      int count = 1;
      const auto add = [&](std::size_t j) {
        for (std::size_t q = 0; q < mean.size(); ++q) mean[q] += profiles[j][q];
        ++count;
      };
      std::size_t ahead = 1, behind = 1;
      for (; ahead < n && apart(i, (i + ahead) % n) <= kSectorMm; ++ahead) add((i + ahead) % n);
      for (; behind + ahead <= n && apart(i, (i + n - behind) % n) <= kSectorMm; ++behind)
        add((i + n - behind) % n);
      for (double& v : mean) v /= count;
      std::size_t peak = static_cast<std::size_t>(firstPeak);
      for (auto q = static_cast<std::size_t>(firstPeak); q <= static_cast<std::size_t>(lastPeak);
           ++q)
        if (mean[q] > mean[peak]) peak = q;
      const double bright = mean[peak];
      if (!(bright - darkGray >= options.minStepGray)) continue;  // no step here
      const double level =
          10.0 * std::log10(0.5 * (toPower(darkGray) + toPower(bright))) / dbPerGray;
      std::size_t q = peak;
      while (q > 0 && mean[q] >= level) --q;
      if (mean[q] >= level) continue;  // no crossing within kProfileMm inside: no vote
      const double below = mean[q], above = mean[q + 1];
      const double at =
          static_cast<double>(q) +
          (above > below ? std::clamp((level - below) / (above - below), 0.0, 1.0) : 0.0);
      offsets.push_back(std::clamp(-kProfileMm + kStepMm * at, -kMaxShiftMm, kMaxShiftMm));
      double plateau = 0.0;
      for (int r = plateauFrom; r < kProfileSamples; ++r)
        plateau += mean[static_cast<std::size_t>(r)];
      plateau /= static_cast<double>(kProfileSamples - plateauFrom);
      rims.push_back((bright - plateau) * dbPerGray);
    }
  }
  // A target brighter than its surroundings is not this rule's: left alone.
  if (offsets.empty() || outsideCount == 0 ||
      darkGray >= outsideSum / static_cast<double>(outsideCount))
    return EdgeLevelReading{};
  EdgeLevelReading reading;
  reading.votes = offsets.size();
  reading.distanceMm = detail::upperMedian(offsets);
  reading.rimDb = detail::upperMedian(rims);
  return reading;
}

double offsetSliceRegion(SliceContours& slice, double distanceMm, double minAreaMm2) {
  if (!std::isfinite(distanceMm) || std::abs(distanceMm) < 1e-4 || slice.contours.empty())
    return 0.0;
  auto nested = nestContours(slice, "edge level");
  if (!nested) return 0.0;
  std::size_t outerLoops = 0;
  cl::Paths paths;
  for (const NestedContour& c : *nested) {
    outerLoops += isHole(c) ? 0 : 1;
    paths.push_back(detail::toClipperPath(c.points));
  }
  // The region offset by that distance, made strictly simple.
  const cl::Paths simple = detail::strictlySimpleUnion(
      detail::offsetClosed(paths, distanceMm * detail::kClipperUnitsPerMm,
                           kArcToleranceMm * detail::kClipperUnitsPerMm));
  std::vector<Polygon> out;
  std::size_t outerOut = 0;
  for (const cl::Path& path : simple) {
    Polygon p = detail::fromClipperPath(path);
    const double area = p.points.size() < 3 ? 0.0 : signedArea(p.points);
    if (area == 0.0 || !(std::abs(area) >= minAreaMm2)) continue;
    outerOut += area > 0.0 ? 1 : 0;
    out.push_back(std::move(p));
  }
  // An inward shift that would take a whole part away leaves the slice alone (a small part
  // whose own boundary may be right; a merge of parts outwards is kept).
  if (out.empty() || (distanceMm < 0.0 && outerOut < outerLoops)) return 0.0;
  slice.contours = std::move(out);
  return distanceMm;
}

Expected<double> placeAtEdgeLevel(ImageView frame, const Mat4& pose, SliceContours& slice,
                                  const EdgeLevelOptions& options) {
  auto reading = readEdgeLevel(frame, pose, slice, options);
  if (!reading) return std::unexpected(reading.error());
  return offsetSliceRegion(slice, reading->distanceMm, options.minAreaMm2);
}

}  // namespace contessa::recon
