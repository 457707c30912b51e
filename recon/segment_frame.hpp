// contessa::recon — the plane a frame's pose puts its pixels in: checks that it is a plane
// z = const and converts between pixel coordinates and in-plane mm; and the coarser work grid
// a frame is segmented on.
#pragma once

#include <cmath>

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

  /// The pixel's size (mm): the geometric mean of its column and row steps.
  [[nodiscard]] double pixelMm() const { return std::sqrt(colMm * rowMm); }
  /// In-plane mm of pixel coordinates (col, row), sub-pixel allowed.
  [[nodiscard]] Vec2 toMm(Vec2 px) const;
  /// Pixel coordinates (col, row) of an in-plane point (x, y) mm.
  [[nodiscard]] Vec2 toPixel(Vec2 mm) const;
  /// The same plane seen from a grid coarser by factorX along the columns and factorY along
  /// the rows, whose cell (u, v) covers the pixels [factorX u, factorX (u + 1)) x
  /// [factorY v, factorY (v + 1)) (an area average, as OpenCV's INTER_AREA shrinks): its pose
  /// maps (u, v) to their centre, ((u + 0.5) factorX - 0.5, (v + 0.5) factorY - 0.5). Factors
  /// need not be whole; one under 1 (or not finite) counts as 1.
  [[nodiscard]] FramePlane coarser(double factorX, double factorY) const;
  /// coarser(factor, factor).
  [[nodiscard]] FramePlane coarser(double factor) const { return coarser(factor, factor); }
};

/// The automatic work grid's cell size for ultrasound frames (mm): every rule of the
/// segmentation was measured on 0.2 mm frames shrunk by 2.
inline constexpr double kAutoWorkPixelMm = 0.4;

/// The grid a frame is segmented on: the frame's first cropWidth x cropHeight pixels shrunk
/// to width x height cells of factorX x factorY pixels each (area averages; see
/// FramePlane::coarser). factorX = cropWidth / width, factorY = cropHeight / height. Plain data.
struct WorkGrid {
  int width = 0;
  int height = 0;
  int cropWidth = 0;
  int cropHeight = 0;
  double factorX = 1.0;
  double factorY = 1.0;
  /// True when the cells are single pixels (nothing to shrink).
  [[nodiscard]] bool isFrame() const { return factorX == 1.0 && factorY == 1.0; }
  /// The frame pixel coordinates of cell coordinates (sub-pixel): the centre of the pixels a
  /// cell averages, ((u + 0.5) factorX - 0.5, (v + 0.5) factorY - 0.5), as
  /// FramePlane::coarser(factorX, factorY) maps them.
  [[nodiscard]] Vec2 framePixelOf(Vec2 cell) const {
    return {(cell.x + 0.5) * factorX - 0.5, (cell.y + 0.5) * factorY - 0.5};
  }
};

/// The work grid of a width x height frame (both >= 1) of pixels pixelMm wide (the geometric
/// mean of its column and row steps). downsample > 0: that whole factor (at most the frame's
/// shorter side), the remainder cropped. 0 (automatic): 1 when isThreshold; for ultrasound,
/// cells of about kAutoWorkPixelMm — the factor kAutoWorkPixelMm / pixelMm held within 1..2
/// and taken whole when within 0.05 of a whole number: 0.2 mm pixels (and finer) shrink by 2
/// exactly, as always, 0.3 mm pixels by 1.33 (0.4 mm cells), 0.4 mm and coarser not at all.
/// A pixel size that is not finite and positive counts as fine (2). Thread rules: pure.
[[nodiscard]] WorkGrid workGridOf(int width, int height, double pixelMm, int downsample,
                                  bool isThreshold);

/// Checks that `pose` maps the image plane to a plane z = const — third row (0, 0, *, z) to
/// within 1e-6 rad, or maxTiltDeg when larger — with finite entries and non-singular pixel
/// axes, and returns its in-plane map (zMm: the z of pixel (0, 0); within a tolerated tilt
/// the plane is treated as z = const). Errors: BadInput naming the non-finite entry, the
/// singular axes, or the tilt in degrees with the offending third row. Thread rules: pure.
[[nodiscard]] Expected<FramePlane> framePlane(const Mat4& pose, double maxTiltDeg = 0.0);

}  // namespace contessa::recon
