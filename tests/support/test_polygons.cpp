#include "support/test_polygons.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace contessa::test {

recon::Polygon square(double x0, double y0, double side) {
  return recon::Polygon{{{x0, y0}, {x0 + side, y0}, {x0 + side, y0 + side}, {x0, y0 + side}}};
}

recon::Polygon reversed(recon::Polygon p) {
  std::reverse(p.points.begin() + 1, p.points.end());
  return p;
}

recon::Polygon circle(recon::Vec2 center, double radiusMm, int n) {
  recon::Polygon p;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * std::numbers::pi * i / n;
    p.points.push_back({center.x + radiusMm * std::cos(a), center.y + radiusMm * std::sin(a)});
  }
  return p;
}

}  // namespace contessa::test
