// Self-intersection check.
//
// Method: broad phase by a bounding-volume hierarchy over the triangles' axis-aligned
// boxes (median split of the box centres along the widest axis, leaves of <= 4), queried
// once per triangle for the boxes overlapping its own; narrow phase by the interval test of
// Moller, "A fast triangle-triangle intersection test", Journal of Graphics Tools 2(2),
// 1997: reject when one triangle lies strictly on one side of the other's plane, otherwise
// both triangles cut the line where the planes meet in an interval, and they intersect when
// the intervals overlap. The intervals are computed here from the edge/plane crossing
// points projected on the unit line direction (rather than Moller's projection on the
// dominant axis) so the overlap length is in mm and can be compared with a tolerance; that
// is what the shared-vertex rule needs (two triangles sharing one vertex always meet there:
// they intersect only when the common interval is longer than the tolerance). Coplanar
// triangles (every vertex of one within the tolerance of the other's plane) go to a 2D test
// in the projection that drops the normal's dominant axis: edge/edge crossings and
// vertex-in-triangle, or, for a shared vertex, overlap of the two angular sectors at it.
//
// All arithmetic is double, on coordinates translated to the first triangle of the pair.
// The hierarchy's node layout and build are shared with hausdorff.cpp (recon/detail/bvh.hpp).
#include "recon/self_intersection.hpp"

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

using detail::Box;

// Overlap queries over a detail::Bvh of boxes, split at the box centres. Each node also keeps
// the largest box id below it, so a query for partners with a larger id skips whole subtrees.
class BoxBvh {
 public:
  explicit BoxBvh(const std::vector<Box>& boxes) {
    std::vector<Vec3> centres(boxes.size());
    for (std::size_t i = 0; i < boxes.size(); ++i) centres[i] = (boxes[i].lo + boxes[i].hi) * 0.5;
    bvh_ = detail::buildBvh(boxes, centres);
    leafBoxes_.resize(boxes.size());
    for (std::size_t k = 0; k < bvh_.order.size(); ++k) leafBoxes_[k] = boxes[bvh_.order[k]];
  }

  // Box ids in leaf order: consecutive ids are near each other (good query order).
  [[nodiscard]] const std::vector<std::uint32_t>& leafOrder() const { return bvh_.order; }

  // Calls fn(j) for every box j > minId that overlaps `query`.
  template <class Fn>
  void forEachOverlapAbove(const Box& query, std::uint32_t minId, Fn&& fn) const {
    const std::vector<detail::BvhNode>& nodes = bvh_.nodes;
    const std::vector<std::uint32_t>& order = bvh_.order;
    if (nodes.empty()) return;
    std::array<std::uint32_t, detail::kBvhStackSize> stack{};
    std::size_t top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const detail::BvhNode& node = nodes[stack[--top]];
      if (node.maxId <= minId || !node.box.overlaps(query)) continue;
      if (node.count > 0) {
        for (std::uint32_t k = node.first; k < node.first + node.count; ++k) {
          if (order[k] > minId && leafBoxes_[k].overlaps(query)) fn(order[k]);
        }
        continue;
      }
      stack[top++] = node.right;
      stack[top++] = node.left;
    }
  }

 private:
  detail::Bvh bvh_;
  std::vector<Box> leafBoxes_;  // boxes in leaf order: leafBoxes_[k] is box bvh_.order[k]
};

// ---- narrow phase ----

using Tri = std::array<Vec3, 3>;

// Two triangles sharing a vertex whose planes meet at a sine below this are judged by their
// angular sectors in projection (a well-conditioned projection for both) as well as by the
// line where their planes meet; sectors apart by more than this margin (radians) cannot meet.
constexpr double kNearCoplanarSin = 0.1;
constexpr double kSectorMarginRad = 1e-6;

struct Tolerance {
  double distMm = 0.0;  // distances at or below this are zero
  double angle = kIntersectionEpsRel;
};

// The unit normal of t into n; false (n untouched) for a zero-area triangle.
bool unitNormal(const Tri& t, Vec3& n) {
  const Vec3 e1 = t[1] - t[0], e2 = t[2] - t[0];
  const Vec3 c = cross(e1, e2);
  const double len = length(c);
  if (!(len > kIntersectionEpsRel * length(e1) * length(e2))) return false;
  n = c * (1.0 / len);
  return true;
}

// Signed distances of t's vertices to the plane (n, through o), snapped to 0 within tol.
std::array<double, 3> planeDistances(const Tri& t, Vec3 n, Vec3 o, double tol) {
  std::array<double, 3> d{};
  for (int i = 0; i < 3; ++i) {
    d[i] = dot(n, t[i] - o);
    if (std::abs(d[i]) <= tol) d[i] = 0.0;
  }
  return d;
}

bool isStrictlyOneSide(const std::array<double, 3>& d) {
  return (d[0] > 0.0 && d[1] > 0.0 && d[2] > 0.0) || (d[0] < 0.0 && d[1] < 0.0 && d[2] < 0.0);
}

bool isAllZero(const std::array<double, 3>& d) { return d[0] == 0.0 && d[1] == 0.0 && d[2] == 0.0; }

struct Interval {
  double lo = kInf;
  double hi = -kInf;
};

// The interval that t cuts on the line of direction dir (unit) where the planes meet:
// its vertices on the plane and its edges' crossing points, projected on dir.
Interval lineInterval(const Tri& t, const std::array<double, 3>& d, Vec3 dir) {
  Interval r;
  auto add = [&](Vec3 x) {
    const double s = dot(dir, x);
    r.lo = std::min(r.lo, s);
    r.hi = std::max(r.hi, s);
  };
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    if (d[i] == 0.0) add(t[i]);
    if ((d[i] < 0.0 && d[j] > 0.0) || (d[i] > 0.0 && d[j] < 0.0)) {
      add(t[i] + (t[j] - t[i]) * (d[i] / (d[i] - d[j])));
    }
  }
  return r;
}

// ---- 2D predicates for coplanar pairs ----

int dominantAxis(Vec3 n) {
  const double ax = std::abs(n.x), ay = std::abs(n.y), az = std::abs(n.z);
  return ax >= ay && ax >= az ? 0 : (ay >= az ? 1 : 2);
}

Vec2 project(Vec3 p, int dropAxis) {
  if (dropAxis == 0) return {p.y, p.z};
  if (dropAxis == 1) return {p.z, p.x};
  return {p.x, p.y};
}

// Side of c relative to the line a->b: +1 left, -1 right, 0 within tol (distance, mm).
int side(Vec2 a, Vec2 b, Vec2 c, double tol) {
  const double len = length(b - a);
  const double o = cross(b - a, c - a);
  if (std::abs(o) <= tol * len) return 0;
  return o > 0.0 ? 1 : -1;
}

// c (collinear with a-b) lies on the closed segment a-b.
bool isOnSegment(Vec2 a, Vec2 b, Vec2 c, double tol) {
  const Vec2 ab = b - a;
  const double len = length(ab);
  const double s = dot(c - a, ab);
  return s >= -tol * len && s <= len * len + tol * len;
}

bool segmentsIntersect(Vec2 a, Vec2 b, Vec2 c, Vec2 d, double tol) {
  const int o1 = side(a, b, c, tol), o2 = side(a, b, d, tol);
  const int o3 = side(c, d, a, tol), o4 = side(c, d, b, tol);
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  return (o1 == 0 && isOnSegment(a, b, c, tol)) || (o2 == 0 && isOnSegment(a, b, d, tol)) ||
         (o3 == 0 && isOnSegment(c, d, a, tol)) || (o4 == 0 && isOnSegment(c, d, b, tol));
}

// p in the closed triangle t (either orientation).
bool isInTriangle(const std::array<Vec2, 3>& t, Vec2 p, double tol) {
  const int s0 = side(t[0], t[1], p, tol), s1 = side(t[1], t[2], p, tol),
            s2 = side(t[2], t[0], p, tol);
  const bool hasNeg = s0 < 0 || s1 < 0 || s2 < 0;
  const bool hasPos = s0 > 0 || s1 > 0 || s2 > 0;
  return !(hasNeg && hasPos);
}

std::array<Vec2, 3> project(const Tri& t, int axis) {
  return {project(t[0], axis), project(t[1], axis), project(t[2], axis)};
}

bool coplanarIntersect(const Tri& p, const Tri& q, int axis, double tol) {
  const auto a = project(p, axis), b = project(q, axis);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (segmentsIntersect(a[i], a[(i + 1) % 3], b[j], b[(j + 1) % 3], tol)) return true;
    }
  }
  return isInTriangle(b, a[0], tol) || isInTriangle(a, b[0], tol);
}

// r strictly inside the open sector from u counter-clockwise to w (angle < pi).
bool isInSector(Vec2 u, Vec2 w, Vec2 r, double angleTol) {
  return cross(u, r) > angleTol * length(u) * length(r) &&
         cross(r, w) > angleTol * length(r) * length(w);
}

// Coplanar triangles p = (v, p1, p2), q = (v, q1, q2) sharing v (index 0 of both):
// their interiors overlap exactly when the open angular sectors at v do.
bool coplanarSectorsOverlap(const Tri& p, const Tri& q, int axis, double angleTol) {
  const Vec2 v = project(p[0], axis);
  Vec2 u1 = project(p[1], axis) - v, w1 = project(p[2], axis) - v;
  Vec2 u2 = project(q[1], axis) - v, w2 = project(q[2], axis) - v;
  if (cross(u1, w1) < 0.0) std::swap(u1, w1);
  if (cross(u2, w2) < 0.0) std::swap(u2, w2);
  // Two open convex sectors overlap iff a boundary ray of one is strictly inside the other,
  // or they are the same sector (then the bisector of one is inside the other).
  const Vec2 bisector = u1 * (1.0 / length(u1)) + w1 * (1.0 / length(w1));
  return isInSector(u1, w1, u2, angleTol) || isInSector(u1, w1, w2, angleTol) ||
         isInSector(u2, w2, u1, angleTol) || isInSector(u2, w2, w1, angleTol) ||
         isInSector(u2, w2, bisector, angleTol);
}

// Closed segment a-b against closed triangle q with unit normal n (no shared vertex).
bool segmentTriangleIntersect(Vec3 a, Vec3 b, const Tri& q, Vec3 n, double tol) {
  double da = dot(n, a - q[0]), db = dot(n, b - q[0]);
  if (std::abs(da) <= tol) da = 0.0;
  if (std::abs(db) <= tol) db = 0.0;
  if ((da > 0.0 && db > 0.0) || (da < 0.0 && db < 0.0)) return false;
  const int axis = dominantAxis(n);
  const auto qq = project(q, axis);
  if (da == 0.0 && db == 0.0) {
    const Vec2 a2 = project(a, axis), b2 = project(b, axis);
    for (int j = 0; j < 3; ++j) {
      if (segmentsIntersect(a2, b2, qq[j], qq[(j + 1) % 3], tol)) return true;
    }
    return isInTriangle(qq, a2, tol);
  }
  const Vec3 x = da == 0.0 ? a : (db == 0.0 ? b : a + (b - a) * (da / (da - db)));
  return isInTriangle(qq, project(x, axis), tol);
}

Tri longestEdgeAsSegment(const Tri& t) {
  const double l0 = length(t[1] - t[0]), l1 = length(t[2] - t[1]), l2 = length(t[0] - t[2]);
  if (l0 >= l1 && l0 >= l2) return {t[0], t[1], t[1]};
  if (l1 >= l2) return {t[1], t[2], t[2]};
  return {t[2], t[0], t[0]};
}

// How two triangles with unit normals np, nq lie against each other's planes.
struct PlaneCut {
  enum class Kind { kSeparated, kCoplanar, kCrossing } kind = Kind::kSeparated;
  // kCrossing only: the intervals p and q cut on the line where the planes meet, mm along it.
  Interval onLineP;
  Interval onLineQ;
};

// kSeparated when one triangle lies strictly on one side of the other's plane; kCoplanar when
// one lies in the other's plane (within tol.distMm) or the planes are parallel (within
// tol.angle); kCrossing otherwise, with both intervals.
PlaneCut cutPlanes(const Tri& p, Vec3 np, const Tri& q, Vec3 nq, const Tolerance& tol) {
  PlaneCut r;
  const auto dp = planeDistances(p, nq, q[0], tol.distMm);
  if (isStrictlyOneSide(dp)) return r;
  const auto dq = planeDistances(q, np, p[0], tol.distMm);
  if (isStrictlyOneSide(dq)) return r;
  const Vec3 line = cross(np, nq);
  const double sinAngle = length(line);
  if (isAllZero(dp) || isAllZero(dq) || sinAngle <= tol.angle) {
    r.kind = PlaneCut::Kind::kCoplanar;
    return r;
  }
  const Vec3 dir = line * (1.0 / sinAngle);
  r.kind = PlaneCut::Kind::kCrossing;
  r.onLineP = lineInterval(p, dp, dir);
  r.onLineQ = lineInterval(q, dq, dir);
  return r;
}

// Whether some axis of the separating-axis test (the triangles' normals, each edge of one
// crossed with each of the other's, and each edge crossed with its own normal) has the two
// triangles' projections apart by more than tol: then they cannot meet. Exact in principle
// and well-conditioned where the line where two nearly parallel planes meet is not.
bool isSeparatedOnSomeAxis(const Tri& p, Vec3 np, const Tri& q, Vec3 nq, double tol) {
  auto apart = [&](Vec3 axis) {
    const double len = length(axis);
    if (!(len > kIntersectionEpsRel)) return false;
    const Vec3 u = axis * (1.0 / len);
    double pLo = kInf, pHi = -kInf, qLo = kInf, qHi = -kInf;
    for (int i = 0; i < 3; ++i) {
      pLo = std::min(pLo, dot(u, p[i])), pHi = std::max(pHi, dot(u, p[i]));
      qLo = std::min(qLo, dot(u, q[i])), qHi = std::max(qHi, dot(u, q[i]));
    }
    return pHi + tol < qLo || qHi + tol < pLo;
  };
  if (apart(np) || apart(nq)) return true;
  for (int i = 0; i < 3; ++i) {
    const Vec3 ep = p[(i + 1) % 3] - p[i], eq = q[(i + 1) % 3] - q[i];
    if (apart(cross(np, ep)) || apart(cross(nq, eq))) return true;
    for (int j = 0; j < 3; ++j) {
      if (apart(cross(ep, q[(j + 1) % 3] - q[j]))) return true;
    }
  }
  return false;
}

// Triangles sharing no vertex: closed triangles intersect.
bool disjointPairIntersects(const Tri& p, const Tri& q, const Tolerance& tol) {
  Vec3 np, nq;
  const bool isPValid = unitNormal(p, np), isQValid = unitNormal(q, nq);
  if (!isPValid && !isQValid) return false;
  if (!isPValid) {
    const Tri s = longestEdgeAsSegment(p);
    return segmentTriangleIntersect(s[0], s[1], q, nq, tol.distMm);
  }
  if (!isQValid) {
    const Tri s = longestEdgeAsSegment(q);
    return segmentTriangleIntersect(s[0], s[1], p, np, tol.distMm);
  }
  const PlaneCut cut = cutPlanes(p, np, q, nq, tol);
  if (cut.kind == PlaneCut::Kind::kSeparated) return false;
  if (cut.kind == PlaneCut::Kind::kCoplanar) {
    return coplanarIntersect(p, q, dominantAxis(np), tol.distMm);
  }
  // Nearly parallel planes: the line where they meet is ill-conditioned (two band triangles
  // of neighbouring steps 6 mm apart on the slice between them were counted as crossing).
  if (length(cross(np, nq)) < kNearCoplanarSin && isSeparatedOnSomeAxis(p, np, q, nq, tol.distMm))
    return false;
  const Interval &ip = cut.onLineP, &iq = cut.onLineQ;
  return std::max(ip.lo, iq.lo) <= std::min(ip.hi, iq.hi) + tol.distMm;
}

// Triangles sharing exactly vertex 0 of both: they meet in more than that vertex.
bool sharedVertexPairIntersects(const Tri& p, const Tri& q, const Tolerance& tol) {
  Vec3 np, nq;
  if (!unitNormal(p, np) || !unitNormal(q, nq)) return false;
  const PlaneCut cut = cutPlanes(p, np, q, nq, tol);
  if (cut.kind == PlaneCut::Kind::kSeparated) return false;
  if (cut.kind == PlaneCut::Kind::kCoplanar) {
    return coplanarSectorsOverlap(p, q, dominantAxis(np), tol.angle);
  }
  // Nearly coplanar, the line where the planes meet is ill-conditioned and the snapped plane
  // distances decide the verdict (a fan's two slivers at 0.4 mm counted as crossing under one
  // tolerance and not under the next). Any common point but the shared vertex would project
  // into both triangles, so sectors apart by a margin in the projection cannot meet.
  if (length(cross(np, nq)) < kNearCoplanarSin &&
      !coplanarSectorsOverlap(p, q, dominantAxis(np), -kSectorMarginRad)) {
    return false;
  }
  const Interval &ip = cut.onLineP, &iq = cut.onLineQ;
  return std::min(ip.hi, iq.hi) - std::max(ip.lo, iq.lo) > tol.distMm;
}

}  // namespace

std::size_t countSelfIntersections(const StripMesh& mesh, std::size_t maxReport,
                                   std::vector<std::pair<Triangle, Triangle>>* out,
                                   double extentMm) {
  const std::vector<Triangle> tris = triangleList(mesh);
  Box all;
  for (const Triangle& t : tris) {
    all.add(toVec3(mesh.vertices[t.a]));
    all.add(toVec3(mesh.vertices[t.b]));
    all.add(toVec3(mesh.vertices[t.c]));
  }
  if (tris.size() < 2) return 0;
  Tolerance tol;
  tol.distMm = kIntersectionEpsRel * (extentMm > 0.0 ? extentMm : length(all.hi - all.lo));
  const Vec3 pad{tol.distMm, tol.distMm, tol.distMm};

  std::vector<Box> boxes(tris.size());
  for (std::size_t i = 0; i < tris.size(); ++i) {
    boxes[i].add(toVec3(mesh.vertices[tris[i].a]));
    boxes[i].add(toVec3(mesh.vertices[tris[i].b]));
    boxes[i].add(toVec3(mesh.vertices[tris[i].c]));
    boxes[i].lo = boxes[i].lo - pad;
    boxes[i].hi = boxes[i].hi + pad;
  }
  const BoxBvh bvh(boxes);

  std::size_t count = 0;
  std::size_t reported = 0;
  // Each pair (i, j > i) once; queries in leaf order for memory locality.
  for (const std::uint32_t i : bvh.leafOrder()) {
    const Triangle ti = tris[i];
    const std::array<std::uint32_t, 3> vi = {ti.a, ti.b, ti.c};
    bvh.forEachOverlapAbove(boxes[i], i, [&](std::uint32_t j) {
      const Triangle tj = tris[j];
      const std::array<std::uint32_t, 3> vj = {tj.a, tj.b, tj.c};
      int shared = 0;
      int si = 0, sj = 0;  // positions of a shared vertex
      for (int x = 0; x < 3; ++x) {
        for (int y = 0; y < 3; ++y) {
          if (vi[x] == vj[y]) {
            ++shared;
            si = x;
            sj = y;
          }
        }
      }
      if (shared >= 2) return;
      // Rotate so a shared vertex comes first, and translate to p[0] for precision.
      const Vec3 origin = toVec3(mesh.vertices[vi[si]]);
      Tri p, q;
      for (int k = 0; k < 3; ++k) {
        p[k] = toVec3(mesh.vertices[vi[(si + k) % 3]]) - origin;
        q[k] = toVec3(mesh.vertices[vj[(sj + k) % 3]]) - origin;
      }
      const bool isHit =
          shared == 1 ? sharedVertexPairIntersects(p, q, tol) : disjointPairIntersects(p, q, tol);
      if (!isHit) return;
      ++count;
      if (out != nullptr && reported < maxReport) {
        out->emplace_back(ti, tj);
        ++reported;
      }
    });
  }
  return count;
}

}  // namespace contessa::recon
