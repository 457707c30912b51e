// bench — VTK's marching cubes and voxel-contour filter on a contour stack, for side-by-side
// numbers. Only built when VTK is found.
#pragma once

#include "recon/geometry.hpp"
#include "recon/strip_mesh.hpp"

namespace contessa::bench {

struct PeerResult {
  recon::StripMesh mesh;                 ///< the peer's triangles (loose)
  double ms = 0.0;                       ///< the peer's own filter time, best of the repeats
  double stripIndicesPerTriangle = 0.0;  ///< vtkStripper on the peer's output, restarts counted
};

/// The stack rasterised at `voxelMm` (each voxel takes the contour of the slab it lies in:
/// the slice nearest in z), then vtkFlyingEdges3D-free plain vtkMarchingCubes at 0.5.
/// Rasterising is not timed.
PeerResult runVtkMarchingCubes(const recon::ContourStack& stack, double voxelMm, int repeats);

/// vtkVoxelContoursToSurfaceFilter on the contours as polylines.
PeerResult runVtkVoxelContours(const recon::ContourStack& stack, int repeats);

}  // namespace contessa::bench
