// contessa::gl — an orthographic camera that fits a surface.
//
// Orthographic, as pictures in a report are (sizes can be compared across the picture, and a
// sphere of radius r covers exactly pi r^2 pixelsPerMm^2 pixels, which the tests check).
// Views, in the scanner frame of the contours (x, y in the slice planes, z the sweep axis):
//   front  looking along +y, z up        side  looking along -x, z up
//   top    looking along -z, y up        iso   looking along (-1, 1, -1), z up
// Plain values and pure functions: any thread, no GL needed.
#pragma once

#include <limits>
#include <span>
#include <string_view>

#include "platform/error.hpp"
#include "platform/mat4.hpp"
#include "recon/geometry.hpp"

namespace contessa::gl {

enum class View { Iso, Front, Side, Top };

/// "iso", "front", "side" or "top". Errors: BadInput naming the text and the choices.
[[nodiscard]] Expected<View> parseView(std::string_view text);

/// An axis-aligned box in mm; empty until a point is added. Plain data.
struct Bounds {
  recon::Vec3 min{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                  std::numeric_limits<double>::infinity()};
  recon::Vec3 max{-std::numeric_limits<double>::infinity(),
                  -std::numeric_limits<double>::infinity(),
                  -std::numeric_limits<double>::infinity()};

  void extend(recon::Vec3f p);
  [[nodiscard]] bool isEmpty() const { return !(min.x <= max.x); }
  [[nodiscard]] recon::Vec3 centre() const;
  /// Half the diagonal (mm): the radius of a sphere around centre() holding the box.
  [[nodiscard]] double radius() const;
};

/// Where the eye is and what it sees. Plain data.
struct Camera {
  Mat4 view;                  ///< mm (scanner frame) -> eye space (mm): rotation + translation
  Mat4 projection;            ///< eye space -> clip space, orthographic
  double halfHeightMm = 1.0;  ///< half the picture height, mm
  /// Picture pixels per mm for a picture `heightPx` pixels high.
  [[nodiscard]] double pixelsPerMm(int heightPx) const { return heightPx / (2.0 * halfHeightMm); }
  friend bool operator==(const Camera&, const Camera&) = default;
};

/// A camera looking at `bounds` from `view`, the box's projection filling the picture of aspect
/// `aspect` (width / height) less `margin` (fraction of the picture) on each side; the depth
/// range holds the box's bounding sphere. An empty box gives a camera on the origin.
[[nodiscard]] Camera fitCamera(const Bounds& bounds, View view, double aspect,
                               double margin = 0.04);

/// The same, framing the projection of `points` themselves (tighter than their box in the iso
/// view); centre and depth range from their box. O(points). For still pictures.
[[nodiscard]] Camera fitCamera(std::span<const recon::Vec3f> points, View view, double aspect,
                               double margin = 0.04);

}  // namespace contessa::gl
