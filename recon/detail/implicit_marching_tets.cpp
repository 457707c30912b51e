// implicitSurfaceMesh: marching tetrahedra (A. Doi and A. Koide, "An efficient method of
// triangulating equi-valued surfaces by using tetrahedral cells", IEICE Trans. E74-D, 1991)
// on the Kuhn (Freudenthal) split of each grid cube into 6 tetrahedra.
//
// Method: the 6 tetrahedra are the monotone paths from corner (0,0,0) to (1,1,1), one per
// order of the axes, so every tetrahedron edge joins a grid point p to p + s for some
// s in {0,1}^3 \ {0} and every cube face is split along the diagonal from its lowest corner:
// neighbouring cubes agree and the tetrahedra tile space. In each tetrahedron the linear
// interpolant of the corner distances has a planar zero set: a triangle (one corner on one
// side) or a convex quad (two and two), split into two triangles. Vertices are keyed by
// their grid edge (lower grid point, offset s), so the triangles of neighbouring
// tetrahedra share them and the mesh is closed and manifold. Orientation comes from
// exact integer determinants of the corner offsets (see orientTriangle/emitQuad), not from
// the interpolated positions. Two grid layers of distances are kept at a time.
#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "recon/implicit_shapes.hpp"

namespace contessa::recon {
namespace {

constexpr double kEndClearance = 1e-3;  // vertices stay off grid points: no zero-area triangles

// Corner c of a cube has offset (bit 0, bit 1, bit 2) = (x, y, z).
constexpr std::array<std::array<unsigned, 4>, 6> kTetrahedra{
    {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7}, {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}}};

struct Offset {
  int x, y, z;
};
constexpr Offset offsetOf(unsigned c) {
  return {static_cast<int>(c & 1U), static_cast<int>((c >> 1) & 1U),
          static_cast<int>((c >> 2) & 1U)};
}
constexpr Offset minus(Offset a, Offset b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
constexpr int det(Offset a, Offset b, Offset c) {
  return a.x * (b.y * c.z - b.z * c.y) - a.y * (b.x * c.z - b.z * c.x) +
         a.z * (b.x * c.y - b.y * c.x);
}

class TetMesher {
 public:
  TetMesher(const ImplicitShape& shape, double cellMm) : shape_(shape), cell_(cellMm) {
    const Vec3 margin{2.0 * cellMm, 2.0 * cellMm, 2.0 * cellMm};
    origin_ = shape.boundsMinMm - margin;
    const Vec3 span = shape.boundsMaxMm - shape.boundsMinMm + margin * 2.0;
    const auto points = [&](double extent) {
      return static_cast<std::size_t>(std::ceil(std::max(extent, 0.0) / cellMm)) + 1;
    };
    nx_ = points(span.x);
    ny_ = points(span.y);
    nz_ = points(span.z);
    layer_[0].resize(nx_ * ny_);
    layer_[1].resize(nx_ * ny_);
  }

  StripMesh run() {
    fillLayer(0, layer_[0]);
    for (std::size_t k = 0; k + 1 < nz_; ++k) {
      fillLayer(k + 1, layer_[1]);
      for (std::size_t j = 0; j + 1 < ny_; ++j) {
        for (std::size_t i = 0; i + 1 < nx_; ++i) cube(i, j, k);
      }
      std::swap(layer_[0], layer_[1]);
    }
    return std::move(mesh_);
  }

 private:
  Vec3 point(std::size_t i, std::size_t j, std::size_t k) const {
    return origin_ +
           Vec3{static_cast<double>(i), static_cast<double>(j), static_cast<double>(k)} * cell_;
  }

  void fillLayer(std::size_t k, std::vector<double>& values) const {
    for (std::size_t j = 0; j < ny_; ++j) {
      for (std::size_t i = 0; i < nx_; ++i)
        values[j * nx_ + i] = signedDistance(shape_, point(i, j, k));
    }
  }

  void cube(std::size_t i, std::size_t j, std::size_t k) {
    i_ = i;
    j_ = j;
    k_ = k;
    unsigned insideCount = 0;
    for (unsigned c = 0; c < 8; ++c) {
      const Offset o = offsetOf(c);
      value_[c] = layer_[o.z][(j + static_cast<std::size_t>(o.y)) * nx_ + i +
                              static_cast<std::size_t>(o.x)];
      if (value_[c] < 0.0) ++insideCount;
    }
    if (insideCount == 0 || insideCount == 8) return;
    for (const auto& tet : kTetrahedra) tetrahedron(tet);
  }

  void tetrahedron(const std::array<unsigned, 4>& tet) {
    std::array<unsigned, 4> in{}, out{};
    std::size_t nIn = 0, nOut = 0;
    for (const unsigned c : tet) {
      if (value_[c] < 0.0) {
        in[nIn++] = c;
      } else {
        out[nOut++] = c;
      }
    }
    if (nIn == 1) {
      orientTriangle(in[0], out[0], out[1], out[2], true);
    } else if (nIn == 3) {
      orientTriangle(out[0], in[0], in[1], in[2], false);
    } else if (nIn == 2) {
      emitQuad(in[0], in[1], out[0], out[1]);
    }
  }

  // The triangle cutting corner `apex` off from b, c, d, with its normal pointing away from
  // the apex when the apex is inside, towards it when outside. The triangle's vertices lie on
  // the edges apex->b, apex->c, apex->d at positive parameters, so its orientation relative
  // to the apex is the sign of det(b - apex, c - apex, d - apex).
  void orientTriangle(unsigned apex, unsigned b, unsigned c, unsigned d, bool isApexInside) {
    const Offset a = offsetOf(apex);
    const int s = det(minus(offsetOf(b), a), minus(offsetOf(c), a), minus(offsetOf(d), a));
    if ((s > 0) != isApexInside) std::swap(c, d);
    emit(vertexOn(apex, b), vertexOn(apex, c), vertexOn(apex, d));
  }

  // The quad between inside corners i0, i1 and outside corners o0, o1: P00 P01 P11 P10
  // (Pab on edge ia-ob). For midpoint vertices it is the parallelogram with sides
  // (o1 - o0) / 2 and (i1 - i0) / 2 through the midpoints, outward when
  // det(o1 - o0, i1 - i0, o0 - i0) > 0; moving the vertices along their edges keeps it planar
  // and non-degenerate, so the sign holds for any vertex positions.
  void emitQuad(unsigned i0, unsigned i1, unsigned o0, unsigned o1) {
    const Offset a = offsetOf(i0), b = offsetOf(i1), p = offsetOf(o0), q = offsetOf(o1);
    if (det(minus(q, p), minus(b, a), minus(p, a)) < 0) std::swap(o0, o1);
    const std::uint32_t p00 = vertexOn(i0, o0), p01 = vertexOn(i0, o1);
    const std::uint32_t p11 = vertexOn(i1, o1), p10 = vertexOn(i1, o0);
    emit(p00, p01, p11);
    emit(p00, p11, p10);
  }

  void emit(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    mesh_.triangles.insert(mesh_.triangles.end(), {a, b, c});
  }

  // The vertex on the edge between cube corners u and v (one inside, one outside) of the
  // current cube, created once per grid edge.
  std::uint32_t vertexOn(unsigned u, unsigned v) {
    if (value_[u] >= 0.0) std::swap(u, v);  // u inside: the position is computed one way only
    const unsigned low = u & v;             // Kuhn edges join comparable corners: low is one end
    const Offset l = offsetOf(low);
    const std::uint64_t lowPoint =
        ((k_ + static_cast<std::size_t>(l.z)) * ny_ + j_ + static_cast<std::size_t>(l.y)) * nx_ +
        i_ + static_cast<std::size_t>(l.x);
    const std::uint64_t key = lowPoint * 8U + (u ^ v);
    const auto [it, isNew] =
        vertexOfEdge_.try_emplace(key, static_cast<std::uint32_t>(mesh_.vertices.size()));
    if (isNew) {
      assert(mesh_.vertices.size() < kRestart && "implicitSurfaceMesh: too many vertices");
      const Offset ou = offsetOf(u), ov = offsetOf(v);
      const Vec3 pu =
          point(i_ + static_cast<std::size_t>(ou.x), j_ + static_cast<std::size_t>(ou.y),
                k_ + static_cast<std::size_t>(ou.z));
      const Vec3 pv =
          point(i_ + static_cast<std::size_t>(ov.x), j_ + static_cast<std::size_t>(ov.y),
                k_ + static_cast<std::size_t>(ov.z));
      const double du = value_[u], dv = value_[v];  // du < 0 <= dv
      const double t = std::clamp(du / (du - dv), kEndClearance, 1.0 - kEndClearance);
      mesh_.vertices.push_back(toVec3f(pu + (pv - pu) * t));
    }
    return it->second;
  }

  const ImplicitShape& shape_;
  double cell_;
  Vec3 origin_;
  std::size_t nx_ = 0, ny_ = 0, nz_ = 0;
  std::array<std::vector<double>, 2> layer_;  // distances of grid layers k and k + 1
  std::size_t i_ = 0, j_ = 0, k_ = 0;         // the current cube
  double value_[8] = {};                      // its corner distances
  std::unordered_map<std::uint64_t, std::uint32_t> vertexOfEdge_;
  StripMesh mesh_;
};

}  // namespace

StripMesh implicitSurfaceMesh(const ImplicitShape& shape, double cellMm) {
  assert(cellMm > 0.0 && "implicitSurfaceMesh: cell must be positive");
  if (shape.nodes.empty()) return {};
  return TetMesher(shape, cellMm).run();
}

}  // namespace contessa::recon
