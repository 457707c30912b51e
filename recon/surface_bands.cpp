// SurfaceBuilder's one-to-one bands (surface_builder.hpp): two contours linked one to one are
// tiled directly (tile.hpp), or, where their shapes differ much (a lobe that ends between the
// slices, a notch that fills in), through their half-way section (detail/mid_section.hpp): a
// ring of transvertices at mid-height, so neither band's triangles cut across the difference.
#include <cstdint>
#include <vector>

#include "recon/detail/mid_section.hpp"
#include "recon/surface_builder.hpp"
#include "recon/tessellate.hpp"

namespace contessa::recon {

void SurfaceBuilder::appendOneToOneBand(SliceRecord& L, ContourRec& a, SliceRecord& U,
                                        ContourRec& b, MeshDelta& d) {
  const double dz = U.zMm - L.zMm;
  const double gapLimit = options_.midSectionGapPerSpacing * dz;
  if (gapLimit > 0.0 && detail::shapesDiffer(a.tess, b.tess, gapLimit) &&
      detail::midSection(a.tess, b.tess, options_.toleranceMm, mid_)) {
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
  } else {
    tileBand(a.tess, L.zMm, b.tess, U.zMm, options_.tile, scratch_, tiling_);
    U.swaps += appendBandStrip(tiling_, a.firstVertex, a.tess.size(), b.firstVertex, b.tess.size(),
                               d.strips, &d.fans);
  }
  b.driftPerMm = (b.centroid - a.centroid) * (1.0 / dz);
  b.areaBelowMm2 = a.areaMm2;
  a.areaAboveMm2 = b.areaMm2;
}

}  // namespace contessa::recon
