// contessa::recon — joining a slice's overlapping contours into the boundary of their union,
// for contour stacks whose parts overlap (a mesh of interpenetrating parts cut into contours,
// structures drawn over each other). The surface builder itself requires disjoint contours
// (nesting.hpp); this is the opt-in step before it (`contessa recon --merge-overlaps`).
#pragma once

#include <cstddef>
#include <string>

#include "platform/error.hpp"
#include "recon/geometry.hpp"

namespace contessa::recon {

/// What mergeOverlappingContours did to one slice. Plain data.
struct MergedSlice {
  SliceContours slice;          ///< the slice with every overlapping group replaced by its union
  std::size_t groups = 0;       ///< groups of crossing contours merged (0: slice unchanged)
  std::size_t contoursIn = 0;   ///< contours those groups held
  std::size_t contoursOut = 0;  ///< loops their unions gave
};

/// Replaces each group of contours whose boundaries cross or touch (crossingContourPairs,
/// joined transitively) by the boundary loops of the union of their regions: overlapping
/// parts become one part, overlapping holes of one part one hole. A group's kind comes from
/// its largest contour's depth among the slice's other contours (even: parts; odd: holes of a
/// part), and every contour of it is taken as of that kind, whatever its orientation (as in
/// nestContours): a part that crosses into another part's hole is united with the hole as
/// cavity (its material inside the hole is lost; outside it lies in material anyway). Contours in
/// no group are kept as they are, in input order; each group's loops take the place of its
/// first contour. Loops come out simple and pairwise disjoint (Clipper's strictly simple union
/// on its 0.1 µm grid), holes of a union (parts that close a ring) included; nestContours then
/// orients everything as usual.
///
/// `joinGapMm` > 0 (mm): contours closer than it are grouped too, and each group's union is
/// closed by a disc of half of it (gaps narrower than joinGapMm filled, no boundary moved
/// further than joinGapMm / 2, corners of the gaps rounded). Contours closer together than
/// the tessellation tolerance can have tessellations that cross each other (a chord of one
/// cutting into the other), which no later step undoes; `contessa recon --merge-overlaps`
/// passes the tolerance. 0: only contours that cross or touch are merged, exactly.
///
/// Fails with ErrorCode::BadInput on a contour nestContours would reject by itself (fewer
/// than 3 points, a coordinate that is not finite or lies beyond kMaxAbsCoordinateMm, zero
/// area), and should Clipper refuse a union; `where` (e.g. "stack.json: slice 4") prefixes
/// the message, which names the contour. Cost: the crossing pass over the slice's edges, with
/// a join gap a distance test between contours whose boxes come that close (O(n m) for two
/// such contours of n and m points), a point-in-polygon test per group against the others,
/// and a union per group.
/// Reentrant; the slice is borrowed for the call only.
[[nodiscard]] Expected<MergedSlice> mergeOverlappingContours(const SliceContours& slice,
                                                             const std::string& where,
                                                             double joinGapMm = 0.0);

}  // namespace contessa::recon
