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

/// Distance (mm) from point q to the closed polyline `loop`. For tests and checks.
[[nodiscard]] double distanceToLoop(Vec2 q, std::span<const Vec2> loop);

}  // namespace contessa::recon
