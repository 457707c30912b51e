// Branch splitting (see branch.hpp). Method: nearest-branch labelling of the trunk's vertices,
// run cleaning (every branch but the dominant one ends with one run), pockets of runs between
// the dominant branch's runs, and per pocket a ridge tree dual to a triangulation of its
// branches' polygon, picked by dynamic programming (O(M^3) junction solves for M branches in
// a pocket; one shared junction beyond 16). Junctions: the grid point inside the trunk where
// the three signed distances agree best, refined by Gauss-Newton. Ridge samples: straight
// lines between tree nodes, each sample moved along the line's normal by bisection to the
// point equidistant from the two branches (a rough medial axis of the gap, after Bajaj, Coyle
// & Lin 1996, "Arbitrary topology shape reconstruction from planar cross sections").
#include "recon/branch.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "recon/contour_ops.hpp"

namespace contessa::recon {
namespace {

// Distance from q to the polygon's boundary; negative inside unless `boundaryOnly`.
double distanceToPolygon(Vec2 q, std::span<const Vec2> poly, bool boundaryOnly) {
  double best = INFINITY;
  const std::size_t n = poly.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) best = std::min(best, distanceToSegment(q, poly[j], poly[i]));
  return !boundaryOnly && containsPoint(poly, q) ? -best : best;
}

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

// Moves x along `normal` to where it is equally far from branches a and b (if the two
// distances change order within +-reach; otherwise x stays).
Vec2 medial(Vec2 x, Vec2 normal, double reach, std::span<const Vec2> a, std::span<const Vec2> b,
            bool boundaryOnly) {
  auto g = [&](double s) {
    const Vec2 p = x + normal * s;
    return distanceToPolygon(p, a, boundaryOnly) - distanceToPolygon(p, b, boundaryOnly);
  };
  double lo = -reach, hi = reach, glo = g(lo), ghi = g(hi);
  if ((glo > 0) == (ghi > 0)) return x;
  for (int it = 0; it < 30; ++it) {
    const double mid = 0.5 * (lo + hi), gm = g(mid);
    if ((gm > 0) == (glo > 0)) {
      lo = mid;
      glo = gm;
    } else {
      hi = mid;
    }
  }
  return x + normal * (0.5 * (lo + hi));
}

// Signed distance to a polygon's boundary (as distanceToPolygon) and its gradient (a unit
// vector pointing away from the nearest boundary point, flipped inside).
struct DistanceGrad {
  double d = INFINITY;
  Vec2 grad{};
};
DistanceGrad distanceWithGrad(Vec2 q, std::span<const Vec2> poly, bool boundaryOnly) {
  DistanceGrad r;
  Vec2 nearest{};
  const std::size_t n = poly.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2 a = poly[j], ab = poly[i] - poly[j];
    const double l2 = dot(ab, ab);
    const double t = l2 > 0.0 ? std::clamp(dot(q - a, ab) / l2, 0.0, 1.0) : 0.0;
    const Vec2 c = a + ab * t;
    const double d = length(q - c);
    if (d < r.d) {
      r.d = d;
      nearest = c;
    }
  }
  r.grad = r.d > 1e-12 ? (q - nearest) * (1.0 / r.d) : Vec2{};
  if (!boundaryOnly && containsPoint(poly, q)) {
    r.d = -r.d;
    r.grad = r.grad * -1.0;
  }
  return r;
}

// x moved onto the bisector of branches a and b (d_a = d_b) by Newton steps along the
// gradient of d_a - d_b; x itself when that runs off further than maxMove.
Vec2 ontoBisector(Vec2 x, double maxMove, std::span<const Vec2> a, std::span<const Vec2> b,
                  bool boundaryOnly) {
  Vec2 p = x;
  for (int it = 0; it < 20; ++it) {
    const DistanceGrad da = distanceWithGrad(p, a, boundaryOnly);
    const DistanceGrad db = distanceWithGrad(p, b, boundaryOnly);
    const double f = da.d - db.d;
    const Vec2 g = da.grad - db.grad;
    const double g2 = dot(g, g);
    if (std::abs(f) < 1e-4 || g2 < 1e-12) break;
    Vec2 step = g * (f / g2);
    const double len = length(step);
    if (len > 0.5 * maxMove) step = step * (0.5 * maxMove / len);
    p = p - step;
    if (length(p - x) > maxMove) return x;
  }
  return p;
}

// The point equidistant from three branches (a Voronoi vertex of the gap's rough medial
// axis), by Gauss-Newton on d_a - d_b = 0, d_b - d_c = 0 from `start`. Returns false when it
// does not settle (parallel bisectors, or it runs off further than `reach` from start).
bool equidistantPoint(Vec2 start, double reach, std::span<const Vec2> a, std::span<const Vec2> b,
                      std::span<const Vec2> c, bool boundaryOnly, Vec2& out) {
  Vec2 p = start;
  for (int it = 0; it < 40; ++it) {
    const DistanceGrad da = distanceWithGrad(p, a, boundaryOnly);
    const DistanceGrad db = distanceWithGrad(p, b, boundaryOnly);
    const DistanceGrad dc = distanceWithGrad(p, c, boundaryOnly);
    const double f1 = da.d - db.d, f2 = db.d - dc.d;
    if (std::abs(f1) + std::abs(f2) < 1e-6) {
      out = p;
      return true;
    }
    const Vec2 g1 = da.grad - db.grad, g2 = db.grad - dc.grad;
    const double det = g1.x * g2.y - g1.y * g2.x;
    if (std::abs(det) < 1e-9) return false;
    Vec2 step{(f1 * g2.y - f2 * g1.y) / det, (g1.x * f2 - g2.x * f1) / det};
    const double len = length(step), cap = 0.25 * reach;
    if (len > cap) step = step * (cap / len);
    p = p - step;
    if (length(p - start) > reach) return false;
  }
  out = p;
  return true;
}

// Ridge points stay at least this fraction of the spacing away from either slice.
constexpr double kRidgeMinFraction = 0.1;
// Ridge points stay at least this many mean trunk edges inside the trunk.
constexpr double kRidgeMinDepthEdges = 0.2;
// Beyond this many runs the triangulation search (O(R^3) junction solves) gives way to one
// junction shared by all runs.
constexpr std::size_t kMaxTriangulatedRuns = 16;

// One junction of the ridge tree: a triangle of the runs' R-gon.
struct RunTriangle {
  std::size_t v[3] = {0, 0, 0};  ///< runs (vertices of the R-gon)
  std::size_t node = 0;          ///< tree node of its junction
  [[nodiscard]] bool has(std::size_t x) const { return v[0] == x || v[1] == x || v[2] == x; }
  [[nodiscard]] std::size_t third(std::size_t a, std::size_t b) const {
    for (std::size_t c : v) {
      if (c != a && c != b) return c;
    }
    return v[0];
  }
};

// Chooses the ridge tree of one pocket: the triangulation of the pocket's polygon (its items,
// each a branch, in cyclic order) whose junctions best fit the branches' Voronoi diagram
// inside the trunk (dynamic programming over polygon triangulations). A triangle's cost is
// its junction's distance to its three branches plus a large penalty for their disagreement,
// for every other branch nearer than that (the junction's circle must be empty, as in a
// Delaunay triangulation) and for lying outside the trunk. Junctions closer than half an edge
// share one tree node; new nodes are appended to nodeXY.
void triangulateItems(std::span<const Vec2> trunk, const std::vector<std::span<const Vec2>>& items,
                      bool boundaryOnly, double meanEdge, std::vector<RunTriangle>& tris,
                      std::vector<Vec2>& nodeXY) {
  const std::size_t R = items.size();
  auto branchOf = [&](std::size_t k) { return items[k]; };
  std::vector<Vec2> centre(R);
  for (std::size_t k = 0; k < R; ++k) {
    Vec2 c{};
    for (const Vec2& p : branchOf(k)) c = c + p;
    centre[k] = c * (1.0 / static_cast<double>(branchOf(k).size()));
  }
  Vec2 lo = trunk[0], hi = trunk[0];
  for (const Vec2& p : trunk) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
  }
  if (R > kMaxTriangulatedRuns) {
    Vec2 j{};
    for (const Vec2& c : centre) j = j + c * (1.0 / static_cast<double>(R));
    nodeXY.push_back(j);
    for (std::size_t m = 1; m + 1 < R; ++m) tris.push_back(RunTriangle{{0, m, m + 1}, nodeXY.size() - 1});
    return;
  }
  // Signed distances to every branch on a grid over the trunk: each junction search starts at
  // the grid point inside the trunk where its three distances agree best (then Gauss-Newton).
  constexpr std::size_t kGrid = 48;
  const double cell = std::max(hi.x - lo.x, hi.y - lo.y) / static_cast<double>(kGrid);
  std::vector<Vec2> gridXY;
  for (std::size_t gy = 0; gy <= kGrid; ++gy) {
    for (std::size_t gx = 0; gx <= kGrid; ++gx) {
      const Vec2 q{lo.x + cell * static_cast<double>(gx), lo.y + cell * static_cast<double>(gy)};
      if (q.y <= hi.y && q.x <= hi.x && containsPoint(trunk, q)) gridXY.push_back(q);
    }
  }
  std::vector<double> gridD(gridXY.size() * R);
  for (std::size_t g = 0; g < gridXY.size(); ++g) {
    for (std::size_t k = 0; k < R; ++k) gridD[g * R + k] = distanceToPolygon(gridXY[g], branchOf(k), boundaryOnly);
  }
  std::vector<Vec2> junction(R * R * R);
  std::vector<double> triCost(R * R * R, 0.0);
  auto at = [R](std::size_t i, std::size_t m, std::size_t j) { return (i * R + m) * R + j; };
  for (std::size_t i = 0; i < R; ++i) {
    for (std::size_t m = i + 1; m < R; ++m) {
      for (std::size_t j = m + 1; j < R; ++j) {
        Vec2 start = (centre[i] + centre[m] + centre[j]) * (1.0 / 3.0);
        double bestSpread = INFINITY;
        for (std::size_t g = 0; g < gridXY.size(); ++g) {
          const double a = gridD[g * R + i], b = gridD[g * R + m], c = gridD[g * R + j];
          const double spread = std::max({a, b, c}) - std::min({a, b, c});
          if (spread < bestSpread) {
            bestSpread = spread;
            start = gridXY[g];
          }
        }
        Vec2 p = start;
        if (!equidistantPoint(start, 2.0 * cell, branchOf(i), branchOf(m), branchOf(j), boundaryOnly, p)) {
          p = start;
        }
        const double di = distanceToPolygon(p, branchOf(i), boundaryOnly);
        const double dm = distanceToPolygon(p, branchOf(m), boundaryOnly);
        const double dj = distanceToPolygon(p, branchOf(j), boundaryOnly);
        const double r = std::max({di, dm, dj});
        double penalty = r - std::min({di, dm, dj});
        for (std::size_t o = 0; o < R; ++o) {
          if (o == i || o == m || o == j) continue;
          penalty += std::max(0.0, r - distanceToPolygon(p, branchOf(o), boundaryOnly));
        }
        if (!boundaryOnly) penalty += std::max(0.0, distanceToPolygon(p, trunk, false));
        junction[at(i, m, j)] = p;
        triCost[at(i, m, j)] = std::abs(r) + 100.0 * penalty;
      }
    }
  }
  // best[i][j]: cheapest triangulation of the sub-polygon i, i+1, ..., j.
  std::vector<double> best(R * R, 0.0);
  std::vector<std::size_t> pick(R * R, 0);
  for (std::size_t len = 2; len < R; ++len) {
    for (std::size_t i = 0; i + len < R; ++i) {
      const std::size_t j = i + len;
      best[i * R + j] = INFINITY;
      for (std::size_t m = i + 1; m < j; ++m) {
        const double c = best[i * R + m] + best[m * R + j] + triCost[at(i, m, j)];
        if (c < best[i * R + j]) {
          best[i * R + j] = c;
          pick[i * R + j] = m;
        }
      }
    }
  }
  const std::size_t firstJunction = nodeXY.size();
  std::vector<std::pair<std::size_t, std::size_t>> todo{{0, R - 1}};
  while (!todo.empty()) {
    const auto [i, j] = todo.back();
    todo.pop_back();
    if (j < i + 2) continue;
    const std::size_t m = pick[i * R + j];
    const Vec2 p = junction[at(i, m, j)];
    std::size_t node = nodeXY.size();
    for (std::size_t q = firstJunction; q < nodeXY.size(); ++q) {
      if (length(nodeXY[q] - p) < 0.5 * meanEdge) node = q;
    }
    if (node == nodeXY.size()) nodeXY.push_back(p);
    tris.push_back(RunTriangle{{i, m, j}, node});
    todo.emplace_back(i, m);
    todo.emplace_back(m, j);
  }
}

}  // namespace

BranchSplit splitForBranches(std::span<const Vec2> trunk, std::span<const std::uint32_t> trunkIds,
                             double zTrunk, std::span<const std::vector<Vec2>> branches,
                             double zBranch, std::uint32_t firstNewId, bool boundaryOnly) {
  const std::size_t n = trunk.size(), nb = branches.size();
  BranchSplit out;
  out.loops.resize(nb);
  std::vector<int> owner(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    double best = INFINITY;
    for (std::size_t j = 0; j < nb; ++j) {
      const double d = distanceToPolygon(trunk[i], branches[j], boundaryOnly);
      if (d < best) {
        best = d;
        owner[i] = static_cast<int>(j);
      }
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
  std::vector<std::size_t> owned(nb, 0);
  for (std::size_t i = 0; i < n; ++i) ++owned[static_cast<std::size_t>(owner[i])];
  const int dominant = static_cast<int>(std::max_element(owned.begin(), owned.end()) - owned.begin());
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
    for (std::size_t i = 0; i < runs[shortest].length; ++i) owner[(runs[shortest].start + i) % n] = to;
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
  double meanEdge = 0.0;
  for (std::size_t i = 0; i < n; ++i) meanEdge += length(trunk[(i + 1) % n] - trunk[i]);
  meanEdge = std::max(meanEdge / static_cast<double>(n), 1e-6);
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
  // Ridge points stay a fifth of an edge inside the trunk (a branch outside the trunk's rim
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
  std::vector<std::uint32_t> nodeId;
  for (std::size_t k = 0; k < R; ++k) {
    nodeXY.push_back(trunk[runs[k].start]);
    nodeId.push_back(trunkIds[runs[k].start]);
  }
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
      triangulateItems(trunk, items, boundaryOnly, meanEdge, pocket.tris, nodeXY);
    }
    pockets.push_back(std::move(pocket));
  }
  std::vector<bool> placed(nodeXY.size(), false);
  for (std::size_t k = 0; k < R; ++k) placed[k] = true;
  nodeId.resize(nodeXY.size(), 0);
  // A junction sits at mid-height: where three regions meet the trunk is locally at its
  // thickest, and the linear blend of distances would lift it too high (a 1->3 split's
  // centre opens below the point where its lobes part).
  auto nodeOf = [&](std::size_t node) {
    if (!placed[node]) {
      nodeId[node] = addTransvertex(nodeXY[node], 0.5 * (zTrunk + zBranch));
      placed[node] = true;
    }
    return nodeId[node];
  };
  // Interior ridge ids from node u to node v on the ridge between branches a and b, sampled
  // about an edge length apart along the straight line, each sample moved onto the medial
  // axis; stored from the lower node to the higher so both loops share them.
  std::map<std::pair<std::size_t, std::size_t>, std::vector<std::uint32_t>> edges;
  auto edgePath = [&](std::size_t u, std::size_t v, std::size_t a, std::size_t b) {
    const std::pair<std::size_t, std::size_t> key{std::min(u, v), std::max(u, v)};
    auto it = edges.find(key);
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
        Vec2 p = medial(x, nrm, 0.5 * len, branches[lo], branches[hi], boundaryOnly);
        if (p.x == x.x && p.y == x.y) p = ontoBisector(x, 0.5 * len, branches[lo], branches[hi], boundaryOnly);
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
        for (std::uint32_t id : edgePath(atNode, node, P.branch[k], P.branch[entered])) ids.push_back(id);
        ids.push_back(nodeOf(node));
        atNode = node;
      }
      const std::size_t third = P.tris[t].third(k, entered);
      if (third == prev) break;
      t = triWith(k, third, t);
      entered = third;
    }
    for (std::uint32_t id : edgePath(atNode, P.leaf[k], P.branch[prev], P.branch[k])) ids.push_back(id);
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
