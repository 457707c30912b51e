// contessa::recon — the plane a frame's pose puts its pixels in: checks that it is a plane
// z = const and converts between pixel coordinates and in-plane mm.
#pragma once

#include "platform/error.hpp"
#include "platform/mat4.hpp"
#include "recon/geometry.hpp"

namespace contessa::recon {

/// The in-plane affine map of a frame: pixel (col, row) -> mm (x, y) = pose.apply(col, row, 0)
/// on the plane z = zMm, and its inverse. Plain data; made by framePlane().
struct FramePlane {
  Mat4 pose;           ///< pixel (col, row, 0, 1) -> mm
  double zMm = 0.0;    ///< the plane's z
  double colMm = 1.0;  ///< length of one column step in mm
  double rowMm = 1.0;  ///< length of one row step in mm

  /// In-plane mm of pixel coordinates (col, row), sub-pixel allowed.
  [[nodiscard]] Vec2 toMm(Vec2 px) const;
  /// Pixel coordinates (col, row) of an in-plane point (x, y) mm.
  [[nodiscard]] Vec2 toPixel(Vec2 mm) const;
  /// The same plane seen from a grid `factor` times coarser whose cell (u, v) averages the
  /// factor x factor pixels from (factor u, factor v): its pose maps (u, v) to the centre of
  /// those pixels, (factor u + (factor - 1) / 2, ...). factor >= 1.
  [[nodiscard]] FramePlane coarser(int factor) const;
};

/// Checks that `pose` maps the image plane to a plane z = const — third row (0, 0, *, z) to
/// within 1e-6 rad, or maxTiltDeg when larger — with finite entries and non-singular pixel
/// axes, and returns its in-plane map (zMm: the z of pixel (0, 0); within a tolerated tilt
/// the plane is treated as z = const). Errors: BadInput naming the non-finite entry, the
/// singular axes, or the tilt in degrees with the offending third row. Thread rules: pure.
[[nodiscard]] Expected<FramePlane> framePlane(const Mat4& pose, double maxTiltDeg = 0.0);

}  // namespace contessa::recon
