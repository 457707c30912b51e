// contessa::recon — the incremental surface (DESIGN.md "Incremental surface").
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "platform/error.hpp"
#include "recon/branch.hpp"
#include "recon/cap.hpp"
#include "recon/correspond.hpp"
#include "recon/geometry.hpp"
#include "recon/strip_mesh.hpp"
#include "recon/tile.hpp"

namespace contessa::recon {

/// Settings of a reconstruction.
struct SurfaceOptions {
  double toleranceMm = 0.3;  ///< tessellation tolerance (every input point within it)
  /// The tessellation's vertices moved off the contour so that each section whose inscribed
  /// polygon loses more than 2% of the contour's area keeps that area (areaKeepingVertices,
  /// tessellate.hpp; each vertex by at most toleranceMm, undone for a contour whose moved
  /// outline would cross itself or another contour of its slice). Off by default for now
  /// (every vertex on a slice is then a point of its input contour, as DESIGN.md says; the
  /// tests check that). The inscribed polygon loses about (4/3) t / r of a circle's area at
  /// tolerance t: side by side (bench cuts, one run), the analytic solids at 30 slices lose
  /// 1.3-8.7% of their volume without it (tubes of 3.5-4 mm radius 8-9%, the 1.2 mm oblique
  /// rod 39%) and are within -0.9 .. +1.6% with it (the block with the channel -1.9%, its
  /// flat ends' caps), same triangles; bunny and femur volumes -0.2 .. -1.0% either way; the
  /// distance to the 0.4 mm marching-tetrahedra truth mesh moves both ways (tube 1->2 0.49 ->
  /// 0.38 mm, C into O 0.38 -> 0.42, at 12 slices tubes 0.92 -> 1.05).
  bool keepContourArea = false;
  /// Longest contour edge (mm) the tessellation aims at (edges split at input points, so up
  /// to one input-point spacing longer); 0: no limit (edges as long as the tolerance allows). A
  /// limit puts vertices along straight runs, where a branch's ridge or a neighbouring slice's
  /// detail would otherwise meet one long edge. Measured (bunny cut every 1 mm): 2 mm gives
  /// Hausdorff 0.72 instead of 0.77 mm for 2.9 times the triangles (27 690, a tenth of marching
  /// cubes'; 1.20 without before branching bands went through half-way sections); at 2 and 3 mm
  /// spacing it helps less (2.15, 2.37 mm) and on the femur it adds self-intersections (234 -> 484
  /// pairs at 2 mm).
  double maxEdgeMm = 0.0;
  /// Cap height as a fraction of the spacing to the neighbouring slice (see cap.hpp). A cap of
  /// a part or hole that ends or starts between slices is lowered to 0.7 or 0.4 of it
  /// where that gives fewer crossings among its band step's triangles (femur at 3 mm: 234 ->
  /// 158 intersecting pairs).
  double capHeightFraction = 0.5;
  /// Cap height (mm) while the stack has a single slice (no spacing known yet).
  double singleSliceCapMm = 1.0;
  /// A one-to-one band whose two contours differ in shape by more than this many slice
  /// spacings (the furthest vertex of one from the other, with centroids aligned and areas
  /// made equal: a lobe that ends between the slices, a notch that fills in) is tiled through
  /// its half-way section, traced by shape-based interpolation (the zero set of the mean of
  /// the two signed distances, on a grid of toleranceMm) as a ring of transvertices at
  /// mid-height; when that section is not one loop the band is tiled directly. 0: never.
  /// The section is taken with the contours as they lie; with the centroids aligned instead
  /// where either contour holds holes or islands, where the in-place section is not one
  /// loop, or where the in-place band's triangles cross each other (since the second
  /// 2026-12-22 session; aligned everywhere before: bunny along x / y at 2 mm 1.26 / 1.26 ->
  /// 1.04 / 1.16 mm, along y at 3 mm 1.78 -> 1.73).
  /// Measured (bunny cut every 1, 2, 3 mm): Hausdorff distance 1.30, 2.75, 3.15 -> 1.20,
  /// 2.36, 2.42 mm for 15, 12, 1 % more triangles; about 2 ms a band so tiled.
  /// The same limit applies to a branching band of outer contours without holes (no pits or
  /// canyons): where some vertex of one is this far from the other, the band goes through
  /// the half-way section of the trunk and the branches' union (one piece: a one-to-one band
  /// between it and the trunk, the split on the branches' side; one piece per branch: the
  /// split on the trunk's side, one-to-one bands to the branches; anything else, or new
  /// triangles that cross each other, is tiled directly). Measured (bench cut): bunny at
  /// 1 mm 1.20 -> 0.77 mm, femur at 3 mm 3.08 -> 2.52 mm Hausdorff. 1.5 since the seventh
  /// 2026-12-21 session (3 before): the bunny cut along y at 2 / 3 mm 1.53 / 1.99 ->
  /// 1.26 / 1.78 mm, along x 1.49 / 1.66 -> 1.26 / 1.66 (marching cubes 1.25 / 1.74), the
  /// femur 2.05 -> 2.07, analytic solids the same or closer; the bunny at 1 mm builds in
  /// about 1.7 times the time. At 1: the standing torus 0.30 -> 0.54 mm.
  double midSectionGapPerSpacing = 1.5;
  /// A band step whose triangles still cross each other after every other rule (checked in
  /// every step but one made of a single band between two contours: about 25 µs for a step
  /// of 700 triangles) is tiled instead as a staircase (staircase.hpp): each section straight up or
  /// down to mid-height, and there a flat terrace over what only one of the two slices holds. A
  /// staircase never crosses itself nor its neighbours (walls in their own contour's prism,
  /// the terrace in the plane between), is within half a spacing of any surface through both
  /// sections that rises monotonically across the step, and joins parts exactly where their
  /// regions overlap; it is further from smooth surfaces than a ruled band, which is why it
  /// is the last resort. staircaseSteps() counts them; the warnings() of the step's own
  /// splits and caps go with the tiling they described. false: steps keep their crossing
  /// tiling.
  bool staircaseWhereCrossing = true;
  /// Every band step a staircase, whatever its tiling (a marching-cubes-like surface: each
  /// section held to mid-height). Off by default; for tests of the staircase on every kind of
  /// step, and for input whose shapes change too much between slices to be tiled at all.
  bool staircaseEveryStep = false;
  /// A band step whose sections lie far apart — some contour vertex of one slice further than
  /// this many slice spacings from every outline of the other (outlinesApart) — is a staircase
  /// too (0: never). There the surface turns within the step (a lobe ends, a nearly level
  /// face): a ruled band between the sections can be up to a spacing off, a staircase at most
  /// half of one. Default 4, measured side by side with 0 (bench cuts; marching cubes at
  /// 0.5 mm in brackets): Hausdorff bunny at 1, 2, 3 mm 0.77, 2.36, 2.42 -> 0.70, 1.08, 1.52 mm
  /// (0.75, 1.24, 1.75), femur at 3 mm 2.52 -> 2.20 mm (2.17: still short); every analytic
  /// solid stays closer than marching cubes (bowl and two bodies at 12 slices 0.40 and 0.41 ->
  /// 0.67 and 0.78 mm, marching cubes 0.84 and 0.96); the phantom sweeps unchanged at
  /// default settings (poorly segmented gland end slices can jump further: coarse PSF 2.06 ->
  /// 2.33 mm, unseen dense draws 1.25 -> 1.34). Costs: mean distances grow (bunny at 2 mm 0.18 ->
  /// 0.24 mm), more triangles (bunny at 2 mm 5306 -> 6512), level faces show terraces, and it
  /// replaces half-way sections where both apply. At 3: the same bunny and femur, but the
  /// phantom gland's domed ends (3.5 spacings) become terraces (surface Hausdorff median over six
  /// draws 1.10 -> 1.50 mm with the true contours' surface built the same way), and where
  /// sections of the two slices touch at one point it can leave a vertex where two sheets meet
  /// (dicompyler's left lung at 3: Euler 63 instead of 64; edges stay manifold; at 4: 64). At
  /// 2: femur 1.97 mm, but a standing torus at 30 slices gets a seventh of marching cubes'
  /// triangles.
  double staircaseGapPerSpacing = 4.0;
  /// A band step where parts or holes branch (a split or merge, canyon, pit or N->M group),
  /// start or end (caps), whose tiling (bands, ridges, caps) lies somewhere further than this
  /// many slice spacings from the step's staircase is a staircase too (0: never). The
  /// staircase is the nearest-slice surface (each section held to mid-height, as marching
  /// cubes on the stacked slices): a tiling that far from it is interpolating across something
  /// neither slice shows (fans across the mouth of the notch between two branches, a lobe's tip
  /// drawn out to the other slice, a cap far from where its part ends), where the staircase stays
  /// within about half a spacing. Tested by sampling the tiling every half spacing against the
  /// staircase (surfaceWithin, stopping at the first sample that strays): a staircase and a bounded
  /// distance query per such step (femur at 3 mm, whole stack: 81 -> 130 ms; the worst
  /// addSlice of the bunny at 1 mm 7.1 -> 8.4 ms). Plain steps, one band per contour and
  /// nothing starting or ending, are not tested: there it cost twice the build time on the
  /// bunny at 1 mm, turned the phantom gland's domed ends and a standing torus's level faces
  /// into terraces (2.5 times the triangles) and still left the bunny cut along y short of
  /// marching cubes. Default 0.35, side by side with 0 (marching cubes in brackets): bunny cut
  /// along its x axis at 2 / 3 mm 1.51 / 2.23 -> 1.49 / 1.66 mm Hausdorff (1.25 / 1.74), femur
  /// at 3 mm 2.20 -> 2.05 mm (2.17), 8 -> 6 components, Euler 16 -> 12 (true 1, -2); every
  /// analytic solid, the bunny along z and y and the phantom's prostate and tube unchanged
  /// (lying torus draws: median 1.40 mm either way). At 0.4 the bunny along x at 3 mm keeps
  /// a 1.83 mm step.
  double staircaseDeviationPerSpacing = 0.35;
  /// Correspondence's third chance (CorrespondOptions::nearReachMm), in slice spacings: a
  /// section that ends and one that starts in the same band step, both overlapping nothing,
  /// are one part (or hole) that moved sideways when their outlines come closer than this
  /// (0: off). The first step of a rod, vessel or channel narrower than the spacing has no
  /// drift to predict it by. Side by side with 0 (implicit_shapes.hpp, 12 slices, about 2.1
  /// mm apart): obliqueRod 12 parts -> 1, Hausdorff 0.93 -> 0.76 mm; obliqueChannel 11
  /// closed bubbles -> one tunnel (Euler 22 -> 0), 0.90 -> 0.64 mm; at 20 slices the channel
  /// lost its tunnel without it (Euler 2 -> 0); dicompyler's left lung 32 -> 29 components,
  /// one more staircase step (33); the femur, bunny and every other analytic solid the same.
  double continuationReachPerSpacing = 1.5;
  TileOptions tile;
  CapOptions cap;
  CorrespondOptions correspond;
  std::size_t expectedSlices = 0;  ///< reserve for this many slices up front (0: grow)
};

/// Builds a closed surface one slice at a time. At any moment mesh() is closed: the ends carry
/// caps, and the top caps are replaced by the next slice's bands and new caps.
///
/// A slice may hold any number of disjoint contours (any orientation): they are nested per
/// slice (outer boundaries, holes, islands in holes) and linked to the previous slice's by true
/// overlap, the drift prediction and, for sections left alone, nearness (correspond.hpp). Each
/// class of linked contours becomes: one band (1–1, holes included), branch bands split by a ridge
/// of transvertices (1→N, N→1; branch.hpp), caps for parts and holes that end or start between the
/// slices (a hole's cap faces into its cavity; an ending outer contour with holes gets a flat lid
/// over the annulus). A class linking several contours on both sides (N→M) is split by overlap
/// area, largest link first, into groups that stay 1–1, 1→N or N→1 (tiled as above); contours left
/// with no link are capped, and each split is reported in warnings(). Where the class's links all
/// come from the drift prediction (no overlap in place) it is capped on both sides and reported.
///
/// Mesh layout (what lets a slice cost the same whatever the mesh size): vertices are
/// [slice 0][bottom caps][slice 1][ridges 0-1]...[slice k][ridges][top caps]; strips, fans and
/// loose triangles are [bottom caps][band step 0-1]...[band step k-1 - k][top caps]. The top
/// caps are always last, so removing them is a truncation. replaceSlice appends the re-tiled
/// band steps and leaves the old ones as cleared ranges (kRestart / degenerate triangles) and
/// the old vertices unreferenced; compact() removes them. addSlice does the same with the band
/// step below the previous slice when parts or holes started there (their caps are shaped by
/// the sections above them, known only now).
///
/// Contours must be simple polygons (checkContour / the stack reader check that; addSlice does
/// not re-check self-crossings, which would cost more than the reconstruction).
///
/// Thread rules: one thread at a time (not internally synchronised). mesh() is valid until
/// the next addSlice/replaceSlice.
class SurfaceBuilder {
 public:
  explicit SurfaceBuilder(SurfaceOptions options = {});

  /// Adds a slice above the current top (zMm strictly greater than the last slice's) and
  /// returns what changed. Cost is proportional to the new slice and the one below it, never
  /// to the mesh. Errors (BadInput, mesh unchanged): z not above the last slice or not finite,
  /// a contour with fewer than 3 points or non-finite coordinates, contours that cross or
  /// touch each other.
  [[nodiscard]] Expected<MeshDelta> addSlice(const SliceContours& slice);

  /// Replaces slice `index` (e.g. re-segmented); its z must stay strictly between its
  /// neighbours. Re-tiles only the band steps touching it (and the caps next to it).
  [[nodiscard]] Expected<MeshDelta> replaceSlice(std::size_t index, const SliceContours& slice);

  /// The current closed mesh (may hold cleared ranges after replaceSlice, or after addSlice
  /// re-tiled a band step; see compact()).
  [[nodiscard]] const StripMesh& mesh() const { return mesh_; }

  [[nodiscard]] std::size_t sliceCount() const { return slices_.size(); }

  /// The tessellated contour `contour` of a slice (mm, in plane zMm; CCW for outer boundaries,
  /// CW for holes). Valid until the next change.
  [[nodiscard]] const std::vector<Vec2>& tessellated(std::size_t slice,
                                                     std::size_t contour = 0) const {
    return slices_[slice].contours[contour].tess;
  }
  [[nodiscard]] double sliceZ(std::size_t slice) const { return slices_[slice].zMm; }

  /// How many band steps are tiled as staircases now (SurfaceOptions::staircaseWhereCrossing:
  /// steps whose tiling crossed itself).
  [[nodiscard]] std::size_t staircaseSteps() const;

  /// Total repeated ("swap") indices in the live band strips.
  [[nodiscard]] std::size_t swapCount() const;

  /// Things the builder closed but could not join as the overlaps say (N→M classes and how they
  /// were split, branches no part of the trunk reached), one message each, naming the slices
  /// and contours. A band step built again (replaceSlice, caps reshaped) reports again.
  [[nodiscard]] const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  struct ContourRec {
    std::vector<Vec2> tess;  // tessellated; CCW outer, CW hole
    bool isHole = false;
    int depth = 0;  // nesting depth (0 outer, 1 hole, 2 island, ...)
    int parent = -1;
    std::uint32_t firstVertex = 0;  // mesh index of tess[0]
    Vec2 centroid;
    Vec2 driftPerMm;            // centroid motion per mm from its 1-1 partner below
    double areaMm2 = 0.0;       // enclosed area of tess
    double areaBelowMm2 = 0.0;  // area of its 1-1 partner below (0: none)
    double areaAboveMm2 = 0.0;  // area of its 1-1 partner above (0: none, or not known yet)
  };
  struct Region {
    IndexRange vertices, strips, fans, triangles;
  };
  struct SliceRecord {
    double zMm = 0.0;
    std::vector<ContourRec> contours;
    Region band;  // the band step (slice-1, slice); empty for slice 0
    std::size_t swaps = 0;
    bool startCaps = false;     // the band step below capped parts or holes starting here
    bool endCapsBelow = false;  // ... and parts or holes ending at the slice below
    bool staircase = false;     // the band step below is a staircase (appendStaircase)
  };

  Expected<void> prepare(const SliceContours& slice, std::size_t index, SliceRecord& rec);
  void appendSliceVertices(SliceRecord& rec, MeshDelta& d);
  void appendBandStep(std::size_t lower, MeshDelta& d);
  // Splits each N→M class (several contours on both sides) of the band step between L and U
  // into classes that can be tiled: links by overlap area (those of at least the
  // correspondence rule's minOverlapFraction of the smaller contour), largest first, each
  // kept when its group stays one-to-one, 1→N or N→1; contours left without a link are
  // capped as ending or starting. Reports each split in warnings() (`between` names the
  // step). Cost: one polygon clipping per pair of the class's contours.
  void splitManyToMany(const SliceRecord& L, const SliceRecord& U, const std::string& between,
                       std::vector<CorrespondenceClass>& classes);
  // The band between contour a of slice L and b of the slice U above it, linked one to one:
  // tiled directly, or through their half-way section when their shapes differ much
  // (surface_bands.cpp). Sets b's drift and both contours' areas across the band.
  void appendOneToOneBand(SliceRecord& L, ContourRec& a, SliceRecord& U, ContourRec& b,
                          MeshDelta& d);
  // That band through the half-way section of a and b (detail::midSection, the centroids
  // aligned or not); false, with d and U's swap count as they were, when there is no
  // section, or when, in place, the band's new triangles cross each other.
  bool appendOneToOneThroughMid(const SliceRecord& L, const ContourRec& a, SliceRecord& U,
                                const ContourRec& b, MeshDelta& d, bool alignCentroids);
  // How a branching band went through its half-way sections: tiled, not tried because its
  // contours do not differ much, or declined (holes, no limit, sections that do not fit, new
  // triangles that cross: nothing appended).
  enum class MidTiling { kTiled, kShapesAlike, kDeclined };
  // A branching band (the trunk contour on one slice, the branches on the other) whose
  // contours differ much, tiled through its half-way sections (surface_bands.cpp); anything
  // but kTiled leaves d as it was and the caller tiles the band directly. U is the upper
  // slice (its swap count). `always`: whether they differ or not (the retry of a direct split
  // whose triangles crossed).
  MidTiling appendBranchThroughMid(const SliceRecord& trunkSlice, const ContourRec& trunk,
                                   const SliceRecord& branchSlice,
                                   std::span<const std::uint32_t> branchIdx, SliceRecord& U,
                                   MeshDelta& d, bool always = false);
  // A trunk (contour `trunk` of trunkSlice) whose only hole is `pit`, a hole over none of the
  // branches' material surrounded by them, split into one sector per branch
  // (splitAnnulusForBranches; surface_bands.cpp): false, nothing appended, when the sectors do
  // not fit or their triangles cross.
  bool appendAnnulusSplit(const SliceRecord& trunkSlice, std::uint32_t trunk, std::uint32_t pit,
                          const SliceRecord& branchSlice, std::span<const std::uint32_t> branchIdx,
                          SliceRecord& U, MeshDelta& d);
  // A canyon class whose holes are notches (a C on the trunk's slice closing into an O on the
  // other), closed at mid-height: flat where it has one hole (appendNotchFlat), else through
  // the other slice's contours copied at mid-height (the notch closes over in the trunk's half
  // of the step, and the contours rise straight from there; surface_canyons.cpp). False,
  // nothing appended, when the class is not such a notch, the split leaves a contour out, or
  // its triangles cross.
  bool appendCanyonThroughMid(const SliceRecord& trunkSlice, const ContourRec& trunk,
                              const SliceRecord& branchSlice,
                              std::span<const std::uint32_t> branchIdx, SliceRecord& U,
                              MeshDelta& d);
  // The notch of such a class closed flat at mid-height: the trunk rises straight to it, the
  // notch's region there is a flat ceiling (or floor), and the other slice's contours, made at
  // mid-height of the trunk's rim and their own arcs across the notch, reach their slice one
  // to one (surface_canyons.cpp). One hole only; nearMm: how close a trunk vertex must be to
  // a contour's rim to be on it. False, nothing appended, when the rims do not cut the trunk
  // into one outer run, a wall, one hole run and a wall, or the triangles cross.
  bool appendNotchFlat(const SliceRecord& trunkSlice, const ContourRec& trunk,
                       const SliceRecord& branchSlice, std::span<const std::uint32_t> branchIdx,
                       double nearMm, SliceRecord& U, MeshDelta& d);
  // Pit canyons of a branch's band (surface_canyons.cpp): the branch (planar, at zBranch,
  // with mesh ids) is the trunk of a second split among its loop on the first trunk
  // (projected: the outer contour) and the trunk slice's pits inside that loop. False, nothing
  // appended, when no pit opens (the caller tiles the band as usual); opened pits leave
  // `pits`, the others stay.
  bool openPits(const BranchLoop& loop, std::span<const Vec2> branch,
                std::span<const std::uint32_t> branchIds, double zBranch,
                const SliceRecord& trunkSlice, std::vector<std::uint32_t>& pits, bool splitsUp,
                SliceRecord& U, MeshDelta& d);
  // The band step between L and U tiled as a staircase (staircase.hpp; surface_staircase.cpp)
  // into d: each contour of L rises straight to mid-height and each of U falls to it, and the
  // terrace there is flat: one strip per wall (its swaps added to U's), the terrace as loose
  // triangles. False, nothing appended, when the staircase cannot be formed.
  bool appendStaircase(const SliceRecord& L, SliceRecord& U, MeshDelta& d);
  // A slice's tessellated contours as the staircase functions read them (borrowed from s).
  static std::vector<std::span<const Vec2>> outlinesOf(const SliceRecord& s);
  // A loop of the plane z (mm) in 3D.
  static std::vector<Vec3> atZ(std::span<const Vec2> loop, double z);
  // Contours of slice s nested directly in contour `parent` (its holes, or a hole's islands).
  static std::size_t childCount(const SliceRecord& s, std::uint32_t parent);
  // Tiles the band between loops a and b (3D, with mesh ids) into d, the lower one first
  // (aBelow: a is the lower), adding its swaps to U's.
  void appendBand(std::span<const Vec3> a, std::span<const std::uint32_t> ia,
                  std::span<const Vec3> b, std::span<const std::uint32_t> ib, bool aBelow,
                  SliceRecord& U, MeshDelta& d);
  // Where a tiling attempt began: the sizes of d's vertices, strips, fans and loose
  // triangles and U's swap count then.
  struct DeltaMark {
    std::size_t vertices = 0, strips = 0, fans = 0, triangles = 0, swaps = 0;
  };
  static DeltaMark markOf(const MeshDelta& d, const SliceRecord& U) {
    return {d.vertices.size(), d.strips.size(), d.fans.size(), d.triangles.size(), U.swaps};
  }
  // Removes everything appended to d since `since` and puts U's swap count back.
  static void undoSince(MeshDelta& d, const DeltaMark& since, SliceRecord& U) {
    d.vertices.resize(since.vertices);
    d.strips.resize(since.strips);
    d.fans.resize(since.fans);
    d.triangles.resize(since.triangles);
    U.swaps = since.swaps;
  }
  // True when the strips, fans and loose triangles appended since `since` do not cross each
  // other; otherwise everything appended to d since then is removed again and U's swap count
  // goes back (false).
  bool keepUnlessCrossing(MeshDelta& d, const DeltaMark& since, const SliceRecord& a,
                          const SliceRecord& b, SliceRecord& U) const;
  // The strips, fans and loose triangles appended to d since the given offsets, as a mesh
  // of their own (a copy of the vertices they use; surface_bands.cpp).
  StripMesh piecesSince(const MeshDelta& d, std::size_t stripsFrom, std::size_t fansFrom,
                        std::size_t trianglesFrom) const;
  // How many pairs of the triangles appended to d since the given offsets (strips, fans,
  // loose triangles) cross each other, with the distance tolerance relative to the band step
  // between slices a and b (surface_bands.cpp).
  std::size_t crossingsSince(const MeshDelta& d, std::size_t stripsFrom, std::size_t fansFrom,
                             std::size_t trianglesFrom, const SliceRecord& a,
                             const SliceRecord& b) const;
  void appendEndCaps(std::size_t slice, const std::vector<std::uint32_t>& contours, double heightMm,
                     MeshDelta& d);
  Region appendAllCaps(std::size_t slice, bool top, MeshDelta& d);
  void rebuildAll(MeshDelta& d);
  void beginDelta(MeshDelta& d) const;
  double capHeight(std::size_t slice, bool top) const;
  double lidScale(const ContourRec& c, bool top) const;
  static void clearRegion(const Region& r, MeshDelta& d);
  void redoStartCaps(std::size_t slice, MeshDelta& d);
  void retileBandStep(std::size_t lower, MeshDelta& d);
  std::vector<std::uint32_t> idsOf(const ContourRec& c) const;
  static double materialFraction(const ContourRec& hole, const SliceRecord& other);
  // Moves each hole that starts or ends over no material of the other slice into its outer
  // contour's class: canyon[c] marks a 1-1 class that took holes (a canyon split), and
  // branchPits[c] the holes of a branching trunk (class c), opened beside a branch.
  static void joinCanyons(const SliceRecord& L, const SliceRecord& U,
                          std::vector<CorrespondenceClass>& classes, std::vector<bool>& canyon,
                          std::vector<std::vector<std::uint32_t>>& branchPits);

  SurfaceOptions options_;
  StripMesh mesh_;
  std::vector<SliceRecord> slices_;
  Region bottomCaps_, topCaps_;
  TileScratch scratch_;
  BandTiling tiling_;
  std::vector<Vec2> work_;
  std::vector<std::uint32_t> tessIdx_;
  std::vector<std::vector<Vec2>> onContour_;  // prepare: a slice's outlines before keepContourArea
  std::vector<Vec2> mid_, midTess_;           // a band's half-way section, traced and tessellated
  std::vector<std::string> warnings_;
};

/// Batch reconstruction: a loop of addSlice over the stack, compacted (no cleared ranges).
/// Errors name the slice.
[[nodiscard]] Expected<StripMesh> reconstruct(const ContourStack& stack,
                                              const SurfaceOptions& options);

}  // namespace contessa::recon
