// SurfaceBuilder's staircase (surface_builder.hpp): a band step tiled as walls straight to
// mid-height and a flat terrace there (the geometry: staircase.cpp), the builder's last
// resort for a step whose tiling crosses itself.
#include "recon/staircase.hpp"
#include "recon/surface_builder.hpp"

namespace contessa::recon {

bool SurfaceBuilder::appendStaircase(const SliceRecord& L, const SliceRecord& U,
                                     MeshDelta& d) const {
  std::vector<std::vector<Vec2>> lower, upper;
  for (const ContourRec& c : L.contours) lower.push_back(c.tess);
  for (const ContourRec& c : U.contours) upper.push_back(c.tess);
  const std::optional<Staircase> st = staircase(lower, upper);
  if (!st) return false;
  const double zMid = 0.5 * (L.zMm + U.zMm);
  const auto base = static_cast<std::uint32_t>(d.keepVertices + d.vertices.size());
  for (const Vec2& p : st->points) d.vertices.push_back(toVec3f(Vec3{p.x, p.y, zMid}));
  auto tri = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    d.triangles.insert(d.triangles.end(), {a, b, c});
  };
  // A wall between a contour (its mesh ids) and its ring at mid-height: per contour edge, the
  // quad between the edge and the ring's points along it, split into triangles in the edge's
  // vertical plane. Wound outward either way: along the contour's direction, material on the
  // left, as every band is.
  auto wall = [&](const ContourRec& c, std::size_t k, bool below) {
    const std::vector<std::uint32_t> ids = idsOf(c);
    const std::vector<std::uint32_t>& ring = st->rings[k];
    const std::vector<std::size_t>& corner = st->corners[k];
    const std::size_t n = ids.size();
    auto mid = [&](std::size_t m) { return base + ring[m % ring.size()]; };
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t a = ids[i], b = ids[(i + 1) % n];
      const std::size_t from = corner[i], to = i + 1 < n ? corner[i + 1] : ring.size();
      if (below) {  // the contour is the wall's foot
        tri(a, b, mid(to));
        for (std::size_t m = from; m < to; ++m) tri(a, mid(m + 1), mid(m));
      } else {  // the contour is the wall's top
        for (std::size_t m = from; m < to; ++m) tri(mid(m), mid(m + 1), a);
        tri(mid(to), b, a);
      }
    }
  };
  for (std::size_t k = 0; k < L.contours.size(); ++k) wall(L.contours[k], k, true);
  for (std::size_t k = 0; k < U.contours.size(); ++k) wall(U.contours[k], L.contours.size() + k, false);
  for (const auto& t : st->terrace) tri(base + t[0], base + t[1], base + t[2]);
  return true;
}

}  // namespace contessa::recon
