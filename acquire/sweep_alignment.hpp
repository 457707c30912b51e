// contessa::acquire — putting the frames of a sweep into one frame of reference whose z axis
// is normal to the slices, as the parallel-contour reconstruction needs.
#pragma once

#include "platform/mat4.hpp"

namespace contessa::acquire {

/// The rotation that turns the image plane of `firstPose` (pixels -> mm) into a plane
/// z = const: its rows are the plane's unit x axis, unit y axis and normal (x cross y), so
/// rotation(firstPose) maps pixel (c, r) to (c * sx, r * sy, z0). Identity when the plane is
/// already an axial one with x along x (a stepper sweep): coordinates then stay the scanner's.
/// `sweepDirection` (mm, any length; zero: ignored) flips the normal so that z grows along
/// the sweep. Reentrant; cannot fail (a degenerate pose gives the identity).
[[nodiscard]] Mat4 sweepAlignment(const Mat4& firstPose, const double sweepDirection[3] = nullptr);

/// Angle in degrees between the image plane of `alignedPose` and the plane z = const.
[[nodiscard]] double tiltFromAxialDeg(const Mat4& alignedPose);

}  // namespace contessa::acquire
