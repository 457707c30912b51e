// splitAnnulusForBranches (branch.hpp): a trunk with one hole splitting into branches that
// surround the hole, as a tube's centre opens just before its lobes part. The annulus is cut
// into one sector per branch by ridges from the outer contour to the hole, so the hole opens
// into the gaps between the branches instead of closing as a bubble.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "recon/branch.hpp"
#include "recon/contour_ops.hpp"
#include "recon/detail/branch_medial.hpp"

namespace contessa::recon {
namespace {

// Ridge heights stay within this fraction of the spacing from either slice (as branch.cpp's).
constexpr double kMinFraction = 0.1;

// The branch nearest each point (inside counts as negative distance).
std::vector<std::size_t> nearestBranch(std::span<const Vec2> pts,
                                       std::span<const std::vector<Vec2>> branches) {
  std::vector<std::size_t> owner(pts.size(), 0);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    double best = INFINITY;
    for (std::size_t b = 0; b < branches.size(); ++b) {
      const double d = detail::distanceToPolygon(pts[i], branches[b], false);
      if (d < best) best = d, owner[i] = b;
    }
  }
  return owner;
}

// Where each branch's single run starts on a loop of owners walked in its stored order:
// start[b] is the index of the first point owned by b after a point owned by another.
// False unless every branch owns exactly one run.
bool runStarts(const std::vector<std::size_t>& owner, std::size_t branches,
               std::vector<std::size_t>& start) {
  const std::size_t n = owner.size();
  start.assign(branches, n);
  std::size_t runs = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t prev = owner[(i + n - 1) % n];
    if (owner[i] == prev) continue;
    if (start[owner[i]] != n) return false;  // a second run of the same branch
    start[owner[i]] = i;
    ++runs;
  }
  return runs == branches;
}

}  // namespace

BranchSplit splitAnnulusForBranches(std::span<const Vec2> trunk,
                                    std::span<const std::uint32_t> trunkIds,
                                    std::span<const Vec2> hole,
                                    std::span<const std::uint32_t> holeIds, double zTrunk,
                                    std::span<const std::vector<Vec2>> branches, double zBranch,
                                    std::uint32_t firstNewId) {
  BranchSplit out;
  const std::size_t nb = branches.size(), nt = trunk.size(), nh = hole.size();
  if (nb < 2 || nt < 3 || nh < 3 || trunkIds.size() != nt || holeIds.size() != nh) return out;
  // Runs on the outer contour (counter-clockwise), one per branch; ridge k separates
  // order[k-1] from order[k] (order: the branches by where their run starts).
  std::vector<std::size_t> tStart;
  if (!runStarts(nearestBranch(trunk, branches), nb, tStart)) return out;
  std::vector<std::size_t> order(nb);
  for (std::size_t b = 0; b < nb; ++b) order[b] = b;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return tStart[a] < tStart[b]; });
  // Each ridge ends on the hole at the hole's point nearest its trunk leaf (a small hole may
  // have fewer points than would give each branch a run of its own); walked clockwise, the
  // hole must meet the ridges' ends in the reverse order, all distinct.
  std::vector<std::size_t> hLeaf(nb);
  for (std::size_t k = 0; k < nb; ++k) {
    const Vec2 t = trunk[tStart[order[k]]];
    double best = INFINITY;
    for (std::size_t i = 0; i < nh; ++i) {
      const double d = length(hole[i] - t);
      if (d < best) best = d, hLeaf[k] = i;
    }
  }
  for (std::size_t k = 0; k < nb; ++k) {
    // From ridge k's end, clockwise, the next ridge end met must be ridge k-1's.
    const std::size_t from = hLeaf[k];
    std::size_t firstMet = nb;
    for (std::size_t step = 1; step <= nh && firstMet == nb; ++step) {
      const std::size_t i = (from + step) % nh;
      for (std::size_t j = 0; j < nb; ++j)
        if (hLeaf[j] == i) firstMet = j;
    }
    if (firstMet != (k + nb - 1) % nb) return out;
  }
  const double meanEdge = std::max(perimeter(trunk) / static_cast<double>(nt), 1e-6);
  struct Ridge {
    std::size_t trunkLeaf, holeLeaf;
    std::vector<std::uint32_t> ids;  // interior points, trunk to hole
    std::vector<Vec3> points;
  };
  std::vector<Ridge> ridges(nb);
  std::uint32_t next = firstNewId;
  for (std::size_t k = 0; k < nb; ++k) {
    Ridge& r = ridges[k];
    r.trunkLeaf = tStart[order[k]];
    r.holeLeaf = hLeaf[k];
    const Vec2 a = trunk[r.trunkLeaf], b = hole[r.holeLeaf];
    const auto pieces =
        std::max<std::size_t>(2, static_cast<std::size_t>(std::round(length(b - a) / meanEdge)));
    const std::size_t ba = order[(k + nb - 1) % nb], bb = order[k];
    for (std::size_t s = 1; s < pieces; ++s) {
      const Vec2 straight = a + (b - a) * (static_cast<double>(s) / static_cast<double>(pieces));
      auto inAnnulus = [&](Vec2 q) { return containsPoint(trunk, q) && !containsPoint(hole, q); };
      // On the gap between the two branches where that stays in the annulus (near a small
      // hole the bisector may run into it), else on the straight leaf-to-leaf line.
      Vec2 p =
          detail::ontoBisector(straight, 0.5 * length(b - a), branches[ba], branches[bb], false);
      if (!inAnnulus(p)) p = straight;
      if (!inAnnulus(p)) return BranchSplit{};
      // Height: where the blend of the slices' signed distances crosses zero (dT the depth
      // in the annulus, dB the distance to the two branches).
      const double dT = std::min(-detail::distanceToPolygon(p, trunk, false),
                                 detail::distanceToPolygon(p, hole, true));
      const double dB = std::min(detail::distanceToPolygon(p, branches[ba], false),
                                 detail::distanceToPolygon(p, branches[bb], false));
      double t = dT <= 0.0 ? 0.0 : dB <= 0.0 ? 1.0 : dT / (dT + dB);
      t = std::clamp(t, kMinFraction, 1.0 - kMinFraction);
      r.points.push_back({p.x, p.y, zTrunk + t * (zBranch - zTrunk)});
      r.ids.push_back(next++);
      out.transvertices.push_back(r.points.back());
    }
  }
  // Loop of branch order[k]: its trunk run from ridge k's leaf to ridge k+1's, ridge k+1
  // inwards, its hole run (clockwise) back to ridge k's hole leaf, ridge k outwards.
  out.loops.assign(nb, BranchLoop{});
  for (std::size_t k = 0; k < nb; ++k) {
    const Ridge& in = ridges[(k + 1) % nb];
    const Ridge& back = ridges[k];
    BranchLoop& loop = out.loops[order[k]];
    auto add = [&](Vec3 p, std::uint32_t id) {
      loop.points.push_back(p);
      loop.ids.push_back(id);
    };
    for (std::size_t i = back.trunkLeaf;; i = (i + 1) % nt) {
      add({trunk[i].x, trunk[i].y, zTrunk}, trunkIds[i]);
      if (i == in.trunkLeaf) break;
    }
    for (std::size_t s = 0; s < in.ids.size(); ++s) add(in.points[s], in.ids[s]);
    for (std::size_t i = in.holeLeaf;; i = (i + 1) % nh) {
      add({hole[i].x, hole[i].y, zTrunk}, holeIds[i]);
      if (i == back.holeLeaf) break;
    }
    for (std::size_t s = back.ids.size(); s-- > 0;) add(back.points[s], back.ids[s]);
    if (loop.ids.size() < 3) return BranchSplit{};
  }
  return out;
}

}  // namespace contessa::recon
