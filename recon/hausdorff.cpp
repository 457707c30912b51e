// Surface-to-surface distance by sampling.
//
// Method: sample both surfaces (vertices plus sub-triangle centroids, see the header), and
// for each sample find the exact distance to the nearest triangle of the other surface:
// - closest point on a triangle: Ericson, "Real-Time Collision Detection" (2005), 5.1.5,
//   in double, with a segment fallback for zero-area triangles;
// - nearest-triangle query: a bounding-volume hierarchy of axis-aligned boxes built by
//   median split of the triangle centroids along the widest axis (leaves of <= 4
//   triangles), searched depth-first, nearer child first, pruning boxes farther than the
//   best distance so far. Consecutive samples are close to each other, so the previous
//   sample's nearest triangle seeds the search (same result, fewer nodes visited).
// This is the sampling approach of Metro (Cignoni, Rocchini & Scopigno, "Metro: measuring
// error on simplified surfaces", Computer Graphics Forum 17(2), 1998).
// The hierarchy's node layout and build are shared with self_intersection.cpp
// (recon/detail/bvh.hpp).
#include "recon/hausdorff.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "recon/detail/bvh.hpp"

namespace contessa::recon {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Tri3 {
  Vec3 a, b, c;
};

Vec3 closestOnSegment(Vec3 p, Vec3 a, Vec3 b) {
  const Vec3 ab = b - a;
  const double len2 = dot(ab, ab);
  if (len2 <= 0.0) return a;
  const double t = std::clamp(dot(p - a, ab) / len2, 0.0, 1.0);
  return a + ab * t;
}

// Ericson 5.1.5: classify p against the Voronoi regions of the vertices, edges and face.
Vec3 closestOnTriangle(Vec3 p, const Tri3& t) {
  const Vec3 ab = t.b - t.a, ac = t.c - t.a, ap = p - t.a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) return t.a;
  const Vec3 bp = p - t.b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) return t.b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return t.a + ab * (d1 / (d1 - d3));
  const Vec3 cp = p - t.c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) return t.c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return t.a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) {
    return t.b + (t.c - t.b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  }
  const double sum = va + vb + vc;
  if (!(sum > 0.0)) {
    // Zero-area triangle (distinct but collinear vertices): it is its edges.
    const Vec3 q[3] = {closestOnSegment(p, t.a, t.b), closestOnSegment(p, t.b, t.c),
                       closestOnSegment(p, t.c, t.a)};
    const Vec3* best = &q[0];
    for (const Vec3& x : q) {
      if (dot(p - x, p - x) < dot(p - *best, p - *best)) best = &x;
    }
    return *best;
  }
  return t.a + ab * (vb / sum) + ac * (vc / sum);
}

double distanceSq(Vec3 p, const Tri3& t) {
  const Vec3 d = p - closestOnTriangle(p, t);
  return dot(d, d);
}

// Nearest-triangle queries over a detail::Bvh of the triangles' boxes, split at centroids.
class TriangleBvh {
 public:
  explicit TriangleBvh(const std::vector<Tri3>& tris) {
    std::vector<detail::Box> boxes(tris.size());
    std::vector<Vec3> centroids(tris.size());
    for (std::size_t i = 0; i < tris.size(); ++i) {
      boxes[i].add(tris[i].a);
      boxes[i].add(tris[i].b);
      boxes[i].add(tris[i].c);
      centroids[i] = (tris[i].a + tris[i].b + tris[i].c) * (1.0 / 3.0);
    }
    bvh_ = detail::buildBvh(boxes, centroids);
    // Store the triangles in leaf order, so a leaf reads contiguous memory.
    tris_.resize(tris.size());
    for (std::size_t k = 0; k < bvh_.order.size(); ++k) tris_[k] = tris[bvh_.order[k]];
  }

  [[nodiscard]] bool isEmpty() const { return tris_.empty(); }

  // Squared distance from p to the nearest triangle; `hint` (a triangle slot, updated) is
  // tried first.
  // At most `boundSq`: nodes and triangles no nearer than it are not searched, and boundSq
  // comes back when none is nearer.
  [[nodiscard]] double nearestSq(Vec3 p, std::uint32_t& hint, double boundSq = kInf) const {
    const std::vector<detail::BvhNode>& nodes = bvh_.nodes;
    double bestSq = std::min(distanceSq(p, tris_[hint]), boundSq);
    std::array<std::uint32_t, detail::kBvhStackSize> stack{};
    std::size_t top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const detail::BvhNode& node = nodes[stack[--top]];
      if (node.box.distanceSq(p) >= bestSq) continue;
      if (node.count > 0) {
        for (std::uint32_t i = node.first; i < node.first + node.count; ++i) {
          const double d = distanceSq(p, tris_[i]);
          if (d < bestSq) {
            bestSq = d;
            hint = i;
          }
        }
        continue;
      }
      const double dl = nodes[node.left].box.distanceSq(p);
      const double dr = nodes[node.right].box.distanceSq(p);
      // Push the farther child first so the nearer one is searched first.
      const bool isLeftNearer = dl <= dr;
      const std::uint32_t nearChild = isLeftNearer ? node.left : node.right;
      const std::uint32_t farChild = isLeftNearer ? node.right : node.left;
      if (std::max(dl, dr) < bestSq) stack[top++] = farChild;
      if (std::min(dl, dr) < bestSq) stack[top++] = nearChild;
    }
    return bestSq;
  }

 private:
  detail::Bvh bvh_;
  std::vector<Tri3> tris_;  // in leaf order: a leaf's triangles are [first, first + count)
};

std::vector<Tri3> positions(const StripMesh& mesh, const std::vector<Triangle>& tris) {
  std::vector<Tri3> out;
  out.reserve(tris.size());
  for (const Triangle& t : tris) {
    out.push_back(
        {toVec3(mesh.vertices[t.a]), toVec3(mesh.vertices[t.b]), toVec3(mesh.vertices[t.c])});
  }
  return out;
}

// Calls fn(p) for every sample of the triangles `tris` of `mesh` (positions `pos`): each
// vertex they use once, then each triangle's sub-triangle centroids (see surfaceDistance);
// stops early, returning false, when fn returns false.
template <typename Fn>
bool forEachSample(const StripMesh& mesh, const std::vector<Triangle>& tris,
                   const std::vector<Tri3>& pos, double spacingMm, Fn&& fn) {
  std::vector<std::uint8_t> isUsed(mesh.vertices.size(), 0);
  for (const Triangle& t : tris) isUsed[t.a] = isUsed[t.b] = isUsed[t.c] = 1;
  for (std::size_t v = 0; v < isUsed.size(); ++v) {
    if (isUsed[v] != 0 && !fn(toVec3(mesh.vertices[v]))) return false;
  }
  if (!(spacingMm > 0.0)) return true;
  for (const Tri3& t : pos) {
    const double longest = std::max({length(t.b - t.a), length(t.c - t.b), length(t.a - t.c)});
    const auto n = static_cast<std::size_t>(std::max(1.0, std::ceil(longest / spacingMm)));
    const double h = 1.0 / static_cast<double>(n);
    const Vec3 u = t.b - t.a, w = t.c - t.a;
    // Sub-triangle (i, j): "upright" ones have corners (i, j), (i+1, j), (i, j+1) in units of
    // h along u and w; "inverted" ones (i+1, j), (i+1, j+1), (i, j+1).
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; i + j < n; ++j) {
        const double fi = static_cast<double>(i), fj = static_cast<double>(j);
        if (!fn(t.a + u * ((fi + 1.0 / 3.0) * h) + w * ((fj + 1.0 / 3.0) * h))) return false;
        if (i + j + 1 < n && !fn(t.a + u * ((fi + 2.0 / 3.0) * h) + w * ((fj + 2.0 / 3.0) * h))) {
          return false;
        }
      }
    }
  }
  return true;
}

std::vector<Vec3> samplePoints(const StripMesh& mesh, const std::vector<Triangle>& tris,
                               const std::vector<Tri3>& pos, double spacingMm) {
  std::vector<Vec3> out;
  forEachSample(mesh, tris, pos, spacingMm, [&](Vec3 p) {
    out.push_back(p);
    return true;
  });
  return out;
}

struct OneSided {
  double max = 0.0;
  double mean = 0.0;
  double p95 = 0.0;
};

OneSided oneSided(const std::vector<Vec3>& samples, const TriangleBvh& target) {
  OneSided r;
  if (samples.empty()) return r;
  if (target.isEmpty()) return {kInf, kInf, kInf};
  std::vector<double> d(samples.size());
  std::uint32_t hint = 0;
  double sum = 0.0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    d[i] = std::sqrt(target.nearestSq(samples[i], hint));
    sum += d[i];
    r.max = std::max(r.max, d[i]);
  }
  r.mean = sum / static_cast<double>(d.size());
  const std::size_t rank = std::max<std::size_t>(1, (95 * d.size() + 99) / 100);
  auto nth = d.begin() + static_cast<std::ptrdiff_t>(rank - 1);
  std::nth_element(d.begin(), nth, d.end());
  r.p95 = *nth;
  return r;
}

}  // namespace

bool surfaceWithin(const StripMesh& a, const StripMesh& b, double sampleSpacingMm, double limitMm) {
  const std::vector<Triangle> trisA = triangleList(a);
  if (trisA.empty()) return true;
  const std::vector<Triangle> trisB = triangleList(b);
  const TriangleBvh target(positions(b, trisB));
  if (target.isEmpty()) return false;
  const double limitSq = limitMm * limitMm;
  std::uint32_t hint = 0;
  return forEachSample(a, trisA, positions(a, trisA), sampleSpacingMm,
                       [&](Vec3 p) { return target.nearestSq(p, hint, limitSq) < limitSq; });
}

SurfaceDistance surfaceDistance(const StripMesh& a, const StripMesh& b, double sampleSpacingMm) {
  const std::vector<Triangle> trisA = triangleList(a);
  const std::vector<Triangle> trisB = triangleList(b);
  const std::vector<Tri3> posA = positions(a, trisA);
  const std::vector<Tri3> posB = positions(b, trisB);
  const std::vector<Vec3> samplesA = samplePoints(a, trisA, posA, sampleSpacingMm);
  const std::vector<Vec3> samplesB = samplePoints(b, trisB, posB, sampleSpacingMm);
  const TriangleBvh bvhA(posA);
  const TriangleBvh bvhB(posB);
  const OneSided ab = oneSided(samplesA, bvhB);
  const OneSided ba = oneSided(samplesB, bvhA);
  SurfaceDistance r;
  r.maxAtoB = ab.max;
  r.maxBtoA = ba.max;
  r.hausdorff = std::max(ab.max, ba.max);
  r.meanAtoB = ab.mean;
  r.meanBtoA = ba.mean;
  r.p95AtoB = ab.p95;
  r.p95BtoA = ba.p95;
  return r;
}

}  // namespace contessa::recon
