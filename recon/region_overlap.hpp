// contessa::recon — how well two slices' regions agree: areas, intersection, Dice, and the
// boundary distances between them (segmentation against ground truth).
#pragma once

#include "recon/geometry.hpp"

namespace contessa::recon {

/// Agreement of two slices' regions (each the even-odd fill of its contours, so holes are
/// empty), mm and mm². Plain data.
struct RegionOverlap {
  double areaAMm2 = 0.0;
  double areaBMm2 = 0.0;
  double intersectionMm2 = 0.0;
  double dice = 1.0;  ///< 2|A∩B| / (|A| + |B|); 1 when both are empty
  double meanBoundaryMm =
      0.0;  ///< mean distance from each boundary point to the other boundary (both ways)
  double maxBoundaryMm =
      0.0;  ///< the largest such distance (symmetric Hausdorff of the boundaries)
};

/// Overlap of the regions of `a` and `b` (z ignored), by exact polygon clipping (Clipper,
/// 0.1 µm grid). Boundary distances sample both boundaries every `boundaryStepMm` (> 0) and
/// are +infinity when exactly one side has no contour. Reentrant. Cannot fail (contours with
/// coordinates beyond kMaxAbsCoordinateMm or fewer than 3 points are ignored).
[[nodiscard]] RegionOverlap regionOverlap(const SliceContours& a, const SliceContours& b,
                                          double boundaryStepMm = 0.1);

}  // namespace contessa::recon
