// RadialBoundaryFinder: the boundary of a roughly star-shaped target as the best closed path
// through a polar edge map, the radial bas-relief idea of Y. J. Liu et al. (Med. Biol. Eng.
// Comput. 35, 1997: the image minus its copy shifted along the ray from a centre) scored by
// dynamic programming as in polar active-contour / "optimal path" boundary finders.
//
// Method: sample the image along `angles` rays (bilinear, stepPx apart); along each ray the
// edge strength at radius r is polarity * (mean over [r - d, r) - mean over (r, r + d]), from
// prefix sums (d = edgeHalfWidthPx). A path picks one radius per ray with adjacent rays at most
// maxJumpPx apart and maximises the summed strength. The circular constraint is met in two
// passes: an open pass gives a start radius, a second pass starts there and must end within a
// jump of it. Each chosen radius is then re-placed at the nearby maximum of the plain difference
// over half the width (the vertex of the parabola through it and its neighbours), and becomes
// the median of the radii of kMedianRays rays around it. Cost O(angles x radii x (2 jump + 1));
// scratch kept between calls.
#include "recon/segment_radial.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <vector>

#include "recon/detail/bilinear.hpp"

namespace contessa::recon {
namespace {

constexpr float kForbidden = -1e30F;
constexpr float kReachable = -1e29F;  // scores above this came from an admissible path
constexpr int kMaxRadii = 8192;
// The path is scored by the step relative to the local level, (in - out) / (in + out + c): over
// multiplicative speckle a ratio is the edge measure with a constant false-alarm rate (Touzi
// et al., IEEE TGRS 26, 1988), where a plain difference lets the bright texture inside a
// bright target outscore its boundary. The softening c (mid-gray) keeps near-black, noisy
// areas from producing large ratios out of a few gray levels. Measured on the bench: synthetic
// frames 0.959 -> 0.974 mean Dice, HC18 0.915 -> 0.945, usgra 0.596 -> 0.549 (Radial).
constexpr double kRatioSoftening = 128.0;
constexpr double kRatioScale = 256.0;  // keeps scores in gray-level-like units
// How far (in steps) a chosen radius may move to the plain difference's maximum.
constexpr int kRelocateSteps = 3;
// Rays whose radii a path's radius is the median of (odd).
constexpr int kMedianRays = 17;

// Distance from p (inside the box [0, w-1] x [0, h-1]) along the unit vector d to the box.
double rayExit(Vec2 p, Vec2 d, int w, int h) {
  double t = 1e300;
  const double maxX = w - 1, maxY = h - 1;
  if (d.x > 1e-12) t = std::min(t, (maxX - p.x) / d.x);
  if (d.x < -1e-12) t = std::min(t, -p.x / d.x);
  if (d.y > 1e-12) t = std::min(t, (maxY - p.y) / d.y);
  if (d.y < -1e-12) t = std::min(t, -p.y / d.y);
  return std::max(0.0, t);
}

// The angle of (x, y) in turns, [0, 1): atan2 by octant reduction and a minimax polynomial
// (error < 2e-6 rad: 0.0002 px at 100 px), several times faster than std::atan2.
double turnsOf(double x, double y) {
  const double ax = std::abs(x), ay = std::abs(y);
  const double hi = std::max(ax, ay), lo = std::min(ax, ay);
  if (hi <= 0.0) return 0.0;
  const double z = lo / hi, z2 = z * z;
  double a =
      z * (0.99997726 +
           z2 * (-0.33262347 +
                 z2 * (0.19354346 + z2 * (-0.11643287 + z2 * (0.05265332 + z2 * -0.01172120)))));
  if (ay > ax) a = 0.5 * std::numbers::pi - a;
  if (x < 0.0) a = std::numbers::pi - a;
  if (y < 0.0) a = 2.0 * std::numbers::pi - a;
  const double turns = a / (2.0 * std::numbers::pi);
  return turns >= 1.0 ? 0.0 : turns;
}

}  // namespace

void RadialBoundaryFinder::find(std::span<const float> image, int width, int height,
                                int strideFloats, const RadialSearch& search, RadialBoundary& out) {
  const int k = std::clamp(search.angles, 8, 4096);
  const auto nk = static_cast<std::size_t>(k);
  out.radiusPx.assign(nk, 0.0);
  out.meanEdge = 0.0;
  out.isFound = false;
  if (width < 2 || height < 2 || strideFloats < width ||
      image.size() < static_cast<std::size_t>(strideFloats) * static_cast<std::size_t>(height - 1) +
                         static_cast<std::size_t>(width)) {
    return;
  }
  const Vec2 c = search.centrePx;
  if (!(c.x >= 0.0 && c.y >= 0.0 && c.x <= width - 1 && c.y <= height - 1)) return;
  const bool hasBands = search.lowPx.size() >= nk && search.highPx.size() >= nk;
  const double step = std::isfinite(search.stepPx) ? std::max(search.stepPx, 0.05) : 1.0;
  const int d =
      static_cast<int>(std::clamp(std::round(search.edgeHalfWidthPx / step), 1.0, 4096.0));
  const int jump = static_cast<int>(std::clamp(std::round(search.maxJumpPx / step), 0.0, 127.0));
  double lo = search.minRadiusPx, hi = search.maxRadiusPx;
  if (hasBands) {
    lo = *std::min_element(search.lowPx.begin(), search.lowPx.begin() + k);
    hi = *std::max_element(search.highPx.begin(), search.highPx.begin() + k);
  }
  lo = std::max(lo, step);
  hi = std::min(hi, std::hypot(width, height));
  if (!(hi >= lo)) return;
  const int m = std::min(kMaxRadii, static_cast<int>((hi - lo) / step) + 1);
  const auto nm = static_cast<std::size_t>(m);

  // Edge map: rays x radii, for the first polarity tried (the other one is its negation).
  const float firstPolarity = search.polarity < 0.0F ? -1.0F : 1.0F;
  edge_.assign(nk * nm, kForbidden);
  plain_.assign(nk * nm, 0.0F);
  local_.assign(nk * nm, 0.0F);
  profile_.resize(nm + 2 * static_cast<std::size_t>(d));
  prefix_.resize(profile_.size() + 1);
  for (int a = 0; a < k; ++a) {
    const double theta = 2.0 * std::numbers::pi * a / k;
    const Vec2 dir{std::cos(theta), std::sin(theta)};
    const double exit = rayExit(c, dir, width, height);
    const double rayLo = hasBands ? search.lowPx[static_cast<std::size_t>(a)] : lo;
    const double rayHi =
        std::min(hasBands ? search.highPx[static_cast<std::size_t>(a)] : hi, exit - d * step);
    if (rayHi < rayLo) continue;
    prefix_[0] = 0.0;
    for (std::size_t i = 0; i < profile_.size(); ++i) {
      const double r = std::max(0.0, lo + (static_cast<double>(i) - d) * step);
      profile_[i] = detail::sampleBilinear(image, width, height, strideFloats, c.x + r * dir.x,
                                           c.y + r * dir.y);
      prefix_[i + 1] = prefix_[i] + profile_[i];
    }
    float* e = edge_.data() + static_cast<std::size_t>(a) * nm;
    const std::size_t h = static_cast<std::size_t>(std::max(1, d / 2));  // local_'s half width
    const double invH = 1.0 / static_cast<double>(h);
    for (int j = 0; j < m; ++j) {
      const double r = lo + j * step;
      if (r < rayLo || r > rayHi) continue;
      const std::size_t i = static_cast<std::size_t>(j + d);  // profile index of radius r
      const double inner = (prefix_[i] - prefix_[i - static_cast<std::size_t>(d)]) / d;
      const double outer = (prefix_[i + 1 + static_cast<std::size_t>(d)] - prefix_[i + 1]) / d;
      const double rise = firstPolarity * (inner - outer);
      plain_[static_cast<std::size_t>(a) * nm + static_cast<std::size_t>(j)] =
          static_cast<float>(rise);
      const double near = (prefix_[i] - prefix_[i - h]) - (prefix_[i + 1 + h] - prefix_[i + 1]);
      local_[static_cast<std::size_t>(a) * nm + static_cast<std::size_t>(j)] =
          static_cast<float>(firstPolarity * near * invH);
      e[j] = static_cast<float>(kRatioScale * rise / (inner + outer + kRatioSoftening));
    }
  }

  // Dynamic programming over the rays; `start` < 0: open start. Every ray's scores are kept
  // in rows padded by `jump` forbidden entries on both sides, so the forward pass is a fixed
  // window maximum (no branches, no back pointers) and the traceback re-finds each argmax.
  const std::size_t pad = static_cast<std::size_t>(jump), stride = nm + 2 * pad;
  score_.assign(nk * stride, kForbidden);
  path_.resize(nk);
  const auto solve = [&](int start) -> bool {
    float* row0 = score_.data() + pad;
    for (int j = 0; j < m; ++j)
      row0[j] = (start < 0 || j == start) ? edge_[static_cast<std::size_t>(j)] : kForbidden;
    for (int a = 1; a < k; ++a) {
      const float* prev = score_.data() + static_cast<std::size_t>(a - 1) * stride;  // padded
      float* cur = score_.data() + static_cast<std::size_t>(a) * stride + pad;
      const float* e = edge_.data() + static_cast<std::size_t>(a) * nm;
      if (jump ==
          3) {  // the Segmenter's 1.5 px at 0.5 px steps: a fixed window the compiler vectorises
        for (int j = 0; j < m; ++j) {
          const float best =
              std::max(std::max(std::max(prev[j], prev[j + 1]), std::max(prev[j + 2], prev[j + 3])),
                       std::max(std::max(prev[j + 4], prev[j + 5]), prev[j + 6]));
          cur[j] = (e[j] > kReachable && best > kReachable) ? best + e[j] : kForbidden;
        }
      } else {
        for (int j = 0; j < m; ++j) {
          float best = prev[j];
          for (int o = 1; o <= 2 * jump; ++o) best = std::max(best, prev[j + o]);
          cur[j] = (e[j] > kReachable && best > kReachable) ? best + e[j] : kForbidden;
        }
      }
    }
    const float* last = score_.data() + static_cast<std::size_t>(k - 1) * stride + pad;
    int end = -1;
    for (int j = 0; j < m; ++j) {
      if (start >= 0 && std::abs(j - start) > jump) continue;
      if (last[j] > kReachable && (end < 0 || last[j] > last[end])) end = j;
    }
    if (end < 0) return false;
    path_[nk - 1] = end;
    for (int a = k - 1; a > 0; --a) {
      const int j = path_[static_cast<std::size_t>(a)];
      const float* prev = score_.data() + static_cast<std::size_t>(a - 1) * stride + pad;
      int bestQ = std::max(0, j - jump);
      for (int q = bestQ + 1; q <= std::min(m - 1, j + jump); ++q) {
        if (prev[q] > prev[bestQ]) bestQ = q;
      }
      path_[static_cast<std::size_t>(a - 1)] = bestQ;
    }
    return true;
  };
  // One polarity: the closed path, its mean step and refined radii into `out` when it beats
  // what `out` holds.
  const auto run = [&](float sign) {
    if (!solve(-1)) return;
    if (std::abs(path_[nk - 1] - path_[0]) > jump && !solve(path_[0]))
      return;  // open path did not close
    double sum = 0.0;
    for (int a = 0; a < k; ++a) {
      sum += sign * plain_[static_cast<std::size_t>(a) * nm +
                           static_cast<std::size_t>(path_[static_cast<std::size_t>(a)])];
    }
    const double mean = sum / k;
    if (out.isFound && mean <= out.meanEdge) return;
    // Where on the ray: the ratio that chose the path peaks on the dark side of a blurred step
    // (its denominator grows towards the bright side), so each radius is re-placed at the
    // maximum of the plain difference of the two means over half the edge width (symmetric
    // about a symmetric step, and less pulled by a thin bright rim beyond the edge) within
    // kRelocateSteps of the path, refined by the vertex of the parabola through it. On a
    // sharp disc this moved the boundary from 0.17 to 0.03 mm inside the truth.
    for (int a = 0; a < k; ++a) {
      const float* e = edge_.data() + static_cast<std::size_t>(a) * nm;
      const float* p = local_.data() + static_cast<std::size_t>(a) * nm;
      const int j0 = path_[static_cast<std::size_t>(a)];
      int j = j0;
      for (int q = std::max(0, j0 - kRelocateSteps); q <= std::min(m - 1, j0 + kRelocateSteps);
           ++q) {
        if (e[q] > kReachable && sign * p[q] > sign * p[j]) j = q;
      }
      double offset = 0.0;
      if (j > 0 && j + 1 < m && e[j - 1] > kReachable && e[j + 1] > kReachable) {
        const double curvature = sign * (p[j - 1] - 2.0 * p[j] + p[j + 1]);
        if (curvature < 0.0)
          offset = std::clamp(0.5 * sign * (p[j - 1] - p[j + 1]) / curvature, -0.5, 0.5);
      }
      out.radiusPx[static_cast<std::size_t>(a)] = lo + (j + offset) * step;
    }
    // A boundary notch narrower than about kMedianRays / 2 rays (a speckle cluster the path
    // dipped into, a shadow's edge) is not anatomy: each radius becomes the median of the
    // kMedianRays around it. Measured on the phantom sweeps: prostate Hausdorff 4.1 -> 2.2 mm.
    median_.assign(out.radiusPx.begin(), out.radiusPx.begin() + k);
    const int half = kMedianRays / 2;
    for (int a = 0; a < k && k > kMedianRays; ++a) {
      window_.clear();
      for (int q = -half; q <= half; ++q)
        window_.push_back(median_[static_cast<std::size_t>((a + q + k) % k)]);
      std::nth_element(window_.begin(), window_.begin() + half, window_.end());
      out.radiusPx[static_cast<std::size_t>(a)] = window_[static_cast<std::size_t>(half)];
    }
    out.meanEdge = mean;
    out.polarity = sign * firstPolarity;
    out.isFound = true;
  };
  run(1.0F);
  if (search.polarity == 0.0F) {
    for (float& e : edge_) e = e > kReachable ? -e : e;
    run(-1.0F);
  }
}

void loopRadii(std::span<const Vec2> loopPx, Vec2 centrePx, int angles, std::vector<double>& out) {
  const auto nk = static_cast<std::size_t>(std::max(angles, 0));
  out.assign(nk, 0.0);
  const std::size_t n = loopPx.size();
  if (n < 3 || nk == 0) return;
  const double perRadian = static_cast<double>(nk) / (2.0 * std::numbers::pi);
  // Each edge meets only the rays within the angle it spans as seen from the centre.
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 p = loopPx[i] - centrePx, q = loopPx[(i + 1) % n] - centrePx;
    const Vec2 e = q - p;
    double a0 = std::atan2(p.y, p.x), span = std::atan2(q.y, q.x) - a0;
    if (span > std::numbers::pi) span -= 2.0 * std::numbers::pi;
    if (span < -std::numbers::pi) span += 2.0 * std::numbers::pi;
    if (span < 0.0) {
      a0 += span;
      span = -span;
    }
    const double k0 = std::ceil(a0 * perRadian - 1e-9),
                 k1 = std::floor((a0 + span) * perRadian + 1e-9);
    for (double kk = k0; kk <= k1; kk += 1.0) {
      const double theta = kk / perRadian;
      const Vec2 dir{std::cos(theta), std::sin(theta)};
      // Ray t dir against segment p + s e, s in [0, 1].
      const double den = cross(dir, e);
      if (std::abs(den) < 1e-12) continue;
      const double t = cross(p, e) / den;
      const double sp = cross(p, dir) / den;
      if (t <= 0.0 || sp < -1e-9 || sp > 1.0 + 1e-9) continue;
      const auto k =
          static_cast<std::size_t>(static_cast<long long>(kk) % static_cast<long long>(nk) +
                                   static_cast<long long>(nk)) %
          nk;
      out[k] = std::max(out[k], t);
    }
  }
}

void starField(std::span<const StarRegion> regions, int width, int height,
               std::vector<float>& field, double reachPx) {
  const int pw = std::max(width, 0) + 2, ph = std::max(height, 0) + 2;
  reachPx = std::clamp(reachPx, 1.0, 1e6);
  field.assign(static_cast<std::size_t>(pw) * static_cast<std::size_t>(ph),
               static_cast<float>(-reachPx - 1.0));
  for (const StarRegion& region : regions) {
    const std::size_t nk = region.radiusPx.size();
    if (nk < 3) continue;
    const double rMax =
        *std::max_element(region.radiusPx.begin(), region.radiusPx.end()) + reachPx + 1.0;
    const Vec2 c = region.centrePx;
    const int u0 = std::max(0, static_cast<int>(std::floor(c.x - rMax)));
    const int u1 = std::min(width - 1, static_cast<int>(std::ceil(c.x + rMax)));
    const int v0 = std::max(0, static_cast<int>(std::floor(c.y - rMax)));
    const int v1 = std::min(height - 1, static_cast<int>(std::ceil(c.y + rMax)));
    // Well inside the smallest radius the exact value does not matter (no loop passes there):
    // rMin - dist, a positive lower bound, saves the angle.
    const double rMin = *std::min_element(region.radiusPx.begin(), region.radiusPx.end()) - 2.0;
    const double perTurn = static_cast<double>(nk);
    for (int v = v0; v <= v1; ++v) {
      float* row =
          field.data() + static_cast<std::size_t>(v + 1) * static_cast<std::size_t>(pw) + 1;
      const double dy = v - c.y;
      for (int u = u0; u <= u1; ++u) {
        const double dx = u - c.x;
        const double dist = std::sqrt(dx * dx + dy * dy);
        if (dist > rMax) continue;
        if (dist < rMin) {
          row[u] = std::max(row[u], static_cast<float>(rMin - dist));
          continue;
        }
        double t = turnsOf(dx, dy) * perTurn;
        const auto k0 = static_cast<std::size_t>(t) % nk;
        const double f = t - std::floor(t);
        const double r = (1.0 - f) * region.radiusPx[k0] + f * region.radiusPx[(k0 + 1) % nk];
        row[u] = std::max(row[u], static_cast<float>(r - dist));
      }
    }
  }
}

}  // namespace contessa::recon
