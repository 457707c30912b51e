// contessa::recon — a dark target's sections placed where their boundary's gray profile
// crosses the edge level (placeAtEdgeLevel): the last step of a segmented sweep's second pass
// (refineSweep). The rule and its measurements are in segment_edge_level.cpp.
#pragma once

#include "platform/error.hpp"
#include "platform/image_view.hpp"
#include "platform/mat4.hpp"
#include "recon/geometry.hpp"

namespace contessa::recon {

/// What placeAtEdgeLevel needs to know besides the frame. Plain data.
struct EdgeLevelOptions {
  /// dB spanned by the gray ramp 0..255 (the scanner's dynamic range setting); <= 0: off.
  double rangeDb = 50.0;
  /// The pose's tolerated tilt (degrees; see framePlane).
  double maxTiltDeg = 0.0;
  /// Loops the shift leaves under this area (mm²) are dropped.
  double minAreaMm2 = 0.0;
  /// Least step (gray levels) from the inside's mean to a point's bright level for the point
  /// to count.
  double minStepGray = 12.0;
};

/// Moves the whole of `slice` — the sections of a target darker than its surroundings, found
/// on `frame` (borrowed for the call) with `pose` (pixel (col, row, 0) -> mm) — outwards (or
/// inwards) by one distance: the median over the boundary's points of where the frame's gray
/// profile across the boundary crosses the edge level, the log of the mean of the echo powers
/// inside and on the bright side (segment_edge_level.cpp). The region is offset as a whole
/// (round joins, then made strictly simple): loops that come within twice the distance merge,
/// none cross; outer loops come out counter-clockwise, holes clockwise; z is kept. Left as it
/// is (returns 0): an empty slice, options.rangeDb <= 0, a slice whose inside reads brighter
/// than its surroundings, one without a step of options.minStepGray on any point,
/// and one a contour of which has a coordinate off Clipper's grid. Returns the distance (mm,
/// > 0 outwards, at most 1 either way).
///
/// Errors (slice unchanged): BadInput for a frame without pixels or a stride under its width,
/// and for a pose framePlane refuses. Units mm. Reentrant; allocates (not for a real-time
/// thread). Cost: about 60 bilinear samples per boundary point, a 3x3 median and a Gaussian
/// over the slice's box.
[[nodiscard]] Expected<double> placeAtEdgeLevel(ImageView frame, const Mat4& pose,
                                                SliceContours& slice,
                                                const EdgeLevelOptions& options);

}  // namespace contessa::recon
