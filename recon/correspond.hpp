// contessa::recon — correspondence between the contours of two adjacent slices: which lower
// contours and which upper contours bound the same part (or the same hole) of the solid, by
// the true overlap of their filled regions.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "recon/geometry.hpp"

namespace contessa::recon {

/// A contour as correspondence sees it: its polygon (mm, any orientation; closed, last point not
/// repeated, simple — as checkContour leaves it) and whether it bounds a hole. The points are
/// borrowed; they must outlive the call that reads them.
struct RegionRef {
  std::span<const Vec2> points;
  bool isHole = false;
};

/// Contours that belong together between a lower and an upper slice: a connected component of
/// the overlap graph. `lower`/`upper` hold indices into the inputs, each sorted ascending;
/// exactly one of them may be empty (a part or hole that ends: lower only; that starts: upper
/// only). All contours of one class are of the same kind (all holes or all outers/islands).
struct CorrespondenceClass {
  std::vector<std::uint32_t> lower, upper;
  friend bool operator==(const CorrespondenceClass&, const CorrespondenceClass&) = default;
};

/// Tuning of correspond(). Plain data.
struct CorrespondOptions {
  /// Overlap area / the smaller polygon's area needed to link two contours.
  double minOverlapFraction = 0.01;
  /// Third chance (near continuation), mm; 0 turns it off: a lower and an upper contour of
  /// one kind that are both still without a partner after the overlap rule and the drift
  /// pass are linked when their outlines come closer than this (nearest pairs first, each
  /// contour in one such link at most). SurfaceBuilder sets it per band step from
  /// SurfaceOptions::continuationReachPerSpacing.
  double nearReachMm = 0.0;
};

/// Links every lower contour to the upper contours of the same kind (hole with hole,
/// outer/island with outer/island) whose filled polygons overlap, and returns the connected
/// components of that overlap graph.
///
/// The rule: lower contour i and upper contour j are linked when they are of the same kind and
/// area(fill(i) ∩ fill(j)) > 0 and ≥ minOverlapFraction · min(area(i), area(j)). Areas and the
/// intersection are exact polygon clipping (Clipper) on integer coordinates at 0.1 µm, after a
/// bounding-box rejection; the fill is non-zero winding, so orientation does not matter.
/// Second chance (the paper's cross-shadow idea): when `lowerDriftMm` is non-empty it must
/// hold one vector per lower contour, lowerDriftMm[i] being how far lower contour i's centroid
/// is predicted to move between the two slices (the caller extrapolates it from the last two
/// slices). Every lower contour left without a partner by the rule is shifted by its drift and
/// tested again, by the same rule, against the upper contours that the rule left without a
/// partner (that set is fixed before the second pass, so two unlinked lower contours may both
/// reach one unlinked upper contour). A non-finite drift is treated as none.
/// Third chance, when options.nearReachMm > 0: a lower and an upper contour of the same kind
/// that are both still alone (no link from either pass) are linked when the least distance
/// between their outlines (from each one's vertices to the other's edges) is below
/// nearReachMm; the candidate pairs are taken nearest first, and a contour linked this way
/// takes no second link. This is the first step of a thin oblique part or hole (a rod, a
/// vessel, a channel narrower than the slice spacing) whose sections never overlap and have no
/// drift yet: without it each section reads as a part that ends and one that starts (a chain
/// of separate blobs or closed bubbles). It never links a contour that overlaps anything, so
/// a part that ends beside one that continues (a lobe's tip) is still capped.
///
/// Limits of the rule:
/// - A part that moves more than its own width per slice (a thin oblique rod, a vessel crossing
///   slices at a shallow angle) has no overlap and is not linked unless a drift estimate
///   brings it back over its successor; it then reads as one part that ends and one that starts.
/// - Two contours that touch only at a point or along an edge overlap by zero area and are not
///   linked; neither are overlaps below minOverlapFraction (a sliver from neighbouring parts).
/// - Kinds never mix, even where a hole's filled polygon overlaps an outer contour: a hole that
///   closes off between slices shows up as a hole that ends, not as a link to the outer contour.
/// - Any overlap links, so two parts that both overlap one contour of the other slice join one
///   class (branching N→M is a class with several contours on both sides); the rule does not
///   judge whether the overlap is plausible anatomy.
/// - Contours with fewer than 3 points, zero area, or a coordinate that is not finite or beyond
///   kMaxAbsCoordinateMm (contour_ops.hpp) are never linked (each forms its own class).
///
/// Returns the classes ordered by their smallest lower index, then the classes with no lower
/// contour ordered by their upper index; every input index appears in exactly one class.
/// Cost: O(L·U) bounding-box tests plus one clipping, O((n+m) log(n+m)), per pair whose boxes
/// overlap; the third chance adds O(n·m) per pair of lone contours whose boxes come within
/// nearReachMm. Allocates; reentrant, no globals: any thread may call it. Cannot fail (a
/// `lowerDriftMm` of the wrong size is a programmer error, asserted).
[[nodiscard]] std::vector<CorrespondenceClass> correspond(std::span<const RegionRef> lower,
                                                          std::span<const RegionRef> upper,
                                                          const CorrespondOptions& options,
                                                          std::span<const Vec2> lowerDriftMm = {});

/// The linking rule of correspond() on its numbers: an overlap of `overlapMm2` links two
/// contours of areas `aMm2` and `bMm2` when it is > 0 and at least minOverlapFraction of the
/// smaller area. For callers that regroup a class by its overlaps (SurfaceBuilder's N→M split).
[[nodiscard]] bool overlapLinks(double overlapMm2, double aMm2, double bMm2,
                                const CorrespondOptions& options);

/// Area (mm²) of the intersection of two filled polygons (any orientation, non-zero winding),
/// by Clipper on integer coordinates at 0.1 µm. 0 when either polygon has fewer than 3 points
/// or a coordinate that is not finite or beyond kMaxAbsCoordinateMm. Used by the canyon and
/// branching half-way section rules, tests and diagnostics; reentrant.
[[nodiscard]] double overlapAreaMm2(std::span<const Vec2> a, std::span<const Vec2> b);

}  // namespace contessa::recon
