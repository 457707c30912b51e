// Region overlap (see region_overlap.hpp). Areas by Clipper's even-odd union and
// intersection on a 0.1 µm integer grid (detail/clipper_paths.hpp); boundary distances by
// sampling each boundary and taking the exact point-segment distance to the other
// (O(samples x edges): for evaluation, not for the real-time path).
#include "recon/region_overlap.hpp"

#include <polyclipping/clipper.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "recon/contour_ops.hpp"
#include "recon/detail/clipper_paths.hpp"

namespace contessa::recon {
namespace {

namespace cl = ClipperLib;

cl::Paths toPaths(const SliceContours& s) {
  cl::Paths out;
  for (const Polygon& c : s.contours) {
    if (c.points.size() < 3) continue;
    const bool ok = std::all_of(c.points.begin(), c.points.end(), [](const Vec2& q) {
      return detail::fitsClipperGrid(q.x) && detail::fitsClipperGrid(q.y);
    });
    if (ok) out.push_back(detail::toClipperPath(c.points));
  }
  return out;
}

double areaOf(const cl::Paths& paths) {
  double a = 0.0;
  for (const cl::Path& p : paths) a += cl::Area(p);  // holes come out negative
  return std::abs(a) * detail::kClipperMm2PerUnit2;
}

double fillArea(const cl::Paths& subject) {
  cl::Clipper c;
  c.AddPaths(subject, cl::ptSubject, true);
  cl::Paths out;
  c.Execute(cl::ctUnion, out, cl::pftEvenOdd, cl::pftEvenOdd);
  return areaOf(out);
}

double distanceToBoundary(Vec2 q, const SliceContours& s) {
  double best = std::numeric_limits<double>::infinity();
  for (const Polygon& c : s.contours) {
    const std::size_t n = c.points.size();
    for (std::size_t i = 0, j = n - 1; i < n; j = i++)
      best = std::min(best, distanceToSegment(q, c.points[j], c.points[i]));
  }
  return best;
}

void boundaryStats(const SliceContours& from, const SliceContours& to, double step, double& sum,
                   std::size_t& count, double& maxD) {
  for (const Polygon& c : from.contours) {
    const std::size_t n = c.points.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2 a = c.points[i], b = c.points[(i + 1) % n];
      const auto k = static_cast<std::size_t>(std::max(1.0, std::ceil(length(b - a) / step)));
      for (std::size_t t = 0; t < k; ++t) {
        const double d =
            distanceToBoundary(a + (b - a) * (static_cast<double>(t) / static_cast<double>(k)), to);
        sum += d;
        ++count;
        maxD = std::max(maxD, d);
      }
    }
  }
}

}  // namespace

RegionOverlap regionOverlap(const SliceContours& a, const SliceContours& b, double boundaryStepMm) {
  RegionOverlap r;
  const cl::Paths pa = toPaths(a), pb = toPaths(b);
  r.areaAMm2 = fillArea(pa);
  r.areaBMm2 = fillArea(pb);
  cl::Clipper c;
  c.AddPaths(pa, cl::ptSubject, true);
  c.AddPaths(pb, cl::ptClip, true);
  cl::Paths inter;
  c.Execute(cl::ctIntersection, inter, cl::pftEvenOdd, cl::pftEvenOdd);
  r.intersectionMm2 = areaOf(inter);
  const double total = r.areaAMm2 + r.areaBMm2;
  r.dice = total > 0.0 ? 2.0 * r.intersectionMm2 / total : 1.0;
  if (pa.empty() != pb.empty()) {
    r.meanBoundaryMm = r.maxBoundaryMm = std::numeric_limits<double>::infinity();
    return r;
  }
  const double step = boundaryStepMm > 0.0 ? boundaryStepMm : 0.1;
  double sum = 0.0;
  std::size_t count = 0;
  boundaryStats(a, b, step, sum, count, r.maxBoundaryMm);
  boundaryStats(b, a, step, sum, count, r.maxBoundaryMm);
  r.meanBoundaryMm = count > 0 ? sum / static_cast<double>(count) : 0.0;
  return r;
}

}  // namespace contessa::recon
