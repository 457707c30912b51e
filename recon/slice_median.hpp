// contessa::recon — a median across neighbouring slices of each part (with its branches):
// spurs and notches a segmentation leaves on one or two frames are taken out (`contessa
// segment`, the acquisition bench). The method and its measurements are in slice_median.cpp.
#pragma once

#include <cstddef>
#include <span>

#include "recon/geometry.hpp"

namespace contessa::recon {

/// Options of medianAcrossSlices. Plain data.
struct SliceMedianOptions {
  /// Slices on each side of a part's slice that take part (0: no filtering). The window
  /// shrinks where the part ends sooner on one side (a tip, the sweep's ends); a part without
  /// a neighbour on both sides is kept.
  std::size_t halfWindow = 2;
  /// Pieces of the median under this area are dropped (mm², >= 0).
  double minAreaMm2 = 2.0;
};

/// Replaces the contours of every slice of `slices` (in sweep order; slices without contours
/// are skipped over, so a frame where the target was lost joins its neighbours), group by
/// group, by their median region over up to 2 halfWindow + 1 slices: the points lying inside
/// the group's sections on more than half of those slices. A group starts from one contour
/// and takes in, slice by slice outwards and back, every contour overlapping one of its
/// sections on the neighbouring slice, until nothing changes within the window: a part that
/// splits or merges within the window brings its branches in, on this slice too (so two
/// parts about to merge are one group). Each slice's sections are first moved back along the
/// group's drift (the slope of a straight line fitted to each slice's area centroid against
/// its offset: a part that drifts sideways keeps its shape, an outlier's centroid hardly
/// counts). Every result is computed from the slices as given (not from slices already
/// filtered). z is kept.
///
/// A slice is left as it is when any of its contours lies inside another (holes, islands),
/// when two of its results would overlap or touch, or when a coordinate is beyond
/// kMaxAbsCoordinateMm; a part whose median comes out empty keeps its contour. Results are
/// simple polygons with counter-clockwise points (Clipper's strictly simple output on a 0.1 µm
/// grid), at least minAreaMm2 each.
///
/// Units mm. `slices` is modified in place and borrowed for the call. Reentrant; allocates
/// (not for a real-time thread: run it on the stack after the sweep, or on slice k once slice
/// k + halfWindow is in). Cannot fail.
void medianAcrossSlices(std::span<SliceContours> slices, const SliceMedianOptions& options = {});

}  // namespace contessa::recon
