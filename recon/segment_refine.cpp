// refineSweep (segment_refine.hpp): a second pass over a segmented sweep.
//
// Why: the segmentation tracks a target frame by frame, each frame's result the next one's
// prior, so an error made on one frame — a bite where bright speckle inside the target stays
// above the threshold, a spur left in the gap where a part split, a corner creeping into the
// acoustic shadow — is carried on by the band and the shape prior over the frames after it.
// The median across slices takes out what lasts one or two frames, but an error carried over
// three or more stays. Segmenting each frame again with the filtered slice as its prior — a
// shape its neighbours on both sides agree on, and the same shape as the frame before, so the
// shape prior's trend is nil and every radius is held within trendBandMm of it — lets the image
// decide the boundary afresh near a prior that no longer carries the error; the second median
// then takes out what the new pass got wrong on a frame or two.
// The sweep's first and last slices keep their filtered slices: the median does not filter
// them (no neighbour on one side), and segmented again around themselves they came out worse
// (the lying torus at lower contrast, draw 5: the last section 1.69 -> 2.61 mm).
//
// Measured (scratch harness of contessa_bench_acquire's sweeps: 24 frames 352x288 at 0.2 mm;
// median surface Hausdorff over draws 5-10, then over the ten unseen draws 1-4 and 11-16;
// without -> with this pass, same segmentations; README "Measured"): branching tube, default
// 1.33 / 1.35 -> 1.08 / 1.22 mm, lower contrast 1.59 / 1.41 -> 1.36 / 1.42, baseband model
// 1.53 / 1.22 -> 1.07 / 1.30, baseband lower contrast 1.69 / 2.23 -> 1.33 / 1.57; lying torus
// default 1.32 / 1.25 -> 1.18 / 1.16, baseband 1.52 / 1.63 -> 1.48 / 1.47, coarse PSF 2.84 /
// 2.09 -> 2.03 / 1.90; prostate default 0.83 / 0.87 -> 0.88 / 1.00, lower contrast 1.00 / 1.05
// -> 1.27 / 1.25 (the one shape it costs: its sections were already held close), baseband
// 1.15 / 1.09 -> 1.18 / 1.10.
// Tried, not kept: a second pass of this (torus 1.18 -> 1.54 mm); no median after it (tube
// 1.68); a trend-free prior (no frame before it: torus 1.66); the first and last slices
// refined too (torus lower contrast 1.61 -> 2.09); a band of 0.75 or 0.5 trendBandMm on the
// slices whose median had its whole window (prostate lower contrast 1.27 -> 1.08 / 1.01, but
// the noisy prostate 1.45 -> 1.52 and the baseband torus's unseen draws 1.47 -> 1.52); the sweep
// tracked backwards from its last slice, and its result voting with the forward one in the median
// (tube 1.37 mm, but torus default 1.32 -> 1.51 and prostate lower contrast 1.00 -> 1.35: two
// results that disagree for several frames leave no majority, and the one that bit into the target
// won as often as not).
#include "recon/segment_refine.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "recon/detail/median.hpp"
#include "recon/segment_concavity.hpp"

namespace contessa::recon {

EdgeLevelOptions edgeLevelOptionsOf(const SegmentOptions& o) {
  return EdgeLevelOptions{.rangeDb = o.edgeLevelRangeDb,
                          .maxTiltDeg = o.maxTiltDeg,
                          .minAreaMm2 = o.minAreaMm2,
                          .minStepGray = o.minContrast};
}

double edgeLevelWeight(double rimDb, double fullRimDb) {
  const double half = 0.5 * fullRimDb;
  if (!(half > 0.0) || !std::isfinite(half)) return 1.0;  // no gate (a subnormal one too)
  if (std::isnan(rimDb)) return 0.0;
  return std::clamp((rimDb - half) / half, 0.0, 1.0);
}

Expected<void> refineSweep(Segmenter& segmenter, std::span<const KeptFrame> frames,
                           std::span<SliceContours> slices, const SliceMedianOptions& median) {
  medianAcrossSlices(slices, median);
  if (frames.size() != slices.size()) {
    return fail(ErrorCode::BadInput, "refine sweep: " + std::to_string(frames.size()) +
                                         " frames for " + std::to_string(slices.size()) +
                                         " slices");
  }
  if (segmenter.options().mode != SegmentOptions::Mode::Ultrasound) return {};
  std::size_t first = slices.size(), last = 0;
  for (std::size_t k = 0; k < slices.size(); ++k) {
    if (slices[k].contours.empty()) continue;
    const GrayImage& image = frames[k].image;
    if (image.width <= 0 || image.height <= 0) {
      return fail(ErrorCode::BadInput,
                  "refine sweep: frame " + std::to_string(k) + " has contours but no pixels");
    }
    if (image.pixels.size() !=
        static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height)) {
      return fail(ErrorCode::BadInput, "refine sweep: frame " + std::to_string(k) + " holds " +
                                           std::to_string(image.pixels.size()) + " bytes for " +
                                           std::to_string(image.width) + " x " +
                                           std::to_string(image.height) + " pixels");
    }
    first = std::min(first, k);
    last = k;
  }
  if (first < last) {
    std::vector<SliceContours> refined(slices.size());
    for (std::size_t k = first + 1; k < last; ++k) {
      const std::vector<Polygon>& prior = slices[k].contours;
      if (prior.empty()) continue;
      if (auto r = segmenter.segmentWithPrior(frames[k].image.view(), frames[k].pose, prior, prior,
                                              refined[k]);
          !r) {
        return std::unexpected(r.error().withContext("refine sweep: frame " + std::to_string(k)));
      }
    }
    for (std::size_t k = first + 1; k < last; ++k) {
      if (!refined[k].contours.empty()) slices[k].contours = std::move(refined[k].contours);
    }
    medianAcrossSlices(slices, median);
  }
  fillShallowConcavities(slices, segmenter.options().concavityFillShare);
  const EdgeLevelOptions level = edgeLevelOptionsOf(segmenter.options());
  if (level.rangeDb > 0.0) {
    std::vector<EdgeLevelReading> readings(slices.size());
    std::vector<double> rims;
    for (std::size_t k = 0; k < slices.size(); ++k) {
      if (slices[k].contours.empty()) continue;
      auto r = readEdgeLevel(frames[k].image.view(), frames[k].pose, slices[k], level);
      if (!r)
        return std::unexpected(r.error().withContext("refine sweep: frame " + std::to_string(k)));
      readings[k] = *r;
      if (r->votes > 0) rims.push_back(r->rimDb);
    }
    if (rims.empty()) return {};
    const double weight =
        edgeLevelWeight(detail::upperMedian(rims), segmenter.options().edgeLevelRimDb);
    if (weight <= 0.0) return {};
    for (std::size_t k = 0; k < slices.size(); ++k) {
      if (readings[k].votes > 0)
        (void)offsetSliceRegion(slices[k], weight * readings[k].distanceMm, level.minAreaMm2);
    }
  }
  return {};
}

}  // namespace contessa::recon
