// contessa::recon — star-shaped boundaries around a centre: dynamic programming over the
// radial bas-relief edge map of a smoothed image. Segmenter's seed star and tracked parts (the
// Region boundary's envelope, the Radial boundary itself).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "recon/geometry.hpp"

namespace contessa::recon {

/// Where and how RadialBoundaryFinder looks (pixels of the image it is given). Plain data.
struct RadialSearch {
  Vec2 centrePx;                 ///< the rays' origin; must lie inside the image
  int angles = 256;              ///< rays, equally spaced counter-clockwise from +x; 8..4096
  double stepPx = 1.0;           ///< radial sample spacing, > 0
  double edgeHalfWidthPx = 3.0;  ///< bas-relief offset: mean of this much inside minus outside
  double maxJumpPx = 2.0;        ///< largest radius change from one ray to the next
  float polarity = 1.0F;         ///< +1: brighter inside the boundary; -1: darker; 0: both
  /// Allowed radius per ray (px), angles entries each; empty: [minRadiusPx, maxRadiusPx].
  std::span<const double> lowPx;
  std::span<const double> highPx;
  double minRadiusPx = 1.0;
  double maxRadiusPx = 1e9;  ///< clamped to where the outer bas-relief window leaves the image
};

/// The boundary found: one radius per ray, sub-sample refined, and its mean edge strength.
struct RadialBoundary {
  std::vector<double> radiusPx;  ///< angles entries, ray k at angle 2 pi k / angles
  double meanEdge = 0.0;         ///< mean step s along the path (gray levels)
  float polarity = 1.0F;         ///< the polarity of the path (the better one when both tried)
  bool isFound = false;          ///< false when no ray has an admissible radius
};

/// Finds the closed star-shaped path r(theta) around a centre that maximises the summed
/// radial bas-relief contrast — the step s = polarity * (mean inside - mean outside over
/// edgeHalfWidthPx) relative to the local level, s / (inside + outside + 128) — under
/// |r(k+1) - r(k)| <= maxJumpPx (circularly), by dynamic programming over rays x radii (two
/// passes: an open pass picks the start radius, a closed pass ties the end to it unless the
/// open path already closes). With polarity 0 both are tried on one edge map and the path
/// with the larger mean step wins. The path's radii are then moved to the plain step's
/// maximum over half the width within 3 steps (the ratio peaks on a blurred step's dark side)
/// and each replaced by the median of the 17 rays around it (speckle-cluster notches).
/// Thread rules: one finder per thread (it keeps scratch); spans are borrowed for the call.
class RadialBoundaryFinder {
 public:
  /// `image`: width x height floats, row stride `strideFloats`. Writes `out` (its memory
  /// reused). Cost O(angles x radii x jump). Never fails: a search without admissible radii
  /// leaves out.isFound false.
  void find(std::span<const float> image, int width, int height, int strideFloats,
            const RadialSearch& search, RadialBoundary& out);

 private:
  std::vector<float> profile_;           // samples along one ray (with margins)
  std::vector<double> prefix_;           // prefix sums of profile_
  std::vector<float> edge_;              // angles x radii: path score, kForbidden when not allowed
  std::vector<float> plain_;             // angles x radii: polarity * (mean inside - mean outside)
  std::vector<float> local_;             // the same over half the width: where an edge lies
  std::vector<double> median_, window_;  // radii before the median across rays, its window
  std::vector<float> score_;             // angles x (radii + 2 jump): DP scores, padded rows
  std::vector<int> path_;
};

/// A star-shaped region: a centre and the boundary radius along each of radiusPx.size() rays
/// (ray k at angle 2 pi k / size, counter-clockwise from +x). Plain data.
struct StarRegion {
  Vec2 centrePx;
  std::vector<double> radiusPx;
};

/// Radius (px) at which each of `angles` rays from `centrePx` leaves the closed loop `loopPx`
/// for the last time (its outermost crossing), 0 for a ray that misses it. Writes `out`
/// (angles entries, memory reused). Cost O(points + crossings).
void loopRadii(std::span<const Vec2> loopPx, Vec2 centrePx, int angles, std::vector<double>& out);

/// Writes the level image of the union of star regions for LevelContourTracer: a
/// (width + 2) x (height + 2) grid (a 1-sample border, so pixel (u, v) is sample (u+1, v+1)),
/// value max over regions of r(theta) - |p - centre| (px; r linear between rays: positive
/// inside, the radial distance to the boundary) within reachPx outside the regions, and
/// -(reachPx + 1) farther out and on the border. `field` is resized, its memory reused.
void starField(std::span<const StarRegion> regions, int width, int height,
               std::vector<float>& field, double reachPx = 2.0);

}  // namespace contessa::recon
