#include "recon/analytic_shapes.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace contessa::recon {
namespace {

constexpr double kPi = std::numbers::pi;

double normalisedZ(const RadialShape& s, double z) {
  return (2.0 * z - s.zMinMm - s.zMaxMm) / (s.zMaxMm - s.zMinMm);
}

double profileAt(const RadialShape& s, double z) {
  const double t = std::clamp(normalisedZ(s, z), -1.0, 1.0);
  double p =
      s.profile == RadialShape::Profile::Cylinder ? 1.0 : std::sqrt(std::max(0.0, 1.0 - t * t));
  return p * (1.0 + s.taper * t);
}

}  // namespace

RadialShape sphereShape(double r) { return ellipsoidShape(r, r, r); }

RadialShape ellipsoidShape(double a, double b, double c) {
  RadialShape s;
  s.zMinMm = -c;
  s.zMaxMm = c;
  s.semiAxisXMm = a;
  s.semiAxisYMm = b;
  return s;
}

RadialShape cylinderShape(double r, double h) {
  RadialShape s;
  s.profile = RadialShape::Profile::Cylinder;
  s.zMinMm = 0.0;
  s.zMaxMm = h;
  s.semiAxisXMm = r;
  s.semiAxisYMm = r;
  return s;
}

RadialShape prostateShape() {
  RadialShape s;
  s.zMinMm = -18.0;
  s.zMaxMm = 18.0;
  s.semiAxisXMm = 22.0;
  s.semiAxisYMm = 15.0;
  s.lobe2 = 0.04;
  s.lobe3 = 0.05;
  s.dentPosterior = 0.18;
  s.taper = 0.12;
  return s;
}

Vec2 radialPoint(const RadialShape& s, double z, double theta) {
  const double th = theta - s.twistRadPerMm * z;
  const double c = std::cos(th), sn = std::sin(th);
  // Ellipse radius in direction th, then relative modulations.
  const double ea = s.semiAxisXMm, eb = s.semiAxisYMm;
  double r = ea * eb / std::sqrt(eb * eb * c * c + ea * ea * sn * sn);
  r *= 1.0 + s.lobe2 * std::cos(2.0 * th) + s.lobe3 * std::cos(3.0 * th);
  if (sn < 0.0) r *= 1.0 - s.dentPosterior * std::pow(-sn, 4.0);
  r *= profileAt(s, z);
  const Vec2 centre = s.centre + s.shiftPerMm * z;
  const double cw = std::cos(theta), sw = std::sin(theta);
  // The modulation rotates with the twist; the point lies in direction theta.
  return Vec2{centre.x + r * cw, centre.y + r * sw};
}

double crossSectionArea(const RadialShape& s, double z) {
  const int n = 4096;
  double a = 0.0;
  Vec2 prev = radialPoint(s, z, 0.0);
  const Vec2 c = s.centre + s.shiftPerMm * z;
  for (int k = 1; k <= n; ++k) {
    const Vec2 p = radialPoint(s, z, 2.0 * kPi * k / n);
    a += cross(prev - c, p - c);
    prev = p;
  }
  return 0.5 * a;
}

double shapeVolumeMl(const RadialShape& s) {
  const int n = 2000;  // midpoint rule over z
  double v = 0.0;
  const double dz = (s.zMaxMm - s.zMinMm) / n;
  for (int k = 0; k < n; ++k) v += crossSectionArea(s, s.zMinMm + (k + 0.5) * dz) * dz;
  return v / 1000.0;
}

std::vector<double> slabCentres(const RadialShape& s, std::size_t count) {
  std::vector<double> zs(count);
  const double dz = (s.zMaxMm - s.zMinMm) / static_cast<double>(count);
  for (std::size_t k = 0; k < count; ++k) zs[k] = s.zMinMm + (static_cast<double>(k) + 0.5) * dz;
  return zs;
}

ContourStack sliceShape(const RadialShape& s, std::span<const double> zs, std::size_t points,
                        double phase) {
  ContourStack stack;
  for (const double z : zs) {
    SliceContours slice;
    slice.zMm = z;
    Polygon poly;
    poly.points.reserve(points);
    for (std::size_t k = 0; k < points; ++k) {
      poly.points.push_back(radialPoint(
          s, z, phase + 2.0 * kPi * static_cast<double>(k) / static_cast<double>(points)));
    }
    slice.contours.push_back(std::move(poly));
    stack.slices.push_back(std::move(slice));
  }
  return stack;
}

StripMesh trueSurfaceMesh(const RadialShape& s, std::size_t rings, std::size_t segments) {
  StripMesh m;
  std::vector<Triangle> tris;
  const bool cyl = s.profile == RadialShape::Profile::Cylinder;
  // Ring k at z(k); ellipsoids use a cosine spacing so the poles are sampled finely.
  auto zAt = [&](std::size_t k) {
    const double u = static_cast<double>(k) / static_cast<double>(rings);
    if (cyl) return s.zMinMm + u * (s.zMaxMm - s.zMinMm);
    return 0.5 * (s.zMinMm + s.zMaxMm) - 0.5 * (s.zMaxMm - s.zMinMm) * std::cos(kPi * u);
  };
  const auto seg = static_cast<std::uint32_t>(segments);
  for (std::size_t k = 0; k <= rings; ++k) {
    const double z = zAt(k);
    for (std::uint32_t j = 0; j < seg; ++j) {
      const Vec2 p = radialPoint(s, z, 2.0 * kPi * j / seg);
      m.vertices.push_back(toVec3f(Vec3{p.x, p.y, z}));
    }
  }
  for (std::uint32_t k = 0; k < rings; ++k) {
    const std::uint32_t a = k * seg, b = (k + 1) * seg;
    for (std::uint32_t j = 0; j < seg; ++j) {
      const std::uint32_t j1 = (j + 1) % seg;
      tris.push_back({a + j, a + j1, b + j});
      tris.push_back({a + j1, b + j1, b + j});
    }
  }
  // Close the ends with a fan around the axis point (pole or disc centre).
  const auto bottom = static_cast<std::uint32_t>(m.vertices.size());
  const Vec2 cb = s.centre + s.shiftPerMm * s.zMinMm, ct = s.centre + s.shiftPerMm * s.zMaxMm;
  m.vertices.push_back(toVec3f(Vec3{cb.x, cb.y, s.zMinMm}));
  const auto top = static_cast<std::uint32_t>(m.vertices.size());
  m.vertices.push_back(toVec3f(Vec3{ct.x, ct.y, s.zMaxMm}));
  const auto lastRing = static_cast<std::uint32_t>(rings) * seg;
  for (std::uint32_t j = 0; j < seg; ++j) {
    const std::uint32_t j1 = (j + 1) % seg;
    tris.push_back({bottom, j1, j});
    tris.push_back({top, lastRing + j, lastRing + j1});
  }
  return meshFromTriangles(std::move(m.vertices), tris);
}

}  // namespace contessa::recon
