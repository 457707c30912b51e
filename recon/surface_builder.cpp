#include "recon/surface_builder.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "recon/branch.hpp"
#include "recon/contour_ops.hpp"
#include "recon/detail/branch_medial.hpp"
#include "recon/hausdorff.hpp"
#include "recon/nesting.hpp"
#include "recon/staircase.hpp"
#include "recon/tessellate.hpp"

namespace contessa::recon {
namespace {

// Cuts v back to its first `from` elements and returns what it held after them (an attempt's
// output set aside while another is tried, and put back if that one fails).
template <class T>
std::vector<T> tail(std::vector<T>& v, std::size_t from) {
  std::vector<T> t(v.begin() + static_cast<std::ptrdiff_t>(from), v.end());
  v.resize(from);
  return t;
}

IndexRange rangeFrom(std::size_t keep, std::size_t before, std::size_t after) {
  return IndexRange{keep + before, keep + after};
}

// Lid scales below this give the plain dome.
constexpr double kMinLidScale = 0.15;
// Sample spacing of the deviation test (SurfaceOptions::staircaseDeviationPerSpacing), in
// slice spacings.
constexpr double kDeviationSampleSpacing = 0.5;

// keepContourArea: the tessellation's share of a section's area that it may lose before its
// vertices are moved to keep the area (SurfaceOptions::keepContourArea).
constexpr double kKeepAreaAbove = 0.02;

std::string fmtZ(double z) {
  std::string s = std::to_string(z);
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

void appendIndices(std::string& text, const std::vector<std::uint32_t>& indices) {
  for (std::uint32_t c : indices) text.append(1, ' ').append(std::to_string(c));
}

// "<between>: contours 0 5 below meet contours 0 1 above (N to M)": the start of both N→M
// warnings.
std::string describeManyToMany(const std::string& between, const CorrespondenceClass& cls) {
  std::string text = between + ": contours";
  appendIndices(text, cls.lower);
  text.append(" below meet contours");
  appendIndices(text, cls.upper);
  text.append(" above (N to M)");
  return text;
}

}  // namespace

SurfaceBuilder::SurfaceBuilder(SurfaceOptions options) : options_(std::move(options)) {
  if (options_.expectedSlices > 0) slices_.reserve(options_.expectedSlices);
}

std::size_t SurfaceBuilder::swapCount() const {
  std::size_t s = 0;
  for (const SliceRecord& r : slices_) s += r.swaps;
  return s;
}

std::size_t SurfaceBuilder::staircaseSteps() const {
  return static_cast<std::size_t>(std::count_if(slices_.begin(), slices_.end(),
                                                [](const SliceRecord& r) { return r.staircase; }));
}

std::vector<std::uint32_t> SurfaceBuilder::idsOf(const ContourRec& c) const {
  std::vector<std::uint32_t> ids(c.tess.size());
  for (std::size_t k = 0; k < ids.size(); ++k)
    ids[k] = c.firstVertex + static_cast<std::uint32_t>(k);
  return ids;
}

Expected<void> SurfaceBuilder::prepare(const SliceContours& slice, std::size_t index,
                                       SliceRecord& rec) {
  const std::string where = "slice " + std::to_string(index);
  if (!std::isfinite(slice.zMm)) return fail(ErrorCode::BadInput, where + ": z is not finite");
  rec.zMm = slice.zMm;
  rec.contours.clear();
  onContour_.clear();  // a slice refused midway leaves none behind
  // Orientation and nesting: one contour is an outer boundary (no nesting needed).
  std::vector<NestedContour> nested;
  if (slice.contours.size() == 1) {
    NestedContour c;
    c.points = slice.contours[0].points;
    nested.push_back(std::move(c));
  } else if (slice.contours.size() > 1) {
    auto n = nestContours(slice, where);
    if (!n) return std::unexpected(n.error());
    nested = std::move(*n);
  }
  for (std::size_t ci = 0; ci < nested.size(); ++ci) {
    work_ = std::move(nested[ci].points);
    for (std::size_t i = 0; i < work_.size(); ++i) {
      if (!std::isfinite(work_[i].x) || !std::isfinite(work_[i].y)) {
        return fail(ErrorCode::BadInput, where + ", contour " + std::to_string(ci) + ", point " +
                                             std::to_string(i) + ": not a finite number");
      }
    }
    removeRepeatedPoints(work_);
    if (work_.size() < 3) {
      return fail(ErrorCode::BadInput,
                  where + ", contour " + std::to_string(ci) + ": fewer than 3 distinct points");
    }
    const bool hole = isHole(nested[ci]);
    const double area = signedArea(work_);
    if ((area < 0.0) != hole) std::reverse(work_.begin(), work_.end());
    tessellateIndices(work_, options_.toleranceMm, tessIdx_, options_.maxEdgeMm);
    ContourRec c;
    c.isHole = hole;
    c.depth = nested[ci].depth;
    c.parent = nested[ci].parent;
    c.tess.reserve(tessIdx_.size());
    for (std::uint32_t i : tessIdx_) c.tess.push_back(work_[i]);
    if (options_.keepContourArea) {
      std::vector<Vec2> moved;
      areaKeepingVertices(work_, tessIdx_, options_.toleranceMm, kKeepAreaAbove, moved);
      if (nested.size() > 1) onContour_.push_back(c.tess);
      c.tess.swap(moved);
    }
    rec.contours.push_back(std::move(c));
  }
  if (options_.keepContourArea && nested.size() > 1) {
    // A moved outline that meets another contour's (two sections closer than the
    // tolerance) goes back onto its contour, both of them.
    SliceContours moved;
    for (const ContourRec& c : rec.contours) moved.contours.push_back(Polygon{c.tess});
    std::vector<bool> back(rec.contours.size(), false);
    for (const auto& [a, b] : crossingContourPairs(moved)) back[a] = back[b] = true;
    for (std::size_t k = 0; k < rec.contours.size(); ++k) {
      if (back[k]) rec.contours[k].tess = std::move(onContour_[k]);
    }
    onContour_.clear();
  }
  for (ContourRec& c : rec.contours) {
    c.centroid = areaCentroid(c.tess);
    c.areaMm2 = std::abs(signedArea(c.tess));
  }
  return {};
}

void SurfaceBuilder::beginDelta(MeshDelta& d) const {
  d.keepVertices = topCaps_.vertices.begin;
  d.keepStrips = topCaps_.strips.begin;
  d.keepFans = topCaps_.fans.begin;
  d.keepTriangles = topCaps_.triangles.begin;
  const std::size_t top = slices_.size() - 1;
  for (std::size_t c = 0; c < slices_[top].contours.size(); ++c)
    d.capsRemoved.push_back(CapRef{top, c, true});
}

void SurfaceBuilder::appendSliceVertices(SliceRecord& rec, MeshDelta& d) {
  for (ContourRec& c : rec.contours) {
    c.firstVertex = static_cast<std::uint32_t>(d.keepVertices + d.vertices.size());
    for (const Vec2& p : c.tess) d.vertices.push_back(toVec3f(Vec3{p.x, p.y, rec.zMm}));
  }
}

double SurfaceBuilder::capHeight(std::size_t slice, bool top) const {
  double h = options_.singleSliceCapMm;
  if (slices_.size() > 1) {
    const std::size_t other = top ? slice - 1 : slice + 1;
    h = options_.capHeightFraction * std::abs(slices_[slice].zMm - slices_[other].zMm);
  }
  return top ? h : -h;
}

double SurfaceBuilder::lidScale(const ContourRec& c, bool top) const {
  // The section one slice further in says how the solid ends: extrapolating the area
  // linearly to the cap's height h = f * spacing gives A(h) = A_end * (1 + (1 - q) * f), q =
  // A_in / A_end. A paraboloid tip half a slice out has q = 3 (A(h) = 0: the dome); a
  // cylinder q = 1 (A(h) = A_end: a wall and a flat lid). Unknown partner: the dome.
  const double inner = top ? c.areaBelowMm2 : c.areaAboveMm2;
  if (inner <= 0.0 || c.areaMm2 <= 0.0) return 0.0;
  const double q = inner / c.areaMm2;
  const double s2 = std::clamp(1.0 + (1.0 - q) * options_.capHeightFraction, 0.0, 1.0);
  const double sigma = std::sqrt(s2);
  return sigma < kMinLidScale ? 0.0 : sigma;
}

void SurfaceBuilder::clearRegion(const Region& r, MeshDelta& d) {
  // A region kept from earlier deltas is cleared by the delta; one this delta appended is
  // blanked in place (restart markers, degenerate triangles).
  auto clear = [](IndexRange range, std::size_t keep, std::vector<std::uint32_t>& appended,
                  std::vector<IndexRange>& cleared, std::uint32_t blank) {
    if (range.begin >= keep) {
      std::fill(appended.begin() + static_cast<std::ptrdiff_t>(range.begin - keep),
                appended.begin() + static_cast<std::ptrdiff_t>(range.end - keep), blank);
    } else {
      cleared.push_back(range);
    }
  };
  clear(r.strips, d.keepStrips, d.strips, d.clearedStrips, kRestart);
  clear(r.fans, d.keepFans, d.fans, d.clearedFans, kRestart);
  clear(r.triangles, d.keepTriangles, d.triangles, d.clearedTriangles, 0U);
}

void SurfaceBuilder::appendEndCaps(std::size_t slice, const std::vector<std::uint32_t>& ending,
                                   double heightMm, MeshDelta& d) {
  const SliceRecord& rec = slices_[slice];
  std::vector<bool> isEnding(rec.contours.size(), false);
  for (std::uint32_t c : ending) isEnding[c] = true;
  CapOutput out{0, &d.vertices, &d.strips, &d.fans, &d.triangles};
  for (std::uint32_t ci : ending) {
    const ContourRec& c = rec.contours[ci];
    out.vertexBase = static_cast<std::uint32_t>(d.keepVertices + d.vertices.size());
    if (c.isHole) {
      // A hole inside an ending outer is covered by that outer's lid.
      if (c.parent >= 0 && isEnding[static_cast<std::size_t>(c.parent)]) continue;
      appendCap(c.tess, idsOf(c), true, rec.zMm, heightMm, c.driftPerMm,
                lidScale(c, heightMm > 0.0), options_.cap, out);
    } else {
      std::vector<std::vector<Vec2>> holes;
      std::vector<std::vector<std::uint32_t>> holeIds;
      for (std::size_t h = 0; h < rec.contours.size(); ++h) {
        const ContourRec& hc = rec.contours[h];
        if (hc.isHole && hc.parent == static_cast<int>(ci) && isEnding[h]) {
          holes.push_back(hc.tess);
          holeIds.push_back(idsOf(hc));
        }
      }
      if (holes.empty()) {
        appendCap(c.tess, idsOf(c), false, rec.zMm, heightMm, c.driftPerMm,
                  lidScale(c, heightMm > 0.0), options_.cap, out);
      } else {  // an annulus ends: a flat lid over the region between the contours, raised
                // half the cap height, or all of it where the outer wall does not taper
        const double lift = 0.5 * heightMm * (1.0 + lidScale(c, heightMm > 0.0));
        appendLidWithHoles(c.tess, idsOf(c), holes, holeIds, rec.zMm, lift, out);
      }
    }
    d.capsAdded.push_back(CapRef{slice, ci, heightMm > 0.0});
  }
}

void SurfaceBuilder::splitManyToMany(const SliceRecord& L, const SliceRecord& U,
                                     const std::string& between,
                                     std::vector<CorrespondenceClass>& classes) {
  const std::size_t count = classes.size();
  for (std::size_t ci = 0; ci < count; ++ci) {
    if (classes[ci].lower.size() < 2 || classes[ci].upper.size() < 2) continue;
    const CorrespondenceClass cls = classes[ci];
    // Links by overlap, largest first; a link is kept when it leaves its group a star (one
    // contour on one side at least), so the group can be tiled as a band or a branching.
    struct Link {
      double areaMm2;
      std::uint32_t lo, up;
    };
    std::vector<Link> links;
    for (std::uint32_t i : cls.lower) {
      for (std::uint32_t j : cls.upper) {
        // The correspondence rule's own: a sliver that did not link the two on its own does
        // not link them here.
        const double a = overlapAreaMm2(L.contours[i].tess, U.contours[j].tess);
        if (overlapLinks(a, L.contours[i].areaMm2, U.contours[j].areaMm2, options_.correspond))
          links.push_back(Link{a, i, j});
      }
    }
    if (links.empty()) continue;  // linked by drift only: capped on both sides below
    std::stable_sort(links.begin(), links.end(),
                     [](const Link& a, const Link& b) { return a.areaMm2 > b.areaMm2; });
    constexpr std::size_t kNone = SIZE_MAX;
    std::vector<std::size_t> groupOfLower(L.contours.size(), kNone),
        groupOfUpper(U.contours.size(), kNone);
    std::vector<CorrespondenceClass> groups;
    for (const Link& k : links) {
      const std::size_t gl = groupOfLower[k.lo], gu = groupOfUpper[k.up];
      if (gl == kNone && gu == kNone) {
        groupOfLower[k.lo] = groupOfUpper[k.up] = groups.size();
        groups.push_back(CorrespondenceClass{{k.lo}, {k.up}});
      } else if (gl != kNone && gu == kNone && groups[gl].lower.size() == 1) {
        groups[gl].upper.push_back(k.up);  // the lower contour splits among more above
        groupOfUpper[k.up] = gl;
      } else if (gu != kNone && gl == kNone && groups[gu].upper.size() == 1) {
        groups[gu].lower.push_back(k.lo);  // more below merge into the upper contour
        groupOfLower[k.lo] = gu;
      }
    }
    std::string list = describeManyToMany(between, cls) + "; linked by their largest overlaps as";
    for (CorrespondenceClass& g : groups) {
      std::sort(g.lower.begin(), g.lower.end());
      std::sort(g.upper.begin(), g.upper.end());
      list.append(" [");
      appendIndices(list, g.lower);
      list.append(" ->");
      appendIndices(list, g.upper);
      list.append(" ]");
    }
    std::vector<std::uint32_t> alone[2];
    for (std::uint32_t c : cls.lower)
      if (groupOfLower[c] == kNone) alone[0].push_back(c);
    for (std::uint32_t c : cls.upper)
      if (groupOfUpper[c] == kNone) alone[1].push_back(c);
    if (!alone[0].empty() || !alone[1].empty()) list.append(", the others capped");
    warnings_.push_back(std::move(list));
    classes[ci] = std::move(groups.front());
    for (std::size_t g = 1; g < groups.size(); ++g) classes.push_back(std::move(groups[g]));
    for (std::uint32_t c : alone[0]) classes.push_back(CorrespondenceClass{{c}, {}});
    for (std::uint32_t c : alone[1]) classes.push_back(CorrespondenceClass{{}, {c}});
  }
}

void SurfaceBuilder::retileBandStep(std::size_t lower, MeshDelta& d) {
  // The old primitives are cleared and the band step made again at the end; the caps it
  // holds are reported as removed and added again (the same classes come out).
  clearRegion(slices_[lower + 1].band, d);
  const std::size_t added = d.capsAdded.size();
  appendBandStep(lower, d);
  for (std::size_t k = added; k < d.capsAdded.size(); ++k) d.capsRemoved.push_back(d.capsAdded[k]);
}

void SurfaceBuilder::redoStartCaps(std::size_t slice, MeshDelta& d) {
  // Caps of parts and holes that start at `slice` were shaped before the band above it told
  // how their sections go on: now that it has, the band step below is made again.
  if (slice == 0 || !slices_[slice].startCaps) return;
  retileBandStep(slice - 1, d);
}

SurfaceBuilder::Region SurfaceBuilder::appendAllCaps(std::size_t slice, bool top, MeshDelta& d) {
  const std::size_t v0 = d.vertices.size(), s0 = d.strips.size(), f0 = d.fans.size(),
                    t0 = d.triangles.size();
  std::vector<std::uint32_t> all(slices_[slice].contours.size());
  for (std::size_t c = 0; c < all.size(); ++c) all[c] = static_cast<std::uint32_t>(c);
  appendEndCaps(slice, all, capHeight(slice, top), d);
  return Region{rangeFrom(d.keepVertices, v0, d.vertices.size()),
                rangeFrom(d.keepStrips, s0, d.strips.size()),
                rangeFrom(d.keepFans, f0, d.fans.size()),
                rangeFrom(d.keepTriangles, t0, d.triangles.size())};
}

void SurfaceBuilder::appendBandStep(std::size_t lower, MeshDelta& d) {
  SliceRecord& L = slices_[lower];
  SliceRecord& U = slices_[lower + 1];
  const std::size_t v0 = d.vertices.size(), s0 = d.strips.size(), f0 = d.fans.size(),
                    t0 = d.triangles.size(), c0 = d.capsAdded.size(), w0 = warnings_.size();
  const double dz = U.zMm - L.zMm;
  U.swaps = 0;
  for (ContourRec& c : U.contours) {
    c.driftPerMm = Vec2{};
    c.areaBelowMm2 = 0.0;
  }
  for (ContourRec& c : L.contours) c.areaAboveMm2 = 0.0;
  std::vector<CorrespondenceClass> classes;
  if (L.contours.size() == 1 && U.contours.size() == 1 && !L.contours[0].isHole &&
      !U.contours[0].isHole &&
      (containsPoint(U.contours[0].tess, L.contours[0].centroid) ||
       containsPoint(L.contours[0].tess, U.contours[0].centroid))) {
    // The common case, one section over another around the same centre: linked without
    // clipping (clipping would cost more than tiling the band).
    classes.push_back(CorrespondenceClass{{0}, {0}});
  } else {
    // Contours link only with contours of the same nesting depth: an island in a hole must
    // not link with the outer wall around that hole, whose filled polygon covers it.
    int maxDepth = 0;
    for (const ContourRec& c : L.contours) maxDepth = std::max(maxDepth, c.depth);
    for (const ContourRec& c : U.contours) maxDepth = std::max(maxDepth, c.depth);
    for (int depth = 0; depth <= maxDepth; ++depth) {
      std::vector<RegionRef> lowRefs, upRefs;
      std::vector<Vec2> drift;  // the cross-shadow prediction: each section keeps drifting
      std::vector<std::uint32_t> lowIdx, upIdx;
      for (std::size_t i = 0; i < L.contours.size(); ++i) {
        const ContourRec& c = L.contours[i];
        if (c.depth != depth) continue;
        lowRefs.push_back(RegionRef{c.tess, c.isHole});
        drift.push_back(c.driftPerMm * dz);
        lowIdx.push_back(static_cast<std::uint32_t>(i));
      }
      for (std::size_t i = 0; i < U.contours.size(); ++i) {
        const ContourRec& c = U.contours[i];
        if (c.depth != depth) continue;
        upRefs.push_back(RegionRef{c.tess, c.isHole});
        upIdx.push_back(static_cast<std::uint32_t>(i));
      }
      if (lowRefs.empty() && upRefs.empty()) continue;
      CorrespondOptions co = options_.correspond;
      if (options_.continuationReachPerSpacing > 0.0)
        co.nearReachMm = options_.continuationReachPerSpacing * dz;
      for (CorrespondenceClass cls : correspond(lowRefs, upRefs, co, drift)) {
        for (std::uint32_t& v : cls.lower) v = lowIdx[v];
        for (std::uint32_t& v : cls.upper) v = upIdx[v];
        classes.push_back(std::move(cls));
      }
    }
  }
  const std::string between = "slices " + std::to_string(lower) + "-" + std::to_string(lower + 1) +
                              " (z " + fmtZ(L.zMm) + " to " + fmtZ(U.zMm) + " mm)";
  splitManyToMany(L, U, between, classes);
  std::vector<bool> canyon(classes.size(), false);
  std::vector<std::vector<std::uint32_t>> branchPits(classes.size());
  joinCanyons(L, U, classes, canyon, branchPits);
  std::vector<std::uint32_t> endingLower, startingUpper;
  std::size_t bands = 0;       // one-to-one bands tiled
  bool plainBandsOnly = true;  // no branching class (splits, canyons, pits) in the step
  // The band between a loop on a branching class's trunk slice and one on its branch slice.
  auto trunkBand = [&](bool trunkBelow, std::span<const Vec3> onTrunk,
                       std::span<const std::uint32_t> trunkIds, std::span<const Vec3> onBranch,
                       std::span<const std::uint32_t> branchIds) {
    appendBand(onTrunk, trunkIds, onBranch, branchIds, trunkBelow, U, d);
  };
  for (std::size_t ci = 0; ci < classes.size(); ++ci) {
    const CorrespondenceClass& cls = classes[ci];
    if (cls.lower.empty() && cls.upper.empty()) continue;  // merged into a canyon
    if (cls.upper.empty()) {
      endingLower.insert(endingLower.end(), cls.lower.begin(), cls.lower.end());
    } else if (cls.lower.empty()) {
      startingUpper.insert(startingUpper.end(), cls.upper.begin(), cls.upper.end());
    } else if (cls.lower.size() == 1 && cls.upper.size() == 1) {
      appendOneToOneBand(L, L.contours[cls.lower[0]], U, U.contours[cls.upper[0]], d);
      ++bands;
    } else if (cls.lower.size() == 1 || cls.upper.size() == 1) {
      // Branching: the single contour is the trunk, split among the others by a ridge.
      plainBandsOnly = false;
      const bool splitsUp = cls.lower.size() == 1;
      SliceRecord& trunkSlice = splitsUp ? L : U;
      SliceRecord& branchSlice = splitsUp ? U : L;
      const ContourRec& trunk = trunkSlice.contours[splitsUp ? cls.lower[0] : cls.upper[0]];
      const std::vector<std::uint32_t>& branchIdx = splitsUp ? cls.upper : cls.lower;
      const bool plain = !canyon[ci] && branchPits[ci].empty() && !trunk.isHole;
      const MidTiling mid =
          plain ? appendBranchThroughMid(trunkSlice, trunk, branchSlice, branchIdx, U, d)
                : MidTiling::kDeclined;
      if (mid == MidTiling::kTiled) continue;
      if (canyon[ci] && appendCanyonThroughMid(trunkSlice, trunk, branchSlice, branchIdx, U, d))
        continue;
      if (!canyon[ci] && branchPits[ci].size() == 1 && !trunk.isHole &&
          appendAnnulusSplit(trunkSlice, splitsUp ? cls.lower[0] : cls.upper[0], branchPits[ci][0],
                             branchSlice, branchIdx, U, d)) {
        continue;
      }
      const std::size_t rv = d.vertices.size(), rs = d.strips.size(), rf = d.fans.size(),
                        rw = warnings_.size(), rsu = startingUpper.size(), rel = endingLower.size(),
                        rswaps = U.swaps;
      std::vector<std::vector<Vec2>> branches;
      for (std::uint32_t bi : branchIdx) branches.push_back(branchSlice.contours[bi].tess);
      const auto firstNew = static_cast<std::uint32_t>(d.keepVertices + d.vertices.size());
      const BranchSplit split = splitForBranches(trunk.tess, idsOf(trunk), trunkSlice.zMm, branches,
                                                 branchSlice.zMm, firstNew, canyon[ci]);
      for (const Vec3& v : split.transvertices) d.vertices.push_back(toVec3f(v));
      // Pits of the trunk (holes over none of the branches' material) open beside the branch
      // nearest to them, as a pit canyon of that branch's band (its loop as the outer contour).
      std::vector<std::vector<std::uint32_t>> pitsNear(branchIdx.size());
      for (std::uint32_t h : branchPits[ci]) {
        std::size_t best = 0;
        double bestD = INFINITY;
        for (std::size_t k = 0; k < branchIdx.size(); ++k) {
          const double dist = detail::distanceToPolygon(
              trunkSlice.contours[h].centroid, branchSlice.contours[branchIdx[k]].tess, true);
          if (dist < bestD) bestD = dist, best = k;
        }
        pitsNear[best].push_back(h);
      }
      for (std::size_t k = 0; k < branchIdx.size(); ++k) {
        const ContourRec& br = branchSlice.contours[branchIdx[k]];
        const BranchLoop& loop = split.loops[k];
        if (loop.ids.size() < 3) {  // no part of the trunk is nearest this branch: cap it
          // (a canyon's hole that does not open cleanly is closed like any ending hole)
          if (!(canyon[ci] && br.isHole))
            warnings_.push_back(between + ": contour " + std::to_string(branchIdx[k]) +
                                " of slice " + std::to_string(splitsUp ? lower + 1 : lower) +
                                " is reached by no part of its trunk; capped separately");
          (splitsUp ? startingUpper : endingLower).push_back(branchIdx[k]);
          continue;
        }
        if (!pitsNear[k].empty() && openPits(loop, br.tess, idsOf(br), branchSlice.zMm, trunkSlice,
                                             pitsNear[k], splitsUp, U, d)) {
          continue;
        }
        trunkBand(splitsUp, loop.points, loop.ids, atZ(br.tess, branchSlice.zMm), idsOf(br));
      }
      for (std::size_t k = 0; k < branchIdx.size(); ++k) {
        for (std::uint32_t h : pitsNear[k]) (splitsUp ? endingLower : startingUpper).push_back(h);
      }
      // A plain split whose own triangles cross (a ridge running close to the trunk's rim) is
      // tried again through its half-way sections, kept where those do not cross (only when
      // they were not tried for lack of difference: a declined try would decline again).
      if (mid == MidTiling::kShapesAlike &&
          crossingsSince(d, rs, rf, d.triangles.size(), L, U) > 0) {
        auto sv = tail(d.vertices, rv);
        auto ss = tail(d.strips, rs);
        auto sf = tail(d.fans, rf);
        auto sw = tail(warnings_, rw);
        auto su = tail(startingUpper, rsu);
        auto se = tail(endingLower, rel);
        const std::size_t swaps = U.swaps;
        U.swaps = rswaps;
        if (appendBranchThroughMid(trunkSlice, trunk, branchSlice, branchIdx, U, d, true) !=
            MidTiling::kTiled) {
          d.vertices.insert(d.vertices.end(), sv.begin(), sv.end());
          d.strips.insert(d.strips.end(), ss.begin(), ss.end());
          d.fans.insert(d.fans.end(), sf.begin(), sf.end());
          warnings_.insert(warnings_.end(), sw.begin(), sw.end());
          startingUpper.insert(startingUpper.end(), su.begin(), su.end());
          endingLower.insert(endingLower.end(), se.begin(), se.end());
          U.swaps = swaps;
        }
      }
    } else {
      warnings_.push_back(describeManyToMany(between, cls) +
                          "; closed with caps on both sides, not joined");
      endingLower.insert(endingLower.end(), cls.lower.begin(), cls.lower.end());
      startingUpper.insert(startingUpper.end(), cls.upper.begin(), cls.upper.end());
    }
  }
  const double h = options_.capHeightFraction * dz;
  std::sort(endingLower.begin(), endingLower.end());
  std::sort(startingUpper.begin(), startingUpper.end());
  // Caps of parts and holes that end or start between the slices can cross a neighbouring
  // band of this step where the section beside them runs close: of the cap heights h, 0.7 h
  // and 0.4 h, the first with the fewest crossings in the step is kept (lower caps, down to
  // h/5, removed no more crossings on the femur and moved its surface further from the truth).
  const std::size_t cv = d.vertices.size(), cs = d.strips.size(), cf = d.fans.size(),
                    ct = d.triangles.size(), cc = d.capsAdded.size();
  auto caps = [&](double height) {
    d.vertices.resize(cv);
    d.strips.resize(cs);
    d.fans.resize(cf);
    d.triangles.resize(ct);
    d.capsAdded.resize(cc);
    if (!endingLower.empty()) appendEndCaps(lower, endingLower, height, d);
    if (!startingUpper.empty()) appendEndCaps(lower + 1, startingUpper, -height, d);
  };
  // Sections far apart (a vertex of one further than staircaseGapPerSpacing spacings from
  // the other's outlines): the surface turns within the step, where a ruled band can be up to
  // a spacing off and a staircase at most half of one. Such steps, and every step with
  // staircaseEveryStep, are staircases whatever their tiling.
  const bool forced =
      options_.staircaseEveryStep ||
      (options_.staircaseGapPerSpacing > 0.0 &&
       outlinesApart(outlinesOf(L), outlinesOf(U), options_.staircaseGapPerSpacing * dz));
  // How many pairs of the step's triangles cross: counted in every step but one made of a
  // single band between two contours (the real-time common case; such a band's crossings
  // with itself, if any, stay).
  std::size_t crossings = 0;
  if (!endingLower.empty() || !startingUpper.empty()) {
    double best = h, tried = h;
    std::size_t fewest = SIZE_MAX;
    for (const double scale : {1.0, 0.7, 0.4}) {
      tried = h * scale;
      caps(tried);
      const std::size_t n = crossingsSince(d, s0, f0, t0, L, U);
      if (n < fewest) fewest = n, best = tried;
      if (n == 0) break;
    }
    if (best != tried) caps(best);
    crossings = fewest;
  } else if (!forced && (!plainBandsOnly || bands > 1)) {
    crossings = crossingsSince(d, s0, f0, t0, L, U);
  }
  // The last resort: a step whose triangles still cross is tiled as a staircase, which never
  // crosses (each section held straight to mid-height, the terrace flat between them). The
  // tiling is set aside meanwhile, and put back where no staircase forms or it crosses.
  // A tiling of a step where parts branch, start or end that strays from the staircase by
  // more than staircaseDeviationPerSpacing spacings somewhere is interpolating across
  // something neither slice shows (a fan across a notch's mouth, a lobe's tip drawn out to
  // the other slice, a cap far from where its part ends): the staircase, within half a
  // spacing of both sections, replaces it.
  const bool tryStair = forced || (crossings > 0 && options_.staircaseWhereCrossing);
  const bool changesTopology =
      !plainBandsOnly || !endingLower.empty() || !startingUpper.empty();  // splits, caps
  const bool checkDeviation =
      !tryStair && changesTopology && options_.staircaseDeviationPerSpacing > 0.0;
  bool stair = false;
  if (tryStair || checkDeviation) {
    const StripMesh tiled = checkDeviation ? piecesSince(d, s0, f0, t0) : StripMesh{};
    const std::size_t swaps = U.swaps;
    auto sv = tail(d.vertices, v0);
    auto ss = tail(d.strips, s0);
    auto sf = tail(d.fans, f0);
    auto st = tail(d.triangles, t0);
    auto sc = tail(d.capsAdded, c0);
    auto sw = tail(warnings_, w0);
    U.swaps = 0;
    const DeltaMark mark = markOf(d, U);
    stair = appendStaircase(L, U, d);
    if (stair && checkDeviation) {
      const StripMesh terraced = piecesSince(d, mark.strips, mark.fans, mark.triangles);
      if (surfaceWithin(tiled, terraced, kDeviationSampleSpacing * dz,
                        options_.staircaseDeviationPerSpacing * dz)) {
        undoSince(d, mark, U);
        stair = false;
      }
    }
    stair = stair && keepUnlessCrossing(d, mark, L, U, U);
    if (!stair) {
      d.vertices.insert(d.vertices.end(), sv.begin(), sv.end());
      d.strips.insert(d.strips.end(), ss.begin(), ss.end());
      d.fans.insert(d.fans.end(), sf.begin(), sf.end());
      d.triangles.insert(d.triangles.end(), st.begin(), st.end());
      d.capsAdded.insert(d.capsAdded.end(), sc.begin(), sc.end());
      warnings_.insert(warnings_.end(), sw.begin(), sw.end());
      U.swaps = swaps;
    }
  }
  U.staircase = stair;
  U.startCaps = !stair && !startingUpper.empty();
  U.endCapsBelow = !stair && !endingLower.empty();
  U.band =
      Region{rangeFrom(d.keepVertices, v0, d.vertices.size()),
             rangeFrom(d.keepStrips, s0, d.strips.size()), rangeFrom(d.keepFans, f0, d.fans.size()),
             rangeFrom(d.keepTriangles, t0, d.triangles.size())};
}

void SurfaceBuilder::rebuildAll(MeshDelta& d) {
  // One or two slices: everything is rebuilt (the bottom caps' height needs the spacing).
  d.keepVertices = d.keepStrips = d.keepFans = d.keepTriangles = 0;
  appendSliceVertices(slices_[0], d);
  if (slices_.size() == 2) {
    appendSliceVertices(slices_[1], d);
    appendBandStep(0, d);  // first: the bottom caps' shape needs the sections above
  }
  bottomCaps_ = appendAllCaps(0, false, d);
  topCaps_ = appendAllCaps(slices_.size() - 1, true, d);
}

Expected<MeshDelta> SurfaceBuilder::addSlice(const SliceContours& slice) {
  const std::size_t index = slices_.size();
  if (index > 0 && !(slice.zMm > slices_.back().zMm)) {
    return fail(ErrorCode::BadInput, "slice " + std::to_string(index) + " (z = " + fmtZ(slice.zMm) +
                                         " mm) is not above slice " + std::to_string(index - 1) +
                                         " (z = " + fmtZ(slices_.back().zMm) + " mm)");
  }
  SliceRecord rec;
  if (auto ok = prepare(slice, index, rec); !ok) return std::unexpected(ok.error());
  MeshDelta d;
  if (index <= 1) {
    if (index == 1) {
      for (std::size_t c = 0; c < slices_[0].contours.size(); ++c) {
        d.capsRemoved.push_back(CapRef{0, c, false});
        d.capsRemoved.push_back(CapRef{0, c, true});
      }
    }
    slices_.push_back(std::move(rec));
    rebuildAll(d);
  } else {
    beginDelta(d);
    slices_.push_back(std::move(rec));
    appendSliceVertices(slices_[index], d);
    appendBandStep(index - 1, d);
    redoStartCaps(index - 1, d);
    topCaps_ = appendAllCaps(index, true, d);
  }
  applyDelta(mesh_, d);
  return d;
}

Expected<MeshDelta> SurfaceBuilder::replaceSlice(std::size_t index, const SliceContours& slice) {
  const std::size_t count = slices_.size();
  if (index >= count) {
    return fail(ErrorCode::BadInput, "replaceSlice: slice " + std::to_string(index) +
                                         " does not exist (" + std::to_string(count) + " slices)");
  }
  if ((index > 0 && !(slice.zMm > slices_[index - 1].zMm)) ||
      (index + 1 < count && !(slice.zMm < slices_[index + 1].zMm))) {
    return fail(ErrorCode::BadInput, "replaceSlice: slice " + std::to_string(index) +
                                         " must stay strictly between its neighbours in z");
  }
  SliceRecord rec;
  if (auto ok = prepare(slice, index, rec); !ok) return std::unexpected(ok.error());
  MeshDelta d;
  const std::size_t last = count - 1;
  if (count <= 2) {
    for (std::size_t c = 0; c < slices_[0].contours.size(); ++c)
      d.capsRemoved.push_back(CapRef{0, c, false});
    for (std::size_t c = 0; c < slices_[last].contours.size(); ++c)
      d.capsRemoved.push_back(CapRef{last, c, true});
    slices_[index] = std::move(rec);
    rebuildAll(d);
    applyDelta(mesh_, d);
    return d;
  }
  beginDelta(d);
  if (index > 0) clearRegion(slices_[index].band, d);
  if (index < last) clearRegion(slices_[index + 1].band, d);
  const bool newBottom = index <= 1;
  if (newBottom) {
    for (std::size_t c = 0; c < slices_[0].contours.size(); ++c)
      d.capsRemoved.push_back(CapRef{0, c, false});
    clearRegion(bottomCaps_, d);
  }
  rec.band = slices_[index].band;
  slices_[index] = std::move(rec);
  appendSliceVertices(slices_[index], d);
  if (index > 0) appendBandStep(index - 1, d);
  if (index < last) appendBandStep(index, d);
  // Caps next to the replaced slice are shaped by its sections too: parts and holes that
  // start here or one slice down, or end one slice up.
  if (index < last) redoStartCaps(index, d);
  if (index >= 1) redoStartCaps(index - 1, d);
  if (index + 2 <= last && slices_[index + 2].endCapsBelow) retileBandStep(index + 1, d);
  if (newBottom) bottomCaps_ = appendAllCaps(0, false, d);
  topCaps_ = appendAllCaps(last, true, d);
  applyDelta(mesh_, d);
  return d;
}

Expected<StripMesh> reconstruct(const ContourStack& stack, const SurfaceOptions& options) {
  SurfaceOptions o = options;
  o.expectedSlices = stack.slices.size();
  SurfaceBuilder builder(o);
  for (const SliceContours& s : stack.slices) {
    if (auto d = builder.addSlice(s); !d) return std::unexpected(d.error());
  }
  return compact(builder.mesh());
}

}  // namespace contessa::recon
