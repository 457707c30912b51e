// FramePlane: a frame pose's in-plane affine map and its checks; the work grid (workGridOf).
#include "recon/segment_frame.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

namespace contessa::recon {
namespace {

constexpr double kMaxTiltRad = 1e-6;

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

Vec2 FramePlane::toMm(Vec2 px) const {
  const auto p = pose.apply(px.x, px.y, 0.0);
  return {p[0], p[1]};
}

Vec2 FramePlane::toPixel(Vec2 mm) const {
  const double a = pose.at(0, 0), b = pose.at(0, 1), c = pose.at(1, 0), d = pose.at(1, 1);
  const double det = a * d - b * c;
  const double x = mm.x - pose.at(0, 3), y = mm.y - pose.at(1, 3);
  return {(d * x - b * y) / det, (-c * x + a * y) / det};
}

FramePlane FramePlane::coarser(double factorX, double factorY) const {
  const auto atLeastOne = [](double f) { return std::isfinite(f) && f > 1.0 ? f : 1.0; };
  const double fx = atLeastOne(factorX), fy = atLeastOne(factorY);
  FramePlane out = *this;
  out.pose =
      pose * Mat4::translation(0.5 * (fx - 1.0), 0.5 * (fy - 1.0), 0.0) * Mat4::scale(fx, fy, 1.0);
  out.colMm = fx * colMm;
  out.rowMm = fy * rowMm;
  return out;
}

WorkGrid workGridOf(int width, int height, double pixelMm, int downsample, bool isThreshold) {
  WorkGrid g;
  width = std::max(width, 1);
  height = std::max(height, 1);
  double factor = 1.0;
  if (downsample > 0) {
    factor = std::min({downsample, width, height});
  } else if (!isThreshold) {
    factor = std::isfinite(pixelMm) && pixelMm > 0.0
                 ? std::clamp(kAutoWorkPixelMm / pixelMm, 1.0, 2.0)
                 : 2.0;
    if (std::abs(factor - std::round(factor)) < 0.05) factor = std::round(factor);
    factor = std::min(factor, static_cast<double>(std::min(width, height)));
  }
  // (A hair over the quotient: 192 / (0.4 / 0.3) is 143.99999999999997.)
  g.width = std::max(1, static_cast<int>(std::floor(width / factor + 1e-9)));
  g.height = std::max(1, static_cast<int>(std::floor(height / factor + 1e-9)));
  g.cropWidth = std::min(width, static_cast<int>(std::lround(g.width * factor)));
  g.cropHeight = std::min(height, static_cast<int>(std::lround(g.height * factor)));
  g.factorX = static_cast<double>(g.cropWidth) / g.width;
  g.factorY = static_cast<double>(g.cropHeight) / g.height;
  return g;
}

Expected<FramePlane> framePlane(const Mat4& pose, double maxTiltDeg) {
  for (const int k : {0, 1, 3, 4, 5, 7, 8, 9, 10, 11}) {
    if (!std::isfinite(pose.m[static_cast<std::size_t>(k)])) {
      return fail(ErrorCode::BadInput, "pose entry (" + std::to_string(k / 4) + ", " +
                                           std::to_string(k % 4) + ") is not finite");
    }
  }
  // The images of the pixel axes and the plane's normal.
  const Vec3 ex{pose.at(0, 0), pose.at(1, 0), pose.at(2, 0)};
  const Vec3 ey{pose.at(0, 1), pose.at(1, 1), pose.at(2, 1)};
  const Vec3 n = cross(ex, ey);
  if (!(length(n) > 1e-12 * length(ex) * length(ey))) {
    return fail(ErrorCode::BadInput,
                "pose maps the image plane to a line or a point (singular pixel axes)");
  }
  const double tilt = std::atan2(std::hypot(n.x, n.y), std::abs(n.z));
  const double allowed = std::isfinite(maxTiltDeg)
                             ? std::max(kMaxTiltRad, maxTiltDeg * std::numbers::pi / 180.0)
                             : kMaxTiltRad;
  if (tilt > allowed) {
    return fail(ErrorCode::BadInput,
                "pose tilts the image plane by " + fmt(tilt * 180.0 / std::numbers::pi) +
                    " degrees out of a plane z = const (third row " + fmt(pose.at(2, 0)) + ", " +
                    fmt(pose.at(2, 1)) + ", " + fmt(pose.at(2, 2)) + ", " + fmt(pose.at(2, 3)) +
                    "; needs 0, 0, *, z): reslice the frame first");
  }
  FramePlane out;
  out.pose = pose;
  out.zMm = pose.at(2, 3);
  out.colMm = std::hypot(ex.x, ex.y);
  out.rowMm = std::hypot(ey.x, ey.y);
  return out;
}

}  // namespace contessa::recon
