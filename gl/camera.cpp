// contessa::gl — orthographic camera (camera.hpp).
#include "gl/camera.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace contessa::gl {
namespace {

using recon::Vec3;

Vec3 normalized(Vec3 v) {
  const double n = recon::length(v);
  return {v.x / n, v.y / n, v.z / n};
}

}  // namespace

Expected<View> parseView(std::string_view text) {
  if (text == "iso") return View::Iso;
  if (text == "front") return View::Front;
  if (text == "side") return View::Side;
  if (text == "top") return View::Top;
  return fail(ErrorCode::BadInput,
              "unknown view '" + std::string(text) + "' (choose iso, front, side or top)");
}

void Bounds::extend(recon::Vec3f p) {
  min = {std::min(min.x, double{p.x}), std::min(min.y, double{p.y}), std::min(min.z, double{p.z})};
  max = {std::max(max.x, double{p.x}), std::max(max.y, double{p.y}), std::max(max.z, double{p.z})};
}

recon::Vec3 Bounds::centre() const {
  if (isEmpty()) return {};
  return {(min.x + max.x) / 2, (min.y + max.y) / 2, (min.z + max.z) / 2};
}

double Bounds::radius() const {
  if (isEmpty()) return 0.0;
  const Vec3 d{max.x - min.x, max.y - min.y, max.z - min.z};
  return std::sqrt(recon::dot(d, d)) / 2;
}

namespace {

Camera fit(const Bounds& bounds, std::span<const recon::Vec3f> points, View view, double aspect,
           double margin) {
  Vec3 forward{0, 1, 0};
  Vec3 up{0, 0, 1};
  switch (view) {
    case View::Front:
      break;
    case View::Side:
      forward = {-1, 0, 0};
      break;
    case View::Top:
      forward = {0, 0, -1};
      up = {0, 1, 0};
      break;
    case View::Iso:
      forward = normalized({-1, 1, -1});
      break;
  }
  const Vec3 right = normalized(recon::cross(forward, up));
  const Vec3 trueUp = recon::cross(right, forward);
  const Vec3 c = bounds.centre();
  const double r = std::max(bounds.radius(), 1e-3);
  const double distance = 3.0 * r;
  const Vec3 eye{c.x - forward.x * distance, c.y - forward.y * distance,
                 c.z - forward.z * distance};

  Camera cam;
  const Vec3 rows[3] = {right, trueUp, {-forward.x, -forward.y, -forward.z}};
  for (int i = 0; i < 3; ++i) {
    const auto k = static_cast<std::size_t>(4 * i);
    cam.view.m[k + 0] = rows[i].x;
    cam.view.m[k + 1] = rows[i].y;
    cam.view.m[k + 2] = rows[i].z;
    cam.view.m[k + 3] = -recon::dot(rows[i], eye);
  }
  // Frame the box's projection (its 8 corners on the picture axes), not its bounding sphere: a
  // long organ seen from the side fills the picture. Depth still spans the sphere.
  double extentRight = 1e-3, extentUp = 1e-3;
  if (!points.empty()) {
    for (const recon::Vec3f& q : points) {
      const Vec3 d{q.x - c.x, q.y - c.y, q.z - c.z};
      extentRight = std::max(extentRight, std::abs(recon::dot(d, right)));
      extentUp = std::max(extentUp, std::abs(recon::dot(d, trueUp)));
    }
  } else if (!bounds.isEmpty()) {
    for (int corner = 0; corner < 8; ++corner) {
      const Vec3 p{(corner & 1) ? bounds.max.x : bounds.min.x,
                   (corner & 2) ? bounds.max.y : bounds.min.y,
                   (corner & 4) ? bounds.max.z : bounds.min.z};
      const Vec3 d{p.x - c.x, p.y - c.y, p.z - c.z};
      extentRight = std::max(extentRight, std::abs(recon::dot(d, right)));
      extentUp = std::max(extentUp, std::abs(recon::dot(d, trueUp)));
    }
  }
  const double fill = std::clamp(1.0 - 2.0 * margin, 0.05, 1.0);
  const double a = aspect > 0 ? aspect : 1.0;
  cam.halfHeightMm = std::max(extentUp, extentRight / a) / fill;
  const double halfWidth = cam.halfHeightMm * a;
  const double nearMm = distance - 2.0 * r;
  const double farMm = distance + 2.0 * r;
  cam.projection = Mat4{};
  cam.projection.m[0] = 1.0 / halfWidth;
  cam.projection.m[5] = 1.0 / cam.halfHeightMm;
  cam.projection.m[10] = -2.0 / (farMm - nearMm);
  cam.projection.m[11] = -(farMm + nearMm) / (farMm - nearMm);
  return cam;
}

}  // namespace

Camera fitCamera(const Bounds& bounds, View view, double aspect, double margin) {
  return fit(bounds, {}, view, aspect, margin);
}

Camera fitCamera(std::span<const recon::Vec3f> points, View view, double aspect, double margin) {
  Bounds box;
  for (const recon::Vec3f& p : points) box.extend(p);
  return fit(box, points, view, aspect, margin);
}

}  // namespace contessa::gl
