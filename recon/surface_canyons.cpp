// SurfaceBuilder's canyon decisions (surface_builder.hpp): which holes that start or end
// between two slices open into the outside (a notch closing over, as a C closes into an O, or
// a pit in an end face) instead of being closed by a cap, and which band they join. The
// tiling itself is appendBandStep's (surface_builder.cpp) and splitForBranches' (branch.cpp).
#include "recon/surface_builder.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

#include "recon/branch.hpp"
#include "recon/cap.hpp"
#include "recon/contour_ops.hpp"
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
    if ((k == 0) == br.isHole ||
        childCount(branchSlice, branchIdx[k]) > (k == 0 ? branchIdx.size() - 1 : 0))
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
  if (appendNotchFlat(trunkSlice, trunk, branchSlice, branchIdx, near, U, d)) return true;
  const double zMid = 0.5 * (zT + zB);
  const DeltaMark mark = markOf(d, U);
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
    d.vertices.resize(mark.vertices);
    return false;
  }
  for (const Vec3& v : split.transvertices) d.vertices.push_back(toVec3f(v));
  for (std::size_t k = 0; k < branches.size(); ++k) {
    const ContourRec& br = branchSlice.contours[branchIdx[k]];
    const std::vector<Vec3> mid = atZ(br.tess, zMid);
    appendBand(split.loops[k].points, split.loops[k].ids, mid, midIds[k], splitsUp, U, d);
    appendBand(mid, midIds[k], atZ(br.tess, zB), idsOf(br), splitsUp, U, d);
  }
  return keepUnlessCrossing(d, mark, trunkSlice, branchSlice, U);
}

bool SurfaceBuilder::appendNotchFlat(const SliceRecord& trunkSlice, const ContourRec& trunk,
                                     const SliceRecord& branchSlice,
                                     std::span<const std::uint32_t> branchIdx, double nearMm,
                                     SliceRecord& U, MeshDelta& d) {
  if (branchIdx.size() != 2) return false;
  const ContourRec& outer = branchSlice.contours[branchIdx[0]];
  const ContourRec& hole = branchSlice.contours[branchIdx[1]];
  const std::vector<Vec2>& c = trunk.tess;
  const std::size_t n = c.size();
  // Each trunk vertex on the outer contour's rim (0), on the hole's (1), or on a wall (2).
  std::vector<int> label(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double dO = detail::distanceToPolygon(c[i], outer.tess, true);
    const double dH = detail::distanceToPolygon(c[i], hole.tess, true);
    label[i] = std::min(dO, dH) > nearMm ? 2 : dO <= dH ? 0 : 1;
  }
  // Rotated to start the outer rim's run, the labels must read: outer+ wall* hole+ wall*.
  std::size_t s0 = n;
  for (std::size_t i = 0; i < n; ++i) {
    if (label[i] == 0 && label[(i + n - 1) % n] != 0) {
      if (s0 != n) return false;  // the outer rim in several runs
      s0 = i;
    }
  }
  if (s0 == n) return false;
  auto at = [&](std::size_t k) { return (s0 + k) % n; };
  std::size_t a = 0;
  while (a < n && label[at(a)] == 0) ++a;
  std::size_t b = a;
  while (b < n && label[at(b)] == 2) ++b;
  std::size_t e = b;
  while (e < n && label[at(e)] == 1) ++e;
  if (e == b) return false;  // no hole rim
  for (std::size_t k = e; k < n; ++k)
    if (label[at(k)] != 2) return false;
  // The other slice's arcs across the notch: the outer contour's mouth and the hole's inner
  // end (their vertices off the trunk's rim), each one run that starts next to the trunk's
  // run before it.
  auto arcOff = [&](const std::vector<Vec2>& loop, Vec2 from, Vec2 to, std::vector<Vec2>& arc) {
    const std::size_t m = loop.size();
    std::vector<bool> off(m);
    for (std::size_t i = 0; i < m; ++i)
      off[i] = detail::distanceToPolygon(loop[i], c, true) > nearMm;
    std::size_t first = m, runs = 0;
    for (std::size_t i = 0; i < m; ++i) {
      if (off[i] && !off[(i + m - 1) % m]) first = i, ++runs;
    }
    arc.clear();
    if (runs == 0) return std::all_of(off.begin(), off.end(), [](bool o) { return !o; });
    if (runs != 1) return false;
    for (std::size_t i = first; off[i % m]; ++i) arc.push_back(loop[i % m]);
    return length(arc.front() - from) + length(arc.back() - to) <=
           length(arc.front() - to) + length(arc.back() - from);
  };
  const Vec2 A = c[at(0)], B = c[at(a - 1)], D = c[at(b)], E = c[at(e - 1)];
  std::vector<Vec2> mouth, inner;
  if (!arcOff(outer.tess, B, A, mouth) || !arcOff(hole.tess, E, D, inner)) return false;
  // Both contours made at mid-height need three vertices at least (a slot narrower than the
  // contours' edges may have no arc across it).
  if (a + mouth.size() < 3 || (e - b) + inner.size() < 3) return false;

  const double zT = trunkSlice.zMm, zB = branchSlice.zMm, zMid = 0.5 * (zT + zB);
  const bool trunkBelow = zT < zB;
  const DeltaMark mark = markOf(d, U);
  auto add = [&](Vec2 q) {
    d.vertices.push_back(toVec3f(Vec3{q.x, q.y, zMid}));
    return static_cast<std::uint32_t>(d.keepVertices + d.vertices.size() - 1);
  };
  std::vector<std::uint32_t> lifted(n), mouthIds, innerIds;
  for (std::size_t i = 0; i < n; ++i) lifted[i] = add(c[i]);
  for (const Vec2& q : mouth) mouthIds.push_back(add(q));
  for (const Vec2& q : inner) innerIds.push_back(add(q));
  // The trunk rises straight to mid-height.
  appendBand(atZ(c, zT), idsOf(trunk), atZ(c, zMid), lifted, trunkBelow, U, d);
  // The other slice's contours at mid-height: the trunk's rim runs and the arcs across the
  // notch, reaching their own contours one to one.
  std::vector<Vec2> ring;
  std::vector<std::uint32_t> ringIds;
  auto reach = [&](std::size_t from, std::size_t to, const std::vector<Vec2>& arc,
                   const std::vector<std::uint32_t>& arcIds, const ContourRec& top) {
    ring.clear();
    ringIds.clear();
    for (std::size_t k = from; k < to; ++k)
      ring.push_back(c[at(k)]), ringIds.push_back(lifted[at(k)]);
    ring.insert(ring.end(), arc.begin(), arc.end());
    ringIds.insert(ringIds.end(), arcIds.begin(), arcIds.end());
    appendBand(atZ(ring, zMid), ringIds, atZ(top.tess, zB), idsOf(top), trunkBelow, U, d);
  };
  reach(0, a, mouth, mouthIds, outer);
  reach(b, e, inner, innerIds, hole);
  // The notch's region at mid-height, flat: B, the wall to D, the inner arc from D's side to
  // E's, E, the wall to A, the mouth from A's side to B's; clockwise seen from above.
  ring.clear();
  ringIds.clear();
  auto put = [&](Vec2 q, std::uint32_t id) { ring.push_back(q), ringIds.push_back(id); };
  for (std::size_t k = a - 1; k <= b; ++k) put(c[at(k)], lifted[at(k)]);
  for (std::size_t k = inner.size(); k-- > 0;) put(inner[k], innerIds[k]);
  for (std::size_t k = e - 1; k <= n; ++k) put(c[at(k)], lifted[at(k)]);
  for (std::size_t k = mouth.size(); k-- > 0;) put(mouth[k], mouthIds[k]);
  std::reverse(ring.begin(), ring.end());
  std::reverse(ringIds.begin(), ringIds.end());
  const std::vector<std::uint32_t> tris = earClip(ring);
  // earClip's triangles face up: a ceiling over the trunk faces down.
  for (std::size_t t = 0; t + 2 < tris.size(); t += 3) {
    d.triangles.push_back(ringIds[tris[t]]);
    d.triangles.push_back(ringIds[tris[t + (trunkBelow ? 2 : 1)]]);
    d.triangles.push_back(ringIds[tris[t + (trunkBelow ? 1 : 2)]]);
  }
  // earClip always gives the polygon's n - 2 triangles (a fallback ear where none is clean,
  // which may fold): the crossing check is what rejects a bad ceiling.
  return keepUnlessCrossing(d, mark, trunkSlice, branchSlice, U);
}

bool SurfaceBuilder::openPits(const BranchLoop& loop, std::span<const Vec2> branch,
                              std::span<const std::uint32_t> branchIds, double zBranch,
                              const SliceRecord& trunkSlice, std::vector<std::uint32_t>& pits,
                              bool splitsUp, SliceRecord& U, MeshDelta& d) {
  std::vector<std::vector<Vec2>> parts(1);
  for (const Vec3& p : loop.points) parts[0].push_back({p.x, p.y});
  // Only pits inside the loop (a pit on the ridge between branches would open across a
  // neighbour's band): every point of the pit inside the loop's outline.
  std::vector<std::uint32_t> inside, closed;
  for (std::uint32_t h : pits) {
    bool ok = true;
    for (const Vec2& q : trunkSlice.contours[h].tess) ok = ok && containsPoint(parts[0], q);
    (ok ? inside : closed).push_back(h);
  }
  if (inside.empty()) return false;
  pits = inside;
  for (std::uint32_t h : pits) parts.push_back(trunkSlice.contours[h].tess);
  const auto firstNew = static_cast<std::uint32_t>(d.keepVertices + d.vertices.size());
  const BranchSplit split =
      splitForBranches(branch, branchIds, zBranch, parts, trunkSlice.zMm, firstNew, true);
  bool any = false;
  for (std::size_t i = 1; i < split.loops.size(); ++i) any = any || split.loops[i].ids.size() >= 3;
  if (!any || split.loops[0].ids.size() < 3) {
    pits.insert(pits.end(), closed.begin(), closed.end());
    return false;
  }
  for (const Vec3& v : split.transvertices) d.vertices.push_back(toVec3f(v));
  appendBand(loop.points, loop.ids, split.loops[0].points, split.loops[0].ids, splitsUp, U, d);
  for (std::size_t i = 0; i < pits.size(); ++i) {
    const BranchLoop& mouth = split.loops[i + 1];
    if (mouth.ids.size() < 3) {
      closed.push_back(pits[i]);
      continue;
    }
    const ContourRec& h = trunkSlice.contours[pits[i]];
    appendBand(atZ(h.tess, trunkSlice.zMm), idsOf(h), mouth.points, mouth.ids, splitsUp, U, d);
  }
  pits = std::move(closed);
  return true;
}

}  // namespace contessa::recon
