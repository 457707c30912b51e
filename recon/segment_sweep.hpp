// contessa::recon — a sweep segmented frame by frame, with the frames just before the target
// was first found segmented again backwards (SweepSegmenter). Used by `contessa segment` and
// the acquisition bench; the method and its measurements are in segment_sweep.cpp.
#pragma once

#include <cstddef>
#include <deque>
#include <vector>

#include "platform/error.hpp"
#include "platform/image_view.hpp"
#include "platform/mat4.hpp"
#include "recon/geometry.hpp"
#include "recon/segment.hpp"
#include "recon/segment_image.hpp"

namespace contessa::recon {

/// Segments a sweep's frames in order through a Segmenter (Ultrasound: each slice the prior of
/// the next) and recovers the frames just before the target was first found — an organ's tip
/// too small or too faint to seed on: once the first slice with contours has two more after
/// it, the up to kLookBackFrames frames right before it are segmented again, nearest first,
/// each with the next two slices, as tracked, as its prior (Segmenter::segmentWithPrior and
/// trackedContours); the first that gives nothing ends the walk. This happens once per sweep.
///
/// Thread rules: one thread at a time (as Segmenter). Move-only. Memory: copies of at most
/// kLookBackFrames frames while nothing has been found (their buffers reused frame after
/// frame); none once the walk is done.
class SweepSegmenter {
 public:
  static constexpr std::size_t kLookBackFrames = 2;

  /// Takes over `segmenter` (its options decide the mode; Threshold sweeps are never revised).
  explicit SweepSegmenter(Segmenter segmenter);

  /// Segments one frame (`image` borrowed for the call; `pose` as Segmenter::segment).
  /// `slice` gets this frame's result (possibly no contours). `earlier` is cleared and, at
  /// most once per sweep, gets the recovered slices of frames before the first slice with
  /// contours, in frame order (so they go before every slice returned so far). Errors as
  /// Segmenter::segment; the recovery's own errors only end the walk.
  [[nodiscard]] Expected<void> next(ImageView image, const Mat4& pose, SliceContours& slice,
                                    std::vector<SliceContours>& earlier);

  /// The segmenter (its phase, options).
  [[nodiscard]] const Segmenter& segmenter() const { return segmenter_; }

 private:
  struct KeptFrame {
    GrayImage image;
    Mat4 pose;
  };
  Segmenter segmenter_;
  std::deque<KeptFrame> before_;        // the latest frames without contours, before any slice
  std::vector<SliceContours> first_;    // the first two slices with contours, until the walk
  std::vector<std::vector<Polygon>> firstTracked_;  // ... as tracked (their priors in the walk)
  bool isWalked_ = false;               // the backward walk happened (or cannot any more)
};

}  // namespace contessa::recon
