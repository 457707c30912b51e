// The cut check.
//
// Method: plane/triangle intersection with symbolic perturbation (Edelsbrunner & Mucke,
// "Simulation of Simplicity", ACM TOG 9(1), 1990, in its simplest form: a vertex on the
// plane is treated as above it, so no triangle is ever cut through a vertex or along an
// edge and every crossing lies on a below-above edge). The crossing point of an edge is
// computed from its below end to its above end whichever triangle asks, so the two
// triangles sharing an edge produce bit-identical endpoints, and segments are chained by
// the mesh edge they cut (topology, not coordinates).
//
// Distances: point to segment in 2D, nearest segments found through a uniform grid
// (detail/segment_grid.hpp).
#include "recon/reslice.hpp"

#include "recon/contour_ops.hpp"
#include "recon/detail/segment_grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>

namespace contessa::recon {
namespace {

// A cut segment with the mesh edges its ends lie on (key: lo << 32 | hi vertex index).
struct CutSegment {
  Segment2 s;
  std::uint64_t fromEdge = 0;
  std::uint64_t toEdge = 0;
};

std::uint64_t edgeKey(std::uint32_t u, std::uint32_t v) {
  return (static_cast<std::uint64_t>(std::min(u, v)) << 32) | std::max(u, v);
}

double planeZ(double zMm) { return static_cast<double>(static_cast<float>(zMm)); }

// The segments (zero-length ones included, they carry the chaining) of the triangles in
// `tris` that cross z = zc.
void cutTriangles(const StripMesh& mesh, std::span<const Triangle> tris, double zc,
                  std::vector<CutSegment>& out) {
  for (const Triangle& t : tris) {
    const std::uint32_t v[3] = {t.a, t.b, t.c};
    Vec3 p[3];
    bool isAbove[3];
    for (int i = 0; i < 3; ++i) {
      p[i] = toVec3(mesh.vertices[v[i]]);
      isAbove[i] = p[i].z >= zc;
    }
    if (isAbove[0] == isAbove[1] && isAbove[1] == isAbove[2]) continue;
    CutSegment seg;
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3;
      if (isAbove[i] == isAbove[j]) continue;
      const int lo = isAbove[i] ? j : i;  // the end below the plane
      const int hi = isAbove[i] ? i : j;
      Vec2 x{p[hi].x, p[hi].y};
      if (p[hi].z != zc) {
        const double s = (zc - p[lo].z) / (p[hi].z - p[lo].z);
        x = Vec2{p[lo].x, p[lo].y} + Vec2{p[hi].x - p[lo].x, p[hi].y - p[lo].y} * s;
      }
      // Walking the triangle counter-clockwise from outside, the material is on the left
      // going down; the segment runs from the downward edge to the upward one.
      if (isAbove[i]) {
        seg.s.a = x;
        seg.fromEdge = edgeKey(v[i], v[j]);
      } else {
        seg.s.b = x;
        seg.toEdge = edgeKey(v[i], v[j]);
      }
    }
    out.push_back(seg);
  }
}

std::vector<CutPolyline> chain(const std::vector<CutSegment>& segs) {
  // Segments by the edge they start on, and the set of edges some segment ends on.
  std::vector<std::uint32_t> byFrom(segs.size());
  std::vector<std::uint64_t> toEdges(segs.size());
  for (std::size_t i = 0; i < segs.size(); ++i) {
    byFrom[i] = static_cast<std::uint32_t>(i);
    toEdges[i] = segs[i].toEdge;
  }
  std::stable_sort(byFrom.begin(), byFrom.end(), [&](std::uint32_t x, std::uint32_t y) {
    return segs[x].fromEdge < segs[y].fromEdge;
  });
  std::sort(toEdges.begin(), toEdges.end());
  std::vector<std::uint8_t> isUsed(segs.size(), 0);

  auto nextAfter = [&](std::uint64_t edge) -> std::size_t {
    auto it =
        std::lower_bound(byFrom.begin(), byFrom.end(), edge,
                         [&](std::uint32_t x, std::uint64_t e) { return segs[x].fromEdge < e; });
    for (; it != byFrom.end() && segs[*it].fromEdge == edge; ++it) {
      if (isUsed[*it] == 0) return *it;
    }
    return segs.size();
  };
  auto push = [](std::vector<Vec2>& pts, Vec2 p) {
    if (pts.empty() || !(pts.back() == p)) pts.push_back(p);
  };

  std::vector<CutPolyline> out;
  auto walk = [&](std::size_t first) {
    CutPolyline line;
    push(line.points, segs[first].s.a);
    std::size_t cur = first;
    while (cur < segs.size()) {
      isUsed[cur] = 1;
      push(line.points, segs[cur].s.b);
      if (segs[cur].toEdge == segs[first].fromEdge) {
        line.isClosed = true;
        break;
      }
      cur = nextAfter(segs[cur].toEdge);
    }
    if (line.isClosed && line.points.size() > 1 && line.points.back() == line.points.front()) {
      line.points.pop_back();
    }
    if (line.points.size() >= 2) out.push_back(std::move(line));
  };
  // Open chains start where no segment ends.
  for (std::size_t i = 0; i < segs.size(); ++i) {
    if (isUsed[i] == 0 && !std::binary_search(toEdges.begin(), toEdges.end(), segs[i].fromEdge)) {
      walk(i);
    }
  }
  for (std::size_t i = 0; i < segs.size(); ++i) {
    if (isUsed[i] == 0) walk(i);
  }
  return out;
}

// Appends the distances of one slice's two point sets to `out`.
void sliceDistances(const std::vector<CutPolyline>& cut, const SliceContours& input,
                    std::vector<double>& out) {
  std::vector<Segment2> cutSegs;
  for (const CutPolyline& line : cut) {
    const std::size_t n = line.points.size();
    for (std::size_t i = 0; i + 1 < n; ++i) cutSegs.push_back({line.points[i], line.points[i + 1]});
    if (line.isClosed && n >= 2) cutSegs.push_back({line.points[n - 1], line.points[0]});
  }
  std::vector<Segment2> inputEdges;
  for (const Polygon& poly : input.contours) {
    const std::size_t n = poly.points.size();
    for (std::size_t i = 0; i < n; ++i)
      inputEdges.push_back({poly.points[i], poly.points[(i + 1) % n]});
  }
  const detail::SegmentGrid cutGrid(std::move(cutSegs));
  const detail::SegmentGrid inputGrid(std::move(inputEdges));
  for (const Polygon& poly : input.contours) {
    for (Vec2 p : poly.points) out.push_back(cutGrid.nearest(p));
  }
  for (const CutPolyline& line : cut) {
    for (Vec2 p : line.points) out.push_back(inputGrid.nearest(p));
  }
}

ResliceError summarize(std::vector<double>& d) {
  ResliceError r;
  r.points = d.size();
  if (d.empty()) return r;
  double sum = 0.0;
  for (double x : d) {
    sum += x;
    r.maxMm = std::max(r.maxMm, x);
  }
  r.meanMm = sum / static_cast<double>(d.size());
  const std::size_t rank = std::max<std::size_t>(1, (95 * d.size() + 99) / 100);
  auto nth = d.begin() + static_cast<std::ptrdiff_t>(rank - 1);
  std::nth_element(d.begin(), nth, d.end());
  r.p95Mm = *nth;
  return r;
}

}  // namespace

std::vector<Segment2> cutMeshAtZ(const StripMesh& mesh, double zMm) {
  const std::vector<Triangle> tris = triangleList(mesh);
  std::vector<CutSegment> segs;
  cutTriangles(mesh, tris, planeZ(zMm), segs);
  std::vector<Segment2> out;
  out.reserve(segs.size());
  for (const CutSegment& s : segs) {
    if (!(s.s.a == s.s.b)) out.push_back(s.s);
  }
  return out;
}

std::vector<CutPolyline> cutMeshPolylinesAtZ(const StripMesh& mesh, double zMm) {
  const std::vector<Triangle> tris = triangleList(mesh);
  std::vector<CutSegment> segs;
  cutTriangles(mesh, tris, planeZ(zMm), segs);
  return chain(segs);
}

namespace {
// The plane one float step above z: a flat lid lying in the plane z (a part or an annulus
// that starts there) is "above" the plane z and so never cut; one step up it is below.
double planeZUp(double zMm) {
  return static_cast<double>(std::nextafter(static_cast<float>(zMm), INFINITY));
}

// Appends the polylines of `up` that the cut `cut` does not already hold (a polyline whose
// first, middle and last points lie within 1e-5 mm of `cut` is the same piece seen twice).
void mergeUpCut(std::vector<CutPolyline>& cut, std::vector<CutPolyline> up) {
  const std::size_t original = cut.size();
  for (CutPolyline& p : up) {
    if (p.points.empty()) continue;
    bool seen = true;
    for (const std::size_t k : {std::size_t{0}, p.points.size() / 2, p.points.size() - 1}) {
      double best = INFINITY;
      for (std::size_t c = 0; c < original && best > 1e-5; ++c) {
        const auto& q = cut[c].points;
        for (std::size_t i = 0; i + 1 < q.size() && best > 1e-5; ++i)
          best = std::min(best, distanceToSegment(p.points[k], q[i], q[i + 1]));
        if (cut[c].isClosed && q.size() > 1)
          best = std::min(best, distanceToSegment(p.points[k], q.back(), q.front()));
      }
      seen = seen && best <= 1e-5;
    }
    if (!seen) cut.push_back(std::move(p));
  }
}
}  // namespace

ResliceError resliceError(const StripMesh& mesh, const SliceContours& input) {
  std::vector<double> d;
  std::vector<CutPolyline> cut = cutMeshPolylinesAtZ(mesh, input.zMm);
  mergeUpCut(cut, cutMeshPolylinesAtZ(mesh, planeZUp(input.zMm)));
  sliceDistances(cut, input, d);
  return summarize(d);
}

ResliceError resliceError(const StripMesh& mesh, const ContourStack& input) {
  // Sweep the slices upward over the triangles sorted by their lowest z, so each slice
  // cuts only the triangles that can reach it (a triangle is cut when zmin < z <= zmax).
  std::vector<Triangle> tris = triangleList(mesh);
  auto zOf = [&](std::uint32_t v) { return static_cast<double>(mesh.vertices[v].z); };
  auto zMin = [&](const Triangle& t) { return std::min({zOf(t.a), zOf(t.b), zOf(t.c)}); };
  auto zMax = [&](const Triangle& t) { return std::max({zOf(t.a), zOf(t.b), zOf(t.c)}); };
  std::stable_sort(tris.begin(), tris.end(),
                   [&](const Triangle& x, const Triangle& y) { return zMin(x) < zMin(y); });
  // ContourStack promises increasing z; sorting slice pointers keeps the sweep valid anyway.
  std::vector<const SliceContours*> slices;
  for (const SliceContours& s : input.slices) slices.push_back(&s);
  std::stable_sort(slices.begin(), slices.end(),
                   [](const SliceContours* x, const SliceContours* y) { return x->zMm < y->zMm; });

  std::vector<double> d;
  std::vector<Triangle> active;
  std::size_t next = 0;
  std::vector<CutSegment> segs;
  for (const SliceContours* slice : slices) {
    const double zc = planeZ(slice->zMm);
    // Cut at z and one float step above (see planeZUp), so lids in the plane are seen too.
    while (next < tris.size() && zMin(tris[next]) <= zc) active.push_back(tris[next++]);
    std::erase_if(active, [&](const Triangle& t) { return zMax(t) < zc; });
    segs.clear();
    cutTriangles(mesh, active, zc, segs);
    std::vector<CutPolyline> cut = chain(segs);
    segs.clear();
    cutTriangles(mesh, active, planeZUp(slice->zMm), segs);
    mergeUpCut(cut, chain(segs));
    sliceDistances(cut, *slice, d);
  }
  return summarize(d);
}

}  // namespace contessa::recon
