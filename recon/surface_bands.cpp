// SurfaceBuilder's one-to-one bands (surface_builder.hpp): two contours linked one to one are
// tiled directly (tile.hpp), or, where their shapes differ much (a lobe that ends between the
// slices, a notch that fills in), through their half-way section (detail/mid_section.hpp): a
// ring of transvertices at mid-height, so neither band's triangles cut across the difference.
// Branching bands likewise: a trunk and branches that differ much go through their half-way
// sections, in one piece (the split on the branches' side of it) or one per branch (the split
// on the trunk's side), unless the class's own new triangles would then cross.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "recon/branch.hpp"
#include "recon/correspond.hpp"
#include "recon/detail/mid_section.hpp"
#include "recon/self_intersection.hpp"
#include "recon/surface_builder.hpp"
#include "recon/tessellate.hpp"

namespace contessa::recon {

void SurfaceBuilder::appendOneToOneBand(SliceRecord& L, ContourRec& a, SliceRecord& U,
                                        ContourRec& b, MeshDelta& d) {
  const double dz = U.zMm - L.zMm;
  const double gapLimit = options_.midSectionGapPerSpacing * dz;
  bool tiled = false;
  if (gapLimit > 0.0 && detail::shapesDiffer(a.tess, b.tess, gapLimit)) {
    // The section in place first (the contours as they lie): a lobe that ends moves the
    // centroid, and aligning the centroids would move what both slices share off itself
    // (detail/mid_section.hpp). Its triangles are checked on the spot. Where they cross each
    // other (a crescent reaching a full section far beside it), where the section in place is
    // not one loop, and where a contour holds others (holes or islands, tiled by their own
    // classes: in place, the femur cut along its y axis lost a tunnel), the section with the
    // centroids aligned, as before, unchecked; where that is not one loop either, directly.
    const auto ia = static_cast<std::uint32_t>(&a - L.contours.data());
    const auto ib = static_cast<std::uint32_t>(&b - U.contours.data());
    const bool holdsOthers = childCount(L, ia) > 0 || childCount(U, ib) > 0;
    if (!holdsOthers) tiled = appendOneToOneThroughMid(L, a, U, b, d, false);
    if (!tiled) tiled = appendOneToOneThroughMid(L, a, U, b, d, true);
  }
  if (!tiled) {
    tileBand(a.tess, L.zMm, b.tess, U.zMm, options_.tile, scratch_, tiling_);
    U.swaps += appendBandStrip(tiling_, a.firstVertex, a.tess.size(), b.firstVertex, b.tess.size(),
                               d.strips, &d.fans);
  }
  b.driftPerMm = (b.centroid - a.centroid) * (1.0 / dz);
  b.areaBelowMm2 = a.areaMm2;
  a.areaAboveMm2 = b.areaMm2;
}

bool SurfaceBuilder::appendOneToOneThroughMid(const SliceRecord& L, const ContourRec& a,
                                              SliceRecord& U, const ContourRec& b, MeshDelta& d,
                                              bool alignCentroids) {
  if (!detail::midSection(a.tess, b.tess, options_.toleranceMm, mid_, alignCentroids)) return false;
  const DeltaMark mark = markOf(d, U);
  tessellateIndices(mid_, options_.toleranceMm, tessIdx_, options_.maxEdgeMm);
  const auto firstMid = static_cast<std::uint32_t>(d.keepVertices + d.vertices.size());
  const double zMid = 0.5 * (L.zMm + U.zMm);
  midTess_.clear();
  for (const std::uint32_t i : tessIdx_) midTess_.push_back(mid_[i]);
  for (const Vec2& q : midTess_) d.vertices.push_back(toVec3f(Vec3{q.x, q.y, zMid}));
  tileBand(a.tess, L.zMm, midTess_, zMid, options_.tile, scratch_, tiling_);
  U.swaps += appendBandStrip(tiling_, a.firstVertex, a.tess.size(), firstMid, midTess_.size(),
                             d.strips, &d.fans);
  tileBand(midTess_, zMid, b.tess, U.zMm, options_.tile, scratch_, tiling_);
  U.swaps += appendBandStrip(tiling_, firstMid, midTess_.size(), b.firstVertex, b.tess.size(),
                             d.strips, &d.fans);
  return alignCentroids || keepUnlessCrossing(d, mark, L, U, U);
}

std::vector<Vec3> SurfaceBuilder::atZ(std::span<const Vec2> loop, double z) {
  std::vector<Vec3> p;
  p.reserve(loop.size());
  for (const Vec2& q : loop) p.push_back({q.x, q.y, z});
  return p;
}

std::size_t SurfaceBuilder::childCount(const SliceRecord& s, std::uint32_t parent) {
  return static_cast<std::size_t>(
      std::count_if(s.contours.begin(), s.contours.end(),
                    [&](const ContourRec& c) { return c.parent == static_cast<int>(parent); }));
}

void SurfaceBuilder::appendBand(std::span<const Vec3> a, std::span<const std::uint32_t> ia,
                                std::span<const Vec3> b, std::span<const std::uint32_t> ib,
                                bool aBelow, SliceRecord& U, MeshDelta& d) {
  if (!aBelow) {
    std::swap(a, b);
    std::swap(ia, ib);
  }
  tileBand3(a, b, options_.tile, scratch_, tiling_);
  U.swaps += appendBandStrip(tiling_, ia, ib, d.strips, &d.fans);
}

SurfaceBuilder::MidTiling SurfaceBuilder::appendBranchThroughMid(
    const SliceRecord& trunkSlice, const ContourRec& trunk, const SliceRecord& branchSlice,
    std::span<const std::uint32_t> branchIdx, SliceRecord& U, MeshDelta& d, bool always) {
  const double zT = trunkSlice.zMm, zB = branchSlice.zMm;
  const bool splitsUp = zT < zB;
  const double gapLimit = options_.midSectionGapPerSpacing * std::abs(zB - zT);
  if (!(gapLimit > 0.0)) return MidTiling::kDeclined;
  // Holes inside the trunk or a branch are tiled by their own classes, which the section (of
  // the outer contours alone) could cross: such classes are tiled directly.
  const auto trunkIndex = static_cast<std::uint32_t>(&trunk - trunkSlice.contours.data());
  if (childCount(trunkSlice, trunkIndex) > 0) return MidTiling::kDeclined;
  for (const std::uint32_t bi : branchIdx)
    if (childCount(branchSlice, bi) > 0) return MidTiling::kDeclined;
  std::vector<std::vector<Vec2>> branches;
  for (const std::uint32_t bi : branchIdx) branches.push_back(branchSlice.contours[bi].tess);
  if (!always && !detail::branchesDiffer(trunk.tess, branches, gapLimit)) {
    return MidTiling::kShapesAlike;
  }
  std::vector<std::vector<Vec2>> mids;
  if (!detail::midSections(trunk.tess, branches, options_.toleranceMm, mids))
    return MidTiling::kDeclined;
  const double zMid = 0.5 * (zT + zB);
  // The sections, tessellated, and their vertices' mesh ids (appended only once all fits).
  std::vector<std::vector<Vec2>> midTess(mids.size());
  std::vector<std::vector<std::uint32_t>> midIds(mids.size());
  auto next = static_cast<std::uint32_t>(d.keepVertices + d.vertices.size());
  // Edges no longer than the spacing: the split's ridges end at the sections' vertices, and
  // a long straight edge lets a ridge leaf sit far along it (the 1->3 tube's crossings).
  const double spacing = std::abs(zB - zT);
  const double maxEdge = options_.maxEdgeMm > 0.0 ? std::min(options_.maxEdgeMm, spacing) : spacing;
  for (std::size_t k = 0; k < mids.size(); ++k) {
    tessellateIndices(mids[k], options_.toleranceMm, tessIdx_, maxEdge);
    for (const std::uint32_t i : tessIdx_) {
      midTess[k].push_back(mids[k][i]);
      midIds[k].push_back(next++);
    }
    if (midTess[k].size() < 3) return MidTiling::kDeclined;
  }
  // Either the section is still one piece (the split lies on the branches' side of it: the
  // trunk's band reaches it one to one, and it is the trunk of the split), or it has one
  // piece per branch (the split lies on the trunk's side: the pieces are the split's
  // branches, each reaching its own branch one to one). Anything else is tiled directly.
  std::vector<std::size_t> midOf(branches.size());
  BranchSplit split;
  if (mids.size() == 1) {
    split = splitForBranches(midTess[0], midIds[0], zMid, branches, zB, next);
  } else if (mids.size() == branches.size()) {
    std::vector<bool> taken(mids.size(), false);
    for (std::size_t j = 0; j < branches.size(); ++j) {
      double best = 0.0;
      std::size_t pick = mids.size();
      for (std::size_t k = 0; k < mids.size(); ++k) {
        const double o = overlapAreaMm2(midTess[k], branches[j]);
        if (o > best) best = o, pick = k;
      }
      if (pick == mids.size() || taken[pick]) return MidTiling::kDeclined;
      taken[pick] = true;
      midOf[j] = pick;
    }
    std::vector<std::vector<Vec2>> ordered;
    for (const std::size_t k : midOf) ordered.push_back(midTess[k]);
    split = splitForBranches(trunk.tess, idsOf(trunk), zT, ordered, zMid, next);
  } else {
    return MidTiling::kDeclined;
  }
  for (const BranchLoop& l : split.loops)
    if (l.ids.size() < 3) return MidTiling::kDeclined;
  const DeltaMark mark = markOf(d, U);
  for (const std::vector<Vec2>& m : midTess)
    for (const Vec2& q : m) d.vertices.push_back(toVec3f(Vec3{q.x, q.y, zMid}));
  for (const Vec3& v : split.transvertices) d.vertices.push_back(toVec3f(v));
  auto band = [&](std::span<const Vec3> a, std::span<const std::uint32_t> ia,
                  std::span<const Vec3> b, std::span<const std::uint32_t> ib) {
    appendBand(a, ia, b, ib, splitsUp, U, d);  // a on the trunk's side of b
  };
  const std::vector<std::uint32_t> trunkIds = idsOf(trunk);
  if (mids.size() == 1) {
    band(atZ(trunk.tess, zT), trunkIds, atZ(midTess[0], zMid), midIds[0]);
    for (std::size_t j = 0; j < branches.size(); ++j) {
      const ContourRec& br = branchSlice.contours[branchIdx[j]];
      band(split.loops[j].points, split.loops[j].ids, atZ(br.tess, zB), idsOf(br));
    }
  } else {
    for (std::size_t j = 0; j < branches.size(); ++j) {
      const std::size_t k = midOf[j];
      const ContourRec& br = branchSlice.contours[branchIdx[j]];
      band(split.loops[j].points, split.loops[j].ids, atZ(midTess[k], zMid), midIds[k]);
      band(atZ(midTess[k], zMid), midIds[k], atZ(br.tess, zB), idsOf(br));
    }
  }
  // The split at half the spacing can still fold where a ridge meets the section near a long
  // edge (the left lung): a class whose new triangles cross each other is undone and tiled
  // directly instead.
  return keepUnlessCrossing(d, mark, trunkSlice, branchSlice, U) ? MidTiling::kTiled
                                                                 : MidTiling::kDeclined;
}

bool SurfaceBuilder::appendAnnulusSplit(const SliceRecord& trunkSlice, std::uint32_t trunk,
                                        std::uint32_t pit, const SliceRecord& branchSlice,
                                        std::span<const std::uint32_t> branchIdx, SliceRecord& U,
                                        MeshDelta& d) {
  const ContourRec& t = trunkSlice.contours[trunk];
  const ContourRec& h = trunkSlice.contours[pit];
  // The pit must be the trunk's only hole, with no island in it and no holes in the
  // branches: their own bands could cross the sectors.
  if (childCount(trunkSlice, trunk) != 1 || h.parent != static_cast<int>(trunk) ||
      childCount(trunkSlice, pit) > 0) {
    return false;
  }
  std::vector<std::vector<Vec2>> branches;
  for (const std::uint32_t bi : branchIdx) {
    if (childCount(branchSlice, bi) > 0) return false;
    branches.push_back(branchSlice.contours[bi].tess);
  }
  const double zT = trunkSlice.zMm, zB = branchSlice.zMm;
  const bool splitsUp = zT < zB;
  const auto firstNew = static_cast<std::uint32_t>(d.keepVertices + d.vertices.size());
  const BranchSplit split =
      splitAnnulusForBranches(t.tess, idsOf(t), h.tess, idsOf(h), zT, branches, zB, firstNew);
  if (split.loops.size() != branches.size()) return false;
  const DeltaMark mark = markOf(d, U);
  for (const Vec3& v : split.transvertices) d.vertices.push_back(toVec3f(v));
  for (std::size_t j = 0; j < branches.size(); ++j) {
    const ContourRec& br = branchSlice.contours[branchIdx[j]];
    appendBand(split.loops[j].points, split.loops[j].ids, atZ(br.tess, zB), idsOf(br), splitsUp, U,
               d);
  }
  return keepUnlessCrossing(d, mark, trunkSlice, branchSlice, U);
}

bool SurfaceBuilder::keepUnlessCrossing(MeshDelta& d, const DeltaMark& since, const SliceRecord& a,
                                        const SliceRecord& b, SliceRecord& U) const {
  if (crossingsSince(d, since.strips, since.fans, since.triangles, a, b) == 0) return true;
  undoSince(d, since, U);
  return false;
}

StripMesh SurfaceBuilder::piecesSince(const MeshDelta& d, std::size_t stripsFrom,
                                      std::size_t fansFrom, std::size_t trianglesFrom) const {
  // Over their own copy of the vertices they use (kept mesh vertices below d.keepVertices,
  // the delta's above).
  StripMesh local;
  std::unordered_map<std::uint32_t, std::uint32_t> remap;
  auto copy = [&](std::span<const std::uint32_t> from, std::vector<std::uint32_t>& to) {
    for (const std::uint32_t id : from) {
      if (id == kRestart) {
        to.push_back(kRestart);
        continue;
      }
      auto [it, added] = remap.try_emplace(id, static_cast<std::uint32_t>(local.vertices.size()));
      if (added) {
        local.vertices.push_back(id < d.keepVertices ? mesh_.vertices[id]
                                                     : d.vertices[id - d.keepVertices]);
      }
      to.push_back(it->second);
    }
  };
  copy(std::span<const std::uint32_t>(d.strips).subspan(stripsFrom), local.strips);
  copy(std::span<const std::uint32_t>(d.fans).subspan(fansFrom), local.fans);
  copy(std::span<const std::uint32_t>(d.triangles).subspan(trianglesFrom), local.triangles);
  return local;
}

std::size_t SurfaceBuilder::crossingsSince(const MeshDelta& d, std::size_t stripsFrom,
                                           std::size_t fansFrom, std::size_t trianglesFrom,
                                           const SliceRecord& a, const SliceRecord& b) const {
  const StripMesh local = piecesSince(d, stripsFrom, fansFrom, trianglesFrom);
  // The tolerance relative to the band step's extent (both slices' sections, a spacing above
  // and below for caps) rather than the piece's, so nearly coplanar fan triangles are judged
  // as a whole mesh's check would judge them (the lying torus's one pair at 40 slices), and
  // the same band step gets the same verdict however the stack was built or edited.
  Vec2 lo{INFINITY, INFINITY}, hi{-INFINITY, -INFINITY};
  for (const SliceRecord* s : {&a, &b}) {
    for (const ContourRec& c : s->contours) {
      for (const Vec2& q : c.tess) {
        lo = {std::min(lo.x, q.x), std::min(lo.y, q.y)};
        hi = {std::max(hi.x, q.x), std::max(hi.y, q.y)};
      }
    }
  }
  const double dz = 3.0 * std::abs(b.zMm - a.zMm);
  const double extent = std::hypot(hi.x - lo.x, hi.y - lo.y, dz);
  return countSelfIntersections(local, 0, nullptr, extent);
}

}  // namespace contessa::recon
