// sliceMesh: contour stacks from a closed mesh.
//
// Method: cutMeshPolylinesAtZ (reslice.cpp) chains the plane's crossing segments through the
// mesh edges they cut, so a closed, consistently oriented mesh gives closed polylines already
// oriented with the material on their left; this file only filters them into contours and
// counts what is not closed.
#include "recon/slice_mesh.hpp"

#include <utility>
#include <vector>

#include "recon/reslice.hpp"

namespace contessa::recon {

ContourStack sliceMesh(const StripMesh& closedMesh, std::span<const double> zs,
                       std::size_t* openPolylines) {
  ContourStack stack;
  stack.slices.reserve(zs.size());
  std::size_t open = 0;
  for (const double z : zs) {
    SliceContours slice;
    slice.zMm = z;
    for (CutPolyline& cut : cutMeshPolylinesAtZ(closedMesh, z)) {
      if (!cut.isClosed) {
        ++open;
        continue;
      }
      Polygon contour;
      contour.points.reserve(cut.points.size());
      for (const Vec2 p : cut.points) {
        if (contour.points.empty() || contour.points.back() != p) contour.points.push_back(p);
      }
      while (contour.points.size() > 1 && contour.points.back() == contour.points.front()) {
        contour.points.pop_back();
      }
      if (contour.points.size() >= 3) slice.contours.push_back(std::move(contour));
    }
    stack.slices.push_back(std::move(slice));
  }
  if (openPolylines != nullptr) *openPolylines = open;
  return stack;
}

}  // namespace contessa::recon
