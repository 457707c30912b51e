// Private helper of recon/surface_bands.cpp (SurfaceBuilder): the section half-way between two
// contours of a one-to-one band (or a trunk and its branches) whose shapes differ much (a lobe that
// ends between the slices, a notch that fills in), by shape-based interpolation: the zero set of
// the mean of the two contours' (or the trunk's and the branches' union's) signed distances. Tiling
// the band through it halves the span of the triangles that would otherwise cut straight across the
// difference.
//
// Units: mm. Threads: pure functions of their arguments; any thread may call them.
#pragma once

#include <span>
#include <vector>

#include "recon/geometry.hpp"

namespace contessa::recon::detail {

/// Whether the two contours' shapes differ by more than gapMm: some vertex of one is further
/// than that from the other's boundary, with `b` moved so the centroids align and scaled to
/// the same area (a shifted, oblique or shrinking section is not a change of shape). Typically
/// O(|a| + |b|) where they agree.
[[nodiscard]] bool shapesDiffer(std::span<const Vec2> a, std::span<const Vec2> b, double gapMm);

/// The section half-way between contours a (lower) and b (upper), both outer (CCW) or both
/// holes (CW): the zero set of (d_a + d_b) / 2, the contours as they lie, traced by marching
/// squares on a grid of `finestPixelMm` (coarser for sections over about 500 pixels across:
/// at most 512 x 512 points); in the contours' orientation, untessellated. With
/// `alignCentroids`, b is first moved so the centroids align and the section then moved half
/// of the way back (a shifted disc gives the disc half-way; but where a lobe that ends moves
/// the centroid, the alignment moves what both contours share off itself: a slot both have
/// fills in). False when it is not exactly one loop (the shape splits or vanishes half-way:
/// the caller tries the other alignment or tiles a and b directly). Cost O(grid points x
/// (|a| + |b|)) over the two contours' bounding box.
[[nodiscard]] bool midSection(std::span<const Vec2> a, std::span<const Vec2> b,
                              double finestPixelMm, std::vector<Vec2>& out, bool alignCentroids);

/// Whether a trunk and its branches (a branching band's contours) differ by more than gapMm:
/// some vertex of the trunk further than that from every branch's boundary, or some vertex of
/// a branch further than that from the trunk's (no shift or scaling). O(|trunk| x |branches|)
/// at worst, about linear where they agree.
[[nodiscard]] bool branchesDiffer(std::span<const Vec2> trunk,
                                  std::span<const std::vector<Vec2>> branches, double gapMm);

/// The sections half-way between a trunk (one outer contour, CCW) and its branches (outer
/// contours of the other slice, disjoint, CCW) of a branching band, by the same interpolation
/// without the centroid shift: the zero set of (d_trunk + min_k d_branch[k]) / 2 (the
/// branches' union's signed distance), one CCW loop per piece of the section, untessellated,
/// in `out` (replaced). False when the section is empty or has a hole. Cost O(grid points x
/// (|trunk| + the branches' points)) over the contours' bounding box.
[[nodiscard]] bool midSections(std::span<const Vec2> trunk,
                               std::span<const std::vector<Vec2>> branches, double finestPixelMm,
                               std::vector<std::vector<Vec2>>& out);

}  // namespace contessa::recon::detail
