// contessa::recon — tiling the band between two contours on adjacent slices.
#pragma once

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "recon/geometry.hpp"

namespace contessa::recon {

/// Cost knobs of the tiling. All lengths are measured with the upper contour moved so both
/// centroids align (a shifted or oblique section tiles as if it were straight). The cost of a
/// tiling is the sum over its triangles of
///   area (mm²) + spanWeight · (horizontal length of the span edge the triangle creates)²,
/// plus `swapPenalty` times the band's mean triangle area for every two consecutive triangles
/// that advance on the same contour (each such pair costs a strip one repeated index).
/// Area alone barely notices a span edge that runs diagonally across several chords (its
/// triangles stay thin), yet such an edge strays far from the surface between the slices;
/// the span term keeps spans short. Measured on the bench shapes: Hausdorff distance to the
/// true surface 0.51 → 0.30 mm on a sphere, strip cost unchanged (1.11 indices/triangle).
struct TileOptions {
  double swapPenalty = 0.6;
  double spanWeight = 0.15;
};

/// One tiling of a band: triangle k advances on the lower contour A when moves[k] == 0 and on
/// the upper contour B when moves[k] == 1, starting from the span edge (A[startA], B[startB]).
/// There are exactly |A| moves of kind 0 and |B| of kind 1, so the band closes.
struct BandTiling {
  std::uint32_t startA = 0;
  std::uint32_t startB = 0;
  std::vector<std::uint8_t> moves;
  double cost = 0.0;
};

/// Reusable buffers for tileBand (keep one per thread; no allocation once warmed up).
struct TileScratch {
  std::vector<float> costA, costB, dp;
  std::vector<std::uint8_t> choice;
  std::vector<std::int32_t> lo, hi, rowStart;
  std::vector<std::int32_t> pathLo, pathHi;  // per start: row bounds of its optimal path
  std::vector<double> startCost;
  std::vector<std::pair<std::int32_t, std::int32_t>> intervals;
  std::vector<std::uint8_t> bestMoves, trialMoves;
  std::vector<Vec3> a3, b3;
  std::vector<Vec2> proj;
};

/// Optimal tiling between closed CCW contour `a` (plane z = zA) and closed CCW contour `b`
/// (plane z = zB), over every alignment of the two loops: for each start vertex of the smaller
/// contour the minimum-cost path through the toroidal graph, found by Fuchs–Kedem–Uselton divide
/// and conquer over the starts (O(|A||B| log min(|A|, |B|))). The swap penalty makes the
/// divide-and-conquer bounds a (very good) heuristic rather than a proof of optimality. Fills
/// `out`. Reentrant with distinct scratch. Both contours need >= 3 points.
void tileBand(std::span<const Vec2> a, double zA, std::span<const Vec2> b, double zB,
              const TileOptions& options, TileScratch& scratch, BandTiling& out);

/// The same for loops that need not be planar (a branch loop: part of a contour plus a ridge of
/// transvertices between the slices). `a` is the lower loop, `b` the upper one; both run
/// counter-clockwise seen from +z (holes: clockwise), mm.
void tileBand3(std::span<const Vec3> a, std::span<const Vec3> b, const TileOptions& options,
               TileScratch& scratch, BandTiling& out);

/// The trivial tiling between two loops of equal size whose vertex i correspond (a cap ring
/// and a scaled copy): strictly alternating moves, starting at (0, 0).
void tileMatchedLoops(std::size_t count, BandTiling& out);

/// Appends the band as one triangle strip (then kRestart) to `strips`: vertex i of A is
/// index baseA + i, vertex j of B is baseB + j. Triangles face outward when A is the lower
/// contour, both are CCW seen from +z, and the band bounds the solid between them. The strip
/// starts where its first two triangles advance on A, so it needs one repeated index per
/// further doubled advance. When `fans` is given, every run of at least `minFanRun`
/// consecutive advances on one contour (one vertex reaching many) becomes a fan around that
/// vertex instead (hub first, then kRestart), and the strip resumes after it: a run of r
/// costs r + 3 fan indices plus about 3 to restart the strip, against 2r - 1 inside a strip.
/// Returns the number of repeated indices the strips used.
std::size_t appendBandStrip(const BandTiling& tiling, std::uint32_t baseA, std::size_t countA,
                            std::uint32_t baseB, std::size_t countB,
                            std::vector<std::uint32_t>& strips,
                            std::vector<std::uint32_t>* fans = nullptr, std::size_t minFanRun = 8);

/// The same with arbitrary mesh indices: loop vertex i of A is idsA[i], of B idsB[j].
std::size_t appendBandStrip(const BandTiling& tiling, std::span<const std::uint32_t> idsA,
                            std::span<const std::uint32_t> idsB, std::vector<std::uint32_t>& strips,
                            std::vector<std::uint32_t>* fans = nullptr, std::size_t minFanRun = 8);

}  // namespace contessa::recon
