// contessa_bench — reconstruction speed and quality, side by side with VTK's marching cubes
// and voxel-contour filter when VTK is installed. Run a Release build:
//   build/bin/contessa_bench [--quick] [--json FILE]
// Timing: best of N for whole reconstructions; median over repetitions for single addSlice
// calls. Ratios within one run are what to compare (the machine is shared and noisy).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "recon/analytic_shapes.hpp"
#include "recon/contour_stack_io.hpp"
#include "recon/hausdorff.hpp"
#include "recon/implicit_shapes.hpp"
#include "recon/mesh_io_off.hpp"
#include "recon/metrics.hpp"
#include "recon/reslice.hpp"
#include "recon/self_intersection.hpp"
#include "recon/slice_mesh.hpp"
#include "recon/surface_builder.hpp"
#if CONTESSA_HAVE_VTK
#include "bench/vtk_peers.hpp"
#endif

using namespace contessa;
using namespace contessa::recon;
using Clock = std::chrono::steady_clock;

namespace {

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct Case {
  std::string name;
  ContourStack stack;
  bool hasTruth = false;
  RadialShape shape;
  StripMesh truthMesh;  // when non-empty: the true surface (implicit solids, real meshes)
  double trueVolumeMl = 0.0;
  double alsoMaxEdgeMm = 0.0;       // > 0: a second contessa row with SurfaceOptions::maxEdgeMm
  bool alsoNoGapStaircase = false;  // a contessa row with SurfaceOptions::staircaseGapPerSpacing 0
};

struct Row {
  std::string name, method;
  std::size_t slices = 0, triangles = 0;
  double ms = 0, indicesPerTri = 0, hausdorff = -1, resliceP95 = -1, volumeMl = 0, trueVolumeMl = 0;
  bool closed = false;
  long long euler = 0;
};

std::vector<Row> gRows;

void printRow(const Row& r) {
  std::printf("%-22s %-16s %4zu %7zu %9.3f %6.3f %8s %8s %9.3f %9s %-6s %3lld\n", r.name.c_str(),
              r.method.c_str(), r.slices, r.triangles, r.ms, r.indicesPerTri,
              r.hausdorff < 0 ? "-" : std::to_string(r.hausdorff).substr(0, 6).c_str(),
              r.resliceP95 < 0 ? "-" : std::to_string(r.resliceP95).substr(0, 6).c_str(),
              r.volumeMl,
              r.trueVolumeMl > 0 ? std::to_string(r.trueVolumeMl).substr(0, 7).c_str() : "-",
              r.closed ? "yes" : "NO", r.euler);
  gRows.push_back(r);
}

Row measure(const Case& c, const std::string& method, const StripMesh& mesh, double ms,
            double stripCost, const StripMesh* truth) {
  const MeshStats st = computeMeshStats(mesh);
  Row r;
  r.name = c.name;
  r.method = method;
  r.slices = c.stack.slices.size();
  r.triangles = st.triangles;
  r.ms = ms;
  r.indicesPerTri = stripCost;
  r.volumeMl = st.volumeMl;
  r.trueVolumeMl = c.hasTruth ? shapeVolumeMl(c.shape) : c.trueVolumeMl;
  r.closed = st.isWatertight && st.isConsistentlyOriented;
  r.euler = static_cast<long long>(st.euler);
  if (truth != nullptr) r.hausdorff = surfaceDistance(mesh, *truth, 0.2).hausdorff;
  r.resliceP95 = resliceError(mesh, c.stack).p95Mm;
  return r;
}

void runCase(const Case& c, int repeats) {
  const StripMesh truth = c.hasTruth ? trueSurfaceMesh(c.shape, 600, 900) : c.truthMesh;
  const bool haveTruth = !truth.vertices.empty();
  // The default row, then the variants the case asks for, side by side in one run.
  struct Variant {
    std::string method;
    SurfaceOptions options;
  };
  std::vector<Variant> variants{{"contessa", {}}};
  if (c.alsoMaxEdgeMm > 0.0) {
    SurfaceOptions o;
    o.maxEdgeMm = c.alsoMaxEdgeMm;
    variants.push_back(
        {"contessa-edge" + std::to_string(static_cast<int>(c.alsoMaxEdgeMm)) + "mm", o});
  }
  if (c.alsoNoGapStaircase) {
    SurfaceOptions o;
    o.staircaseGapPerSpacing = 0.0;
    variants.push_back({"contessa-gap0", o});
  }
  for (const Variant& v : variants) {
    StripMesh mesh;
    double best = 1e300;
    for (int k = 0; k < repeats; ++k) {
      const auto t0 = Clock::now();
      auto m = reconstruct(c.stack, v.options);
      best = std::min(best, msSince(t0));
      if (!m) {
        std::printf("%s: %s\n", c.name.c_str(), m.error().message.c_str());
        return;
      }
      mesh = std::move(*m);
    }
    const MeshStats st = computeMeshStats(mesh);
    printRow(measure(c, v.method, mesh, best, st.indicesPerTriangle, haveTruth ? &truth : nullptr));
  }
#if CONTESSA_HAVE_VTK
  const int peerRepeats = std::max(3, repeats / 20);
  const bench::PeerResult mc = bench::runVtkMarchingCubes(c.stack, 0.5, peerRepeats);
  printRow(measure(c, "vtk-mcubes-0.5mm", mc.mesh, mc.ms, mc.stripIndicesPerTriangle,
                   haveTruth ? &truth : nullptr));
  const bench::PeerResult vc = bench::runVtkVoxelContours(c.stack, peerRepeats);
  printRow(measure(c, "vtk-voxelcontour", vc.mesh, vc.ms, vc.stripIndicesPerTriangle,
                   haveTruth ? &truth : nullptr));
#endif
}

// The implicit solids of issue 3 with their topology (Euler characteristic, components).
struct Solid {
  const char* name;
  ImplicitShape shape;
  long long euler;
  std::size_t components;
};
std::vector<Solid> implicitSolids() {
  return {Solid{"tube split 1-2", tubeSplit2(), 2, 1},
          Solid{"tube split 1-3", tubeSplit3(), 2, 1},
          Solid{"torus lying", torusLying(), 0, 1},
          Solid{"torus standing", torusStanding(), 0, 1},
          Solid{"bowl", bowl(), 2, 1},
          Solid{"two bodies", twoBodies(), 4, 2},
          Solid{"island in hole", islandInHole(), 4, 2},
          Solid{"C closing to O", cShapeToO(), 2, 1},
          Solid{"oblique rod", obliqueRod(), 2, 1},
          Solid{"oblique channel", obliqueChannel(), 0, 1}};
}

// The guarantees over many cuts of the implicit solids: 7 slice counts x 3 offsets of the
// slice planes (a third of a spacing either way, and slab centres) per solid. A surface is
// right when it is closed, consistently oriented, free of self-intersection and has the
// solid's Euler characteristic and components; the wrong ones are listed.
void topologySweep() {
  int wrong = 0, total = 0;
  std::printf(
      "\nTopology sweep (implicit solids at 8-60 slices, planes shifted by -0.3, 0, +0.27 "
      "spacing):\n");
  for (const Solid& p : implicitSolids()) {
    for (const std::size_t count : {8, 10, 15, 20, 25, 40, 60}) {
      for (const double shift : {-0.3, 0.0, 0.27}) {
        std::vector<double> zs = slabCentresOf(p.shape, count);
        const double spacing = zs[1] - zs[0];
        for (double& z : zs) z += shift * spacing;
        ContourStack stack = sliceImplicit(p.shape, zs, 0.25);
        std::erase_if(stack.slices, [](const SliceContours& s) { return s.contours.empty(); });
        ++total;
        auto mesh = reconstruct(stack, SurfaceOptions{});
        if (!mesh) {
          std::printf("  %s, %zu slices, shift %+.2f: %s\n", p.name, count, shift,
                      mesh.error().message.c_str());
          ++wrong;
          continue;
        }
        const MeshStats st = computeMeshStats(*mesh);
        const std::size_t crossings = countSelfIntersections(*mesh, 0, nullptr);
        if (st.isWatertight && st.isConsistentlyOriented && st.euler == p.euler &&
            st.components == p.components && crossings == 0) {
          continue;
        }
        ++wrong;
        std::printf(
            "  %s, %zu slices, shift %+.2f: closed %s, Euler %lld, %zu components, %zu "
            "intersecting pairs\n",
            p.name, count, shift, st.isWatertight && st.isConsistentlyOriented ? "yes" : "NO",
            static_cast<long long>(st.euler), st.components, crossings);
      }
    }
  }
  std::printf("  %d of %d right\n", total - wrong, total);
}

// addSlice cost at slice 4 vs slice 400 on a long lobed tube (every slice the same shape,
// so only the mesh size differs). Median over repetitions of each slice's own time.
void incrementalFlatness(int reps, bool threeTubes) {
  RadialShape tube = cylinderShape(15.0, 401.0);
  tube.lobe3 = 0.08;
  const auto zs = slabCentres(tube, 401);
  ContourStack stack = sliceShape(tube, zs, 200, 0.0);
  if (threeTubes) {  // a tube with a hole beside a second solid tube: nesting, overlap, holes
    for (auto& sl : stack.slices) {
      Polygon hole, other;
      for (int k = 0; k < 80; ++k) {
        const double t = 2.0 * 3.141592653589793 * k / 80.0;
        hole.points.push_back({5.0 * std::cos(t), 5.0 * std::sin(t)});
        other.points.push_back({40.0 + 8.0 * std::cos(t), 8.0 * std::sin(t)});
      }
      sl.contours.push_back(hole);
      sl.contours.push_back(other);
    }
  }
  std::vector<std::vector<double>> us(zs.size());
  for (int r = 0; r < reps; ++r) {
    SurfaceBuilder b;
    for (std::size_t k = 0; k < stack.slices.size(); ++k) {
      const auto t0 = Clock::now();
      auto d = b.addSlice(stack.slices[k]);
      us[k].push_back(msSince(t0) * 1000.0);
      if (!d) return;
    }
  }
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  // Slices 4 and 400 alone, and the medians of the windows 4-13 and 391-400 (less noise).
  std::vector<double> early, late;
  for (std::size_t k = 4; k < 14; ++k) early.push_back(median(us[k]));
  for (std::size_t k = 391; k <= 400; ++k) late.push_back(median(us[k]));
  const double m4 = median(us[4]), m400 = median(us[400]);
  std::printf("\naddSlice on a 401-slice %s, median of %d runs:\n",
              threeTubes ? "stack of a tube with a hole beside a second tube (3 contours per slice)"
                         : "tube (200 points per contour)",
              reps);
  std::printf("  slice 4: %.2f us   slice 400: %.2f us   ratio %.3f\n", m4, m400, m400 / m4);
  std::printf("  slices 4-13: %.2f us   slices 391-400: %.2f us   ratio %.3f\n", median(early),
              median(late), median(late) / median(early));
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  const char* jsonPath = nullptr;
  const char* only = nullptr;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0)
      quick = true;
    else if (std::strcmp(argv[i], "--json") == 0 && i + 1 < argc)
      jsonPath = argv[++i];
    else if (std::strcmp(argv[i], "--only") == 0 && i + 1 < argc)
      only = argv[++i];
    else if (std::strcmp(argv[i], "--write-fixtures") == 0 && i + 1 < argc) {
      // The analytic prostate-like stacks as contour files (an explicit regeneration step).
      RadialShape s = prostateShape();
      const std::string dir = argv[++i];
      bool ok = writeContourStack(sliceShape(s, slabCentres(s, 18), 180, 0.1),
                                  dir + "/prostate_like_18.json")
                    .has_value();
      s.zMinMm = -27.0;
      s.zMaxMm = 27.0;
      ok = ok && writeContourStack(sliceShape(s, slabCentres(s, 18), 180, 0.1),
                                   dir + "/prostate_like_18_3mm.json")
                     .has_value();
      return ok ? 0 : 1;
    } else {
      std::fprintf(stderr,
                   "usage: contessa_bench [--quick] [--json FILE] [--only TEXT|sweep] | "
                   "--write-fixtures DIR\n");
      return 2;
    }
  }
  const int repeats = quick ? 20 : 300;
  std::vector<Case> cases;
  {
    const RadialShape s = prostateShape();
    cases.push_back(
        {"prostate-like 18", sliceShape(s, slabCentres(s, 18), 180, 0.1), true, s, {}, 0.0});
    RadialShape s3 = s;  // the same gland 54 mm long: slices 3 mm apart
    s3.zMinMm = -27.0;
    s3.zMaxMm = 27.0;
    cases.push_back({"prostate-like 18 @3mm",
                     sliceShape(s3, slabCentres(s3, 18), 180, 0.1),
                     true,
                     s3,
                     {},
                     0.0});
    const RadialShape sp = sphereShape(20.0);
    cases.push_back(
        {"sphere r20 40", sliceShape(sp, slabCentres(sp, 40), 240, 0.0), true, sp, {}, 0.0});
    const RadialShape el = ellipsoidShape(25.0, 15.0, 30.0);
    cases.push_back(
        {"ellipsoid 30", sliceShape(el, slabCentres(el, 30), 200, 0.0), true, el, {}, 0.0});
    RadialShape ob = ellipsoidShape(14.0, 8.0, 20.0);
    ob.shiftPerMm = Vec2{0.6, -0.3};
    ob.twistRadPerMm = 0.03;
    cases.push_back(
        {"oblique twisted 20", sliceShape(ob, slabCentres(ob, 20), 160, 0.0), true, ob, {}, 0.0});
  }
  // Several contours per slice (issue 3): implicit solids with their true surfaces.
  {
    // 30 slices (about 1.2 mm apart), and 12 (about 3 mm apart, where caps and ridges show).
    for (const std::size_t count : {std::size_t{30}, std::size_t{12}}) {
      for (const Solid& p : implicitSolids()) {
        const std::string name = count == 30 ? std::string(p.name) : std::string(p.name) + " /12";
        Case c{name,
               sliceImplicit(p.shape, slabCentresOf(p.shape, count), 0.25),
               false,
               {},
               implicitSurfaceMesh(p.shape, 0.4),
               implicitVolumeMl(p.shape, 0.25)};
        cases.push_back(std::move(c));
      }
    }
    // CGAL's bunny (scaled to 10 cm) cut every 1, 2 and 3 mm, and its femur (scaled to 40 cm,
    // genus 2) every 3 mm; each slice in the middle of its slab.
    struct M {
      const char* name;
      const char* file;
      float scale;
      double spacingMm;
      char axis = 'z';  // the mesh's axis the slices are stacked along
    };
    // The bunny and the femur also cut along their x and y axes (the mesh turned so that axis
    // is z).
    for (const M& m :
         {M{"bunny @1mm", "bunny00.off", 100.0F, 1.0}, M{"bunny @2mm", "bunny00.off", 100.0F, 2.0},
          M{"bunny @3mm", "bunny00.off", 100.0F, 3.0}, M{"femur @3mm", "femur.off", 400.0F, 3.0},
          M{"bunny along x @2mm", "bunny00.off", 100.0F, 2.0, 'x'},
          M{"bunny along x @3mm", "bunny00.off", 100.0F, 3.0, 'x'},
          M{"bunny along y @2mm", "bunny00.off", 100.0F, 2.0, 'y'},
          M{"bunny along y @3mm", "bunny00.off", 100.0F, 3.0, 'y'},
          M{"femur along x @3mm", "femur.off", 400.0F, 3.0, 'x'},
          M{"femur along y @3mm", "femur.off", 400.0F, 3.0, 'y'}}) {
      auto mesh = readOff(std::string(CONTESSA_SOURCE_DIR) + "/../shared/data/meshes/" + m.file);
      if (!mesh) continue;
      for (Vec3f& v : mesh->vertices) {
        v = Vec3f{v.x * m.scale, v.y * m.scale, v.z * m.scale};
        if (m.axis == 'x') v = Vec3f{v.y, v.z, v.x};  // a cyclic turn: the mesh stays outward
        if (m.axis == 'y') v = Vec3f{v.z, v.x, v.y};
      }
      const MeshStats bs = computeMeshStats(*mesh);
      std::vector<double> zs;
      for (double z = bs.boundsMinMm.z + 0.5 * m.spacingMm; z < bs.boundsMaxMm.z; z += m.spacingMm)
        zs.push_back(z);
      std::size_t open = 0;
      ContourStack st = sliceMesh(*mesh, zs, &open);
      std::erase_if(st.slices, [](const SliceContours& s) { return s.contours.empty(); });
      // The bunny at 1 mm also with 2 mm longest edges (SurfaceOptions::maxEdgeMm).
      // Each also without the gap staircase (SurfaceOptions::staircaseGapPerSpacing 0).
      cases.push_back({m.name,
                       std::move(st),
                       false,
                       {},
                       *mesh,
                       bs.volumeMl,
                       m.spacingMm == 1.0 ? 2.0 : 0.0,
                       true});
    }
  }
  for (const char* f : {"eclipse_bladder", "eclipse_rectum", "eclipse_ptv"}) {
    std::vector<std::string> w;
    auto st = readContourStack(std::string(CONTESSA_SOURCE_DIR) + "/fixtures/" + f + ".json", &w);
    if (st) cases.push_back({f, *st, false, {}, {}, 0.0});
  }
  std::printf("%-22s %-16s %4s %7s %9s %6s %8s %8s %9s %9s %-6s %3s\n", "stack", "method", "sl",
              "tris", "ms", "idx/t", "hausd", "resl95", "vol mL", "true mL", "closed", "eu");
  for (const Case& c : cases) {
    if (only == nullptr || c.name.find(only) != std::string::npos) runCase(c, repeats);
  }
  if (only != nullptr) {  // "--only sweep": the topology sweep alone
    if (std::strcmp(only, "sweep") == 0) topologySweep();
    return 0;
  }
#if !CONTESSA_HAVE_VTK
  std::printf("(VTK not found at configure time: install libvtk9-dev for the peer columns)\n");
#endif
  incrementalFlatness(quick ? 5 : 25, false);
  incrementalFlatness(quick ? 5 : 25, true);
  topologySweep();
  if (jsonPath != nullptr) {
    std::ofstream out(jsonPath);
    out << "[\n";
    for (std::size_t i = 0; i < gRows.size(); ++i) {
      const Row& r = gRows[i];
      out << "  {\"stack\":\"" << r.name << "\",\"method\":\"" << r.method
          << "\",\"triangles\":" << r.triangles << ",\"ms\":" << r.ms
          << ",\"indices_per_triangle\":" << r.indicesPerTri << ",\"hausdorff_mm\":" << r.hausdorff
          << ",\"reslice_p95_mm\":" << r.resliceP95 << ",\"volume_ml\":" << r.volumeMl
          << ",\"closed\":" << (r.closed ? "true" : "false") << "}"
          << (i + 1 < gRows.size() ? "," : "") << "\n";
    }
    out << "]\n";
  }
  return 0;
}
