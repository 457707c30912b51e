// Test helper: the surface guarantees of DESIGN.md, checked with doctest on one mesh.
#pragma once

#include <cstdint>

#include "platform/error.hpp"
#include "recon/geometry.hpp"
#include "recon/metrics.hpp"
#include "recon/strip_mesh.hpp"

namespace contessa::test {

/// Expected topology of a reconstructed solid.
struct Topology {
  std::int64_t euler = 2;
  std::size_t components = 1;
};

/// CHECKs, with the input stack and tolerance that produced `mesh`: closed (no boundary or
/// non-manifold edge), consistently oriented, outward (volume > 0), the expected Euler
/// characteristic and components, no self-intersection, every vertex lying in an input
/// slice's plane is a point of that slice's contours (others are transvertices between slices
/// or cap vertices),
/// and cutting the mesh at every input z gives back that slice's contours within
/// `toleranceMm`. Returns the stats for further checks.
recon::MeshStats checkSurfaceGuarantees(const recon::StripMesh& mesh,
                                        const recon::ContourStack& input, double toleranceMm,
                                        Topology topology = {});

/// REQUIREs that `delta` (what an addSlice or replaceSlice returned) holds a delta, applies it
/// to `mirror` (a copy of the mesh before that call) and CHECKs that `mirror` then equals
/// `mesh` (the builder's mesh after it).
void checkDeltaMirrors(recon::StripMesh& mirror, const Expected<recon::MeshDelta>& delta,
                       const recon::StripMesh& mesh);

}  // namespace contessa::test
