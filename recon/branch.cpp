// Branch splitting (see branch.hpp). Method: nearest-branch labelling of the trunk's vertices,
// run cleaning (every branch but the dominant one ends with one run), pockets of runs between
// the dominant branch's runs, and per pocket a ridge tree dual to a triangulation of its
// branches' polygon, picked by dynamic programming (O(M^3) junction solves for M branches in
// a pocket; one shared junction beyond 16). Junctions: the grid point inside the trunk where
// the three signed distances agree best, refined by Gauss-Newton. Ridge samples: straight
// lines between tree nodes, each sample moved along the line's normal by bisection (or, when
// that brackets nothing, by Newton steps) to the point equidistant from the two branches (a
// rough medial axis of the gap, after Bajaj, Coyle & Lin 1996, "Arbitrary topology shape
// reconstruction from planar cross sections"), then kept inside the trunk.
#include "recon/branch.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <utility>
#include <vector>

#include "recon/contour_ops.hpp"
#include "recon/detail/branch_medial.hpp"

namespace contessa::recon {
namespace {

using detail::DistanceGrad;
using detail::distanceToPolygon;
using detail::distanceWithGrad;
using detail::ontoBisector;
using detail::RunTriangle;

// Ridge points stay at least this fraction of the spacing away from either slice.
constexpr double kRidgeMinFraction = 0.1;
// A notch's ridge samples on the hole's rim closer than this many mean trunk edges to the one
// before are dropped.
constexpr double kRidgeMinSampleEdges = 1e-3;
// Ridge points stay at least this many mean trunk edges inside the trunk.
constexpr double kRidgeMinDepthEdges = 0.3;
// A canyon whose leaves' chord lies less than this many mean trunk edges outside the trunk
// is a pit (the hole beside the trunk), not a notch the chord spans.
constexpr double kPitChordDepthEdges = 0.25;
// A pit's leaves and ridge stay within this multiple of the hole's distance from the trunk
// plus its radius (and half a trunk edge) from its centre, or the hole is capped instead.
constexpr double kPitMaxReach = 2.0;

struct Run {
  std::size_t start = 0, length = 0;
  int owner = -1;
};

std::vector<Run> runsOf(const std::vector<int>& owner) {
  const std::size_t n = owner.size();
  std::vector<Run> runs;
  std::size_t s0 = 0;  // start at a change so no run wraps unseen
  while (s0 < n && owner[s0] == owner[(s0 + n - 1) % n]) ++s0;
  if (s0 == n) return {Run{0, n, owner[0]}};
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = (s0 + k) % n;
    if (runs.empty() || owner[i] != runs.back().owner) {
      runs.push_back(Run{i, 1, owner[i]});
    } else {
      ++runs.back().length;
    }
  }
  return runs;
}

}  // namespace

BranchSplit splitForBranches(std::span<const Vec2> trunk, std::span<const std::uint32_t> trunkIds,
                             double zTrunk, std::span<const std::vector<Vec2>> branches,
                             double zBranch, std::uint32_t firstNewId, bool boundaryOnly,
                             double notchRimMm) {
  const std::size_t n = trunk.size(), nb = branches.size();
  BranchSplit out;
  out.loops.resize(nb);
  std::vector<int> owner(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    double best = INFINITY;
    for (std::size_t j = 0; j < nb; ++j) {
      const double d = distanceToPolygon(trunk[i], branches[j], boundaryOnly);
      if (d < best && (j == 0 || !boundaryOnly || notchRimMm <= 0.0 || d <= notchRimMm)) {
        best = d;
        owner[i] = static_cast<int>(j);
      }
    }
  }
  // A notch's run ends one vertex early: the edge from its last rim vertex onwards is the
  // notch's wall, which joins the outer contour's loop, as does the wall at its start.
  if (boundaryOnly && notchRimMm > 0.0) {
    for (const Run& r : runsOf(owner)) {
      if (r.owner != 0 && r.length >= 2) owner[(r.start + r.length - 1) % n] = 0;
    }
  }
  // Every branch gets at least one run: a branch no trunk vertex is nearest to (small, or deep
  // inside the trunk's outline) takes the two trunk vertices nearest to it, unless that would
  // take the last run of another branch.
  std::vector<Run> runs = runsOf(owner);
  auto runCount = [&](int who) {
    std::size_t c = 0;
    for (const Run& r : runs) c += r.owner == who ? 1 : 0;
    return c;
  };
  for (std::size_t j = 0; j < nb && n >= 2 * nb; ++j) {
    if (runCount(static_cast<int>(j)) > 0) continue;
    std::size_t best = 0;
    double bestD = INFINITY;
    for (std::size_t i = 0; i < n; ++i) {
      const double d = distanceToPolygon(trunk[i], branches[j], boundaryOnly) +
                       distanceToPolygon(trunk[(i + 1) % n], branches[j], boundaryOnly);
      // Only vertices whose run is long enough to give two away.
      std::size_t len = 0;
      for (const Run& r : runs) {
        if ((i + n - r.start) % n < r.length) len = r.length;
      }
      if (len >= 4 && d < bestD) {
        bestD = d;
        best = i;
      }
    }
    if (!std::isfinite(bestD)) continue;
    owner[best] = owner[(best + 1) % n] = static_cast<int>(j);
    runs = runsOf(owner);
  }
  // The dominant branch (the one nearest to most of the trunk) may own several runs: the runs
  // of other branches between two of its runs form a pocket, cut off from it by a ridge (small
  // branches along the trunk's rim, each in its own bay). Every other branch ends with one run:
  // while one owns several, the shortest of them joins its longer neighbour.
  // A canyon's outer contour (branch 0) is its dominant branch: its holes are the bays.
  std::vector<std::size_t> owned(nb, 0);
  for (std::size_t i = 0; i < n; ++i) ++owned[static_cast<std::size_t>(owner[i])];
  const int dominant =
      boundaryOnly ? 0
                   : static_cast<int>(std::max_element(owned.begin(), owned.end()) - owned.begin());
  auto duplicateRun = [&]() -> std::ptrdiff_t {
    std::ptrdiff_t pick = -1;
    for (std::size_t k = 0; k < runs.size(); ++k) {
      if (runs[k].owner == dominant || runCount(runs[k].owner) < 2) continue;
      if (pick < 0 || runs[k].length < runs[static_cast<std::size_t>(pick)].length) {
        pick = static_cast<std::ptrdiff_t>(k);
      }
    }
    return pick;
  };
  for (std::ptrdiff_t k = duplicateRun(); k >= 0 && runs.size() > 1; k = duplicateRun()) {
    const auto shortest = static_cast<std::size_t>(k);
    const Run& prev = runs[(shortest + runs.size() - 1) % runs.size()];
    const Run& next = runs[(shortest + 1) % runs.size()];
    const int to = prev.length >= next.length ? prev.owner : next.owner;
    for (std::size_t i = 0; i < runs[shortest].length; ++i)
      owner[(runs[shortest].start + i) % n] = to;
    runs = runsOf(owner);
  }
  // A canyon's holes each open into their own bay: where the runs of two holes meet, the
  // shorter one goes to the outer contour and its hole is capped by the caller.
  for (bool changed = boundaryOnly; changed;) {
    changed = false;
    for (std::size_t k = 0; k < runs.size() && runs.size() > 1 && !changed; ++k) {
      const Run& a = runs[k];
      const Run& b = runs[(k + 1) % runs.size()];
      if (a.owner == dominant || b.owner == dominant || a.owner == b.owner) continue;
      const Run& lose = a.length < b.length ? a : b;
      for (std::size_t i = 0; i < lose.length; ++i) owner[(lose.start + i) % n] = dominant;
      runs = runsOf(owner);
      changed = true;
    }
  }
  // A pit canyon: a hole beside the trunk (over no material of the trunk's slice; a pit in a
  // bone's end face), so the chord of its run lies in the trunk rather than across a notch.
  // It opens onto the trunk edge nearest to it: its loop is that edge and a ridge round the
  // hole's far side, along the edge of the hole's region (points nearer its rim than the
  // outer contour's), outside the trunk, at the height where the blend of the two slices'
  // distances crosses zero. A ridge that strays far from its hole (a region that runs off
  // along the shelf) is not trusted, and neither is an edge next to another hole's: that
  // hole is capped by the caller.
  const double meanEdge = std::max(perimeter(trunk) / static_cast<double>(n), 1e-6);
  std::vector<std::vector<Vec3>> pitRidge(nb);
  std::vector<Vec2> pitFrom(nb);
  // (Not for notches, `notchRimMm` > 0: the caller knows they are notches, and a run shortened
  // to one vertex would read as a pit.)
  if (boundaryOnly && notchRimMm <= 0.0 && n >= 3) {
    for (std::size_t hole = 0; hole < nb; ++hole) {
      if (static_cast<int>(hole) == dominant) continue;
      bool notch = false;
      for (const Run& run : runs) {
        if (run.owner != static_cast<int>(hole)) continue;
        const Vec2 from = trunk[run.start], to = trunk[(run.start + run.length) % n];
        notch = notch ||
                distanceToPolygon((from + to) * 0.5, trunk, false) > kPitChordDepthEdges * meanEdge;
      }
      if (notch) continue;
      const std::vector<Vec2>& H = branches[hole];
      const std::vector<Vec2>& O = branches[static_cast<std::size_t>(dominant)];
      const Vec2 centre = areaCentroid(H);
      const double radius = std::sqrt(std::abs(signedArea(H)) / std::numbers::pi);
      const double step = 0.25 * std::max(std::min(meanEdge, radius), 0.01 * meanEdge);
      const double margin = std::min(kRidgeMinDepthEdges * meanEdge, radius);
      const double gap = distanceToPolygon(centre, trunk, true);
      // The ridge from trunk vertex `first` to vertex first + count, if it stays near the hole.
      auto tryRun = [&](std::size_t first, std::size_t count) {
        const Vec2 from = trunk[first % n], to = trunk[(first + count) % n];
        const std::size_t mid = first + count / 2;
        const Vec2 nearSide =
            count % 2 == 0 ? trunk[mid % n] : (trunk[mid % n] + trunk[(mid + 1) % n]) * 0.5;
        const double reach = kPitMaxReach * (gap + radius) + 0.5 * meanEdge;
        if (length(from - centre) > reach || length(to - centre) > reach) return false;
        const double len = detail::aroundHoleLength(from, to, nearSide, centre, H, O, trunk, 16,
                                                    step, margin, reach);
        const auto q =
            std::max<std::size_t>(1, static_cast<std::size_t>(std::round(len / meanEdge)));
        std::vector<Vec3> ridge;
        for (const Vec2& p :
             detail::aroundHole(from, to, nearSide, centre, H, O, trunk, q, step, margin, reach)) {
          if (length(p - centre) > reach) return false;
          const double dT = std::max(0.0, distanceToPolygon(p, trunk, false));
          const double dB = distanceToPolygon(p, H, true);
          const double t = std::clamp(dT + dB > 0.0 ? dT / (dT + dB) : 0.5, kRidgeMinFraction,
                                      1.0 - kRidgeMinFraction);
          ridge.push_back({p.x, p.y, zTrunk + t * (zBranch - zTrunk)});
        }
        pitRidge[hole] = std::move(ridge);
        pitFrom[hole] = from;
        return true;
      };
      // Its own run first (the trunk vertices nearer its rim than the outer contour's), when
      // the outer contour's runs lie on both sides; else the trunk edge nearest to it.
      bool opened = false;
      for (const Run& run : runs) {
        if (run.owner != static_cast<int>(hole) || opened) continue;
        const bool apart = owner[(run.start + n - 1) % n] == dominant &&
                           owner[(run.start + run.length) % n] == dominant;
        opened = apart && tryRun(run.start, run.length);
      }
      if (opened) continue;
      for (int& o : owner) o = o == static_cast<int>(hole) ? dominant : o;
      std::size_t edge = n;
      double bestD = INFINITY;
      for (std::size_t i = 0; i < n; ++i) {
        if (owner[(i + n - 1) % n] != dominant || owner[i] != dominant ||
            owner[(i + 1) % n] != dominant)
          continue;
        const double d = distanceToSegment(centre, trunk[i], trunk[(i + 1) % n]);
        if (d < bestD) {
          bestD = d;
          edge = i;
        }
      }
      if (edge < n && tryRun(edge, 1)) owner[edge] = static_cast<int>(hole);
    }
    runs = runsOf(owner);
  }
  // A ridge starts at the first vertex of a run. Where the last vertex of the run before lies
  // closer to equidistant from the two branches (a coarse trunk edge across the gap between
  // them: a notch's inner end), that vertex starts the run instead, so the ridge leaves the
  // trunk nearer the gap's middle and neither band fans across the gap to reach it.
  if (!boundaryOnly && runs.size() > 1) {
    for (const Run& r : runs) {  // owner changes below, runs only after the loop
      const std::size_t start = r.start, last = (start + n - 1) % n;
      const int a = owner[last], b = owner[start];
      // (Only from a run of two or more: every run keeps its first vertex.)
      if (a == b || owner[(last + n - 1) % n] != a) continue;
      auto imbalance = [&](std::size_t i) {
        return std::abs(distanceToPolygon(trunk[i], branches[static_cast<std::size_t>(a)], false) -
                        distanceToPolygon(trunk[i], branches[static_cast<std::size_t>(b)], false));
      };
      if (imbalance(last) < imbalance(start)) owner[last] = b;
    }
    runs = runsOf(owner);
  }
  if (runs.size() == 1) {  // the whole trunk goes to one branch: an ordinary band
    BranchLoop& loop = out.loops[static_cast<std::size_t>(runs[0].owner)];
    for (std::size_t i = 0; i < n; ++i) {
      loop.points.push_back({trunk[i].x, trunk[i].y, zTrunk});
      loop.ids.push_back(trunkIds[i]);
    }
    return out;
  }
  // Rotate so that run 0 is one of the dominant branch's.
  const std::size_t R = runs.size();
  {
    std::size_t first = 0;
    while (runs[first].owner != dominant) ++first;
    std::rotate(runs.begin(), runs.begin() + static_cast<std::ptrdiff_t>(first), runs.end());
  }
  // Height of a ridge point between branches a and b: where the linear blend of the two
  // slices' signed distances crosses zero (shape-based interpolation), i.e. the fraction
  // dT / (dT + dB) of the way from the trunk to the branches, dT the point's depth inside the
  // trunk and dB its distance to the branches. A ridge deep inside a fat trunk next to a narrow
  // gap rises towards the branches; one in a wide gap near the trunk's rim stays low. A
  // canyon's ridge lies outside the trunk (across its notch): mid-height.
  auto ridgeZ = [&](Vec2 p, std::size_t a, std::size_t b) {
    double t = 0.5;
    if (!boundaryOnly) {
      const double dT = -distanceToPolygon(p, trunk, false);
      const double dB = std::min(distanceToPolygon(p, branches[a], false),
                                 distanceToPolygon(p, branches[b], false));
      t = dT <= 0.0 ? 0.0 : dB <= 0.0 ? 1.0 : dT / (dT + dB);
      t = std::clamp(t, kRidgeMinFraction, 1.0 - kRidgeMinFraction);
    }
    return zTrunk + t * (zBranch - zTrunk);
  };
  // Ridge points stay 0.3 of a mean edge inside the trunk (a branch outside the trunk's rim
  // would pull its ridge onto the rim, where its band and the dominant one fold into each
  // other). Not for a canyon, whose ridge crosses the notch outside the trunk.
  auto keepInside = [&](Vec2 p) {
    if (boundaryOnly) return p;
    const double margin = kRidgeMinDepthEdges * meanEdge;
    for (int it = 0; it < 4; ++it) {
      const DistanceGrad d = distanceWithGrad(p, trunk, false);
      if (-d.d >= margin) break;
      p = p - d.grad * (margin + d.d);
    }
    return p;
  };
  auto addTransvertex = [&](Vec2 p, double z) {
    out.transvertices.push_back({p.x, p.y, z});
    return firstNewId + static_cast<std::uint32_t>(out.transvertices.size() - 1);
  };
  // The ridges form trees inside the trunk. Nodes k < R are the meeting vertices t_k (start of
  // run k); nodes >= R are junctions, where three branches' regions meet.
  std::vector<Vec2> nodeXY;
  for (std::size_t k = 0; k < R; ++k) nodeXY.push_back(trunk[runs[k].start]);
  // A pocket: the runs a..b of other branches between two of the dominant branch's runs. Its
  // ridge tree is the dual of a triangulation of the polygon of its items (item 0 the
  // dominant branch, item j the branch of run a + j - 1) in cyclic order: each triangle a
  // junction, each polygon edge (j - 1, j) the leaf t_(a + j - 1) (item 0's: t_(b + 1)), each
  // diagonal a ridge between two junctions. Item j's region is bounded by its trunk run and
  // the tree path from its end leaf back to its start leaf.
  struct Pocket {
    std::vector<std::size_t> leaf;    // leaf node of polygon edge (j - 1, j)
    std::vector<std::size_t> branch;  // branch of item j
    std::vector<RunTriangle> tris;
  };
  std::vector<Pocket> pockets;
  std::vector<std::size_t> pocketAfter(R, 0);  // the pocket that follows a dominant run
  for (std::size_t k = 0; k < R;) {
    if (runs[k].owner == dominant) {
      pocketAfter[k] = pockets.size();
      ++k;
      continue;
    }
    Pocket pocket;
    const std::size_t a = k;
    while (k < R && runs[k].owner != dominant) ++k;
    pocket.leaf.push_back(k % R);
    pocket.branch.push_back(static_cast<std::size_t>(dominant));
    for (std::size_t r = a; r < k; ++r) {
      pocket.leaf.push_back(r);
      pocket.branch.push_back(static_cast<std::size_t>(runs[r].owner));
    }
    if (pocket.leaf.size() >= 3) {
      std::vector<std::span<const Vec2>> items;
      for (std::size_t b : pocket.branch) items.emplace_back(branches[b]);
      detail::triangulatePocket(trunk, items, boundaryOnly, meanEdge, pocket.tris, nodeXY);
    }
    pockets.push_back(std::move(pocket));
  }
  // A junction sits at mid-height: where three regions meet the trunk is locally at its
  // thickest, and the linear blend of distances would lift it too high (a 1->3 split's
  // centre opens below the point where its lobes part). Its transvertex is made when a loop
  // first passes it (leaves are trunk vertices, emitted with the runs).
  constexpr std::uint32_t kNotYet = 0xFFFFFFFFU;
  std::vector<std::uint32_t> junctionId(nodeXY.size(), kNotYet);
  auto nodeOf = [&](std::size_t node) {
    if (junctionId[node] == kNotYet)
      junctionId[node] = addTransvertex(nodeXY[node], 0.5 * (zTrunk + zBranch));
    return junctionId[node];
  };
  // Interior ridge ids from node u to node v on the ridge between branches a and b, sampled
  // about an edge length apart along the straight line, each sample moved onto the medial
  // axis; stored from the lower node to the higher so both loops share them.
  std::map<std::pair<std::size_t, std::size_t>, std::vector<std::uint32_t>> edges;
  auto edgePath = [&](std::size_t u, std::size_t v, std::size_t a, std::size_t b) {
    const std::pair<std::size_t, std::size_t> key{std::min(u, v), std::max(u, v)};
    auto it = edges.find(key);
    if (it == edges.end()) {
      const std::size_t hole = static_cast<int>(a) == dominant ? b : a;
      if (key.second < R && !pitRidge[hole].empty()) {  // a pit canyon's ridge, made above
        std::vector<std::uint32_t> ids;
        for (const Vec3& p : pitRidge[hole]) ids.push_back(addTransvertex({p.x, p.y}, p.z));
        if (nodeXY[key.first].x != pitFrom[hole].x || nodeXY[key.first].y != pitFrom[hole].y) {
          std::reverse(ids.begin(), ids.end());
        }
        it = edges.emplace(key, std::move(ids)).first;
      }
    }
    if (it == edges.end()) {
      const Vec2 from = nodeXY[key.first], to = nodeXY[key.second];
      const double len = length(to - from);
      // A ridge between two meeting vertices needs one point at least to leave the trunk.
      const auto q = std::max<std::size_t>(static_cast<std::size_t>(std::round(len / meanEdge)),
                                           key.second < R ? 1 : 0);
      const Vec2 dir = (to - from) * (1.0 / std::max(len, 1e-12));
      const Vec2 nrm{-dir.y, dir.x};
      const std::size_t lo = std::min(a, b), hi = std::max(a, b);
      std::vector<std::uint32_t> ids;
      for (std::size_t i = 1; i <= q; ++i) {
        const Vec2 x = from + (to - from) * (static_cast<double>(i) / static_cast<double>(q + 1));
        Vec2 p = x;
        if (boundaryOnly && notchRimMm > 0.0 && key.second < R) {
          // A notch's ridge crosses its inner end on the hole's rim (the bay's wall); samples
          // that land on the same rim point as the one before are dropped (no zero-length
          // ridge edge), the first is always kept.
          const DistanceGrad g =
              distanceWithGrad(x, branches[static_cast<int>(a) == dominant ? b : a], true);
          p = x - g.grad * g.d;
          if (!ids.empty() &&
              length(p - Vec2{out.transvertices.back().x, out.transvertices.back().y}) <
                  kRidgeMinSampleEdges * meanEdge) {
            continue;
          }
        } else {
          p = detail::medialAlong(x, nrm, 0.5 * len, branches[lo], branches[hi], boundaryOnly);
          if (p.x == x.x && p.y == x.y)
            p = ontoBisector(x, 0.5 * len, branches[lo], branches[hi], boundaryOnly);
        }
        p = keepInside(p);
        ids.push_back(addTransvertex(p, ridgeZ(p, lo, hi)));
      }
      it = edges.emplace(key, std::move(ids)).first;
    }
    std::vector<std::uint32_t> path = it->second;
    if (u > v) std::reverse(path.begin(), path.end());
    return path;
  };
  // Ridge ids around item k's region of pocket P, from its end leaf back to its start leaf
  // (both leaves excluded): through the junctions of the triangles at polygon vertex k, from
  // the one on edge (k, k+1) to the one on edge (k-1, k).
  auto walk = [&](const Pocket& P, std::size_t k) {
    const std::size_t M = P.leaf.size(), next = (k + 1) % M, prev = (k + M - 1) % M;
    if (M == 2) return edgePath(P.leaf[next], P.leaf[k], P.branch[0], P.branch[1]);
    auto triWith = [&](std::size_t x, std::size_t y, std::size_t skip) {
      for (std::size_t t = 0; t < P.tris.size(); ++t) {
        if (t != skip && P.tris[t].has(x) && P.tris[t].has(y)) return t;
      }
      return P.tris.size();
    };
    std::vector<std::uint32_t> ids;
    std::size_t atNode = P.leaf[next], entered = next;
    for (std::size_t t = triWith(k, next, P.tris.size()); t < P.tris.size();) {
      const std::size_t node = P.tris[t].node;
      if (node != atNode) {
        for (std::uint32_t id : edgePath(atNode, node, P.branch[k], P.branch[entered]))
          ids.push_back(id);
        ids.push_back(nodeOf(node));
        atNode = node;
      }
      const std::size_t third = P.tris[t].third(k, entered);
      if (third == prev) break;
      t = triWith(k, third, t);
      entered = third;
    }
    for (std::uint32_t id : edgePath(atNode, P.leaf[k], P.branch[prev], P.branch[k]))
      ids.push_back(id);
    return ids;
  };
  auto appendRun = [&](BranchLoop& loop, std::size_t k) {  // trunk vertices t_k .. t_k+1
    for (std::size_t i = 0; i <= runs[k].length; ++i) {
      const std::size_t v = (runs[k].start + i) % n;
      loop.points.push_back({trunk[v].x, trunk[v].y, zTrunk});
      loop.ids.push_back(trunkIds[v]);
    }
  };
  auto appendRidge = [&](BranchLoop& loop, const std::vector<std::uint32_t>& ids) {
    for (std::uint32_t id : ids) {
      loop.points.push_back(out.transvertices[id - firstNewId]);
      loop.ids.push_back(id);
    }
  };
  for (std::size_t k = 0; k < R; ++k) {
    if (runs[k].owner != dominant) continue;
    BranchLoop& loop = out.loops[static_cast<std::size_t>(dominant)];
    appendRun(loop, k);
    appendRidge(loop, walk(pockets[pocketAfter[k]], 0));
  }
  for (const Pocket& P : pockets) {
    for (std::size_t j = 1; j < P.leaf.size(); ++j) {
      BranchLoop& loop = out.loops[P.branch[j]];
      appendRun(loop, P.leaf[j]);
      appendRidge(loop, walk(P, j));
    }
  }
  return out;
}

}  // namespace contessa::recon
