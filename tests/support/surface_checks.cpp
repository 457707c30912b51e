#include "support/surface_checks.hpp"

#include <doctest/doctest.h>

#include <set>
#include <tuple>

#include "recon/reslice.hpp"
#include "recon/self_intersection.hpp"

namespace contessa::test {

recon::MeshStats checkSurfaceGuarantees(const recon::StripMesh& mesh,
                                        const recon::ContourStack& input, double toleranceMm,
                                        Topology topology) {
  const recon::MeshStats st = recon::computeMeshStats(mesh);
  CHECK(st.triangles > 0);
  CHECK(st.boundaryEdges == 0);
  CHECK(st.nonManifoldEdges == 0);
  CHECK(st.isWatertight);
  CHECK(st.isConsistentlyOriented);
  CHECK(st.volumeMl > 0.0);
  CHECK(st.euler == topology.euler);
  CHECK(st.components == topology.components);
  CHECK(recon::countSelfIntersections(mesh, 0, nullptr) == 0);

  // Vertices lying in an input slice's plane are points of that slice's contours (compared as
  // the floats the mesh stores); vertices strictly between slices are transvertices (branch
  // ridges) or caps of parts and holes that start or end there; beyond the ends, cap vertices.
  std::set<std::tuple<float, float, float>> inputPoints;
  std::set<float> planes;
  for (const auto& s : input.slices) planes.insert(static_cast<float>(s.zMm));
  for (const auto& s : input.slices) {
    for (const auto& c : s.contours) {
      for (const auto& p : c.points) {
        const recon::Vec3f v = recon::toVec3f(recon::Vec3{p.x, p.y, s.zMm});
        inputPoints.emplace(v.x, v.y, v.z);
      }
    }
  }
  const auto zLo = static_cast<float>(input.slices.front().zMm);
  const auto zHi = static_cast<float>(input.slices.back().zMm);
  std::size_t strangers = 0;
  std::vector<bool> used(mesh.vertices.size(), false);
  recon::forEachTriangle(mesh,
                         [&](recon::Triangle t) { used[t.a] = used[t.b] = used[t.c] = true; });
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const recon::Vec3f v = mesh.vertices[i];
    if (!used[i] || v.z < zLo || v.z > zHi || planes.count(v.z) == 0) continue;
    if (inputPoints.count({v.x, v.y, v.z}) == 0) ++strangers;
  }
  CHECK_MESSAGE(strangers == 0, strangers << " vertices in a slice plane are not input points");

  const recon::ResliceError rs = recon::resliceError(mesh, input);
  CHECK_MESSAGE(rs.maxMm <= toleranceMm + 1e-4, "re-slice error max " << rs.maxMm << " mm");
  return st;
}

void checkDeltaMirrors(recon::StripMesh& mirror, const Expected<recon::MeshDelta>& delta,
                       const recon::StripMesh& mesh) {
  REQUIRE(delta.has_value());
  recon::applyDelta(mirror, *delta);
  CHECK(mirror == mesh);
}

}  // namespace contessa::test
