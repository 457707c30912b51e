// contessa::recon — error-bounded contour tessellation (the paper's section 3.1).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "recon/geometry.hpp"

namespace contessa::recon {

/// Chooses a subset of a closed contour's points such that every input point lies within
/// `toleranceMm` of the resulting closed polyline; vertices are input points (never new ones)
/// and are denser where the curve bends. Writes the chosen indices into `outIndices` (cleared
/// first), in contour order, starting at the point farthest from the vertex mean. Near-linear
/// time. If the subset would cross itself (a feature thinner than the tolerance), the
/// tolerance is halved until it does not (all points at worst). Input must have >= 3 points
/// and no repeated consecutive points. `maxEdgeMm` > 0 also splits every edge longer than it
/// at input points about equally far apart along the contour, so edges end up at most about
/// maxEdgeMm plus one input-point spacing long (an edge with no input point between its ends
/// stays), keeping every input point within the tolerance. Reentrant; allocates.
void tessellateIndices(std::span<const Vec2> contour, double toleranceMm,
                       std::vector<std::uint32_t>& outIndices, double maxEdgeMm = 0.0);

/// Convenience: the chosen points themselves (see tessellateIndices).
[[nodiscard]] std::vector<Vec2> tessellate(std::span<const Vec2> contour, double toleranceMm);

/// The tessellation's vertices moved so that the polygon keeps the contour's area, where the
/// tessellation lost more than `minLossFraction` of it (else `out` is the unmoved points).
/// Vertex k (contour[indices[k]]) moves along the normal of the chord between its two
/// neighbours by (a[k-1] + a[k]) / |v[k+1] - v[k-1]|, where a[k] is the signed area between
/// edge k and the arc of the contour it cuts off; all moves are then scaled together (one
/// secant step, scale at most 1.5) so the moved polygon's area matches the contour's, and
/// each is clamped to maxShiftMm. An inscribed polygon loses about (4/3) t / r of a circle's
/// area at sagitta t (10% for a 4 mm tube at 0.3 mm); a circle's vertices move out by about
/// two thirds of the sagitta, so the polygon crosses the contour and lies within the sagitta
/// of it. Writes the points into `out` (cleared first), in the order of `indices`; with fewer
/// than 3 indices, or where the moved polygon would cross itself or turn its orientation,
/// `out` is the unmoved points. Indices must be as tessellateIndices leaves them (along the
/// contour, at least 3). Reentrant; allocates.
void areaKeepingVertices(std::span<const Vec2> contour, std::span<const std::uint32_t> indices,
                         double maxShiftMm, double minLossFraction, std::vector<Vec2>& out);

/// Distance (mm) from point q to the closed polyline `loop`. For tests and checks.
[[nodiscard]] double distanceToLoop(Vec2 q, std::span<const Vec2> loop);

}  // namespace contessa::recon
