// contessa::recon — implicit solids with known answers for multi-contour reconstruction
// (branching, holes, several bodies): a solid is a small tree of primitives and set
// operations over signed distance functions (negative inside, mm). Sliced by marching
// squares into contour stacks, meshed by marching tetrahedra into the "true surface" for
// Hausdorff distances, and integrated for the true volume. For tests and benchmarks.
//
// Single-contour radial solids live in analytic_shapes.hpp; cutting an existing mesh into
// contours is slice_mesh.hpp.
//
// Thread rules: every function here is a pure function of its arguments (no globals); any
// thread may call it. Shapes and spans are borrowed for the call only; results are the
// caller's.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "recon/geometry.hpp"
#include "recon/strip_mesh.hpp"

namespace contessa::recon {

/// One node of an ImplicitShape: a primitive (exact Euclidean signed distance) or a set
/// operation on two earlier nodes. Plain data.
struct ImplicitNode {
  enum class Kind : std::uint8_t {
    Sphere,        ///< centre a, radius r0
    Capsule,       ///< segment a–b swept by a ball of radius r0 (a tube with round ends)
    Cylinder,      ///< flat-ended cylinder: end-disc centres a and b, radius r0
    Torus,         ///< centre a, unit axis b, major radius r0, tube radius r1
    Box,           ///< axis-aligned box [a, b] (a <= b componentwise)
    Union,         ///< min(left, right)
    Intersection,  ///< max(left, right)
    Difference,    ///< max(left, -right): left with right removed
  };
  Kind kind = Kind::Sphere;
  Vec3 a;
  Vec3 b;
  double r0 = 0.0;
  double r1 = 0.0;
  std::uint32_t left = 0;   ///< operations: index of the first operand (< this node's index)
  std::uint32_t right = 0;  ///< operations: index of the second operand (< this node's index)
  friend bool operator==(const ImplicitNode&, const ImplicitNode&) = default;
};

/// A solid as a tree of ImplicitNodes stored children first; the root is nodes.back().
/// Its signed distance has the exact sign (the surface is its zero set) and is 1-Lipschitz;
/// it is the exact Euclidean distance for a single primitive and a bound (min/max) for set
/// operations. bounds* is an axis-aligned box that contains every point with a negative
/// distance (exact for primitives, unions and intersections of boxes; the left operand's box
/// for a difference). Build it with the implicit* functions below. Plain data, copyable.
struct ImplicitShape {
  std::vector<ImplicitNode> nodes;
  Vec3 boundsMinMm;
  Vec3 boundsMaxMm;
  friend bool operator==(const ImplicitShape&, const ImplicitShape&) = default;
};

// ---- primitives and operations (mm); operands are copied into the result ----

/// A ball of radius r around `centre`.
[[nodiscard]] ImplicitShape implicitSphere(Vec3 centre, double radiusMm);
/// The segment a–b swept by a ball of radius r: a tube with hemispherical ends.
[[nodiscard]] ImplicitShape implicitCapsule(Vec3 a, Vec3 b, double radiusMm);
/// A cylinder of radius r with flat ends: the discs centred at a and b, perpendicular to a–b.
[[nodiscard]] ImplicitShape implicitCylinder(Vec3 a, Vec3 b, double radiusMm);
/// A torus: tube of radius minorR around the circle of radius majorR centred at `centre` in
/// the plane perpendicular to `axis` (normalised here; must be non-zero).
[[nodiscard]] ImplicitShape implicitTorus(Vec3 centre, Vec3 axis, double majorMm, double minorMm);
/// The axis-aligned box [min, max].
[[nodiscard]] ImplicitShape implicitBox(Vec3 minMm, Vec3 maxMm);
/// Points in a or b.
[[nodiscard]] ImplicitShape implicitUnion(const ImplicitShape& a, const ImplicitShape& b);
/// Points in both a and b.
[[nodiscard]] ImplicitShape implicitIntersection(const ImplicitShape& a, const ImplicitShape& b);
/// Points in a and not in b.
[[nodiscard]] ImplicitShape implicitDifference(const ImplicitShape& a, const ImplicitShape& b);

/// The signed distance of p to the solid's surface (mm): < 0 inside, > 0 outside, 0 on the
/// surface; +infinity for a shape without nodes. Recursion depth is the tree's depth.
[[nodiscard]] double signedDistance(const ImplicitShape& shape, Vec3 p);

// ---- presets: sizes 10–40 mm; z is "up", slices are planes z = const ----
// Slice counts below are of the exact solid; sliceImplicit at pixel <= 1 mm reproduces them.

/// A trunk (capsule (0,0,0)–(0,0,15), r 4) splitting at z 15 into two branches (capsules to
/// (±10,0,30), r 3.5), z in [-4, 33.5]. Slices: z < 21: 1 contour; z in (22, 33): 2 contours
/// (the branch cross-sections separate at z ≈ 21.3). Genus 0, Euler 2, one component.
[[nodiscard]] ImplicitShape tubeSplit2();
/// As tubeSplit2 with three branches, to 10 mm from the axis at azimuths 0°, 120°, 240°.
/// Slices: z < 21: 1 contour; z in (23, 33): 3 contours. Genus 0, Euler 2, one component.
[[nodiscard]] ImplicitShape tubeSplit3();
/// A torus lying on its side: centre (0,0,16), axis (0,1,0), major R 12, tube r 4, z in
/// [0, 32]. Slices: z in (0, 8): 1 blob; (8, 24): 2 blobs (the ring cut twice); (24, 32):
/// 1 blob: one contour splits into two that merge again. Genus 1, Euler 0.
[[nodiscard]] ImplicitShape torusLying();
/// A torus standing upright: centre (0,0,4), axis (0,0,1), major R 12, tube r 4, z in
/// [0, 8]. Every slice is an annulus: 2 nested contours (outer and hole). Genus 1, Euler 0.
[[nodiscard]] ImplicitShape torusStanding();
/// A bowl: the spherical shell between radii 11 and 15 around (0,0,15), its lower half
/// (z <= 15), open at the top. Slices: z in (0, 4): 1 disc; z in (4, 15): 1 annulus (2
/// contours). Genus 0 (a ball), Euler 2.
[[nodiscard]] ImplicitShape bowl();
/// Two separate balls of radius 8 around (-10,0,8) and (10,0,10). Slices: z in [0, 2): 1;
/// (2, 16): 2; (16, 18]: 1. Two components, each genus 0: Euler 4.
[[nodiscard]] ImplicitShape twoBodies();
/// A cup (cylinder r 15, z 0..30, with the cavity r 10, z 4..30 removed: open at the top)
/// and an island (solid cylinder r 5, z 8..26) floating in its cavity, touching nothing.
/// Slices: z in (0, 4): 1 disc; (4, 8) and (26, 30): annulus, 2 contours; (8, 26): 3 nested
/// contours (outer, hole, island). Two components, each genus 0: Euler 4.
[[nodiscard]] ImplicitShape islandInHole();
/// A cylinder (r 15, z 0..30) hollowed from below (cavity r 8, z < 24) and slotted through
/// its wall on the +x side (|y| < 3, z < 12): slices are a C (1 contour) for z in (0, 12),
/// an O (2 contours: the hole appears) for z in (12, 24) and a disc (1) for z in (24, 30)
/// (the hole is capped by the lid). Genus 0, Euler 2.
[[nodiscard]] ImplicitShape cShapeToO();
/// A thin rod lying obliquely across the slices: a capsule r 0.6 from (-12,0,0) to (12,0,24)
/// (45°), z in [-0.6, 24.6]. Every slice cuts one ellipse (about 1.2 x 1.7 mm) that moves
/// 1 mm in x per mm of z: at spacings above about 1.7 mm no two slices' sections overlap.
/// Genus 0, Euler 2, one component.
[[nodiscard]] ImplicitShape obliqueRod();
/// A block (x ±20, y ±12, z 0..24) with a thin channel drilled through it obliquely: a
/// cylinder r 0.6 along (-12,0,0)–(12,0,24) extended past both faces, so it opens in the
/// bottom face at x -12 and in the top face at x 12. Slices: a rectangle with one small hole
/// (about 1.2 x 1.7 mm) that moves 1 mm in x per mm of z: at spacings above about 1.7 mm no
/// two slices' holes overlap. Genus 1 (the channel is a tunnel), Euler 0, one component.
[[nodiscard]] ImplicitShape obliqueChannel();

// ---- slicing, volume and the true surface ----

/// The solid cut by each plane z = zs[i] into closed contours, by marching squares on a
/// square grid of spacing pixelMm covering the shape's bounds plus 2 pixels, so the grid's
/// border is outside. A grid point is inside when its distance is < 0 (0 is outside); each
/// cell edge between an inside and an outside point carries one vertex, placed by linear
/// interpolation of the distance and kept at least 1/1000 pixel from both ends. Ambiguous
/// (saddle) cells are decided by the distance at the cell centre: inside joins the two
/// inside corners. Loops enclosing less than 4 pixel^2 are dropped.
///
/// Guarantees: every contour is closed (last point not repeated), has >= 3 points, no
/// repeated point, and is simple; different contours of one slice neither cross nor touch.
/// Why: every vertex lies strictly inside its own grid edge and each crossed edge carries
/// exactly one vertex, used by one contour, so no two contour vertices coincide; each segment
/// lies in one cell, a cell holds at most two segments, and those cut off opposite corners,
/// i.e. lie in the two triangles either side of the cell's other diagonal, which they cannot
/// reach; segments of different cells meet only at the shared edge's vertex.
/// Orientation: material on the left, so outer contours are counter-clockwise and holes
/// clockwise. Contours come in the scan order (cell rows from low y, each from low x) of the
/// first cell they pass through; each starts on that cell's exit edge.
///
/// One slice per z, in the order of zs (strictly increasing zs make a valid ContourStack);
/// a slice that misses the solid is kept, empty. Precondition: pixelMm > 0 (asserted).
/// Cost O(grid points) distance evaluations per slice.
[[nodiscard]] ContourStack sliceImplicit(const ImplicitShape& shape, std::span<const double> zs,
                                         double pixelMm);

/// z of `count` slices at the centres of equal slabs over the shape's z bounds (like
/// analytic_shapes' slabCentres). Empty when count is 0.
[[nodiscard]] std::vector<double> slabCentresOf(const ImplicitShape& shape, std::size_t count);

/// Volume of the solid (mL), on a grid of cubic voxels of side voxelMm over the bounds plus a
/// voxel: each voxel counts the fraction clamp(1/2 - d/voxelMm, 0, 1) of its centre's
/// distance d (the voxel-wide linear ramp across the surface). The error is O(voxel^2 x
/// curvature): + voxel^2 / (4 r^2) relative for a ball of radius r (0.06 % at voxel 0.5,
/// r 10). Precondition: voxelMm > 0 (asserted). Cost O(voxels).
[[nodiscard]] double implicitVolumeMl(const ImplicitShape& shape, double voxelMm);

/// The surface as a closed triangle mesh (loose triangles), by marching tetrahedra: a grid of
/// cubes of side cellMm over the bounds plus 2 cells, each cube split into the 6 tetrahedra
/// around its (0,0,0)–(1,1,1) diagonal (Kuhn), which match across cube faces. A grid point is
/// inside when its distance is < 0; a vertex sits on each tetrahedron edge between an inside
/// and an outside point (linear interpolation, kept 1/1000 of the edge from its ends) and is
/// shared by every triangle on that edge (welded by edge, not by position). The result is the
/// zero set of the piecewise-linear interpolant: closed, manifold, counter-clockwise seen from
/// outside. Its topology is the solid's where features are several cells wide. Precondition:
/// cellMm > 0 and fewer than 2^32 - 1 vertices (asserted). Cost O(grid points); memory
/// O(two grid layers + surface).
[[nodiscard]] StripMesh implicitSurfaceMesh(const ImplicitShape& shape, double cellMm);

}  // namespace contessa::recon
