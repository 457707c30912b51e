// Branch splitting (see branch.hpp). Method: nearest-branch labelling of the trunk's vertices,
// run cleaning (the shortest run joins its longer neighbour until every branch owns at most
// one run), and ridges sampled along straight lines between the meeting vertices, each sample
// moved along the line's normal by bisection to the point equidistant from the two branches
// (a rough medial axis of the gap, after Bajaj, Coyle & Lin 1996, "Arbitrary topology shape
// reconstruction from planar cross sections").
#include "recon/branch.hpp"

#include <algorithm>
#include <cmath>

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
  // Clean: while a branch owns several runs, the shortest of its runs joins its longer
  // neighbour (a branch's last run is never taken).
  auto duplicateRun = [&]() -> std::ptrdiff_t {
    std::ptrdiff_t pick = -1;
    for (std::size_t k = 0; k < runs.size(); ++k) {
      if (runCount(runs[k].owner) < 2) continue;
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
  const std::size_t R = runs.size();
  const double zRidge = 0.5 * (zTrunk + zBranch);
  double meanEdge = 0.0;
  for (std::size_t i = 0; i < n; ++i) meanEdge += length(trunk[(i + 1) % n] - trunk[i]);
  meanEdge /= static_cast<double>(n);
  auto addTransvertex = [&](Vec2 p) {
    out.transvertices.push_back({p.x, p.y, zRidge});
    return firstNewId + static_cast<std::uint32_t>(out.transvertices.size() - 1);
  };
  // ridge[k]: interior ridge points (ids) from meeting vertex t_k towards the other end, which
  // is t_1 (R == 2, k == 0 only) or the junction (R >= 3).
  std::vector<std::vector<std::uint32_t>> ridge(R);
  std::vector<std::vector<Vec2>> ridgeXY(R);
  auto sampleRidge = [&](std::size_t k, Vec2 from, Vec2 to, std::size_t a, std::size_t b) {
    const double len = length(to - from);
    const auto q = static_cast<std::size_t>(std::max(1.0, std::round(len / std::max(meanEdge, 1e-6))));
    const Vec2 dir = (to - from) * (1.0 / std::max(len, 1e-12));
    const Vec2 nrm{-dir.y, dir.x};
    for (std::size_t i = 1; i <= q; ++i) {
      const Vec2 x = from + (to - from) * (static_cast<double>(i) / static_cast<double>(q + 1));
      const Vec2 p = medial(x, nrm, 0.5 * len, branches[a], branches[b], boundaryOnly);
      ridgeXY[k].push_back(p);
      ridge[k].push_back(addTransvertex(p));
    }
  };
  auto ownerOf = [&](std::size_t k) { return static_cast<std::size_t>(runs[k].owner); };
  std::uint32_t junction = 0;
  if (R == 2) {
    sampleRidge(0, trunk[runs[0].start], trunk[runs[1].start], ownerOf(1), ownerOf(0));
  } else {
    Vec2 j{};
    for (std::size_t k = 0; k < R; ++k) {
      Vec2 c{};
      for (const Vec2& p : branches[ownerOf(k)]) c = c + p;
      j = j + c * (1.0 / static_cast<double>(branches[ownerOf(k)].size()));
    }
    j = j * (1.0 / static_cast<double>(R));
    for (std::size_t k = 0; k < R; ++k) {
      sampleRidge(k, trunk[runs[k].start], j, ownerOf((k + R - 1) % R), ownerOf(k));
    }
    junction = addTransvertex(j);
  }
  auto pointOf = [&](std::uint32_t id) {
    const Vec3 v = out.transvertices[id - firstNewId];
    return v;
  };
  for (std::size_t k = 0; k < R; ++k) {
    BranchLoop& loop = out.loops[ownerOf(k)];
    // Trunk vertices t_k .. t_k+1 inclusive.
    for (std::size_t i = 0; i <= runs[k].length; ++i) {
      const std::size_t v = (runs[k].start + i) % n;
      loop.points.push_back({trunk[v].x, trunk[v].y, zTrunk});
      loop.ids.push_back(trunkIds[v]);
    }
    // Back from t_k+1 to t_k through the interior.
    auto emit = [&](std::uint32_t id) {
      loop.points.push_back(pointOf(id));
      loop.ids.push_back(id);
    };
    if (R == 2) {
      const auto& r0 = ridge[0];  // ridge 0 runs t_0 -> t_1
      for (std::size_t i = 0; i < r0.size(); ++i) emit(k == 0 ? r0[r0.size() - 1 - i] : r0[i]);
    } else {
      const auto& out1 = ridge[(k + 1) % R];  // t_k+1 -> junction
      for (std::uint32_t id : out1) emit(id);
      emit(junction);
      const auto& in0 = ridge[k];  // junction -> t_k, i.e. ridge k backwards
      for (std::size_t i = 0; i < in0.size(); ++i) emit(in0[in0.size() - 1 - i]);
    }
  }
  return out;
}

}  // namespace contessa::recon
