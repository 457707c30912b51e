// contessa::recon — a sweep segmented frame by frame, with its first slices revised backwards
// once later ones are known (SweepSegmenter). Used by `contessa segment` and the acquisition
// bench; the method and its measurements are in segment_sweep.cpp.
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

/// What SweepSegmenter::next() (or finish()) hands back besides the frame's own slice: at most
/// once per sweep, the sweep's first slices revised. Plain data.
struct SweepRevision {
  /// In frame order: the recovered frames just before the first slice with contours (up to
  /// kLookBackFrames), then the first `replaces` slices with contours, revised.
  std::vector<SliceContours> slices;
  /// How many of the slices with contours that next() returned before — the sweep's first
  /// ones, consecutive — `slices` replaces (kReviseFrames, fewer when the target or the sweep
  /// ended first): drop them and put `slices` in their place.
  std::size_t replaces = 0;
  void clear() {
    slices.clear();
    replaces = 0;
  }
};

/// A frame kept for segmenting it again (SweepSegmenter's walk, refineSweep): its pixels, owned,
/// and its pose. Plain data; an empty image (width 0) is a frame whose pixels were let go.
struct KeptFrame {
  GrayImage image;
  Mat4 pose;
};

/// Copies `image` (borrowed for the call: `height` rows of `width` valid bytes, `strideBytes`
/// apart, width and height >= 0) into `kept.image`, rows packed, reusing its buffer, and `pose`
/// into `kept.pose`. Allocates only to grow the buffer. Reentrant.
void keepFrame(ImageView image, const Mat4& pose, KeptFrame& kept);

/// Puts `revision` in place in `perFrame`, one slice per frame so far in frame order (empty
/// slices for frames without contours): its slices overwrite those from the first frames before
/// the first slice with contours on. False, with `perFrame` unchanged, when it does not fit
/// (fewer empty frames before that slice than recovered ones, or fewer slices after it than it
/// replaces); an empty revision fits anywhere. O(frames).
bool placeRevision(const SweepRevision& revision, std::vector<SliceContours>& perFrame);

/// Segments a sweep's frames in order through a Segmenter (Ultrasound: each slice the prior of
/// the next) and revises the sweep's start, where an organ's tip is hardest to seed on: once
/// the first slice with contours has kReviseFrames + 1 more after it, the first kReviseFrames
/// slices are segmented again backwards, the latest first, each as a tracked frame whose prior
/// is the two slices after it as tracked (Segmenter::segmentWithPrior and trackedContours; a
/// frame that then gives nothing keeps its first result), the seeded first slice as the part
/// both of its results share; then the up to kLookBackFrames frames before it, nearest first,
/// the same way, the first that gives nothing ending the walk. This happens once per sweep. A
/// target that ends or is lost (Segmenter::Phase::Ended, Lost) or a sweep that ends (finish())
/// before that, with at least three slices found, walks over what it has: all but its last two
/// slices revised; a lost target found again later is not walked. A false start (lost again
/// within three slices) cancels the walk.
///
/// Thread rules: one thread at a time (as Segmenter). Move-only. Memory: copies of at most
/// kLookBackFrames + kReviseFrames + 2 frames until the walk (their buffers reused frame after
/// frame while nothing is found); none after it.
class SweepSegmenter {
 public:
  static constexpr std::size_t kLookBackFrames = 2;
  static constexpr std::size_t kReviseFrames = 4;

  /// Takes over `segmenter` (its options decide the mode; Threshold sweeps are never revised).
  explicit SweepSegmenter(Segmenter segmenter);

  /// Segments one frame (`image` borrowed for the call; `pose` as Segmenter::segment).
  /// `slice` gets this frame's result (possibly no contours). `revision` is cleared and, at
  /// most once per sweep, gets the revised start of the sweep (SweepRevision). Errors as
  /// Segmenter::segment; the walk's own errors end it, keeping what it revised so far.
  [[nodiscard]] Expected<void> next(ImageView image, const Mat4& pose, SliceContours& slice,
                                    SweepRevision& revision);

  /// After the sweep's last frame: `revision` is cleared and, when the walk has not happened
  /// and at least three slices were found, gets the walk over them (as next() does). Later
  /// calls give nothing.
  void finish(SweepRevision& revision);

  /// The segmenter (its phase, options).
  [[nodiscard]] const Segmenter& segmenter() const { return segmenter_; }
  /// The segmenter itself, for segmenting the sweep's frames again after finish()
  /// (refineSweep: Segmenter::segmentWithPrior leaves its tracking state as it was). Valid while
  /// this SweepSegmenter lives. Before finish(), calling its segment(), segmentWithPrior() or
  /// reset() breaks the sweep's tracking and walk.
  [[nodiscard]] Segmenter& segmenter() { return segmenter_; }

 private:
  void walk(std::size_t revised, SweepRevision& revision);  // the first `revised` slices
  void clearKept();

  Segmenter segmenter_;
  std::deque<KeptFrame> before_;        // the latest frames without contours, before any slice
  std::vector<KeptFrame> firstFrames_;  // the first frames with contours, until the walk
  std::vector<SliceContours> first_;    // ... their slices
  std::vector<std::vector<Polygon>> firstTracked_;  // ... as tracked (their priors in the walk)
  bool isWalked_ = false;                           // the walk happened (or cannot any more)
};

}  // namespace contessa::recon
