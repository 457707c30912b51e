// Test helpers: small polygons built exactly, for the recon tests of one slice's contours
// (nesting, overlap merging). All coordinates are mm. Pure functions of their arguments: any
// thread may call them.
#pragma once

#include "recon/geometry.hpp"

namespace contessa::test {

/// The axis-aligned square [x0, x0 + side] x [y0, y0 + side], counter-clockwise, starting at
/// (x0, y0).
recon::Polygon square(double x0, double y0, double side);

/// The same polygon wound the other way, its first point kept first.
recon::Polygon reversed(recon::Polygon p);

/// A counter-clockwise circle of n points, point 0 at angle 0.
recon::Polygon circle(recon::Vec2 center, double radiusMm, int n);

}  // namespace contessa::test
