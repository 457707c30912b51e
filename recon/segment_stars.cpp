// Segmenter, the parts found with radial stars (see segment.cpp for the whole method): the
// Region stage (threshold region within the band of the prior and the stars, parts decided,
// each part's boundary refined), and the star searches — the seed's, the tracked parts'
// within the band, the free re-search from a part's centroid, the refinement of each part.
#include "recon/detail/segment_impl.hpp"

#include <limits>
#include <numbers>

namespace contessa::recon {
using namespace segment_detail;

bool Segmenter::Impl::regionFrame(const FramePlane& work, bool isFirst) {
  const cv::Rect r = roi;
  const double pixelMm = work.pixelMm();
  // Statistics inside the prior and in a ring around it (past a 2-pixel guard), within the
  // band the boundary may move in.
  rasterizeContours(priorMm, work.pose, smooth.cols, smooth.rows, priorMask);
  const cv::Mat prior = cv::Mat(smooth.rows, smooth.cols, CV_8U, priorMask.pixels.data())(r);
  const int bandRadius = std::max(1, radiusPx(options.trackBandMm, pixelMm));
  cv::dilate(prior, band8(r), bandDisc.of(bandRadius), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT,
             cv::Scalar(0));
  cv::dilate(prior, guard8(r), guardDisc.of(2), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT,
             cv::Scalar(0));
  double sumIn = 0.0, sumIn2 = 0.0, nIn = 0.0, sumOut = 0.0, sumOut2 = 0.0, nOut = 0.0;
  for (int v = 0; v < r.height; ++v) {
    const std::uint8_t* pr = prior.ptr<std::uint8_t>(v);
    const std::uint8_t* guard = guard8.ptr<std::uint8_t>(r.y + v) + r.x;
    const std::uint8_t* bd = band8.ptr<std::uint8_t>(r.y + v) + r.x;
    const float* sm = smooth.ptr<float>(r.y + v) + r.x;
    for (int u = 0; u < r.width; ++u) {
      if (pr[u] != 0) {
        sumIn += sm[u];
        sumIn2 += static_cast<double>(sm[u]) * sm[u];
        nIn += 1.0;
      } else if (guard[u] == 0 && bd[u] != 0) {
        sumOut += sm[u];
        sumOut2 += static_cast<double>(sm[u]) * sm[u];
        nOut += 1.0;
      }
    }
  }
  if (nIn <= 0.0) return false;  // the prior left the frame
  const double mIn = sumIn / nIn, mOut = nOut > 0.0 ? sumOut / nOut : mIn;
  if (isFirst) {
    contrast = std::abs(mIn - mOut);
    if (contrast < options.minContrast) return false;
    side = mIn > mOut ? 1.0F : -1.0F;
    threshold = 0.5 * (mIn + mOut);
    // Speckle is multiplicative: the brighter side is the noisier one, and both must be clean.
    const double noiseIn = std::sqrt(std::max(0.0, sumIn2 / nIn - mIn * mIn));
    const double noiseOut =
        nOut > 0.0 ? std::sqrt(std::max(0.0, sumOut2 / nOut - mOut * mOut)) : 0.0;
    adaptSmoothing(std::max(noiseIn, noiseOut));
  } else if (side * (mIn - mOut) >= options.minContrast) {
    const double rate = options.thresholdAdaptRate;
    threshold += rate * (0.5 * (mIn + mOut) - threshold);
    contrast += rate * (std::abs(mIn - mOut) - contrast);
  }

  // The envelope: within edgeWidthMm of a part's star (the strongest radial edges bound the
  // region, so it cannot follow a thin septum into a neighbour), or within the band of a
  // part that has no star.
  const float envelopeMargin = static_cast<float>(std::max(1.0, options.edgeWidthMm / pixelMm));
  starField(std::span<const StarRegion>(stars.data(), starCount), smooth.cols, smooth.rows,
            envelope, envelopeMargin + 1.0);
  const bool hasStarless = !starlessParts.empty();
  if (hasStarless) {
    starlessMm.resize(starlessParts.size());
    for (std::size_t i = 0; i < starlessParts.size(); ++i)
      starlessMm[i] = priorMm[starlessParts[i]];
    rasterizeContours(starlessMm, work.pose, smooth.cols, smooth.rows, starlessMask);
    const cv::Mat m(smooth.rows, smooth.cols, CV_8U, starlessMask.pixels.data());
    cv::Mat view = m(r);
    cv::dilate(view, temp8(r), bandDisc.of(bandRadius), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT,
               cv::Scalar(0));
    temp8(r).copyTo(view);
  }
  // The candidate mask: the target's side of T, within the band and the envelope.
  const float t = static_cast<float>(threshold);
  const std::size_t pw = static_cast<std::size_t>(smooth.cols) + 2;
  // Bridges: where parts come within twice trackBandMm of each other, the gap between their
  // stars (a closing of their union by a disc of that radius) joins the envelope, so parts
  // that merge (the pixels between them cross T) become one component.
  const bool hasBridge = starCount >= 2;
  if (hasBridge) {
    for (int v = 0; v < r.height; ++v) {
      const float* env = envelope.data() + static_cast<std::size_t>(r.y + v + 1) * pw +
                         static_cast<std::size_t>(r.x + 1);
      std::uint8_t* b = bridge8.ptr<std::uint8_t>(r.y + v) + r.x;
      for (int u = 0; u < r.width; ++u) b[u] = env[u] > 0.0F ? 255 : 0;
    }
    morph(bridge8(r), cv::MORPH_CLOSE, bandRadius, bridgeDisc);
  }
  // Joins: parts whose gap reads as target (mergeGapShare), closed wider, in band and envelope.
  const bool hasJoin = hasBridge && options.mergeGapShare > 0.0 && joinParts(r, bandRadius);
  for (int v = 0; v < r.height; ++v) {
    const float* s = smooth.ptr<float>(r.y + v) + r.x;
    const std::uint8_t* bd = band8.ptr<std::uint8_t>(r.y + v) + r.x;
    std::uint8_t* c = candidate.ptr<std::uint8_t>(r.y + v) + r.x;
    const float* env = envelope.data() + static_cast<std::size_t>(r.y + v + 1) * pw +
                       static_cast<std::size_t>(r.x + 1);
    const std::uint8_t* sl = hasStarless ? starlessMask.pixels.data() +
                                               static_cast<std::size_t>(r.y + v) * (pw - 2) +
                                               static_cast<std::size_t>(r.x)
                                         : nullptr;
    const std::uint8_t* br = hasBridge ? bridge8.ptr<std::uint8_t>(r.y + v) + r.x : nullptr;
    const std::uint8_t* jn = hasJoin ? join8.ptr<std::uint8_t>(r.y + v) + r.x : nullptr;
    for (int u = 0; u < r.width; ++u) {
      const bool isJoin = jn != nullptr && jn[u] != 0;
      const bool isInEnvelope = isJoin || env[u] > -envelopeMargin ||
                                (sl != nullptr && sl[u] != 0) || (br != nullptr && br[u] != 0);
      c[u] = side * (s[u] - t) > 0.0F && (bd[u] != 0 || isJoin) && isInEnvelope ? 255 : 0;
    }
  }

  // Opening, components, selection, closing, holes.
  cv::Mat cand = candidate(r), sel = selected(r), lab = labels(r);
  morph(cand, cv::MORPH_OPEN, radiusPx(options.openingRadiusMm, pixelMm), openDisc);
  const int n = cv::connectedComponentsWithStats(cand, lab, stats, centroids, 4, CV_32S);
  labelHits.assign(static_cast<std::size_t>(n), 0);
  labelKeep.assign(static_cast<std::size_t>(n), 0);
  // Components lying at least minPriorOverlap inside the prior, and on average at least
  // kMinDepth x contrast past the threshold (a speckle pocket barely crosses it; the target's
  // inside lies contrast / 2 past it), continue the target.
  labelDepth.assign(static_cast<std::size_t>(n), 0.0);
  // A seeded frame (not yet tracking; segmentWithPrior tracks) keeps only the seed's components.
  const bool isSeeded = phase != Phase::Tracking;
  if (isSeeded) markSeededComponents(n);
  for (int v = 0; v < r.height; ++v) {
    const int* l = lab.ptr<int>(v);
    const std::uint8_t* p = prior.ptr<std::uint8_t>(v);
    const float* sm = smooth.ptr<float>(r.y + v) + r.x;
    for (int u = 0; u < r.width; ++u) {
      const auto k = static_cast<std::size_t>(l[u]);
      labelHits[k] += p[u] != 0 ? 1 : 0;
      labelDepth[k] += side * (sm[u] - t);
    }
  }
  bool isAny = false;
  for (int i = 1; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (labelHits[k] > 0 && labelHits[k] >= options.minPriorOverlap * area &&
        labelDepth[k] >= kMinDepth * contrast * area && (!isSeeded || labelAtSeed[k] != 0)) {
      labelKeep[k] = 1;
      isAny = true;
    }
  }
  if (!isAny) return false;
  if (options.dropShadows)
    dropShadowComponents(n, kShadowGapMm / work.rowMm);  // rows run along the beam
  for (int v = 0; v < r.height; ++v) {
    const int* l = lab.ptr<int>(v);
    std::uint8_t* s = sel.ptr<std::uint8_t>(v);
    for (int u = 0; u < r.width; ++u)
      s[u] = labelKeep[static_cast<std::size_t>(l[u])] != 0 ? 255 : 0;
  }
  morph(sel, cv::MORPH_CLOSE, radiusPx(options.closingRadiusMm, pixelMm), closeDisc);
  if (options.fillHoles) fillHoles();
  // The region decides which parts there are; each part's boundary is then the strongest
  // radial edge within refineBandMm of the region's (a threshold crossing sits inside the
  // true edge where a bright interface blurs into the target).
  if (options.fillHoles && options.refineBandMm > 0.0 && refineStars(work, sel, !isFirst)) {
    shiftStars(work, side);
    applyShapePrior(work);
    starField(std::span<const StarRegion>(stars.data(), starCount), smooth.cols, smooth.rows,
              field);
    // The result's extra shift towards the bright side (the field is r - distance, in px).
    // A dark target whose speckle is cut at gray 0 (low gain) has a brighter mean than its
    // log-compressed speckle would give, which lifts the threshold and undoes the bias the
    // shift is for: the shift fades out as the floor's share inside rises from 5% to 25%.
    if (speckleMm > 0.0) {
      const double fade = side < 0.0F ? std::clamp((kFloorShareNoBias - floorShare()) /
                                                       (kFloorShareNoBias - kFloorShareFull),
                                                   0.0, 1.0)
                                      : 1.0;
      reportShiftPx = -side * fade * options.reportShiftPerSpeckle * speckleMm / pixelMm;
    }
    return true;
  }

  // The level image: F = side * (I - T), its sign forced to the selection.
  for (int v = r.y; v < r.y + r.height; ++v) {
    float* s = smooth.ptr<float>(v);
    for (int u = r.x; u < r.x + r.width; ++u) s[u] = side * (s[u] - t);
  }
  buildField(smooth);
  smoothField(0.5 * contrast);
  return true;
}

namespace {

// Whether q (work px) lies inside `star` (its radius interpolated between rays).
bool isInsideStar(const StarRegion& star, Vec2 q) {
  const std::size_t nk = star.radiusPx.size();
  if (nk < 3) return false;
  const Vec2 d = q - star.centrePx;
  double t = std::atan2(d.y, d.x) / (2.0 * std::numbers::pi);
  if (t < 0.0) t += 1.0;
  t *= static_cast<double>(nk);
  const auto k0 = static_cast<std::size_t>(t) % nk;
  const double f = t - std::floor(t);
  return length(d) < (1.0 - f) * star.radiusPx[k0] + f * star.radiusPx[(k0 + 1) % nk];
}

}  // namespace

// The joins of regionFrame. Each pair of stars is judged on the segment between their
// centres, sampled every 0.5 px on three lines 1 px apart: the samples outside both stars
// (the envelope's field <= 0) that read as target must be mergeGapShare of them. A joined
// pair's closing is taken on a canvas of its own, a radius + 1 px past both stars' bounding
// box, so neither the roi's border nor stale pixels outside it enter it (a closing by a disc
// lies within the convex hull, and every disc the erosion reads about a pixel of the box lies
// on the canvas); the canvas is cut to 2 radii + 1 px around the roi, which bounds its size
// by the roi's whatever the stars' radii. Cost: O(distance) a pair, and O(canvas x disc)
// for a joined one (merge frames only).
bool Segmenter::Impl::joinParts(const cv::Rect& r, int bandRadius) {
  const int radius =
      std::min(kMaxMorphRadiusPx, static_cast<int>(std::lround(kJoinBands * bandRadius)));
  const std::size_t pw = static_cast<std::size_t>(smooth.cols) + 2;
  bool isAny = false;
  for (std::size_t i = 0; i < starCount; ++i) {
    for (std::size_t j = i + 1; j < starCount; ++j) {
      const Vec2 a = stars[i].centrePx, d = stars[j].centrePx - a;
      const double len = length(d);
      if (!(len > 1.0 && std::isfinite(len))) continue;
      const Vec2 across{-d.y / len, d.x / len};
      int count = 0, hits = 0;
      for (double s = 0.0; s <= len; s += 0.5) {
        for (const double o : {-1.0, 0.0, 1.0}) {
          const cv::Point q = nearestPixel(a + d * (s / len) + across * o);
          if (!r.contains(q)) continue;
          if (envelope[static_cast<std::size_t>(q.y + 1) * pw + static_cast<std::size_t>(q.x + 1)] >
              0.0F)
            continue;
          ++count;
          hits += readsAsTarget(Vec2{static_cast<double>(q.x), static_cast<double>(q.y)}) ? 1 : 0;
        }
      }
      if (count < kMinJoinSamples || hits < options.mergeGapShare * count) continue;
      const StarRegion* pair[2] = {&stars[i], &stars[j]};
      if (stars[i].radiusPx.empty() || stars[j].radiusPx.empty()) continue;
      double x0 = std::numeric_limits<double>::max(), y0 = x0, x1 = -x0, y1 = -x0;
      for (const StarRegion* st : pair) {
        const double reach = *std::max_element(st->radiusPx.begin(), st->radiusPx.end()) + 1.0;
        x0 = std::min(x0, st->centrePx.x - reach);
        y0 = std::min(y0, st->centrePx.y - reach);
        x1 = std::max(x1, st->centrePx.x + reach);
        y1 = std::max(y1, st->centrePx.y + reach);
      }
      // The canvas: the pair's box plus a radius, within 2 radii + 1 px of the roi (a closing
      // inside the roi reads no star pixel farther out).
      const int margin = radius + 1, reach = 2 * radius + 1;
      const cv::Rect box(static_cast<int>(std::floor(x0)) - margin,
                         static_cast<int>(std::floor(y0)) - margin,
                         static_cast<int>(std::ceil(x1 - x0)) + 2 * margin + 2,
                         static_cast<int>(std::ceil(y1 - y0)) + 2 * margin + 2);
      const cv::Rect canvas =
          box & cv::Rect(r.x - reach, r.y - reach, r.width + 2 * reach, r.height + 2 * reach);
      if (canvas.area() <= 0) continue;
      const int cu = canvas.x, cv0 = canvas.y, cw = canvas.width, ch = canvas.height;
      pairCanvas.create(ch, cw, CV_8U);
      for (int v = 0; v < ch; ++v) {
        std::uint8_t* p = pairCanvas.ptr<std::uint8_t>(v);
        for (int u = 0; u < cw; ++u) {
          const Vec2 q{static_cast<double>(u + cu), static_cast<double>(v + cv0)};
          p[u] = isInsideStar(*pair[0], q) || isInsideStar(*pair[1], q) ? 255 : 0;
        }
      }
      cv::morphologyEx(pairCanvas, pairClosed, cv::MORPH_CLOSE, joinDisc.of(radius),
                       cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
      if (!isAny) join8(r).setTo(0);
      isAny = true;
      const cv::Rect inRoi = cv::Rect(cu, cv0, cw, ch) & r;
      if (inRoi.area() > 0) {
        cv::Mat dst = join8(inRoi);
        cv::bitwise_or(dst, pairClosed(inRoi - cv::Point(cu, cv0)), dst);
      }
    }
  }
  return isAny;
}

RadialSearch Segmenter::Impl::radialSearch(const FramePlane& work) const {
  const double pixelMm = work.pixelMm();
  RadialSearch search;
  search.angles = kRadialRays;
  search.stepPx = 0.5;
  search.edgeHalfWidthPx = std::max(1.0, options.edgeWidthMm / pixelMm);
  search.maxJumpPx = 1.5;
  return search;
}

// The strongest closed radial-edge path around the seed, both polarities tried (a dark cyst,
// a bright rim): stars = {it}, side = its polarity. False when its edge is under minContrast.
bool Segmenter::Impl::seedStar(const FramePlane& work, Vec2 seedWork) {
  const int w = smooth.cols, h = smooth.rows;
  const double pixelMm = work.pixelMm();
  const std::span<const float> image(smooth.ptr<float>(0),
                                     static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  RadialSearch search = radialSearch(work);
  search.centrePx = seedWork;
  search.minRadiusPx = std::max(1.0, options.seedRadiusMm / pixelMm);
  search.maxRadiusPx = options.maxRadiusMm / pixelMm;
  search.polarity = 0.0F;  // both: a dark cyst, a bright rim
  radialFinder.find(image, w, h, w, search, radialBoundary);
  // A path that hugs the seed's disc says the target may be thinner than the disc (a section
  // at an organ's tip): the search is repeated from a disc half as wide, and its path kept
  // when its step is at least as strong. Large targets keep the wide disc (inner structures
  // of a fetal head outscore its skull from a 1 mm disc).
  if (radialBoundary.isFound && search.minRadiusPx >= 2.0) {
    const double innermost =
        *std::min_element(radialBoundary.radiusPx.begin(), radialBoundary.radiusPx.end());
    if (innermost <= search.minRadiusPx + 1.0) {
      RadialSearch narrower = search;
      narrower.minRadiusPx = std::max(1.0, 0.5 * search.minRadiusPx);
      radialFinder.find(image, w, h, w, narrower, narrowBoundary);
      if (narrowBoundary.isFound && narrowBoundary.meanEdge >= radialBoundary.meanEdge) {
        std::swap(radialBoundary, narrowBoundary);
      }
    }
  }
  clearStars();
  if (!radialBoundary.isFound) return false;
  side = edgePolarity = radialBoundary.polarity;
  // The beam runs down the rows: the acoustic shadow under a small target is a column as
  // dark as a hypoechoic target, and a star that takes it reaches far further down than up.
  // When the star reaches less than kSmallSeedDiscs seed radii above the seed (a tip), a ray
  // pointing down (sin > 0: rows grow with depth) reaches at most maxSeedDepthRatio times as
  // far as its mirror image pointing up.
  if (options.maxSeedDepthRatio > 0.0) {
    std::vector<double>& radius = radialBoundary.radiusPx;
    const std::size_t n = radius.size();
    double upReach = 0.0;  // px above the seed
    for (std::size_t k = n / 2 + 1; k < n; ++k) {
      upReach =
          std::max(upReach, -radius[k] * std::sin(2.0 * std::numbers::pi * static_cast<double>(k) /
                                                  static_cast<double>(n)));
    }
    if (upReach < kSmallSeedDiscs * options.seedRadiusMm / pixelMm) {
      for (std::size_t k = 1; 2 * k < n; ++k) {
        // Ray k points at 2 pi k / n, down the image for k < n / 2; n - k is its mirror.
        radius[k] = std::min(radius[k], options.maxSeedDepthRatio * radius[n - k]);
      }
    }
  }
  addStar(seedWork);
  const double bestEdge = radialBoundary.meanEdge;
  contrast = bestEdge;
  seedEdge = bestEdge;
  return bestEdge >= options.minContrast;
}

// Tracking: each outer prior loop is a part, whose star is searched within trackBandMm of its
// radii around its centroid. A part whose path's mean step is under minContrast has ended,
// unless (Region) its centroid reads as background, where it has split around the centroid,
// or no closed path fits its band while its inside reads as target; those, and one not
// star-shaped about its centroid, go to starlessParts (Region bounds them by the band alone;
// Radial ends them).
void Segmenter::Impl::trackStars(const FramePlane& work) {
  const int w = smooth.cols, h = smooth.rows;
  const double pixelMm = work.pixelMm();
  const std::span<const float> image(smooth.ptr<float>(0),
                                     static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  const double bandPx = std::max(1.0, options.trackBandMm / pixelMm);
  RadialSearch search = radialSearch(work);
  search.polarity = edgePolarity;
  clearStars();
  starlessParts.clear();
  for (std::size_t i = 0; i < priorPx.size(); ++i) {
    const std::vector<Vec2>& loop = priorPx[i].points;
    int depth = 0;  // loops around this one: odd = a hole
    for (std::size_t j = 0; j < priorPx.size(); ++j) {
      if (j != i && containsPoint(priorPx[j].points, loop.front())) ++depth;
    }
    if (depth % 2 == 1) continue;
    const Vec2 centre = areaCentroid(loop);
    if (!containsPoint(loop, centre) ||
        !roi.contains(cv::Point(static_cast<int>(centre.x), static_cast<int>(centre.y)))) {
      starlessParts.push_back(i);
      continue;
    }
    searchAroundLoop(loop, centre, bandPx, image, search);
    // A tracked edge is judged against the one that was seeded (smoothing and the band make
    // it read lower than the free search did), with minContrast / 4 as the floor.
    if (radialBoundary.isFound &&
        radialBoundary.meanEdge >=
            std::max(0.25 * options.minContrast, kTrackedEdgeFraction * seedEdge)) {
      addStar(centre);
    } else if (options.boundary == SegmentOptions::Boundary::Region &&
               (!readsAsTarget(centre) || !radialBoundary.isFound) &&
               targetShare(loop, centre) >= kMinSplitTargetShare) {
      // No edge around a centroid that lies on the background's side of T while much of the
      // loop's inside still reads as target: the part has split around it (a torus's section
      // parting in two), not ended. The band alone bounds it; refineStars gives each new
      // part a star about its own centroid. The same where no closed path fits the band at
      // all (a loop far from star-shaped about its centroid, as one half of a section that
      // split came out: the bands of neighbouring rays leave no step between them) while its
      // inside reads as target: the part is there, its prior's shape is not (measured: the
      // speckle-only torus at -6 dB, draw 5, lost one of its two parts for the rest of the
      // sweep, Dice 0.64 -> 0.92).
      starlessParts.push_back(i);
    }
  }
}

// Region tracking: each outer prior loop whose centroid lies inside it is sought again from
// that centroid (free radial search of the seed's polarity, out to twice the loop's largest
// radius plus the band); parts whose edge falls under minContrast / 4 have ended.
bool Segmenter::Impl::reseedStars(const FramePlane& work) {
  const int w = smooth.cols, h = smooth.rows;
  const double pixelMm = work.pixelMm();
  const std::span<const float> image(smooth.ptr<float>(0),
                                     static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  RadialSearch search = radialSearch(work);
  search.polarity = edgePolarity;
  clearStars();
  for (std::size_t i = 0; i < priorPx.size(); ++i) {
    const std::vector<Vec2>& loop = priorPx[i].points;
    int depth = 0;
    for (std::size_t j = 0; j < priorPx.size(); ++j) {
      if (j != i && containsPoint(priorPx[j].points, loop.front())) ++depth;
    }
    if (depth % 2 == 1) continue;
    const Vec2 centre = areaCentroid(loop);
    if (!containsPoint(loop, centre) || centre.x < 0 || centre.y < 0 || centre.x > w - 1 ||
        centre.y > h - 1)
      continue;
    double reach = 0.0;
    for (const Vec2& q : loop) reach = std::max(reach, length(q - centre));
    search.centrePx = centre;
    search.minRadiusPx = std::max(1.0, std::min(options.seedRadiusMm / pixelMm, 0.5 * reach));
    search.maxRadiusPx =
        std::min(options.maxRadiusMm / pixelMm, 2.0 * reach + options.trackBandMm / pixelMm);
    radialFinder.find(image, w, h, w, search, radialBoundary);
    if (radialBoundary.isFound &&
        radialBoundary.meanEdge >=
            std::max(0.25 * options.minContrast, kReseedEdgeFraction * seedEdge)) {
      addStar(centre);
    }
  }
  return starCount > 0;
}

// Stars around every selected part (see regionFrame); false (nothing changed that matters)
// when a part is not star-shaped around its centroid or shows no edge.
bool Segmenter::Impl::refineStars(const FramePlane& work, const cv::Mat& selection,
                                  bool isTracking) {
  const int w = smooth.cols, h = smooth.rows;
  const double pixelMm = work.pixelMm();
  cv::Mat copy = selection.clone();
  std::vector<std::vector<cv::Point>> parts;
  cv::findContours(copy, parts, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE, cv::Point(roi.x, roi.y));
  // The parts are decided on `smooth` (its sigma widened against speckle); where each boundary
  // lies is read off `fine`, the median image at the base sigma only: a wide Gaussian drags
  // the strongest edge of a thin bright rim (a capsule) inwards.
  const cv::Mat& level = sigma > options.smoothSigmaPx ? fine : smooth;
  const std::span<const float> image(level.ptr<float>(0),
                                     static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  RadialSearch search = radialSearch(work);
  search.polarity = side;
  const double bandPx = std::max(1.0, options.refineBandMm / pixelMm);
  clearStars();
  partEdges.clear();
  partAreas.clear();
  std::vector<Vec2> loop;
  // Specks beside the target (a tenth of the largest part or less) are dropped, not refined.
  double largest = 0.0;
  for (const std::vector<cv::Point>& part : parts)
    largest = std::max(largest, std::abs(cv::contourArea(part)));
  const auto isRefined = [&](const std::vector<cv::Point>& part) {
    const double area = std::abs(cv::contourArea(part));
    return area * pixelMm * pixelMm >= options.minAreaMm2 && area >= kMinPartFraction * largest;
  };
  const auto toLoop = [&](const std::vector<cv::Point>& part) {
    loop.clear();
    for (const cv::Point& q : part) loop.push_back(Vec2{q.x + 0.5, q.y + 0.5});
  };
  partCentres.clear();
  for (const std::vector<cv::Point>& part : parts) {
    if (!isRefined(part)) continue;
    toLoop(part);
    partCentres.push_back(areaCentroid(loop));
  }
  std::size_t refined = 0;  // index into partCentres
  for (const std::vector<cv::Point>& part : parts) {
    if (!isRefined(part)) continue;
    toLoop(part);
    const Vec2 centre = partCentres[refined++];
    if (!containsPoint(loop, centre)) return false;
    if (trendBands.size() <= starCount) trendBands.resize(starCount + 1);
    TrendBand& trend = trendBands[starCount];
    trend.isSet = false;  // a band is this frame's or none (not the last frame's)
    const bool isHeld =
        isTracking && (trendBandFor(centre, partCentres, work, trend) ||
                       (options.capMergedParts && mergeCapFor(loop, centre, work, trend)));
    searchAroundLoop(loop, centre, bandPx, image, search, isHeld ? &trend : nullptr);
    if (!radialBoundary.isFound) return false;
    addStar(centre);
    partEdges.push_back(radialBoundary.meanEdge);
    partAreas.push_back(std::abs(cv::contourArea(part)));
  }
  // A smaller part whose boundary shows less than kMinPartEdgeFraction of the largest part's
  // step is a dark patch beside the target (a shadow, a speckle pocket), not a branch of it.
  // The largest part is the reference (a speck's strong rim must not outrank the target).
  std::size_t main = 0;
  for (std::size_t i = 1; i < starCount; ++i) {
    if (partAreas[i] > partAreas[main]) main = i;
  }
  const double reference = starCount > 0 ? partEdges[main] : 0.0;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < starCount; ++i) {
    if (i != main && partEdges[i] < kMinPartEdgeFraction * reference) continue;
    if (kept != i) {
      std::swap(stars[kept], stars[i]);
      std::swap(trendBands[kept], trendBands[i]);
    }
    ++kept;
  }
  starCount = kept;
  return starCount > 0;
}

double Segmenter::Impl::floorShare() const {
  if (frame8.pixels == nullptr) return 0.0;
  int hits = 0, count = 0;
  for (std::size_t i = 0; i < starCount; ++i) {
    const StarRegion& star = stars[i];
    const std::size_t nk = star.radiusPx.size();
    for (std::size_t k = 0; k < nk; k += 4) {
      const double theta =
          2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(nk);
      for (const double t : {0.3, 0.55, 0.8}) {
        const Vec2 p =
            star.centrePx + Vec2{std::cos(theta), std::sin(theta)} * (t * star.radiusPx[k]);
        const Vec2 q = frameGrid.framePixelOf(p);
        const auto col = static_cast<int>(std::lround(q.x));
        const auto row = static_cast<int>(std::lround(q.y));
        if (col < 0 || row < 0 || col >= frame8.width || row >= frame8.height) continue;
        ++count;
        hits += frame8.at(col, row) <= kFloorGray ? 1 : 0;
      }
    }
  }
  return count > 0 ? static_cast<double>(hits) / count : 0.0;
}

// The work pixel nearest p, and whether it lies where reduceSpeckle wrote this frame.
cv::Point Segmenter::Impl::nearestPixel(Vec2 p) {
  return {static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))};
}

bool Segmenter::Impl::readsAsTarget(Vec2 p) const {
  const cv::Point q = nearestPixel(p);
  return side * (smooth.at<float>(q.y, q.x) - static_cast<float>(threshold)) > 0.0F;
}

// The share of points half and four fifths of the way from `centre` to the vertices of
// `loop` (work pixels; about 64 vertices) that read on the target's side of T in `smooth`,
// among those inside smoothedRect; 0 when none is.
double Segmenter::Impl::targetShare(std::span<const Vec2> loop, Vec2 centre) const {
  const std::size_t stride = std::max<std::size_t>(1, loop.size() / 64);
  int hits = 0, count = 0;
  for (std::size_t i = 0; i < loop.size(); i += stride) {
    for (const double f : {0.5, 0.8}) {
      const Vec2 p = centre + (loop[i] - centre) * f;
      if (!smoothedRect.contains(nearestPixel(p))) continue;
      ++count;
      hits += readsAsTarget(p) ? 1 : 0;
    }
  }
  return count > 0 ? static_cast<double>(hits) / count : 0.0;
}

// The seeded frame: labelAtSeed[k] = 1 for each component k that holds the seed's pixel or
// surrounds it (k's pixels on the seed's row to its left and right, and on its column above
// and below: a ring-shaped region, such as a skull's inside around a bright midline, still
// surrounds its seed). Reads `labels` over roi. Cost O(roi width + height).
void Segmenter::Impl::markSeededComponents(int n) {
  const auto count = static_cast<std::size_t>(n);
  labelAtSeed.assign(count, 0);
  const int su = static_cast<int>(std::lround(seedPx.x)),
            sv = static_cast<int>(std::lround(seedPx.y));
  if (!roi.contains(cv::Point(su, sv))) return;
  // Bit 1: seen left of the seed, 2: right, 4: above, 8: below.
  std::vector<std::uint8_t>& sides = labelSides;
  sides.assign(count, 0);
  const int* row = labels.ptr<int>(sv);
  for (int u = roi.x; u < roi.x + roi.width; ++u) {
    if (u != su) sides[static_cast<std::size_t>(row[u])] |= u < su ? 1 : 2;
  }
  for (int v = roi.y; v < roi.y + roi.height; ++v) {
    if (v != sv) sides[static_cast<std::size_t>(labels.ptr<int>(v)[su])] |= v < sv ? 4 : 8;
  }
  for (std::size_t k = 1; k < count; ++k) labelAtSeed[k] = sides[k] == 15 ? 1 : 0;
  labelAtSeed[static_cast<std::size_t>(row[su])] = 1;
  labelAtSeed[0] = 0;  // the background
}

// Shifts each star by edgeShiftPerSpeckle speckle sizes, and by up to edgeRimShiftPerSpeckle
// more as its rim ratio rises from kPlainRim (a plain blurred step reads about this: the ring
// just outside still holds part of the blur) to 0 (the phantom's capsule reads 0.1-0.15).
void Segmenter::Impl::shiftStars(const FramePlane& work, float polarity) {
  if (speckleMm <= 0.0 ||
      (options.edgeShiftPerSpeckle <= 0.0 && options.edgeRimShiftPerSpeckle <= 0.0))
    return;
  const double pixelMm = work.pixelMm();
  const double speckPx = speckleMm / pixelMm;
  const cv::Mat& level = sigma > options.smoothSigmaPx ? fine : smooth;
  const double edgePx = std::max(1.0, options.edgeWidthMm / pixelMm);
  for (std::size_t i = 0; i < starCount; ++i) {
    double sizes = options.edgeShiftPerSpeckle;
    if (options.edgeRimShiftPerSpeckle > 0.0) {
      const double rim = rimRatio(stars[i], level, edgePx, polarity);
      sizes +=
          options.edgeRimShiftPerSpeckle * std::clamp((rim - kPlainRim) / -kPlainRim, 0.0, 1.0);
    }
    const double shiftPx = -polarity * sizes * speckPx;
    for (double& r : stars[i].radiusPx) r = std::max(0.5, r + shiftPx);
  }
}

double Segmenter::Impl::rimRatio(const StarRegion& star, const cv::Mat& level, double edgePx,
                                 float polarity) const {
  const std::size_t nk = star.radiusPx.size();
  // Only where reduceSpeckle wrote this frame (outside it `level` holds earlier frames).
  const auto inValid = [&](Vec2 p) { return smoothedRect.contains(nearestPixel(p)); };
  const auto at = [&](Vec2 p) {
    const cv::Point q = nearestPixel(p);
    return static_cast<double>(level.at<float>(q.y, q.x));
  };
  // Three samples in each ring on every fourth ray: inside [r - 2e, r - 0.5e] (not past the
  // centre), near (r, r + e), far [r + 1.5e, r + 3e]; rays with a sample outside `valid` skipped.
  double inside = 0.0, near = 0.0, far = 0.0;
  for (std::size_t k = 0; k < nk; k += 4) {
    const double theta = 2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(nk);
    const Vec2 dir{std::cos(theta), std::sin(theta)};
    const double r = star.radiusPx[k];
    const Vec2 outermost = star.centrePx + dir * (r + 3.0 * edgePx);
    if (!inValid(star.centrePx) || !inValid(outermost)) continue;
    for (const double t : {0.25, 0.5, 0.75}) {
      inside += at(star.centrePx + dir * std::max(0.0, r - edgePx * (0.5 + 1.5 * t)));
      near += at(star.centrePx + dir * (r + edgePx * t));
      far += at(star.centrePx + dir * (r + edgePx * (1.5 + 1.5 * t)));
    }
  }
  const double step = -polarity * (far - inside), rim = -polarity * (near - far);
  return step > 0.0 ? rim / step : kPlainRim;  // no step to measure against: no rim shift
}

// Acoustic shadows: the beam runs down the rows, and a bright interface darkens the column of
// tissue below it, which the threshold then takes for the target. A kept component b that
// starts below another kept component a's centroid, within gapPx of a's bottom, with at least
// half its width among a's columns, is a's shadow and is dropped (labelKeep). Cost O(n^2) in
// the components (a handful).
void Segmenter::Impl::dropShadowComponents(int n, double gapPx) {
  for (int b = 1; b < n; ++b) {
    if (labelKeep[static_cast<std::size_t>(b)] == 0) continue;
    const int bLeft = stats.at<int>(b, cv::CC_STAT_LEFT),
              bWidth = stats.at<int>(b, cv::CC_STAT_WIDTH);
    const int bTop = stats.at<int>(b, cv::CC_STAT_TOP);
    for (int a = 1; a < n; ++a) {
      if (a == b || labelKeep[static_cast<std::size_t>(a)] == 0) continue;
      const int aLeft = stats.at<int>(a, cv::CC_STAT_LEFT),
                aWidth = stats.at<int>(a, cv::CC_STAT_WIDTH);
      const int aBottom = stats.at<int>(a, cv::CC_STAT_TOP) + stats.at<int>(a, cv::CC_STAT_HEIGHT);
      const int shared = std::min(aLeft + aWidth, bLeft + bWidth) - std::max(aLeft, bLeft);
      if (2 * shared >= bWidth && bTop >= centroids.at<double>(a, 1) && bTop <= aBottom + gapPx) {
        labelKeep[static_cast<std::size_t>(b)] = 0;
        break;
      }
    }
  }
}

}  // namespace contessa::recon
