// Test helper: two contour stacks (a segmentation and its ground truth) compared through the
// surfaces the surface builder makes of them.
#pragma once

#include "recon/geometry.hpp"

namespace contessa::test {

/// The Hausdorff distance (mm, surfaces sampled at 0.3 mm) between the surfaces built from
/// `got` and `truth` (recon::reconstruct, default options), and got's volume over truth's.
struct StackSurfaceScore {
  double hausdorffMm = 0.0;
  double volumeRatio = 0.0;
};

/// Builds both stacks (their slices must hold contours) and compares the surfaces; REQUIREs
/// that both build.
StackSurfaceScore compareStackSurfaces(const recon::ContourStack& got,
                                       const recon::ContourStack& truth);

}  // namespace contessa::test
