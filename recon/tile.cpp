// Optimal tiling between two closed contours (Keppel 1975; Fuchs, Kedem & Uselton 1977,
// "Optimal surface reconstruction from planar contours"). A tiling is a monotone path through
// the |A| x |B| toroidal grid: each step adds one triangle that advances on A or on B. For a
// fixed start on both loops the best path is a dynamic programme; over all |B| starts (with
// A's start fixed: every vertex of A touches some span edge) the optimal paths do not cross,
// so the path for a start between two solved starts lies between their paths — divide and
// conquer gives O(|A||B| log |B|). The dynamic programme carries the direction of the last
// step so that doubled advances (a strip swap each) can be charged. Triangle costs are
// precomputed once per band and shared by every start.
#include "recon/tile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "recon/contour_ops.hpp"
#include "recon/strip_mesh.hpp"

namespace contessa::recon {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

double area3(Vec3 p, Vec3 q, Vec3 r) { return 0.5 * length(cross(q - p, r - p)); }

struct Grid {
  std::size_t n = 0, m = 0;
  float penalty = 0.0F;
  // Costs unrolled over two turns of B so a column index J in [0, 2m) needs no modulo:
  const float* costA = nullptr;  // [i * 2m + J]: triangle (a_i, a_i+1, b_J)     i in [0, n)
  const float* costB = nullptr;  // [i * 2m + J]: triangle (a_i, b_J, b_J+1)     i in [0, n)
};

// Best path from (0, k) to (n, k + m) with J restricted to [lo[i], hi[i]] on row i.
// Returns its cost (kInf when the region admits none); writes the path's row bounds and,
// when `moves` is non-null, its moves. dpA/dpB: best cost arriving by an A/B step;
// choice bit 0/1: that arrival's predecessor state was B.
float solveStart(const Grid& g, std::int32_t k, TileScratch& s, std::int32_t* pathLo,
                 std::int32_t* pathHi, std::vector<std::uint8_t>* moves) {
  const std::size_t n = g.n, m = g.m, m2 = 2 * m;
  const std::int32_t* lo = s.lo.data();
  const std::int32_t* hi = s.hi.data();
  std::int32_t total = 0;
  for (std::size_t i = 0; i <= n; ++i) {
    s.rowStart[i] = total;
    total += std::max(0, hi[i] - lo[i] + 1);
  }
  const auto cells = static_cast<std::size_t>(total);
  // Every cell is written exactly once below, so the buffers need no clearing.
  if (s.dp.size() < 2 * cells) s.dp.resize(2 * cells);
  if (s.choice.size() < cells) s.choice.resize(cells);
  float* dpA = s.dp.data();
  float* dpB = s.dp.data() + cells;
  std::uint8_t* ch = s.choice.data();
  const float pen = g.penalty;
  auto at = [&](std::size_t i, std::int32_t J) {
    return static_cast<std::size_t>(s.rowStart[i] + (J - lo[i]));
  };
  for (std::size_t i = 0; i <= n; ++i) {
    const std::int32_t L = lo[i], H = hi[i];
    if (H < L) continue;
    const std::size_t base = at(i, L);
    float* rowA = dpA + base;
    float* rowB = dpB + base;
    std::uint8_t* rowC = ch + base;
    const auto w = static_cast<std::size_t>(H - L + 1);
    for (std::size_t c = 0; c < w; ++c) {
      rowA[c] = kInf;
      rowC[c] = 0;
    }
    if (i == 0) {
      if (k >= L && k <= H) rowA[k - L] = 0.0F;
    } else if (lo[i - 1] <= hi[i - 1]) {  // arrivals by an A step from (i-1, J)
      const std::int32_t from = std::max(L, lo[i - 1]), to = std::min(H, hi[i - 1]);
      const float* costRow = g.costA + (i - 1) * m2;
      const float* prevA = dpA + at(i - 1, from);  // indexed by J - from
      const float* prevB = dpB + at(i - 1, from);
      for (std::int32_t J = from; J <= to; ++J) {
        const float viaA = prevA[J - from] + pen, viaB = prevB[J - from];
        const bool fromB = viaB < viaA;
        rowA[J - L] = (fromB ? viaB : viaA) + costRow[J];
        rowC[J - L] = fromB ? 1 : 0;
      }
    }
    // Arrivals by a B step from (i, J-1): a running scan along the row.
    rowB[0] = (i == 0 && L == k) ? 0.0F : kInf;
    const float* costRow = g.costB + (i == n ? 0 : i) * m2 + L;
    for (std::size_t c = 1; c < w; ++c) {
      const float viaA = rowA[c - 1], viaB = rowB[c - 1] + pen;
      const bool fromB = viaB <= viaA;
      rowB[c] = (fromB ? viaB : viaA) + costRow[c - 1];
      if (fromB) rowC[c] = static_cast<std::uint8_t>(rowC[c] | 2U);
    }
  }
  const std::int32_t endJ = k + static_cast<std::int32_t>(m);
  if (endJ < lo[n] || endJ > hi[n]) return kInf;
  const std::size_t endCell = at(n, endJ);
  int state = dpB[endCell] <= dpA[endCell] ? 1 : 0;
  const float best = state == 1 ? dpB[endCell] : dpA[endCell];
  if (!(best < kInf)) return kInf;
  // Trace back, recording row bounds (and moves in reverse).
  for (std::size_t i = 0; i <= n; ++i) {
    pathLo[i] = std::numeric_limits<std::int32_t>::max();
    pathHi[i] = std::numeric_limits<std::int32_t>::min();
  }
  if (moves != nullptr) moves->clear();
  std::size_t i = n;
  std::int32_t J = endJ;
  while (true) {
    pathLo[i] = std::min(pathLo[i], J);
    pathHi[i] = std::max(pathHi[i], J);
    if (i == 0 && J == k) break;
    const std::uint8_t c = ch[at(i, J)];
    const int prev = (c >> state) & 1;
    if (moves != nullptr) moves->push_back(static_cast<std::uint8_t>(state));
    if (state == 0) {
      --i;
    } else {
      --J;
    }
    state = prev;
  }
  if (moves != nullptr) std::reverse(moves->begin(), moves->end());
  return best;
}

}  // namespace

namespace {

// The search itself: A's start fixed, every start of B tried (so B should be the smaller).
void tileBandImpl(std::span<const Vec3> a, std::span<const Vec3> b, const TileOptions& options,
                  TileScratch& s, BandTiling& out) {
  const std::size_t n = a.size(), m = b.size();
  // Costs with B moved so the centroids of the projections align.
  s.proj.clear();
  for (const Vec3& p : a) s.proj.push_back({p.x, p.y});
  const Vec2 ca = areaCentroid(s.proj);
  const double perimA = perimeter(s.proj);
  double zA = 0.0, zB = 0.0;
  for (const Vec3& p : a) zA += p.z;
  s.proj.clear();
  for (const Vec3& p : b) s.proj.push_back({p.x, p.y});
  const Vec2 cb = areaCentroid(s.proj);
  const double perimB = perimeter(s.proj);
  for (const Vec3& p : b) zB += p.z;
  zA /= static_cast<double>(n);
  zB /= static_cast<double>(m);
  const Vec3 shift{ca.x - cb.x, ca.y - cb.y, 0.0};
  const std::size_t m2 = 2 * m;
  const double spanWeight = options.spanWeight;
  s.costA.resize(n * m2);
  s.costB.resize(n * m2);
  auto span2 = [](Vec3 p, Vec3 q) { return (p.x - q.x) * (p.x - q.x) + (p.y - q.y) * (p.y - q.y); };
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 ai = a[i];
    const Vec3 an = a[i + 1 == n ? 0 : i + 1];
    float* rowA = &s.costA[i * m2];
    float* rowB = &s.costB[i * m2];
    for (std::size_t j = 0; j < m; ++j) {
      const Vec3 bj = b[j] + shift, bn = b[j + 1 == m ? 0 : j + 1] + shift;
      // Each step also pays for the horizontal length of the span edge it creates, so spans
      // stay short and the band's triangles stay close to the surface between the slices.
      rowA[j] = rowA[j + m] = static_cast<float>(area3(ai, an, bj) + spanWeight * span2(bj, an));
      rowB[j] = rowB[j + m] = static_cast<float>(area3(ai, bj, bn) + spanWeight * span2(bn, ai));
    }
  }
  const double meanArea = 0.5 * std::abs(zB - zA) * (perimA + perimB) / static_cast<double>(n + m);
  Grid g{n, m, static_cast<float>(options.swapPenalty * meanArea), s.costA.data(), s.costB.data()};

  const auto N1 = n + 1;
  s.lo.resize(N1);
  s.hi.resize(N1);
  s.rowStart.resize(N1);
  s.pathLo.assign((m + 1) * N1, 0);
  s.pathHi.assign((m + 1) * N1, 0);
  s.startCost.assign(m + 1, INFINITY);
  const auto M = static_cast<std::int32_t>(m);

  double bestCost = INFINITY;
  std::int32_t bestK = 0;
  auto solve = [&](std::int32_t k, bool bounded, std::int32_t kl, std::int32_t kh) {
    for (std::size_t i = 0; i <= n; ++i) {
      std::int32_t l = k, h = k + M;
      if (bounded) {
        l = std::max(l, s.pathLo[static_cast<std::size_t>(kl) * N1 + i]);
        h = std::min(h, s.pathHi[static_cast<std::size_t>(kh) * N1 + i]);
      }
      s.lo[i] = l;
      s.hi[i] = h;
    }
    if (bounded) {  // keep consecutive rows connected even if the bounding paths touch oddly
      s.lo[0] = k;
      s.hi[n] = k + M;
      for (std::size_t i = n; i-- > 0;)
        s.hi[i] = std::clamp(std::max(s.hi[i], s.lo[i + 1]), k, k + M);
      for (std::size_t i = 0; i <= n; ++i) s.lo[i] = std::min(s.lo[i], s.hi[i]);
    }
    std::int32_t* pl = &s.pathLo[static_cast<std::size_t>(k) * N1];
    std::int32_t* ph = &s.pathHi[static_cast<std::size_t>(k) * N1];
    float c = solveStart(g, k, s, pl, ph, &s.trialMoves);
    if (!(c < kInf) && bounded) {
      for (std::size_t i = 0; i <= n; ++i) {
        s.lo[i] = k;
        s.hi[i] = k + M;
      }
      c = solveStart(g, k, s, pl, ph, &s.trialMoves);
    }
    s.startCost[static_cast<std::size_t>(k)] = c;
    if (c < bestCost) {
      bestCost = c;
      bestK = k;
      std::swap(s.trialMoves, s.bestMoves);
    }
  };
  solve(0, false, 0, 0);
  for (std::size_t i = 0; i <= n; ++i) {  // start m is start 0 shifted by one turn of B
    s.pathLo[m * N1 + i] = s.pathLo[i] + M;
    s.pathHi[m * N1 + i] = s.pathHi[i] + M;
  }
  // Divide and conquer over starts with an explicit stack of (kl, kh) intervals.
  auto& stack = s.intervals;
  stack.clear();
  stack.emplace_back(0, M);
  while (!stack.empty()) {
    const auto [kl, kh] = stack.back();
    stack.pop_back();
    if (kh - kl <= 1) continue;
    const std::int32_t mid = kl + (kh - kl) / 2;
    solve(mid, true, kl, kh);
    stack.emplace_back(kl, mid);
    stack.emplace_back(mid, kh);
  }
  out.cost = bestCost;
  out.moves.assign(s.bestMoves.begin(), s.bestMoves.end());
  out.startA = 0;
  out.startB = static_cast<std::uint32_t>(bestK % M);
}

}  // namespace

namespace {

// A tiling whose advances on one contour all come in one block fans that whole contour from a
// single vertex of the other: the band pinches into a cone and the span edge at the block's
// ends is used twice (a non-manifold edge). It happens when a small contour lies far to one
// side (a small branch). Moving the block's last advance one step later breaks the circle at
// the price of one different triangle.
void breakFullCircles(BandTiling& t, std::size_t n, std::size_t m) {
  const std::size_t L = t.moves.size();
  for (const std::uint8_t side : {std::uint8_t{1}, std::uint8_t{0}}) {
    const std::size_t count = side == 1 ? m : n;
    if (count == 0 || count == L) continue;
    std::size_t blocks = 0, blockStart = 0;
    for (std::size_t k = 0; k < L; ++k) {
      if (t.moves[k] == side && t.moves[(k + L - 1) % L] != side) {
        ++blocks;
        blockStart = k;
      }
    }
    if (blocks != 1) continue;
    // Rotate so the path starts where the block starts, moving the start node along.
    for (std::size_t k = 0; k < blockStart; ++k) {
      if (t.moves[k] == 0) {
        t.startA = static_cast<std::uint32_t>((t.startA + 1) % n);
      } else {
        t.startB = static_cast<std::uint32_t>((t.startB + 1) % m);
      }
    }
    std::rotate(t.moves.begin(), t.moves.begin() + static_cast<std::ptrdiff_t>(blockStart),
                t.moves.end());
    std::swap(t.moves[count - 1], t.moves[count]);
  }
}

}  // namespace

void tileBand3(std::span<const Vec3> a, std::span<const Vec3> b, const TileOptions& options,
               TileScratch& s, BandTiling& out) {
  if (b.size() <= a.size()) {
    tileBandImpl(a, b, options, s, out);
  } else {
    // Fewer starts to try with the roles swapped; the cost is symmetric in A and B, so the
    // optimum is the same tiling with every move's side flipped.
    tileBandImpl(b, a, options, s, out);
    std::swap(out.startA, out.startB);
    for (std::uint8_t& mv : out.moves) mv = static_cast<std::uint8_t>(1U - mv);
  }
  breakFullCircles(out, a.size(), b.size());
}

void tileBand(std::span<const Vec2> a, double zA, std::span<const Vec2> b, double zB,
              const TileOptions& options, TileScratch& s, BandTiling& out) {
  s.a3.clear();
  s.b3.clear();
  for (const Vec2& p : a) s.a3.push_back({p.x, p.y, zA});
  for (const Vec2& p : b) s.b3.push_back({p.x, p.y, zB});
  tileBand3(s.a3, s.b3, options, s, out);
}

void tileMatchedLoops(std::size_t count, BandTiling& out) {
  out.startA = 0;
  out.startB = 0;
  out.cost = 0.0;
  out.moves.resize(2 * count);
  for (std::size_t k = 0; k < 2 * count; ++k) out.moves[k] = static_cast<std::uint8_t>(k & 1U);
}

namespace {

template <class IdA, class IdB>
std::size_t emitBand(const BandTiling& t, IdA&& A, std::size_t countA, IdB&& B, std::size_t countB,
                     std::vector<std::uint32_t>& strips, std::vector<std::uint32_t>* fans,
                     std::size_t minFanRun) {
  const std::size_t L = t.moves.size();
  const auto& mv = t.moves;
  // Seam r: the strip walks the band backwards from node r, so its first step is mv[r-1].
  // It must advance on A (outward winding at an even position); best if mv[r] does too,
  // since the seam pair then needs no swap.
  std::size_t r = L;
  for (std::size_t k = 0; k < L && r == L; ++k) {
    if (mv[(k + L - 1) % L] == 0 && mv[k] == 0) r = k;
  }
  for (std::size_t k = 0; k < L && r == L; ++k) {
    if (mv[(k + L - 1) % L] == 0) r = k;
  }
  std::size_t ia = t.startA, jb = t.startB;
  for (std::size_t k = 0; k < r; ++k) {
    if (mv[k] == 0) {
      ia = (ia + 1) % countA;
    } else {
      jb = (jb + 1) % countB;
    }
  }
  auto step = [&](std::size_t s) { return mv[(r + L - 1 - s) % L]; };  // s-th step of the walk
  std::size_t extra = 0;  // repeated indices: swaps and parity fixes
  bool inStrip = false;
  std::size_t stripStart = 0;
  int prev = -1;
  std::size_t s = 0;
  while (s < L) {
    const std::uint8_t m = step(s);
    std::size_t run = 1;
    while (s + run < L && step(s + run) == m) ++run;
    if (fans != nullptr && run >= minFanRun) {
      // One vertex reaches many: a fan around it instead of a strip full of swaps.
      if (inStrip) {
        if (strips.size() - stripStart <= 2) {
          strips.resize(stripStart);  // a strip start without a triangle yet
        } else {
          strips.push_back(kRestart);
        }
        inStrip = false;
      }
      if (m == 0) {  // hub B_j; A_i, A_i-1, ..., A_i-run, listed upwards for outward winding
        const std::size_t first = (ia + countA - run % countA) % countA;
        fans->push_back(B(jb));
        for (std::size_t k = 0; k <= run; ++k) fans->push_back(A((first + k) % countA));
        ia = first;
      } else {  // hub A_i; B_j, B_j-1, ..., B_j-run
        fans->push_back(A(ia));
        for (std::size_t k = 0; k <= run; ++k)
          fans->push_back(B((jb + countB - k % countB) % countB));
        jb = (jb + countB - run % countB) % countB;
      }
      fans->push_back(kRestart);
      prev = -1;
      s += run;
      continue;
    }
    for (std::size_t k = 0; k < run; ++k) {
      if (!inStrip) {
        stripStart = strips.size();
        strips.push_back(A(ia));
        strips.push_back(B(jb));
        if (m == 1) {  // a first step on B needs its triangle at an odd position
          strips.push_back(A(ia));
          ++extra;
        }
        inStrip = true;
        prev = -1;
      }
      if (m == 0) {
        if (prev == 0) {
          strips.push_back(B(jb));
          ++extra;
        }
        ia = (ia + countA - 1) % countA;
        strips.push_back(A(ia));
      } else {
        if (prev == 1) {
          strips.push_back(A(ia));
          ++extra;
        }
        jb = (jb + countB - 1) % countB;
        strips.push_back(B(jb));
      }
      prev = m;
    }
    s += run;
  }
  if (inStrip) strips.push_back(kRestart);
  return extra;
}

}  // namespace

std::size_t appendBandStrip(const BandTiling& t, std::uint32_t baseA, std::size_t countA,
                            std::uint32_t baseB, std::size_t countB,
                            std::vector<std::uint32_t>& strips, std::vector<std::uint32_t>* fans,
                            std::size_t minFanRun) {
  return emitBand(
      t, [&](std::size_t i) { return baseA + static_cast<std::uint32_t>(i); }, countA,
      [&](std::size_t j) { return baseB + static_cast<std::uint32_t>(j); }, countB, strips, fans,
      minFanRun);
}

std::size_t appendBandStrip(const BandTiling& t, std::span<const std::uint32_t> idsA,
                            std::span<const std::uint32_t> idsB, std::vector<std::uint32_t>& strips,
                            std::vector<std::uint32_t>* fans, std::size_t minFanRun) {
  return emitBand(
      t, [&](std::size_t i) { return idsA[i]; }, idsA.size(),
      [&](std::size_t j) { return idsB[j]; }, idsB.size(), strips, fans, minFanRun);
}

}  // namespace contessa::recon
