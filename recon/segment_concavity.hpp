// contessa::recon — shallow concavities of segmented sections filled (fillShallowConcavities):
// the last step of a segmented sweep's second pass (refineSweep). The rule and its
// measurements are in segment_concavity.cpp.
#pragma once

#include <span>

#include "recon/geometry.hpp"

namespace contessa::recon {

/// Replaces each outer contour of every slice whose convex hull's area exceeds its own by at
/// most `maxHullExcess` of it (0.05: 5%) by that hull: each run of the contour between two
/// neighbouring hull vertices that leaves the hull becomes the straight chord between them,
/// resampled at the contour's median edge length; the contour's other points (and runs lying
/// on a hull edge) are kept. Left as they are: contours that hold another contour of the
/// slice or lie inside one (holes, islands, and the parts around them), contours whose hull
/// would reach another contour of the slice (a point of it inside, or a chord meeting one of
/// its edges, touching included), contours whose result would cross itself (one touching
/// itself), and contours with fewer than three points or no finite area. Orientation and z are
/// kept. `maxHullExcess` <= 0 (or NaN) changes nothing.
///
/// Units mm. `slices` is modified in place and borrowed for the call. Reentrant; allocates
/// (not for a real-time thread). Cannot fail. Cost O(n log n) a contour plus O(n m) for the
/// checks against the slice's other contours.
void fillShallowConcavities(std::span<SliceContours> slices, double maxHullExcess);

}  // namespace contessa::recon
