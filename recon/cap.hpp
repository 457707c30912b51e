// contessa::recon — end caps: closing the surface where a contour has no neighbour above or
// below.
//
// Where the cap sits: the true surface of an organ goes on beyond its last slice (a slice
// samples the middle of its slab, so the organ's tip lies about half a slice spacing further
// out). A flat lid in the end plane would cut that tip off (~1.5 mm on a prostate at 3 mm
// spacing), so the cap is a dome: rings that are copies of the end contour scaled towards its
// centroid by s, placed at height h·(1 − s²) beyond the end plane, closed at the top by a
// zig-zag strip (convex end contour) or a fan around an apex at height h. The (1 − s²)
// profile is the paraboloid every smooth tip looks like near its end. h defaults to half the
// spacing to the neighbouring slice. Contours that are not star-shaped around their centroid
// get a flat lid (ear clipping) on a copy of the contour raised by h/2, joined to it by a wall.
// A flat-ended solid (a cylinder, a cavity's floor) does not taper: the builder judges that
// from the area of the section one slice further in (a paraboloid tip grows 3x over one
// spacing, a cylinder not at all) and passes a lid scale that turns the dome into a wall and
// a flat lid.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "recon/geometry.hpp"
#include "recon/tile.hpp"

namespace contessa::recon {

/// The shape of a dome cap.
struct CapOptions {
  /// Ring scales towards the centroid, outermost first, each in (0, 1).
  std::vector<double> ringScales = {0.72, 0.42};
};

/// Where a cap writes: appends vertices (whose global indices start at `vertexBase`) and
/// primitives in StripMesh layout. Caller owns the vectors.
struct CapOutput {
  std::uint32_t vertexBase = 0;
  std::vector<Vec3f>* vertices = nullptr;
  std::vector<std::uint32_t>* strips = nullptr;
  std::vector<std::uint32_t>* fans = nullptr;
  std::vector<std::uint32_t>* triangles = nullptr;
};

/// Appends a cap over the CCW contour `contour` lying in plane z = zPlane whose vertices are
/// already in the mesh at indices contourBase + i. heightMm > 0 closes the top of the solid
/// (dome above the plane), < 0 the bottom (dome below), 0 a flat lid. `driftPerMm` is how far
/// the section's centroid moves per mm going outward (from the neighbouring slice; zero for
/// none): the dome leans that way, like an oblique solid's tip, by at most 30% of the
/// centroid's distance to the contour. Triangles face outward. Reentrant; allocates only in
/// the output vectors.
void appendCap(std::span<const Vec2> contour, double zPlane, double heightMm, Vec2 driftPerMm,
               std::uint32_t contourBase, const CapOptions& options, CapOutput out);

/// The same for any contour orientation with arbitrary mesh indices (`ids[i]` is the mesh
/// index of contour[i]). `isHole`: the contour bounds a cavity; its cap is the same dome (or
/// lid) facing into the cavity (the cavity goes on half a slice beyond its last slice too).
/// `lidScale` (sigma, clamped to [0, 1]) is how much of the section is still there at the
/// cap's full height: 0 is the paraboloid dome above (a smooth tip), 1 a vertical wall up to
/// the full height and a flat lid (a flat-ended solid: cylinder, cavity floor); in between,
/// the profile 1 - u^2 over ring scales [sigma, 1] and a flat top of scale sigma.
void appendCap(std::span<const Vec2> contour, std::span<const std::uint32_t> ids, bool isHole,
               double zPlane, double heightMm, Vec2 driftPerMm, double lidScale,
               const CapOptions& options, CapOutput out);

/// A flat lid over an outer contour with holes (an annulus ending), raised `liftMm` beyond the
/// contours' plane z = zPlane (> 0: a top lid facing up, < 0: a bottom lid facing down; 0: in
/// the plane): the loops get raised copies joined to them by wall strips, every hole is bridged
/// into the outer ring, the ring is ear-clipped (loose triangles). Any orientations. The
/// contours' vertices must already be in the mesh; the copies are appended.
void appendLidWithHoles(std::span<const Vec2> outer, std::span<const std::uint32_t> outerIds,
                        std::span<const std::vector<Vec2>> holes,
                        std::span<const std::vector<std::uint32_t>> holeIds, double zPlane,
                        double liftMm, CapOutput out);

/// Triangulation of a simple CCW polygon (indices into `polygon`, CCW triangles, n - 2 of
/// them): CGAL's constrained Delaunay triangulation where CGAL takes the polygon as simple
/// (detail/polygon_cdt.hpp; O(n log n)), else ear clipping (O(n²); also for rings with
/// bridged holes, whose twin vertices CGAL refuses). For caps, lids and ceilings.
[[nodiscard]] std::vector<std::uint32_t> earClip(std::span<const Vec2> polygon);

}  // namespace contessa::recon
