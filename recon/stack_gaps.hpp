// contessa::recon — where a segmented sweep or a contour stack has a gap: frames without
// contours between frames with them (a target lost mid-sweep), and slices much further apart
// than the stack's usual spacing (slices missing). Both are what a surface then bridges by
// interpolation alone; `contessa segment` and `contessa recon` warn about them.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "recon/geometry.hpp"

namespace contessa::recon {

/// A run of consecutive entries, first..last inclusive (indices into the span given).
struct IndexRun {
  std::size_t first = 0;
  std::size_t last = 0;
  friend constexpr bool operator==(const IndexRun&, const IndexRun&) = default;
};

/// The runs of slices without contours that have a slice with contours both before and after
/// them (in span order: a sweep's frame order), first run first. Empty slices before the first
/// slice with contours or after the last (the sweep starting or ending beside the target) are
/// not gaps; no slice with contours gives none. Pure; allocates only the result. O(n).
[[nodiscard]] std::vector<IndexRun> emptyRunsWithin(std::span<const SliceContours> slices);

/// A step between consecutive slices of a stack that is much wider than its usual spacing.
/// Plain data.
struct SpacingGap {
  std::size_t lower = 0;   ///< index of the slice below the gap; the one above is lower + 1
  double gapMm = 0.0;      ///< z of the slice above minus z of the slice below, mm
  double typicalMm = 0.0;  ///< the stack's typical spacing (see spacingGaps), mm
  friend constexpr bool operator==(const SpacingGap&, const SpacingGap&) = default;
};

/// The steps between consecutive slices of `stack` (sorted by increasing z, as ContourStack
/// is; empty slices count like any other) at least `factor` times the stack's typical
/// spacing: the lower median of all its steps (so one step twice the other of three slices
/// counts). Fewer than three slices, a factor that is not finite or under 1, or a typical
/// spacing that is not positive give none. With the default factor, a stack missing one slice
/// of an even spacing shows the gap there (2 times) while a free-hand sweep's uneven steps
/// (up to 1.75 times) do not. Units mm. Pure; allocates only the result. O(n log n).
[[nodiscard]] std::vector<SpacingGap> spacingGaps(const ContourStack& stack, double factor = 1.75);

}  // namespace contessa::recon
