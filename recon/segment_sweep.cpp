// SweepSegmenter: a sweep's frames through a Segmenter, and the backward walk over the frames
// just before the target was first found (segment_sweep.hpp).
//
// Why: a sweep starts at an organ's tip, whose first sections are the hardest to seed on (a
// few millimetres across, beside a shadow darker than the organ). When the first frame gives
// nothing, the seed is tried again on the next; the section missed is lost from the surface
// (its volume, and the cap is one slice short). Once two frames have been tracked after the
// first one found, the frames before it are segmented again as tracked frames whose prior is
// the next slice (and the one beyond, for the shape prior's trend, which then extrapolates
// towards the tip). Measured (contessa_bench_acquire, phantom speckle draws 5-10, against the
// same code without the walk): branching tube Dice 0.788 -> 0.826 and Hausdorff 2.67 -> 2.19
// mm at default settings, 0.848 -> 0.886 and 1.74 -> 1.64 mm noisy; the torus's found draws
// 0.84-0.86 -> 0.88-0.89 Dice; the prostate, whose first frame is always found, unchanged.
// Measured and not kept: segmenting the seeded first slice itself again the same way (better
// on draws 5-10, but prostate Hausdorff 1.25 -> 1.55 mm on the unseen draws 11-16 at default
// settings).
#include "recon/segment_sweep.hpp"

#include <algorithm>
#include <cstdint>
#include <iterator>
#include <span>
#include <utility>

namespace contessa::recon {

SweepSegmenter::SweepSegmenter(Segmenter segmenter) : segmenter_(std::move(segmenter)) {}

Expected<void> SweepSegmenter::next(ImageView image, const Mat4& pose, SliceContours& slice,
                                    std::vector<SliceContours>& earlier) {
  earlier.clear();
  if (auto r = segmenter_.segment(image, pose, slice); !r) return r;
  const bool canWalk = !isWalked_ && segmenter_.options().mode == SegmentOptions::Mode::Ultrasound;
  if (!canWalk) return {};
  if (slice.contours.empty()) {
    if (first_.empty()) {
      // Before anything was found: keep the latest frames (copied: `image` is borrowed; the
      // oldest kept frame's buffer is reused).
      KeptFrame kept;
      if (before_.size() == kLookBackFrames) {
        kept = std::move(before_.front());
        before_.pop_front();
      }
      kept.pose = pose;
      kept.image.width = image.width;
      kept.image.height = image.height;
      kept.image.pixels.resize(static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height));
      for (int row = 0; row < image.height; ++row) {
        const std::uint8_t* src = image.pixels + static_cast<std::size_t>(row) * static_cast<std::size_t>(image.strideBytes);
        std::copy(src, src + image.width, kept.image.pixels.begin() + static_cast<std::ptrdiff_t>(row) * image.width);
      }
      before_.push_back(std::move(kept));
    } else {
      isWalked_ = true;  // the target was found and lost again before two slices followed
      before_.clear();
      first_.clear();
      firstTracked_.clear();
    }
    return {};
  }
  if (first_.size() < 2) {  // the walk needs the first two slices as priors and a third tracked
    first_.push_back(slice);
    const std::span<const Polygon> tracked = segmenter_.trackedContours();
    firstTracked_.emplace_back(tracked.begin(), tracked.end());
    return {};
  }
  // The walk: nearest frame first, each with the two slices after it as its prior.
  isWalked_ = true;
  for (auto it = before_.rbegin(); it != before_.rend(); ++it) {
    SliceContours back;
    if (auto r = segmenter_.segmentWithPrior(it->image.view(), it->pose, firstTracked_[0], firstTracked_[1], back);
        !r || back.contours.empty()) {
      break;
    }
    first_.insert(first_.begin(), std::move(back));
    const std::span<const Polygon> tracked = segmenter_.trackedContours();
    firstTracked_.emplace(firstTracked_.begin(), tracked.begin(), tracked.end());
  }
  earlier.assign(std::make_move_iterator(first_.begin()), std::make_move_iterator(first_.end() - 2));
  before_.clear();
  first_.clear();
  firstTracked_.clear();
  return {};
}

}  // namespace contessa::recon
