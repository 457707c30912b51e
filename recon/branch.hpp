// contessa::recon — branching between two slices: one contour meeting several (1→N, or N→1
// read upside down). No composite contours (the paper's third guideline): the single contour
// ("trunk") is split among its branches along a ridge of transvertices placed between the
// slices on the rough medial axis of the gaps between the branches (as Bajaj, Coyle & Lin do),
// so the saddle is a real part of the surface and each branch band is one ordinary band.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "recon/geometry.hpp"

namespace contessa::recon {

/// The part of the trunk (plus ridge) that tiles with one branch: a closed loop in the trunk's
/// orientation, not planar (trunk vertices at the trunk's z, ridge vertices between the slices).
struct BranchLoop {
  std::vector<Vec3> points;        ///< mm
  std::vector<std::uint32_t> ids;  ///< mesh index of each point
};

/// The result of splitting a trunk among its branches.
struct BranchSplit {
  std::vector<Vec3>
      transvertices;  ///< new ridge vertices (mm), mesh ids firstNewId, firstNewId+1, ...
  std::vector<BranchLoop> loops;  ///< one per branch, same order; empty when no part of the
                                  ///< trunk is nearest that branch (the caller caps it)
};

/// Splits the trunk (tessellated contour at z = zTrunk whose points have mesh ids `trunkIds`)
/// among `branches` (contours at z = zBranch, same orientation as the trunk). Every trunk
/// vertex goes to its nearest branch (inside a branch counts as distance < 0), giving cyclic
/// runs. The dominant branch (nearest to most trunk vertices) may keep several runs; every
/// other branch is cleaned to one (its shortest run joins the longer neighbour). The runs of
/// other branches between two dominant runs form a pocket (one pocket when the dominant
/// branch has one run: an ordinary 1->N split). Each pocket gets a ridge tree inside the
/// trunk: its leaves are the trunk vertices where runs meet, its junctions (where three
/// branches' regions meet) are the points equidistant from those branches, chosen as the
/// triangulation of the pocket's branch polygon that best fits the branches' Voronoi diagram
/// (each junction's circle empty of other branches, inside the trunk). Ridge edges are sampled
/// about an edge length apart and each sample moved to where it is equally far from the two
/// branches it separates (a rough medial axis of the gap). Heights: a junction at mid-height;
/// a ridge point where the linear blend of the two slices' signed distances crosses zero (the
/// fraction dT / (dT + dB) of the way from the trunk, dT its depth inside the trunk, dB its
/// distance to the branches; within [0.1, 0.9]), so ridges near the trunk's rim stay low.
/// Each trunk edge lies in exactly one loop and each ridge edge in exactly two (once in each
/// direction), so the branch bands close up.
/// `boundaryOnly`: a canyon. branches[0] is an outer contour and the others are holes inside
/// it that open into the trunk's slice (over none of its material); distances are to the
/// branches' boundaries only (no "inside counts as negative") and branches[0] is the
/// dominant one. A hole the trunk's notch turns into (Bajaj's canyon: a C closing into an O)
/// keeps its run; its ridge crosses the notch outside the trunk at mid-height. A hole beside
/// the trunk (a pit in an end face: its run's chord lies in the trunk) takes its own run when
/// the outer contour's runs lie on both sides of it, else the trunk edge nearest to it, and a
/// ridge round its far side along the edge of its region (the points nearer its rim than the
/// outer contour's), outside the trunk, at the height where the blend of the slices' signed
/// distances crosses zero. A hole whose ridge or run would stray further from it than twice
/// its gap to the trunk plus its radius (and half a trunk edge), or whose run would touch
/// another hole's, gets no loop (the caller caps it).
/// `notchRimMm` > 0 (canyons only): a hole takes only the trunk vertices within that distance
/// of its rim (the bay's own rim), so the notch's walls go to the outer contour and the ridge
/// crosses the notch at its inner end; 0: every trunk vertex goes to its nearest boundary.
/// Reentrant.
[[nodiscard]] BranchSplit splitForBranches(std::span<const Vec2> trunk,
                                           std::span<const std::uint32_t> trunkIds, double zTrunk,
                                           std::span<const std::vector<Vec2>> branches,
                                           double zBranch, std::uint32_t firstNewId,
                                           bool boundaryOnly = false, double notchRimMm = 0.0);

/// A trunk with one hole (an annulus: `trunk` counter-clockwise, `hole` clockwise, both at
/// zTrunk with mesh ids) splitting into branches that surround the hole (as a tube's centre
/// opens just before its lobes part): the annulus is cut into one sector per branch by a
/// ridge from the outer contour to the hole between each two neighbouring branches, so the
/// hole opens into the gaps between the branches. Every point of the trunk goes to its
/// nearest branch and each branch must own exactly one run; each ridge ends on the hole at
/// the hole's point nearest its trunk leaf, and those ends must be distinct and meet the hole
/// in the reverse order (the hole runs clockwise). Ridge points lie on the bisector of their two
/// branches where it stays inside the annulus, at the height where the blend of the slices' signed
/// distances crosses zero (within [0.1, 0.9] of the way). Loops as splitForBranches' (trunk
/// orientation, ridge edges in two loops once each way); empty loops (the caller tiles otherwise)
/// when the runs do not fit or a ridge would leave the annulus. Reentrant.
[[nodiscard]] BranchSplit splitAnnulusForBranches(
    std::span<const Vec2> trunk, std::span<const std::uint32_t> trunkIds,
    std::span<const Vec2> hole, std::span<const std::uint32_t> holeIds, double zTrunk,
    std::span<const std::vector<Vec2>> branches, double zBranch, std::uint32_t firstNewId);

}  // namespace contessa::recon
