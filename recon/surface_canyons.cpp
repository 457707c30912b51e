// SurfaceBuilder's canyon decisions (surface_builder.hpp): which holes that start or end
// between two slices open into the outside (a notch closing over, as a C closes into an O, or
// a pit in an end face) instead of being closed by a cap, and which band they join. The
// tiling itself is appendBandStep's (surface_builder.cpp) and splitForBranches' (branch.cpp).
#include "recon/surface_builder.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

#include "recon/branch.hpp"
#include "recon/correspond.hpp"
#include "recon/detail/branch_medial.hpp"

namespace contessa::recon {
namespace {

// A hole that starts or ends over less than this fraction of material on the other slice
// opens into the outside there (a canyon); otherwise it is closed by a cap.
constexpr double kCanyonMaxMaterial = 0.5;
// A canyon's hole is a notch (the bay of a C closing into an O) when at least this fraction of
// its vertices lie within this many slice spacings of the trunk's boundary.
constexpr double kNotchRimFraction = 0.5;
constexpr double kNotchRimNearPerSpacing = 0.5;

}  // namespace

double SurfaceBuilder::materialFraction(const ContourRec& hole, const SliceRecord& other) {
  // The material of a slice is its outer contours and islands less its holes (they nest
  // without overlapping), so the overlaps add up with alternating signs (overlapAreaMm2
  // rejects contours whose boxes are apart before clipping).
  if (hole.areaMm2 <= 0.0) return 1.0;
  double material = 0.0;
  for (const ContourRec& c : other.contours) {
    const double overlap = overlapAreaMm2(hole.tess, c.tess);
    material += c.isHole ? -overlap : overlap;
  }
  return std::clamp(material / hole.areaMm2, 0.0, 1.0);
}

void SurfaceBuilder::joinCanyons(const SliceRecord& L, const SliceRecord& U,
                                 std::vector<CorrespondenceClass>& classes,
                                 std::vector<bool>& canyon,
                                 std::vector<std::vector<std::uint32_t>>& branchPits) {
  // Canyons (Bajaj, Coyle & Lin): a hole that starts in the upper slice over no material of
  // the lower one (inside the notch of the contour around it, as a C closes into an O, or
  // beyond its rim, as a pit in a bone's end face opens downward) is where the outside closes
  // over. It joins its outer contour's band as a branch, so the notch's walls (the pit's
  // rim) become the hole's. The same upside down for a hole that ends by opening upward.
  // Several such holes may join one band; the band must have one contour on the other side.
  for (std::size_t ci = 0; ci < classes.size(); ++ci) {
    CorrespondenceClass& hc = classes[ci];
    const bool starts = hc.lower.empty() && hc.upper.size() == 1;
    const bool ends = hc.upper.empty() && hc.lower.size() == 1;
    if (!starts && !ends) continue;
    const SliceRecord& own = starts ? U : L;
    const SliceRecord& other = starts ? L : U;
    const ContourRec& hole = own.contours[starts ? hc.upper[0] : hc.lower[0]];
    if (!hole.isHole || hole.parent < 0) continue;
    if (materialFraction(hole, other) >= kCanyonMaxMaterial) continue;  // an ordinary hole: a cap
    const auto parent = static_cast<std::uint32_t>(hole.parent);
    for (std::size_t cj = 0; cj < classes.size(); ++cj) {
      CorrespondenceClass& pc = classes[cj];
      std::vector<std::uint32_t>& ownSide = starts ? pc.upper : pc.lower;
      const std::vector<std::uint32_t>& otherSide = starts ? pc.lower : pc.upper;
      if (ownSide.empty() || ownSide[0] != parent || otherSide.empty()) continue;
      if (otherSide.size() > 1) {  // the outer contour is a trunk that branches
        if (ownSide.size() != 1) break;
        branchPits[cj].push_back(starts ? hc.upper[0] : hc.lower[0]);
      } else {
        if (ownSide.size() != 1 && !canyon[cj]) break;  // N->1 branching: capped
        ownSide.push_back(starts ? hc.upper[0] : hc.lower[0]);
        canyon[cj] = true;
      }
      hc.lower.clear();
      hc.upper.clear();
      break;
    }
  }
}

}  // namespace contessa::recon

namespace contessa::recon {

bool SurfaceBuilder::appendCanyonThroughMid(const SliceRecord& trunkSlice, const ContourRec& trunk,
                                            const SliceRecord& branchSlice,
                                            std::span<const std::uint32_t> branchIdx,
                                            SliceRecord& U, MeshDelta& d) {
  const double zT = trunkSlice.zMm, zB = branchSlice.zMm, dz = std::abs(zB - zT);
  const bool splitsUp = zT < zB;
  const auto trunkIndex = static_cast<std::uint32_t>(&trunk - trunkSlice.contours.data());
  if (branchIdx.size() < 2 || trunk.isHole || childCount(trunkSlice, trunkIndex) > 0) return false;
  // The outer contour's only holes are the canyon's, and they hold no islands.
  if (childCount(branchSlice, branchIdx[0]) != branchIdx.size() - 1) return false;
  std::vector<std::vector<Vec2>> branches;
  for (std::size_t k = 0; k < branchIdx.size(); ++k) {
    const ContourRec& br = branchSlice.contours[branchIdx[k]];
    if ((k == 0) == br.isHole || childCount(branchSlice, branchIdx[k]) > (k == 0 ? branchIdx.size() - 1 : 0))
      return false;
    branches.push_back(br.tess);
  }
  // Notches only: most of each hole's rim runs along the trunk's (the C's bay), not a pit
  // beyond the trunk's rim.
  const double near = kNotchRimNearPerSpacing * dz;
  for (std::size_t k = 1; k < branches.size(); ++k) {
    std::size_t along = 0;
    for (const Vec2& q : branches[k])
      along += detail::distanceToPolygon(q, trunk.tess, true) <= near ? 1 : 0;
    if (static_cast<double>(along) < kNotchRimFraction * static_cast<double>(branches[k].size()))
      return false;
  }
  const double zMid = 0.5 * (zT + zB);
  const std::size_t v0 = d.vertices.size(), s0 = d.strips.size(), f0 = d.fans.size();
  const std::size_t swaps0 = U.swaps;
  auto next = static_cast<std::uint32_t>(d.keepVertices + d.vertices.size());
  // The other slice's contours, copied at mid-height: the notch closes in the trunk's half.
  std::vector<std::vector<std::uint32_t>> midIds(branches.size());
  for (std::size_t k = 0; k < branches.size(); ++k) {
    for (const Vec2& q : branches[k]) {
      d.vertices.push_back(toVec3f(Vec3{q.x, q.y, zMid}));
      midIds[k].push_back(next++);
    }
  }
  const BranchSplit split =
      splitForBranches(trunk.tess, idsOf(trunk), zT, branches, zMid, next, true, near);
  bool fits = split.loops.size() == branches.size();
  for (const BranchLoop& l : split.loops) fits = fits && l.ids.size() >= 3;
  if (!fits) {
    d.vertices.resize(v0);
    return false;
  }
  for (const Vec3& v : split.transvertices) d.vertices.push_back(toVec3f(v));
  for (std::size_t k = 0; k < branches.size(); ++k) {
    const ContourRec& br = branchSlice.contours[branchIdx[k]];
    const std::vector<Vec3> mid = atZ(br.tess, zMid);
    appendBand(split.loops[k].points, split.loops[k].ids, mid, midIds[k], splitsUp, U, d);
    appendBand(mid, midIds[k], atZ(br.tess, zB), idsOf(br), splitsUp, U, d);
  }
  return keepUnlessCrossing(d, v0, s0, f0, swaps0, trunkSlice, branchSlice, U);
}

}  // namespace contessa::recon
