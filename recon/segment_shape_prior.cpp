// Segmenter, the shape prior across frames (Region boundary; see segment.cpp for the whole
// method and SegmentOptions::trendBandMm for the rule): a part followed one to one from the
// two frames before keeps each radius within trendBandMm of the prior's radius moved by the
// part's trend (each ray's sector area extrapolated from those frames) and by its displacement
// and uniform growth (fitted to the refined edge); a part split off one prior loop is only
// capped by that loop's radii plus trendBandMm (splitCapFor), and a part that several prior
// loops merged into by the farthest of theirs (mergeCapFor). A frame is one
// slice of a sweep: the sections of a smooth organ change smoothly from slice to slice, while
// speckle, shadows and the threshold's leaks move the found boundary from frame to frame by
// millimetres.
// It acts on the stars refineStars found (radii in work pixels about each part's centroid):
// the region's boundary before the edge is refined, the refined edge after. Measured and not
// kept: filling inward notches narrower than 20-35 degrees (a grey-scale closing of the radii)
// helped the prostate at default settings by 0.03 mm and cost the low-contrast prostate 0.03
// to 0.13 Dice and the torus 0.05 (speckle draws 5-10); a band of 0.75 or 1.5 mm instead of 1
// was worse on the prostate (1.69 / 1.57 mm at default settings against 1.42).
#include <limits>
#include <numbers>

#include "recon/detail/median.hpp"
#include "recon/detail/segment_impl.hpp"

namespace contessa::recon {
using namespace segment_detail;

namespace {

constexpr int kMotionIterations = 6;  // reweighted fits of a part's displacement
constexpr int kTrendBoxRays = 59;     // the per-ray trend's running means (twice: sigma 24 rays)
// A ray's shrinking trend reaches up to this many times the whole part's (its area's
// equivalent radius), when that is more than trackBandMm (a growing one trackBandMm at most).
// With trackBandMm alone the gland's last section, where the sweep leaves its tip, was held
// 1.5 mm too wide on a sweep of 16 slices (the trend clamped at 3 mm, the truth 4.5 mm in; 1.5
// gives the same as 2). Tied to the whole part, one side that recedes (a seeded leak into the
// shadow cut back) is still held to trackBandMm: twice trackBandMm on every ray let such a
// trend feed itself (no capsule, seed depth unlimited, draw 7: Dice 0.89 -> 0.60).
constexpr double kShrinkTrendBands = 2.0;

// The index of the only loop of `loops` that contains q, or -1 when none or several do.
int onlyLoopAround(std::span<const Polygon> loops, Vec2 q) {
  int found = -1;
  for (std::size_t i = 0; i < loops.size(); ++i) {
    if (!containsPoint(loops[i].points, q)) continue;
    if (found >= 0) return -1;
    found = static_cast<int>(i);
  }
  return found;
}

// out[k] = mean of in over the `width` (odd) rays centred on k, circularly; out is resized.
void circularMean(std::span<const double> in, int width, std::vector<double>& out) {
  const auto n = static_cast<std::ptrdiff_t>(in.size());
  out.resize(in.size());
  if (n == 0) return;
  const std::ptrdiff_t half = std::min<std::ptrdiff_t>(width / 2, (n - 1) / 2);
  const auto at = [&](std::ptrdiff_t k) { return in[static_cast<std::size_t>(((k % n) + n) % n)]; };
  double sum = 0.0;
  for (std::ptrdiff_t o = -half; o <= half; ++o) sum += at(o);
  const double scale = 1.0 / static_cast<double>(2 * half + 1);
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    out[static_cast<std::size_t>(k)] = sum * scale;
    sum += at(k + half + 1) - at(k - half);
  }
}

double det3(const double m[3][3]) {
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
         m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

// Fits d(theta_k) ~ a + tx cos(theta_k) + ty sin(theta_k) (theta_k = 2 pi k / kRadialRays) by
// iteratively reweighted least squares with Tukey's biweight of width `tukey`, from the median
// of d and no displacement: a near-circular loop moved by t changes its radii by t . u(theta),
// one that grows by a all its radii by a, and the rays where a boundary leaked or was bitten
// get no weight. `scratch` is reused.
void fitDisplacement(std::span<const double> d, double tukey, std::vector<double>& scratch,
                     double& tx, double& ty, double& a) {
  const std::size_t n = d.size();
  tx = ty = a = 0.0;
  if (n != static_cast<std::size_t>(kRadialRays) || !(tukey > 0.0)) return;
  const RayDirections& ray = rayDirections();
  scratch.assign(d.begin(), d.end());
  a = detail::upperMedian(scratch);
  for (int iteration = 0; iteration < kMotionIterations; ++iteration) {
    double s[3][4] = {};  // normal equations of (1, cos, sin), right-hand side in column 3
    for (std::size_t k = 0; k < n; ++k) {
      const double f[3] = {1.0, ray.cos[k], ray.sin[k]};
      const double u = (d[k] - (a + tx * f[1] + ty * f[2])) / tukey;
      const double weight = std::abs(u) < 1.0 ? (1.0 - u * u) * (1.0 - u * u) : 0.0;
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) s[i][j] += weight * f[i] * f[j];
        s[i][3] += weight * f[i] * d[k];
      }
    }
    double m[3][3];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) m[i][j] = s[i][j];
    }
    const double det = det3(m);
    if (!(std::abs(det) > 1e-9)) return;  // too few rays agree: keep the last estimate
    double x[3];
    for (int col = 0; col < 3; ++col) {  // Cramer's rule
      double mc[3][3];
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) mc[i][j] = j == col ? s[i][3] : s[i][j];
      }
      x[col] = det3(mc) / det;
    }
    a = x[0];
    tx = x[1];
    ty = x[2];
  }
}

}  // namespace

bool Segmenter::Impl::trendBandFor(Vec2 centrePx, std::span<const Vec2> partCentresPx,
                                   const FramePlane& work, TrendBand& band) {
  band.isSet = false;
  band.isCapOnly = false;
  if (options.trendBandMm <= 0.0 || priorPx.size() != priorMm.size() ||
      olderPx.size() != olderMm.size())
    return false;
  // One to one: one prior loop around the centre, holding no other part's centre; one loop of
  // the frame before around it, holding no other prior loop's centre.
  const int p = onlyLoopAround(priorPx, centrePx);
  if (p < 0) return false;
  const std::vector<Vec2>& prior = priorPx[static_cast<std::size_t>(p)].points;
  std::size_t inside = 0;
  for (const Vec2& c : partCentresPx) inside += containsPoint(prior, c) ? 1 : 0;
  if (inside > 1) return options.capSplitParts && splitCapFor(prior, centrePx, work, band);
  if (inside != 1) return false;
  const int q = onlyLoopAround(olderPx, centrePx);
  if (q < 0) return false;
  const std::vector<Vec2>& older = olderPx[static_cast<std::size_t>(q)].points;
  std::size_t priorsInside = 0;
  for (const Polygon& loop : priorPx)
    priorsInside += containsPoint(older, areaCentroid(loop.points)) ? 1 : 0;
  if (priorsInside != 1) return false;

  // The prior's radii and those of the frame before, about the part's centre.
  loopRadii(prior, centrePx, kRadialRays, priorRadii);
  // The frame before is aligned with the prior by their centroids: the part's motion between
  // them (which need not go on: a branch that turns back) is no part of the trend;
  // applyShapePrior measures this frame's displacement itself.
  loopRadii(older, centrePx - areaCentroid(prior) + areaCentroid(older), kRadialRays, olderRadii);
  const std::size_t n = priorRadii.size();
  for (double r : priorRadii) {
    if (!(r > 0.0)) return false;  // a ray that misses the prior: not star-shaped about the centre
  }
  bool isOlderStar = olderRadii.size() == n;
  for (double r : olderRadii) isOlderStar = isOlderStar && r > 0.0;
  // The trend of each ray: the sector's area r^2 extrapolated linearly from the frame before
  // to the prior and on to this frame, r' = sqrt(max(0, 2 rP^2 - rQ^2)) - rP (an ellipsoid's
  // sections have areas quadratic in the slice position, so near its tip the radius shrinks
  // faster and faster, which a linear extrapolation of the radius misses), smoothed over
  // 34 degrees (the change of the shape, not of its speckle) and limited to trackBandMm
  // outwards and inwards to trackBandMm or kShrinkTrendBands times the whole part's shrink,
  // whichever is more (a tip can shrink further in one slice than the band reaches). Where the
  // frame before is not star-shaped about the centre, the whole part's trend is every ray's.
  const double pixelMm = work.pixelMm();
  const double limit = options.trackBandMm / pixelMm, reach = options.trendBandMm / pixelMm;
  // The whole part's trend: its area extrapolated the same way, as an equivalent circle's radius.
  const double ap = std::abs(signedArea(priorMm[static_cast<std::size_t>(p)].points));
  const double aq = std::abs(signedArea(olderMm[static_cast<std::size_t>(q)].points));
  const double partTrendPx = (std::sqrt(std::max(0.0, 2.0 * ap - aq) / std::numbers::pi) -
                              std::sqrt(ap / std::numbers::pi)) /
                             pixelMm;
  const double shrinkLimit = std::max(limit, kShrinkTrendBands * std::max(0.0, -partTrendPx));
  rayTrend.resize(n);
  if (isOlderStar) {
    motionScratch.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const double rp = priorRadii[k], rq = olderRadii[k];
      motionScratch[k] = std::sqrt(std::max(0.0, 2.0 * rp * rp - rq * rq)) - rp;
    }
    // Two passes of a circular running mean of kTrendBoxRays rays: a smoothing of standard
    // deviation sqrt(2 (w^2 - 1) / 12) = 24 rays (34 degrees) in O(rays).
    circularMean(motionScratch, kTrendBoxRays, rayTrend);
    circularMean(rayTrend, kTrendBoxRays, motionScratch);
    std::swap(rayTrend, motionScratch);
    for (double& t : rayTrend) t = std::clamp(t, -shrinkLimit, limit);
  } else {
    std::fill(rayTrend.begin(), rayTrend.end(), std::clamp(partTrendPx, -shrinkLimit, limit));
  }
  // A part that came nearer another one: not predicted to retreat towards it, and free to
  // reach further towards it the faster their gap closes (trendKeepsApproach,
  // approachReachMm).
  Vec2 towards{};
  double closedPx = 0.0;  // 0 unless the part came nearer: then no ray faces the other part
  const bool isNearer =
      options.trendKeepsApproach &&
      isApproaching(static_cast<std::size_t>(p), static_cast<std::size_t>(q), towards, closedPx);
  const Vec2 f = isNearer ? towards - centrePx : Vec2{};
  const double fl = length(f);
  const double cosMax = std::cos(kApproachRayDeg * std::numbers::pi / 180.0);
  const RayDirections& ray = rayDirections();
  const double approachReach =
      std::min(options.approachReachMm / pixelMm, kApproachReachPerClosure * closedPx);
  band.lowPx.resize(n);
  band.highPx.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const bool facesOther = fl > 0.0 && ray.cos[k] * f.x + ray.sin[k] * f.y > cosMax * fl;
    if (facesOther) rayTrend[k] = std::max(rayTrend[k], 0.0);
    const double centre = priorRadii[k] + rayTrend[k];
    band.lowPx[k] = std::max(0.5, centre - reach);
    band.highPx[k] = std::max(band.lowPx[k], centre + reach);
    if (facesOther) band.highPx[k] = std::max(band.highPx[k], priorRadii[k] + approachReach);
  }
  band.isSet = true;
  return true;
}

namespace {

// The least vertex-to-vertex distance (px) from `loop` to the other loops of `loops` (not
// `self`), and the other loop's vertex where it is met; infinity when there is none. A vertex
// farther from the other loop's bounding box than the best so far skips that loop's vertices,
// so two loops side by side cost about (vertices + facing vertices x vertices).
double nearestOther(std::span<const Vec2> loop, std::span<const Polygon> loops, std::size_t self,
                    Vec2& at) {
  double best2 = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < loops.size(); ++j) {
    if (j == self || loops[j].points.empty()) continue;
    const std::vector<Vec2>& other = loops[j].points;
    Vec2 lo = other.front(), hi = other.front();
    for (const Vec2& b : other) {
      lo = Vec2{std::min(lo.x, b.x), std::min(lo.y, b.y)};
      hi = Vec2{std::max(hi.x, b.x), std::max(hi.y, b.y)};
    }
    for (const Vec2& a : loop) {
      const double dx = std::max({lo.x - a.x, 0.0, a.x - hi.x}),
                   dy = std::max({lo.y - a.y, 0.0, a.y - hi.y});
      if (dx * dx + dy * dy >= best2) continue;
      for (const Vec2& b : other) {
        const double d2 = (a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y);
        if (d2 < best2) {
          best2 = d2;
          at = b;
        }
      }
    }
  }
  return std::sqrt(best2);
}

}  // namespace

bool Segmenter::Impl::isApproaching(std::size_t self, std::size_t olderSelf, Vec2& towards,
                                    double& closedPx) const {
  Vec2 olderAt{};
  const double now = nearestOther(priorPx[self].points, priorPx, self, towards);
  const double before = nearestOther(olderPx[olderSelf].points, olderPx, olderSelf, olderAt);
  const bool isNearer =
      std::isfinite(now) && std::isfinite(before) && now < before - kApproachMinPx;
  closedPx = isNearer ? before - now : 0.0;
  return isNearer;
}

// A part split off a prior loop that holds other parts' centres too (the torus's section
// parting in two, a vessel's branches): its trend is unknown, but it lies inside what it split
// from. Each radius about the part's centre is capped at the prior loop's (its farthest
// crossing: rays towards the sibling part are not held) plus trendBandMm; nothing holds it
// from below (a part shrinks as it leaves). Without it the new part's boundary is held only
// by trackBandMm and leaks into the shadow under it (torus draw 6: 4.7 mm on the split slice).
bool Segmenter::Impl::splitCapFor(std::span<const Vec2> prior, Vec2 centrePx,
                                  const FramePlane& work, TrendBand& band) {
  loopRadii(prior, centrePx, kRadialRays, priorRadii);
  const double pixelMm = work.pixelMm();
  const double reach = options.trendBandMm / pixelMm;
  const std::size_t n = priorRadii.size();
  band.lowPx.assign(n, 0.5);
  band.highPx.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    if (!(priorRadii[k] > 0.0)) return false;
    band.highPx[k] = priorRadii[k] + reach;
  }
  band.isSet = true;
  band.isCapOnly = true;
  return true;
}

// A part that holds the centroids of two or more prior loops (sections merging: the lying
// torus's two, a vessel's branches joining) has no trend, but it cannot reach further than the
// sections it merged from: each radius about the part's centre is capped at the farthest
// crossing of any of those loops plus trendBandMm; rays that meet none of them (across the gap
// the merge closed) are not held, and nothing holds it from below. Without it the merged
// section's boundary is held only by trackBandMm, and where the bottom echo breaks up under
// one of the sections it took the shadow below (baseband torus, unseen draw 11: 4.65 mm).
bool Segmenter::Impl::mergeCapFor(std::span<const Vec2> loop, Vec2 centrePx, const FramePlane& work,
                                  TrendBand& band) {
  band.isSet = false;
  band.isCapOnly = false;
  if (options.trendBandMm <= 0.0 || priorPx.size() != priorMm.size()) return false;
  const double reach = options.trendBandMm / work.pixelMm();
  std::size_t merged = 0;
  band.highPx.assign(static_cast<std::size_t>(kRadialRays), 0.0);
  for (const Polygon& prior : priorPx) {
    if (prior.points.size() < 3 || !containsPoint(loop, areaCentroid(prior.points))) continue;
    ++merged;
    loopRadii(prior.points, centrePx, kRadialRays, priorRadii);
    for (std::size_t k = 0; k < priorRadii.size(); ++k)
      band.highPx[k] = std::max(band.highPx[k], priorRadii[k]);
  }
  if (merged < 2) return false;
  band.lowPx.assign(band.highPx.size(), 0.5);
  for (double& high : band.highPx)
    high = high > 0.0 ? high + reach : std::numeric_limits<double>::infinity();
  band.isSet = true;
  band.isCapOnly = true;
  return true;
}

void Segmenter::Impl::applyShapePrior(const FramePlane& work) {
  const double pixelMm = work.pixelMm();
  const double reach = options.trendBandMm / pixelMm;
  for (std::size_t i = 0; i < starCount; ++i) {
    std::vector<double>& r = stars[i].radiusPx;
    if (i >= trendBands.size() || !trendBands[i].isSet || trendBands[i].lowPx.size() != r.size())
      continue;
    TrendBand& band = trendBands[i];
    if (band.isCapOnly) {
      for (std::size_t k = 0; k < r.size(); ++k) r[k] = std::min(r[k], band.highPx[k]);
      continue;
    }
    // A section that moves across the image from slice to slice (an oblique vessel, a tilted
    // organ) moves its band: the refined edge's displacement from the band's centre, fitted
    // robustly, soft-thresholded by the band's half width (what the band covers moves
    // nothing, so the fit's noise does not let the prior drift) and limited to trackBandMm.
    // A section that grows or shrinks faster than its trend (a trend read off frames that
    // were too small or too large: a seeded tip, a leak the band then held) widens or narrows
    // its band the same way, by the fit's uniform term: otherwise a wrong trend feeds itself
    // (no capsule, prostate draw 7: Dice 0.48 on the sweep, each frame smaller than the last).
    motionDiff.resize(r.size());
    for (std::size_t k = 0; k < r.size(); ++k)
      motionDiff[k] = r[k] - 0.5 * (band.lowPx[k] + band.highPx[k]);
    double tx = 0.0, ty = 0.0, growth = 0.0;
    fitDisplacement(motionDiff, 2.0 * reach, motionScratch, tx, ty, growth);
    const double limit = options.trackBandMm / pixelMm;
    const double norm = std::hypot(tx, ty);
    const double used = std::min(std::max(0.0, norm - reach), limit);
    tx = norm > 0.0 ? tx * used / norm : 0.0;
    ty = norm > 0.0 ? ty * used / norm : 0.0;
    growth = options.trendFollowsGrowth
                 ? std::copysign(std::min(std::max(0.0, std::abs(growth) - reach), limit), growth)
                 : 0.0;
    const RayDirections& ray = rayDirections();
    for (std::size_t k = 0; k < r.size(); ++k) {
      const double move = growth + tx * ray.cos[k] + ty * ray.sin[k];
      r[k] = std::clamp(r[k], std::max(0.5, band.lowPx[k] + move),
                        std::max(0.5, band.highPx[k] + move));
    }
  }
}

}  // namespace contessa::recon
