// SurfaceBuilder's staircase (surface_builder.hpp): a band step tiled as walls straight to
// mid-height and a flat terrace there (the geometry: staircase.cpp), the builder's last
// resort for a step whose tiling crosses itself.
#include "recon/staircase.hpp"
#include "recon/surface_builder.hpp"
#include "recon/tile.hpp"

namespace contessa::recon {

std::vector<std::span<const Vec2>> SurfaceBuilder::outlinesOf(const SliceRecord& s) {
  std::vector<std::span<const Vec2>> out;
  for (const ContourRec& c : s.contours) out.emplace_back(c.tess);
  return out;
}

bool SurfaceBuilder::appendStaircase(const SliceRecord& L, SliceRecord& U, MeshDelta& d) {
  const std::optional<Staircase> st = staircase(outlinesOf(L), outlinesOf(U));
  if (!st) return false;
  const double zMid = 0.5 * (L.zMm + U.zMm);
  const auto base = static_cast<std::uint32_t>(d.keepVertices + d.vertices.size());
  for (const Vec2& p : st->points) d.vertices.push_back(toVec3f(Vec3{p.x, p.y, zMid}));
  // A wall between a contour and its ring at mid-height, one strip: per contour edge, the
  // ring's points along it are reached from the edge's start, then the edge is crossed (every
  // triangle in the edge's vertical plane). Wound outward as every band: the lower loop first.
  BandTiling tiling;
  std::vector<std::uint32_t> mid;
  auto wall = [&](const ContourRec& c, std::size_t k, bool below) {
    const std::vector<std::uint32_t> ids = idsOf(c);
    const std::vector<std::uint32_t>& ring = st->rings[k];
    const std::vector<std::size_t>& corner = st->corners[k];
    mid.clear();
    for (const std::uint32_t p : ring) mid.push_back(base + p);
    tiling.startA = tiling.startB = 0;
    tiling.moves.clear();
    const std::uint8_t onContour = below ? 0 : 1, onRing = below ? 1 : 0;
    for (std::size_t i = 0; i < ids.size(); ++i) {
      const std::size_t to = i + 1 < ids.size() ? corner[i + 1] : ring.size();
      tiling.moves.insert(tiling.moves.end(), to - corner[i], onRing);
      tiling.moves.push_back(onContour);
    }
    U.swaps += below ? appendBandStrip(tiling, ids, mid, d.strips, &d.fans)
                     : appendBandStrip(tiling, mid, ids, d.strips, &d.fans);
  };
  for (std::size_t k = 0; k < L.contours.size(); ++k) wall(L.contours[k], k, true);
  for (std::size_t k = 0; k < U.contours.size(); ++k)
    wall(U.contours[k], L.contours.size() + k, false);
  for (const auto& t : st->terrace)
    d.triangles.insert(d.triangles.end(), {base + t[0], base + t[1], base + t[2]});
  return true;
}

}  // namespace contessa::recon
