// SweepSegmenter: a sweep's frames through a Segmenter, and the backward walk over its first
// slices and the frames just before them (segment_sweep.hpp).
//
// Why: a sweep starts at an organ's tip, whose first sections are the hardest to segment. The
// seeded first slice has no prior but its seed's star (beside a shadow as dark as the organ,
// its star may take some of it: a spike down the beam); the next few frames may search freely
// from each part's centroid (a first prior at a tip is small) and so have no shape prior
// either; under the phantom's baseband image model bright speckle just inside the gland's
// bottom bit notches 2-4 mm deep into them. Once the sweep has gone on, each of these frames
// can be segmented again as a tracked frame with the two slices after it as its prior: the
// band, the shape prior and the trend then extrapolate towards the tip. The seeded slice keeps
// only what both of its results share: its seed's star guards against the shadow below a tip
// that tracking does not (the lying torus's flat first section, draw 7, took the shadow when
// revised alone: 1.37 -> 3.29 mm), and the revised one cuts the seed's spike.
// When the first frames give nothing at all (a tip too small to seed on), the seed is tried
// again on the next, and the frames missed are recovered by the same walk going on past the
// first slice (the first frame that still gives nothing ends it).
// Measured (scratch harness of contessa_bench_acquire's sweeps, median surface Hausdorff over
// draws 5-10, against the recovery of the missed frames alone; README "Revising the sweep's
// first slices"): baseband prostate 1.51 -> 1.21 mm, lower contrast 2.92 -> 1.76; coarse-PSF
// prostate 2.33 -> 1.51; ten unseen draws, lower-contrast prostate 1.79 -> 1.23 and torus 1.87
// -> 1.46 (a lost draw recovered). Not kept: the seeded slice revised alone (torus draw 7:
// 1.37 -> 3.29 mm) or left as it was (baseband prostate only 1.51 -> 1.29).
#include "recon/segment_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <span>
#include <utility>

#include "recon/detail/clipper_paths.hpp"

namespace contessa::recon {

namespace {

namespace cl = ClipperLib;

// The region inside both `a` and `b` — each a Segmenter result: loops in any orientation that
// neither cross nor touch, a loop inside another a hole (even-odd) — as loops enclosing at
// least minAreaMm2 (mm²): outer boundaries counter-clockwise, holes clockwise; empty when they
// share none or a coordinate is off Clipper's grid.
std::vector<Polygon> sharedRegion(std::span<const Polygon> a, std::span<const Polygon> b,
                                  double minAreaMm2) {
  cl::Clipper clipper;
  clipper.StrictlySimple(true);
  const auto add = [&](std::span<const Polygon> loops, cl::PolyType type) {
    for (const Polygon& loop : loops) {
      const std::optional<detail::GridContour> g = detail::toGridContour(loop.points);
      if (!g) return false;
      clipper.AddPath(g->path, type, true);
    }
    return true;
  };
  std::vector<Polygon> out;
  if (!add(a, cl::ptSubject) || !add(b, cl::ptClip)) return out;
  cl::Paths solution;
  if (!clipper.Execute(cl::ctIntersection, solution, cl::pftEvenOdd, cl::pftEvenOdd)) return out;
  for (const cl::Path& ring : solution) {
    if (!(std::abs(cl::Area(ring)) * detail::kClipperMm2PerUnit2 >= std::max(minAreaMm2, 1e-9)))
      continue;
    out.push_back(detail::fromClipperPath(ring));
  }
  return out;
}

}  // namespace

void keepFrame(ImageView image, const Mat4& pose, KeptFrame& kept) {
  kept.pose = pose;
  kept.image.width = image.width;
  kept.image.height = image.height;
  kept.image.pixels.resize(static_cast<std::size_t>(image.width) *
                           static_cast<std::size_t>(image.height));
  for (int row = 0; row < image.height; ++row) {
    const std::uint8_t* src =
        image.pixels + static_cast<std::size_t>(row) * static_cast<std::size_t>(image.strideBytes);
    std::copy(src, src + image.width,
              kept.image.pixels.begin() + static_cast<std::ptrdiff_t>(row) * image.width);
  }
}

bool placeRevision(const SweepRevision& revision, std::vector<SliceContours>& perFrame) {
  if (revision.slices.empty()) return true;
  const auto first = std::find_if(perFrame.begin(), perFrame.end(),
                                  [](const SliceContours& c) { return !c.contours.empty(); });
  const std::size_t recovered =
      revision.slices.size() - std::min(revision.replaces, revision.slices.size());
  if (static_cast<std::size_t>(first - perFrame.begin()) < recovered ||
      static_cast<std::size_t>(perFrame.end() - first) < revision.replaces) {
    return false;
  }
  std::copy(revision.slices.begin(), revision.slices.end(),
            first - static_cast<std::ptrdiff_t>(recovered));
  return true;
}

SweepSegmenter::SweepSegmenter(Segmenter segmenter) : segmenter_(std::move(segmenter)) {}

Expected<void> SweepSegmenter::next(ImageView image, const Mat4& pose, SliceContours& slice,
                                    SweepRevision& revision) {
  revision.clear();
  if (auto r = segmenter_.segment(image, pose, slice); !r) return r;
  const bool canWalk = !isWalked_ && segmenter_.options().mode == SegmentOptions::Mode::Ultrasound;
  if (!canWalk) return {};
  if (slice.contours.empty()) {
    if (first_.empty()) {
      // Before anything was found: keep the latest frames (the oldest one's buffer reused).
      KeptFrame kept;
      if (before_.size() == kLookBackFrames) {
        kept = std::move(before_.front());
        before_.pop_front();
      }
      keepFrame(image, pose, kept);
      before_.push_back(std::move(kept));
    } else {
      // The target was found and lost again before the walk: a target that ended walks over
      // what it has; a false start does not walk.
      isWalked_ = true;
      const Segmenter::Phase phase = segmenter_.phase();
      if (first_.size() >= 3 &&
          (phase == Segmenter::Phase::Ended || phase == Segmenter::Phase::Lost))
        walk(first_.size() - 2, revision);
      clearKept();
    }
    return {};
  }
  // The walk needs each revised slice's next two slices as its priors.
  firstFrames_.emplace_back();
  keepFrame(image, pose, firstFrames_.back());
  first_.push_back(slice);
  const std::span<const Polygon> tracked = segmenter_.trackedContours();
  firstTracked_.emplace_back(tracked.begin(), tracked.end());
  if (first_.size() < kReviseFrames + 2) return {};
  isWalked_ = true;
  walk(kReviseFrames, revision);
  clearKept();
  return {};
}

void SweepSegmenter::finish(SweepRevision& revision) {
  revision.clear();
  if (!isWalked_ && first_.size() >= 3 && segmenter_.phase() == Segmenter::Phase::Tracking) {
    walk(std::min(kReviseFrames, first_.size() - 2), revision);
  }
  isWalked_ = true;
  clearKept();
}

void SweepSegmenter::clearKept() {
  before_.clear();
  firstFrames_.clear();
  first_.clear();
  firstTracked_.clear();
}

void SweepSegmenter::walk(std::size_t revised, SweepRevision& revision) {
  // The first slices, the latest first, each with the two after it (as revised) as its prior.
  bool isOk = true;
  for (std::size_t j = revised; j-- > 0;) {
    SliceContours back;
    if (!segmenter_.segmentWithPrior(firstFrames_[j].image.view(), firstFrames_[j].pose,
                                     firstTracked_[j + 1], firstTracked_[j + 2], back)) {
      isOk = false;  // keep what was revised so far
      break;
    }
    if (back.contours.empty()) continue;  // this frame keeps its first result
    const std::span<const Polygon> tracked = segmenter_.trackedContours();
    firstTracked_[j].assign(tracked.begin(), tracked.end());
    if (j == 0) {  // the seeded slice: what both results share
      std::vector<Polygon> shared =
          sharedRegion(first_[0].contours, back.contours, segmenter_.options().minAreaMm2);
      if (!shared.empty()) first_[0].contours = std::move(shared);
    } else {
      first_[j] = std::move(back);
    }
  }
  // The frames before the first slice, nearest first; the first that gives nothing ends it.
  std::vector<SliceContours> recovered;
  for (auto it = before_.rbegin(); it != before_.rend() && isOk; ++it) {
    SliceContours back;
    if (!segmenter_.segmentWithPrior(it->image.view(), it->pose, firstTracked_[0], firstTracked_[1],
                                     back) ||
        back.contours.empty()) {
      break;
    }
    recovered.push_back(std::move(back));
    const std::span<const Polygon> tracked = segmenter_.trackedContours();
    firstTracked_.emplace(firstTracked_.begin(), tracked.begin(), tracked.end());
  }
  revision.slices.assign(std::make_move_iterator(recovered.rbegin()),
                         std::make_move_iterator(recovered.rend()));
  revision.slices.insert(
      revision.slices.end(), std::make_move_iterator(first_.begin()),
      std::make_move_iterator(first_.begin() + static_cast<std::ptrdiff_t>(revised)));
  revision.replaces = revised;
}

}  // namespace contessa::recon
