// contessa::recon — where a dark target's sections would sit if placed where their boundary's
// gray profile crosses the edge level, and how bright a rim their boundary shows
// (readEdgeLevel); the region moved by a distance (offsetSliceRegion); both (placeAtEdgeLevel).
// The last step of a segmented sweep's second pass (refineSweep). The rule and its
// measurements are in segment_edge_level.cpp.
#pragma once

#include "platform/error.hpp"
#include "platform/image_view.hpp"
#include "platform/mat4.hpp"
#include "recon/geometry.hpp"

namespace contessa::recon {

/// What readEdgeLevel and placeAtEdgeLevel need to know besides the frame. Plain data.
struct EdgeLevelOptions {
  /// dB spanned by the gray ramp 0..255 (the scanner's dynamic range setting); <= 0: off;
  /// finite (SegmentOptions::edgeLevelRangeDb: 0 or 10..200).
  double rangeDb = 50.0;
  /// The pose's tolerated tilt (degrees; see framePlane).
  double maxTiltDeg = 0.0;
  /// Loops the shift leaves under this area (mm²) are dropped (placeAtEdgeLevel's offset;
  /// readEdgeLevel only checks that it is finite).
  double minAreaMm2 = 0.0;
  /// Least step (gray levels) from the inside's mean to a point's bright level for the point
  /// to count.
  double minStepGray = 12.0;
};

/// One slice's edge level as readEdgeLevel finds it. Plain data.
struct EdgeLevelReading {
  /// The median over the boundary's voting points of where the frame's gray profile across
  /// the boundary crosses the edge level (mm, > 0 outwards, at most 1 either way); 0 with no
  /// vote.
  double distanceMm = 0.0;
  /// The median over the same points of how far the bright level (the profile's largest value
  /// from 0.3 mm inside to 1 mm outside) stands above the plateau beyond it (the mean from 1.1
  /// to 1.5 mm outside), in dB at options.rangeDb. The phantom's sweeps (median over their
  /// slices): a capsule 2.4-5.7 dB (1.8-4.3 with a coarse PSF), specular echoes alone
  /// 1.0-3.9, plain speckle 0.4-1.6.
  /// 0 with no vote.
  double rimDb = 0.0;
  /// The points with a vote; 0: nothing read (the slice would be left alone).
  std::size_t votes = 0;
};

/// Reads the edge level of `slice` — the sections of a target darker than its surroundings,
/// found on `frame` (borrowed for the call) with `pose` (pixel (col, row, 0) -> mm): per
/// boundary point, where the frame's gray profile across the boundary crosses the log of the
/// mean of the echo powers inside and on the bright side (segment_edge_level.cpp); a point
/// whose profile shows no step of options.minStepGray, or no crossing within 1.5 mm inside,
/// has no vote. Where the slice reaches off the frame, only what lies on it is read. Nothing
/// read (votes 0): options.rangeDb <= 0; an empty slice; one nestContours refuses (a contour
/// with fewer than 3 points, a coordinate off Clipper's grid, contours that cross); one lying
/// off the frame (or a frame under 3 x 3 pixels); one whose inside holds no pixel; a target
/// whose inside reads brighter than its surroundings; no point with a vote. `slice` is not
/// changed.
///
/// Errors: BadInput for a frame without pixels or a stride under its width, a pose framePlane
/// refuses, and a non-finite option. Units mm, dB. Reentrant; allocates (not for a real-time
/// thread). Cost: about 60 bilinear samples per boundary point, a 3x3 median, a Gaussian and
/// an erosion over the slice's box.
[[nodiscard]] Expected<EdgeLevelReading> readEdgeLevel(ImageView frame, const Mat4& pose,
                                                       const SliceContours& slice,
                                                       const EdgeLevelOptions& options);

/// Moves the whole region of `slice` outwards (distanceMm > 0) or inwards by `distanceMm`
/// (round joins, then made strictly simple): loops that come within twice the distance merge,
/// none cross; loops left under `minAreaMm2` are dropped; outer loops come out
/// counter-clockwise, holes clockwise; z is kept. Left as it is (returns 0): a distance under
/// 0.1 µm or not finite, an empty slice, one nestContours refuses, an inward distance that
/// would take a whole part away, and one that leaves nothing. Returns the distance applied
/// (mm). No errors (what it cannot do it leaves). Units mm, minAreaMm2 in mm². Reentrant;
/// allocates (not for a real-time thread).
[[nodiscard]] double offsetSliceRegion(SliceContours& slice, double distanceMm, double minAreaMm2);

/// readEdgeLevel, then offsetSliceRegion by the reading's distance with options.minAreaMm2:
/// the whole slice moved to its frame's edge level, whatever its rim. Returns the distance
/// applied (0 where the slice is left alone). Errors as readEdgeLevel's (slice unchanged).
[[nodiscard]] Expected<double> placeAtEdgeLevel(ImageView frame, const Mat4& pose,
                                                SliceContours& slice,
                                                const EdgeLevelOptions& options);

}  // namespace contessa::recon
