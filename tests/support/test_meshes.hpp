// Test helpers: small analytic meshes built exactly, for the recon tests (metrics, distances,
// self-intersection, reslicing). All coordinates are mm; every mesh is closed and wound
// counter-clockwise seen from outside. Pure functions of their arguments: any thread may
// call them.
#pragma once

#include <cstdint>
#include <vector>

#include "recon/geometry.hpp"
#include "recon/strip_mesh.hpp"

namespace contessa::test {

/// The axis-aligned cube [offset, offset + sideMm]^3 as 12 loose triangles (two per face).
/// Vertex i (0..7) has x, y, z = offset + sideMm * (bits 0, 1, 2 of i); the last triangle is
/// (1, 7, 5) on the face x = offset.x + sideMm.
recon::StripMesh cube(double sideMm, recon::Vec3 offset = {});

/// A torus around the z axis (major radius majorMm, tube radius minorMm, centre raised by dzMm)
/// as loose triangles over an n x m quad grid: n steps around z, m around the tube; vertex
/// (i, j) is index i * m + j. It has n * m vertices, 3 * n * m edges and 2 * n * m triangles.
recon::StripMesh torus(std::uint32_t n, std::uint32_t m, double majorMm, double minorMm,
                       double dzMm = 0.0);

/// A closed prism: the counter-clockwise polygon `ring` repeated at each z of `levelsMm`
/// (increasing, at least 2), vertex k * ring size + i being point i at level k. Sides are loose
/// triangles (two per edge and band, the last edge's quad of the last band last); the bottom
/// and top caps are one flat fan each.
recon::StripMesh prism(const recon::Polygon& ring, const std::vector<float>& levelsMm);

}  // namespace contessa::test
