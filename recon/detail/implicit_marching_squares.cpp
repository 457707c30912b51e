// sliceImplicit: marching squares, the 2D form of marching cubes (W. E. Lorensen and
// H. E. Cline, "Marching cubes", SIGGRAPH 1987), over the signed distance sampled on a square
// grid in each slice plane.
//
// The tracing itself is detail::ZeroSetTracer (detail/marching_squares.hpp); here the grid
// covers the shape's bounds plus 2 pixels and the field is the solid's distance in each plane.
#include <algorithm>
#include <cassert>
#include <cmath>
#include <vector>

#include "recon/detail/marching_squares.hpp"
#include "recon/implicit_shapes.hpp"

namespace contessa::recon {

ContourStack sliceImplicit(const ImplicitShape& shape, std::span<const double> zs, double pixelMm) {
  assert(pixelMm > 0.0 && "sliceImplicit: pixel must be positive");
  ContourStack stack;
  stack.slices.reserve(zs.size());
  if (shape.nodes.empty()) {
    for (const double z : zs) stack.slices.push_back(SliceContours{z, {}});
    return stack;
  }
  auto tracer =
      detail::ZeroSetTracer::covering({shape.boundsMinMm.x, shape.boundsMinMm.y},
                                      {shape.boundsMaxMm.x, shape.boundsMaxMm.y}, pixelMm);
  for (const double z : zs) {
    SliceContours s;
    s.zMm = z;
    tracer.trace([&](Vec2 p) { return signedDistance(shape, Vec3{p.x, p.y, z}); }, s.contours);
    stack.slices.push_back(std::move(s));
  }
  return stack;
}

}  // namespace contessa::recon
