// medianAcrossSlices (slice_median.hpp): a median filter along the sweep, on regions.
//
// Why: a segmentation that tracks a part frame by frame leaves errors that last one or a few
// frames — a spur into a speckle cluster or a shadow, a notch, a branch half lost on one frame
// — and on a surface each is a spike as tall as the slices it spans. The median of the part's
// sections over five slices (each point kept when it lies inside the part on at least three of
// them) takes out what lasts one or two frames and keeps what lasts three or more, as a
// median filter does on a signal; a section that grows or shrinks steadily (nested sections)
// is its own median. A part is followed through splits and merges as a group (every contour
// linked to it by overlaps within the window), so the slices next to a branching are
// filtered too, and the gap between branches stays open where it lasts three slices or more.
// The sections are first moved along the group's drift (a straight line fitted to their area
// centroids), so a part that drifts sideways is not pinched, while a spur, which pulls its own
// slice's centroid, moves nothing. The filter runs on the result only: the segmenter's
// tracking never sees it.
//
// How: "inside at least m of n regions" is one Clipper union with positive fill: the n
// sections, counter-clockwise (winding +1 each), and m - 1 clockwise copies of a box around
// them all (winding -1 each) — the winding number is then the count minus m - 1, positive
// exactly where the count reaches m.
//
// Measured (six phantom speckle draws per setting, seeds 5-10, through SweepSegmenter and the
// surface builder as `contessa_bench_acquire` does; README "Measured"): branching tube surface
// Hausdorff median 1.98 -> 1.44 mm at default settings (ten unseen draws 1.79 -> 1.28), lying
// torus 2.09 -> 1.54 mm (2.31 -> 2.08), prostate unchanged (1.10 mm). Parts followed one to one
// only (a split or merge ending the window): tube 1.54, torus 1.92 mm; a window of three
// slices (halfWindow 1, one to one): 1.85 and 1.92 mm.
#include "recon/slice_median.hpp"

#include <polyclipping/clipper.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "recon/contour_ops.hpp"
#include "recon/detail/clipper_paths.hpp"
#include "recon/nesting.hpp"

namespace contessa::recon {
namespace {

namespace cl = ClipperLib;

using detail::kClipperMm2PerUnit2;
using detail::kClipperUnitsPerMm;
using detail::toClipperUnits;
using Box = detail::ClipperBox;
// Clipper's CleanPolygons distance: vertices this close to their neighbours' line go.
constexpr double kCleanMm = 1.0e-3;

bool boxesOverlap(const Box& a, const Box& b) {
  return a.minX <= b.maxX && b.minX <= a.maxX && a.minY <= b.maxY && b.minY <= a.maxY;
}

// A contour ready for clipping: counter-clockwise, on the integer grid, with its box.
struct Section {
  cl::Path path;
  Box box;
  Vec2 centroid;
  double areaMm2 = 0.0;
};

std::optional<Section> prepare(const Polygon& c) {
  auto g = detail::toGridContour(c.points);
  if (!g) return std::nullopt;
  Section s;
  s.centroid = areaCentroid(c.points);
  s.areaMm2 = g->areaMm2;
  s.path = std::move(g->path);
  if (g->isClockwise) std::reverse(s.path.begin(), s.path.end());
  s.box = g->box;
  return s;
}

// The area (mm²) two sections share.
double intersectionMm2(const cl::Path& a, const cl::Path& b) {
  cl::Clipper clipper;
  cl::Paths solution;
  return detail::intersectionMm2(clipper, solution, a, b);
}

bool overlaps(const Section& a, const Section& b) {
  return boxesOverlap(a.box, b.box) && intersectionMm2(a.path, b.path) > 0.0;
}

// One slice prepared: its sections, or none when the slice must be left alone.
struct PreparedSlice {
  std::vector<Section> sections;
  bool isUsable = false;
};

PreparedSlice prepareSlice(const SliceContours& s) {
  PreparedSlice p;
  for (const Polygon& c : s.contours) {
    auto sec = prepare(c);
    if (!sec) return p;
    p.sections.push_back(std::move(*sec));
  }
  // Nested contours (a hole, an island in it) are left alone: the median is of solid parts.
  for (std::size_t i = 0; i < s.contours.size(); ++i) {
    for (std::size_t j = 0; j < s.contours.size(); ++j) {
      if (i != j && containsPoint(s.contours[j].points, s.contours[i].points[0])) return p;
    }
  }
  p.isUsable = !p.sections.empty();
  return p;
}

// The points inside at least `need` of `members` (each moved by its shift), as loops.
cl::Paths atLeast(const std::vector<const Section*>& members,
                  const std::vector<cl::IntPoint>& shifts, int need) {
  cl::Clipper c;
  c.StrictlySimple(true);
  Box all{};
  for (std::size_t m = 0; m < members.size(); ++m) {
    cl::Path moved = members[m]->path;
    for (cl::IntPoint& q : moved) {
      q.X += shifts[m].X;
      q.Y += shifts[m].Y;
    }
    all = m == 0 ? detail::boundsOf(moved) : detail::merged(all, detail::boundsOf(moved));
    c.AddPath(moved, cl::ptSubject, true);
  }
  // A clockwise box around everything, need - 1 times: winding = count - (need - 1).
  const cl::cInt pad = toClipperUnits(1.0);
  const cl::Path box{{all.minX - pad, all.minY - pad},
                     {all.minX - pad, all.maxY + pad},
                     {all.maxX + pad, all.maxY + pad},
                     {all.maxX + pad, all.minY - pad}};
  for (int k = 1; k < need; ++k) c.AddPath(box, cl::ptSubject, true);
  cl::Paths out;
  c.Execute(cl::ctUnion, out, cl::pftPositive, cl::pftPositive);
  cl::CleanPolygons(out, kCleanMm * kClipperUnitsPerMm);
  return out;
}

}  // namespace

void medianAcrossSlices(std::span<SliceContours> slices, const SliceMedianOptions& options) {
  if (options.halfWindow == 0) return;
  // The slices with contours, in order, prepared once; every result comes from these.
  std::vector<std::size_t> order;
  std::vector<PreparedSlice> prepared;
  for (std::size_t k = 0; k < slices.size(); ++k) {
    if (slices[k].contours.empty()) continue;
    order.push_back(k);
    prepared.push_back(prepareSlice(slices[k]));
  }
  // links[k][x][y]: section x of prepared slice k overlaps section y of slice k + 1 (each
  // pair clipped once; the groups below read them many times).
  std::vector<std::vector<std::vector<bool>>> links(order.empty() ? 0 : order.size() - 1);
  for (std::size_t k = 0; k < links.size(); ++k) {
    const PreparedSlice& a = prepared[k];
    const PreparedSlice& b = prepared[k + 1];
    if (!a.isUsable || !b.isUsable) continue;
    links[k].assign(a.sections.size(), std::vector<bool>(b.sections.size(), false));
    for (std::size_t x = 0; x < a.sections.size(); ++x) {
      for (std::size_t y = 0; y < b.sections.size(); ++y)
        links[k][x][y] = overlaps(a.sections[x], b.sections[y]);
    }
  }
  std::vector<std::vector<Polygon>> results(order.size());
  std::vector<bool> changed(order.size(), false);
  const auto count = static_cast<std::ptrdiff_t>(order.size());
  const auto maxReach = static_cast<std::ptrdiff_t>(options.halfWindow);
  for (std::ptrdiff_t at = 0; at < count; ++at) {
    const PreparedSlice& here = prepared[static_cast<std::size_t>(at)];
    if (!here.isUsable) continue;
    std::vector<Polygon>& out = results[static_cast<std::size_t>(at)];
    std::vector<bool> done(here.sections.size(), false);
    for (std::size_t i = 0; i < here.sections.size(); ++i) {
      if (done[i]) continue;
      // The part's group: per slice offset -reach..reach, the sections linked to contour i
      // by overlaps between neighbouring slices of the window, closed both ways (a branch that
      // splits or merges within the window brings its siblings in, on this slice too).
      // sets[maxReach + offset][section] marks membership.
      std::vector<std::vector<bool>> sets(static_cast<std::size_t>(2 * maxReach + 1));
      const auto setAt = [&](std::ptrdiff_t off) -> std::vector<bool>& {
        return sets[static_cast<std::size_t>(maxReach + off)];
      };
      const auto sliceAt = [&](std::ptrdiff_t off) -> const PreparedSlice& {
        return prepared[static_cast<std::size_t>(at + off)];
      };
      setAt(0).assign(here.sections.size(), false);
      setAt(0)[i] = true;
      std::ptrdiff_t reach = 0;
      for (std::ptrdiff_t d = 1; d <= maxReach; ++d) {
        if (at - d < 0 || at + d >= count || !sliceAt(-d).isUsable || !sliceAt(d).isUsable) break;
        const std::vector<std::vector<bool>> before = sets;  // the window -(d-1)..d-1
        setAt(-d).assign(sliceAt(-d).sections.size(), false);
        setAt(d).assign(sliceAt(d).sections.size(), false);
        // Close over the window -d..d: mark every section overlapping a marked one on the
        // neighbouring slice, until nothing changes.
        for (bool grew = true; grew;) {
          grew = false;
          for (std::ptrdiff_t off = -d; off < d; ++off) {
            std::vector<bool>& lo = setAt(off);
            std::vector<bool>& hi = setAt(off + 1);
            const std::vector<std::vector<bool>>& link = links[static_cast<std::size_t>(at + off)];
            for (std::size_t x = 0; x < lo.size(); ++x) {
              for (std::size_t y = 0; y < hi.size(); ++y) {
                if (lo[x] == hi[y] || !link[x][y]) continue;
                lo[x] = hi[y] = true;
                grew = true;
              }
            }
          }
        }
        const bool reached =
            std::find(setAt(-d).begin(), setAt(-d).end(), true) != setAt(-d).end() &&
            std::find(setAt(d).begin(), setAt(d).end(), true) != setAt(d).end();
        if (!reached) {  // the part ends within the window on one side: keep the window before
          sets = before;
          break;
        }
        reach = d;
      }
      std::vector<std::size_t> own;
      for (std::size_t x = 0; x < here.sections.size(); ++x) {
        if (setAt(0)[x]) {
          own.push_back(x);
          done[x] = true;
        }
      }
      const auto keepOwn = [&] {
        for (std::size_t x : own)
          out.push_back(slices[order[static_cast<std::size_t>(at)]].contours[x]);
      };
      if (reach == 0) {
        keepOwn();
        continue;
      }
      // Members: each slice's marked sections, moved together. Drift: the slope of a straight
      // line fitted to each slice's marked area centroid against the slice offsets; each slice
      // moves by the slope times its offset back, so a part drifting sideways lines up, while
      // an outlier's own centroid (a spur pulls it) barely moves the slope and moves no slice.
      Vec2 slope{0.0, 0.0};
      double sumT2 = 0.0;
      for (std::ptrdiff_t off = -reach; off <= reach; ++off) {
        Vec2 c{0.0, 0.0};
        double area = 0.0;
        const std::vector<bool>& marked = setAt(off);
        for (std::size_t x = 0; x < marked.size(); ++x) {
          if (!marked[x]) continue;
          const double a = sliceAt(off).sections[x].areaMm2;
          c = c + sliceAt(off).sections[x].centroid * a;
          area += a;
        }
        if (!(area > 0.0)) continue;
        slope = slope + c * (static_cast<double>(off) / area);
        sumT2 += static_cast<double>(off * off);
      }
      slope = slope * (1.0 / sumT2);
      std::vector<const Section*> members;
      std::vector<cl::IntPoint> shifts;
      for (std::ptrdiff_t off = -reach; off <= reach; ++off) {
        const Vec2 d = slope * -static_cast<double>(off);
        const std::vector<bool>& marked = setAt(off);
        for (std::size_t x = 0; x < marked.size(); ++x) {
          if (!marked[x]) continue;
          members.push_back(&sliceAt(off).sections[x]);
          shifts.push_back(cl::IntPoint(toClipperUnits(d.x), toClipperUnits(d.y)));
        }
      }
      // A slice's sections do not overlap each other, so each slice adds at most 1 to the
      // winding count anywhere: "inside more than half the slices".
      const cl::Paths median = atLeast(members, shifts, static_cast<int>(reach) + 1);
      std::size_t kept = 0;
      for (const cl::Path& p : median) {
        if (p.size() < 3 || cl::Area(p) * kClipperMm2PerUnit2 < std::max(options.minAreaMm2, 1e-9))
          continue;  // holes too
        out.push_back(detail::fromClipperPath(p));
        ++kept;
      }
      if (kept == 0) {
        keepOwn();
      } else {
        changed[static_cast<std::size_t>(at)] = true;
      }
    }
  }
  // Results that cross, touch or lie inside each other would make an invalid slice (the
  // nesting's own check: its crossing test, then containment): keep that slice as it was.
  for (std::size_t s = 0; s < order.size(); ++s) {
    if (!changed[s]) continue;
    SliceContours candidate{slices[order[s]].zMm, std::move(results[s])};
    const auto nested = nestContours(candidate, "median");
    if (nested && std::all_of(nested->begin(), nested->end(),
                              [](const NestedContour& c) { return c.depth == 0; }))
      slices[order[s]].contours = std::move(candidate.contours);
  }
}

}  // namespace contessa::recon
