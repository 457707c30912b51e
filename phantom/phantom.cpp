// The phantom sweep: shape selection and placement, frame geometry, ground truth, and the
// signed distance map each frame's B-mode image is rendered from (bmode.cpp).
//
// Truth and image come from the same analytic solid: implicit shapes through their signed
// distance (the truth is recon::sliceImplicit's marching squares of it on a fine grid), the
// prostate through its radial boundary r(theta) at each z (truth: recon::sliceShape). The
// image needs the distance only near the surface, so it is evaluated in the shape's bounding
// box plus a margin; for the radial solid, the radial gap rho - r(theta) is turned into a
// first-order Euclidean distance by dividing by its gradient's norm sqrt(1 + (r'/rho)^2).
#include "phantom/phantom.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <utility>

namespace contessa::phantom {
namespace {

constexpr std::array<std::string_view, 3> kShapeNames{"prostate", "tube-split", "torus"};
constexpr double kTruthGridMm = 0.05;           // marching-squares pitch of the implicit truth
constexpr std::size_t kTruthPoints = 720;       // points per prostate truth contour (0.5 degree)
constexpr std::size_t kRadiusTableSize = 2048;  // boundary samples per prostate frame
constexpr int kMinImageSide = 16;
constexpr int kMaxImageSide = 4096;
constexpr std::size_t kMaxFrames = 10000;
constexpr double kPi = std::numbers::pi;

// 64-bit finaliser of splitmix64 (bijective): decorrelates the seeds of consecutive frames.
std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

std::uint64_t frameSeed(std::uint64_t seed, std::size_t k) {
  return mix64(mix64(seed) ^ (static_cast<std::uint64_t>(k) * 0xD1B54A32D192ED03ULL + 1U));
}

recon::RadialShape scaled(recon::RadialShape s, double f) {
  s.zMinMm *= f;
  s.zMaxMm *= f;
  s.semiAxisXMm *= f;
  s.semiAxisYMm *= f;
  s.centre = s.centre * f;
  s.twistRadPerMm /= f;  // shiftPerMm (mm per mm) and the relative modulations are scale-free
  return s;
}

// The xy bounding box of a radial solid over its whole z range, by dense sampling (the
// boundary is smooth; 0.5 degree x 1/200 of the height errs by far less than a pixel).
std::pair<recon::Vec2, recon::Vec2> radialBox(const recon::RadialShape& s) {
  recon::Vec2 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  recon::Vec2 hi{-lo.x, -lo.y};
  constexpr int kZSteps = 200;
  for (int iz = 0; iz <= kZSteps; ++iz) {
    const double z = s.zMinMm + (s.zMaxMm - s.zMinMm) * iz / kZSteps;
    for (std::size_t it = 0; it < kTruthPoints; ++it) {
      const recon::Vec2 p =
          recon::radialPoint(s, z, 2.0 * kPi * static_cast<double>(it) / kTruthPoints);
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
    }
  }
  return {lo, hi};
}

Expected<bool> checkOptions(const PhantomOptions& o) {
  auto bad = [](std::string what) { return fail(ErrorCode::BadInput, "phantom options: " + what); };
  if (o.width < kMinImageSide || o.width > kMaxImageSide) {
    return bad("width " + std::to_string(o.width) + " is outside [16, 4096]");
  }
  if (o.height < kMinImageSide || o.height > kMaxImageSide) {
    return bad("height " + std::to_string(o.height) + " is outside [16, 4096]");
  }
  if (!std::isfinite(o.pixelMm) || o.pixelMm <= 0.0) return bad("pixelMm must be finite and > 0");
  if (o.frames < 1 || o.frames > kMaxFrames) {
    return bad("frames " + std::to_string(o.frames) + " is outside [1, 10000]");
  }
  if (!std::isfinite(o.maxFillFraction) || o.maxFillFraction <= 0.0 || o.maxFillFraction >= 1.0) {
    return bad("maxFillFraction must be in (0, 1)");
  }
  if (const std::string_view why = checkBModeOptions(o.bmode); !why.empty()) {
    return bad("bmode." + std::string(why));
  }
  if (std::find(kShapeNames.begin(), kShapeNames.end(), o.shape) == kShapeNames.end()) {
    std::string names;
    for (const std::string_view n : kShapeNames)
      names += (names.empty() ? "" : ", ") + std::string(n);
    return bad("shape '" + o.shape + "' is unknown; valid shapes: " + names);
  }
  return true;
}

}  // namespace

std::span<const std::string_view> phantomShapeNames() { return kShapeNames; }

Expected<PhantomSource> PhantomSource::open(const PhantomOptions& options) {
  if (auto ok = checkOptions(options); !ok) return std::unexpected(ok.error());
  PhantomSource src;
  src.options_ = options;
  const double px = options.pixelMm;
  const double spanXMm = px * (options.width - 1);  // first to last pixel centre
  const double spanYMm = px * (options.height - 1);
  auto fitScale = [&](recon::Vec2 lo, recon::Vec2 hi) {
    const double f = options.maxFillFraction;
    return std::min({1.0, f * spanXMm / (hi.x - lo.x), f * spanYMm / (hi.y - lo.y)});
  };

  std::vector<double> zsShape;  // the planes in the unscaled shape's frame (implicit shapes)
  if (options.shape == "prostate") {
    const recon::RadialShape raw = recon::prostateShape();
    const auto [lo, hi] = radialBox(raw);
    src.scale_ = fitScale(lo, hi);
    const recon::RadialShape shape = scaled(raw, src.scale_);
    src.boxMinMm_ = lo * src.scale_;
    src.boxMaxMm_ = hi * src.scale_;
    src.zsMm_ = recon::slabCentres(shape, options.frames);
    src.truth_ = recon::sliceShape(shape, src.zsMm_, kTruthPoints);
    src.shape_ = shape;
  } else {
    const recon::ImplicitShape shape =
        options.shape == "tube-split" ? recon::tubeSplit2() : recon::torusLying();
    const recon::Vec2 lo{shape.boundsMinMm.x, shape.boundsMinMm.y};
    const recon::Vec2 hi{shape.boundsMaxMm.x, shape.boundsMaxMm.y};
    src.scale_ = fitScale(lo, hi);
    src.boxMinMm_ = lo * src.scale_;
    src.boxMaxMm_ = hi * src.scale_;
    zsShape = recon::slabCentresOf(shape, options.frames);
    src.zsMm_.resize(zsShape.size());
    for (std::size_t k = 0; k < zsShape.size(); ++k) src.zsMm_[k] = zsShape[k] * src.scale_;
    // Slice the unscaled solid on a grid kTruthGridMm fine after scaling, then scale: exact,
    // and independent of how each node kind would have to be scaled.
    src.truth_ = recon::sliceImplicit(shape, zsShape, kTruthGridMm / src.scale_);
    for (std::size_t k = 0; k < src.truth_.slices.size(); ++k) {
      recon::SliceContours& slice = src.truth_.slices[k];
      slice.zMm = src.zsMm_[k];
      for (recon::Polygon& poly : slice.contours) {
        for (recon::Vec2& p : poly.points) p = p * src.scale_;
      }
    }
    src.shape_ = shape;
  }
  // Pixel centre ((width - 1) / 2, (height - 1) / 2) sits on the centre of the xy box.
  src.originXMm_ = 0.5 * (src.boxMinMm_.x + src.boxMaxMm_.x) - 0.5 * spanXMm;
  src.originYMm_ = 0.5 * (src.boxMinMm_.y + src.boxMaxMm_.y) - 0.5 * spanYMm;
  const std::size_t pixels =
      static_cast<std::size_t>(options.width) * static_cast<std::size_t>(options.height);
  src.distance_.resize(pixels);
  src.radiusTable_.resize(kRadiusTableSize + 1);
  return src;
}

Mat4 PhantomSource::poseOf(std::size_t k) const {
  assert(k < zsMm_.size());
  const double px = options_.pixelMm;
  return Mat4::translation(originXMm_, originYMm_, zsMm_[k]) * Mat4::scale(px, px, px);
}

void PhantomSource::fillDistance(std::size_t k) {
  const int width = options_.width, height = options_.height;
  const double px = options_.pixelMm;
  const double z = zsMm_[k];
  // Beyond this margin around the box the map only has to say "tissue, not capsule".
  const double marginMm = options_.bmode.capsuleThicknessMm + 4.0 * px;
  constexpr float kFarMm = 1.0e3F;
  const auto colOf = [&](double x) { return (x - originXMm_) / px; };
  const auto rowOf = [&](double y) { return (y - originYMm_) / px; };
  const int c0 = std::max(0, static_cast<int>(std::floor(colOf(boxMinMm_.x - marginMm))));
  const int c1 = std::min(width - 1, static_cast<int>(std::ceil(colOf(boxMaxMm_.x + marginMm))));
  const int r0 = std::max(0, static_cast<int>(std::floor(rowOf(boxMinMm_.y - marginMm))));
  const int r1 = std::min(height - 1, static_cast<int>(std::ceil(rowOf(boxMaxMm_.y + marginMm))));
  std::fill(distance_.begin(), distance_.end(), kFarMm);
  const auto at = [&](int c, int r) -> float& {
    return distance_[static_cast<std::size_t>(r) * static_cast<std::size_t>(width) +
                     static_cast<std::size_t>(c)];
  };

  if (const auto* implicit = std::get_if<recon::ImplicitShape>(&shape_)) {
    const double inv = 1.0 / scale_;
    for (int r = r0; r <= r1; ++r) {
      for (int c = c0; c <= c1; ++c) {
        const recon::Vec3 p{(originXMm_ + c * px) * inv, (originYMm_ + r * px) * inv, z * inv};
        at(c, r) = static_cast<float>(recon::signedDistance(*implicit, p) * scale_);
      }
    }
    return;
  }

  const auto& radial = std::get<recon::RadialShape>(shape_);
  const recon::Vec2 centre = radial.centre + radial.shiftPerMm * z;
  const double step = 2.0 * kPi / kRadiusTableSize;
  for (std::size_t i = 0; i < kRadiusTableSize; ++i) {
    radiusTable_[i] = static_cast<float>(
        length(recon::radialPoint(radial, z, step * static_cast<double>(i)) - centre));
  }
  radiusTable_[kRadiusTableSize] = radiusTable_[0];
  // Only near the surface is the distance made Euclidean; deeper inside the radial gap is
  // kept (it has the right sign, and near the centre the correction would degenerate).
  const double nearMm = 2.0 * px + marginMm;
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) {
      const double dx = originXMm_ + c * px - centre.x, dy = originYMm_ + r * px - centre.y;
      const double rho = std::sqrt(dx * dx + dy * dy);
      double t = std::atan2(dy, dx) / step;
      if (t < 0.0) t += kRadiusTableSize;
      const auto i = std::min(static_cast<std::size_t>(t), kRadiusTableSize - 1);
      const double frac = t - static_cast<double>(i);
      const double r0Mm = radiusTable_[i], r1Mm = radiusTable_[i + 1];
      double d = rho - (r0Mm + frac * (r1Mm - r0Mm));
      if (std::fabs(d) < nearMm && rho > 0.0) {
        const double slope = (r1Mm - r0Mm) / step / rho;  // r'(theta) / rho
        d /= std::sqrt(1.0 + slope * slope);
      }
      at(c, r) = static_cast<float>(d);
    }
  }
}

Expected<bool> PhantomSource::next(acquire::Frame& out) {
  if (nextFrame_ >= zsMm_.size()) return false;
  const std::size_t k = nextFrame_++;
  fillDistance(k);
  const std::size_t pixels = distance_.size();
  out.pixels.resize(pixels);
  renderer_.render(options_.bmode, distance_, options_.width, options_.height, options_.pixelMm,
                   frameSeed(options_.seed, k), out.pixels);
  out.width = options_.width;
  out.height = options_.height;
  out.strideBytes = options_.width;
  out.index = k;
  out.timestampNs = static_cast<std::int64_t>(k) * kFrameIntervalNs;
  out.hasTimestamp = true;
  out.pose = poseOf(k);
  out.hasPose = true;
  out.isValid = true;
  return true;
}

std::uint64_t PhantomSource::frameCountHint() const { return zsMm_.size(); }

std::string PhantomSource::describe() const {
  char scale[32];
  std::snprintf(scale, sizeof scale, "%.3g", scale_);
  char pitch[32];
  std::snprintf(pitch, sizeof pitch, "%g", options_.pixelMm);
  return "phantom " + options_.shape + ": " + std::to_string(zsMm_.size()) + " frames " +
         std::to_string(options_.width) + "x" + std::to_string(options_.height) + " at " + pitch +
         " mm, seed " + std::to_string(options_.seed) + ", scale " + scale +
         (options_.bmode.randomPhase ? ", random phases" : "");
}

const std::vector<std::string>& PhantomSource::warnings() const { return warnings_; }

}  // namespace contessa::phantom
