// Implicit solids: constructive solid geometry over signed distance functions.
//
// Method: each primitive's exact Euclidean signed distance (sphere, capsule, capped cylinder,
// torus and box as in I. Quilez, "Distance functions", iquilezles.org/articles/distfunctions);
// union, intersection and difference by min, max and max(a, -b) (A. Ricci, "A constructive
// geometry for computer graphics", Computer Journal 16, 1973), which keep the exact sign and
// 1-Lipschitz continuity but only bound the distance near creases. The tree is a vector of nodes,
// children first, so a shape is plain data; evaluation recurses from the root.
//
// Volume: midpoint voxels with fractional occupancy from the distance (a linear ramp one
// voxel wide across the surface), which is unbiased for a plane in any position and leaves
// an O(h^2 x curvature) error. Slicing is in detail/implicit_marching_squares.cpp, the
// surface mesh in detail/implicit_marching_tets.cpp.
#include "recon/implicit_shapes.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>

namespace contessa::recon {
namespace {

using Kind = ImplicitNode::Kind;

Vec3 minOf(Vec3 a, Vec3 b) { return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)}; }
Vec3 maxOf(Vec3 a, Vec3 b) { return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)}; }

ImplicitShape primitive(const ImplicitNode& node, Vec3 lo, Vec3 hi) {
  ImplicitShape s;
  s.nodes.push_back(node);
  s.boundsMinMm = lo;
  s.boundsMaxMm = hi;
  return s;
}

// Half-extent along each coordinate axis of a disc of radius r perpendicular to unit u.
Vec3 discExtent(Vec3 u, double r) {
  return {r * std::sqrt(std::max(0.0, 1.0 - u.x * u.x)),
          r * std::sqrt(std::max(0.0, 1.0 - u.y * u.y)),
          r * std::sqrt(std::max(0.0, 1.0 - u.z * u.z))};
}

ImplicitShape combine(Kind kind, const ImplicitShape& a, const ImplicitShape& b) {
  ImplicitShape s;
  s.nodes.reserve(a.nodes.size() + b.nodes.size() + 1);
  s.nodes.insert(s.nodes.end(), a.nodes.begin(), a.nodes.end());
  const auto offset = static_cast<std::uint32_t>(a.nodes.size());
  for (ImplicitNode n : b.nodes) {
    if (n.kind == Kind::Union || n.kind == Kind::Intersection || n.kind == Kind::Difference) {
      n.left += offset;
      n.right += offset;
    }
    s.nodes.push_back(n);
  }
  ImplicitNode op;
  op.kind = kind;
  op.left = offset - 1;                                       // a's root
  op.right = static_cast<std::uint32_t>(s.nodes.size()) - 1;  // b's root
  s.nodes.push_back(op);
  switch (kind) {
    case Kind::Union:
      s.boundsMinMm = minOf(a.boundsMinMm, b.boundsMinMm);
      s.boundsMaxMm = maxOf(a.boundsMaxMm, b.boundsMaxMm);
      break;
    case Kind::Intersection:
      s.boundsMinMm = maxOf(a.boundsMinMm, b.boundsMinMm);
      s.boundsMaxMm = maxOf(s.boundsMinMm, minOf(a.boundsMaxMm, b.boundsMaxMm));
      break;
    default:
      s.boundsMinMm = a.boundsMinMm;
      s.boundsMaxMm = a.boundsMaxMm;
      break;
  }
  return s;
}

ImplicitShape combineChecked(Kind kind, const ImplicitShape& a, const ImplicitShape& b) {
  if (a.nodes.empty()) return kind == Kind::Union ? b : a;
  if (b.nodes.empty()) return kind == Kind::Intersection ? b : a;
  return combine(kind, a, b);
}

double capsuleDistance(Vec3 p, Vec3 a, Vec3 b, double r) {
  const Vec3 pa = p - a;
  const Vec3 ba = b - a;
  const double baba = dot(ba, ba);
  const double t = baba > 0.0 ? std::clamp(dot(pa, ba) / baba, 0.0, 1.0) : 0.0;
  return length(pa - ba * t) - r;
}

double cylinderDistance(Vec3 p, Vec3 a, Vec3 b, double r) {
  const Vec3 ba = b - a;
  const double h = length(ba);
  if (h == 0.0) return length(p - a);  // a flat disc of no thickness holds no volume
  const Vec3 u = ba * (1.0 / h);
  const Vec3 pa = p - a;
  const double along = dot(pa, u);
  const double radial = length(pa - u * along) - r;          // < 0 within the infinite tube
  const double axial = std::abs(along - 0.5 * h) - 0.5 * h;  // < 0 between the end planes
  const double outside = std::hypot(std::max(radial, 0.0), std::max(axial, 0.0));
  return outside + std::min(std::max(radial, axial), 0.0);
}

double torusDistance(Vec3 p, Vec3 c, Vec3 axis, double major, double minor) {
  const Vec3 q = p - c;
  const double h = dot(q, axis);
  const double radial = length(q - axis * h);
  return std::hypot(radial - major, h) - minor;
}

double boxDistance(Vec3 p, Vec3 lo, Vec3 hi) {
  const Vec3 c = (lo + hi) * 0.5;
  const Vec3 half = (hi - lo) * 0.5;
  const Vec3 q{std::abs(p.x - c.x) - half.x, std::abs(p.y - c.y) - half.y,
               std::abs(p.z - c.z) - half.z};
  const Vec3 qPos = maxOf(q, Vec3{});
  return length(qPos) + std::min(std::max({q.x, q.y, q.z}), 0.0);
}

double evaluate(const std::vector<ImplicitNode>& nodes, std::uint32_t index, Vec3 p) {
  const ImplicitNode& n = nodes[index];
  switch (n.kind) {
    case Kind::Sphere:
      return length(p - n.a) - n.r0;
    case Kind::Capsule:
      return capsuleDistance(p, n.a, n.b, n.r0);
    case Kind::Cylinder:
      return cylinderDistance(p, n.a, n.b, n.r0);
    case Kind::Torus:
      return torusDistance(p, n.a, n.b, n.r0, n.r1);
    case Kind::Box:
      return boxDistance(p, n.a, n.b);
    case Kind::Union:
      return std::min(evaluate(nodes, n.left, p), evaluate(nodes, n.right, p));
    case Kind::Intersection:
      return std::max(evaluate(nodes, n.left, p), evaluate(nodes, n.right, p));
    case Kind::Difference:
      return std::max(evaluate(nodes, n.left, p), -evaluate(nodes, n.right, p));
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace

ImplicitShape implicitSphere(Vec3 centre, double r) {
  ImplicitNode n;
  n.kind = Kind::Sphere;
  n.a = centre;
  n.r0 = r;
  return primitive(n, centre - Vec3{r, r, r}, centre + Vec3{r, r, r});
}

ImplicitShape implicitCapsule(Vec3 a, Vec3 b, double r) {
  ImplicitNode n;
  n.kind = Kind::Capsule;
  n.a = a;
  n.b = b;
  n.r0 = r;
  return primitive(n, minOf(a, b) - Vec3{r, r, r}, maxOf(a, b) + Vec3{r, r, r});
}

ImplicitShape implicitCylinder(Vec3 a, Vec3 b, double r) {
  ImplicitNode n;
  n.kind = Kind::Cylinder;
  n.a = a;
  n.b = b;
  n.r0 = r;
  const double h = length(b - a);
  const Vec3 e = h > 0.0 ? discExtent((b - a) * (1.0 / h), r) : Vec3{};
  return primitive(n, minOf(a, b) - e, maxOf(a, b) + e);
}

ImplicitShape implicitTorus(Vec3 centre, Vec3 axis, double major, double minor) {
  const double len = length(axis);
  assert(len > 0.0 && "implicitTorus: zero axis");
  ImplicitNode n;
  n.kind = Kind::Torus;
  n.a = centre;
  n.b = axis * (1.0 / len);
  n.r0 = major;
  n.r1 = minor;
  const Vec3 e = discExtent(n.b, major) + Vec3{minor, minor, minor};
  return primitive(n, centre - e, centre + e);
}

ImplicitShape implicitBox(Vec3 lo, Vec3 hi) {
  ImplicitNode n;
  n.kind = Kind::Box;
  n.a = lo;
  n.b = hi;
  return primitive(n, lo, hi);
}

ImplicitShape implicitUnion(const ImplicitShape& a, const ImplicitShape& b) {
  return combineChecked(Kind::Union, a, b);
}
ImplicitShape implicitIntersection(const ImplicitShape& a, const ImplicitShape& b) {
  return combineChecked(Kind::Intersection, a, b);
}
ImplicitShape implicitDifference(const ImplicitShape& a, const ImplicitShape& b) {
  return combineChecked(Kind::Difference, a, b);
}

double signedDistance(const ImplicitShape& shape, Vec3 p) {
  if (shape.nodes.empty()) return std::numeric_limits<double>::infinity();
  return evaluate(shape.nodes, static_cast<std::uint32_t>(shape.nodes.size() - 1), p);
}

// ---- presets ----

namespace {

ImplicitShape tubeSplit(int branches) {
  const Vec3 fork{0.0, 0.0, 15.0};
  ImplicitShape s = implicitCapsule({0.0, 0.0, 0.0}, fork, 4.0);
  for (int k = 0; k < branches; ++k) {
    // Two branches at 0° and 180°, three at 0°, 120°, 240°.
    const double phi = 2.0 * std::numbers::pi * k / branches;
    const Vec3 tip{10.0 * std::cos(phi), 10.0 * std::sin(phi), 30.0};
    s = implicitUnion(s, implicitCapsule(fork, tip, 3.5));
  }
  return s;
}

}  // namespace

ImplicitShape tubeSplit2() { return tubeSplit(2); }
ImplicitShape tubeSplit3() { return tubeSplit(3); }

ImplicitShape torusLying() { return implicitTorus({0.0, 0.0, 16.0}, {0.0, 1.0, 0.0}, 12.0, 4.0); }

ImplicitShape torusStanding() { return implicitTorus({0.0, 0.0, 4.0}, {0.0, 0.0, 1.0}, 12.0, 4.0); }

ImplicitShape bowl() {
  const Vec3 c{0.0, 0.0, 15.0};
  const ImplicitShape shell = implicitDifference(implicitSphere(c, 15.0), implicitSphere(c, 11.0));
  return implicitIntersection(shell, implicitBox({-16.0, -16.0, -1.0}, {16.0, 16.0, 15.0}));
}

ImplicitShape twoBodies() {
  return implicitUnion(implicitSphere({-10.0, 0.0, 8.0}, 8.0),
                       implicitSphere({10.0, 0.0, 10.0}, 8.0));
}

ImplicitShape islandInHole() {
  // The cavity reaches past the rim (z 31) so the cup is open, not capped by a skin at z 30.
  const ImplicitShape cup =
      implicitDifference(implicitCylinder({0.0, 0.0, 0.0}, {0.0, 0.0, 30.0}, 15.0),
                         implicitCylinder({0.0, 0.0, 4.0}, {0.0, 0.0, 31.0}, 10.0));
  return implicitUnion(cup, implicitCylinder({0.0, 0.0, 8.0}, {0.0, 0.0, 26.0}, 5.0));
}

ImplicitShape cShapeToO() {
  const ImplicitShape cavity = implicitCylinder({0.0, 0.0, -1.0}, {0.0, 0.0, 24.0}, 8.0);
  const ImplicitShape slot = implicitBox({0.0, -3.0, -1.0}, {20.0, 3.0, 12.0});
  return implicitDifference(implicitCylinder({0.0, 0.0, 0.0}, {0.0, 0.0, 30.0}, 15.0),
                            implicitUnion(cavity, slot));
}

ImplicitShape obliqueRod() { return implicitCapsule({-12.0, 0.0, 0.0}, {12.0, 0.0, 24.0}, 0.6); }

ImplicitShape obliqueChannel() {
  const ImplicitShape block = implicitBox({-20.0, -12.0, 0.0}, {20.0, 12.0, 24.0});
  return implicitDifference(block, implicitCylinder({-14.0, 0.0, -2.0}, {14.0, 0.0, 26.0}, 0.6));
}

// ---- slab centres and volume ----

std::vector<double> slabCentresOf(const ImplicitShape& shape, std::size_t count) {
  std::vector<double> zs(count);
  const double z0 = shape.boundsMinMm.z;
  const double dz = (shape.boundsMaxMm.z - z0) / static_cast<double>(count);
  for (std::size_t k = 0; k < count; ++k) zs[k] = z0 + (static_cast<double>(k) + 0.5) * dz;
  return zs;
}

double implicitVolumeMl(const ImplicitShape& shape, double voxelMm) {
  assert(voxelMm > 0.0 && "implicitVolumeMl: voxel must be positive");
  if (shape.nodes.empty()) return 0.0;
  // One voxel of margin: a voxel centre farther than half a voxel outside counts nothing.
  const Vec3 lo = shape.boundsMinMm - Vec3{voxelMm, voxelMm, voxelMm};
  const Vec3 span =
      shape.boundsMaxMm - shape.boundsMinMm + Vec3{2 * voxelMm, 2 * voxelMm, 2 * voxelMm};
  const auto cells = [&](double extent) {
    return static_cast<std::size_t>(std::ceil(std::max(extent, 0.0) / voxelMm));
  };
  const std::size_t nx = cells(span.x), ny = cells(span.y), nz = cells(span.z);
  double occupied = 0.0;
  for (std::size_t k = 0; k < nz; ++k) {
    const double z = lo.z + (static_cast<double>(k) + 0.5) * voxelMm;
    for (std::size_t j = 0; j < ny; ++j) {
      const double y = lo.y + (static_cast<double>(j) + 0.5) * voxelMm;
      for (std::size_t i = 0; i < nx; ++i) {
        const double x = lo.x + (static_cast<double>(i) + 0.5) * voxelMm;
        occupied += std::clamp(0.5 - signedDistance(shape, {x, y, z}) / voxelMm, 0.0, 1.0);
      }
    }
  }
  return occupied * voxelMm * voxelMm * voxelMm / 1000.0;
}

}  // namespace contessa::recon
