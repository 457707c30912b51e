// `contessa recon`: contour stack → closed strip surface, with statistics.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "apps/cli_args.hpp"
#include "apps/commands.hpp"
#include "platform/log.hpp"
#include "recon/contour_stack_io.hpp"
#include "recon/merge_overlaps.hpp"
#include "recon/mesh_io.hpp"
#include "recon/metrics.hpp"
#include "recon/reslice.hpp"
#include "recon/rtstruct_io.hpp"
#include "recon/self_intersection.hpp"
#include "recon/stack_gaps.hpp"
#include "recon/strip_mesh.hpp"
#include "recon/surface_builder.hpp"

namespace contessa::app {
namespace {

int report(const Error& e) {
  std::fprintf(stderr, "contessa recon: %s\n", e.message.c_str());
  return exitCodeFor(e);
}

Expected<void> writeText(const std::filesystem::path& path, const std::string& text) {
  if (auto ok = ensureParent(path); !ok) return ok;
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return fail(ErrorCode::Io, tmp.string() + ": cannot open for writing");
    out << text;
    if (!out.flush()) return fail(ErrorCode::Io, tmp.string() + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return fail(ErrorCode::Io, path.string() + ": cannot rename into place");
  return {};
}

}  // namespace

int runRecon(const std::vector<std::string>& argv) {
  auto parsed = parseArgs(
      argv,
      {"-o", "--out", "--tolerance-mm", "--max-edge-mm", "--staircase-gap", "--staircase-deviation",
       "--continuation-reach", "--stats-json", "--repeat", "--roi"},
      {"--quiet", "--merge-overlaps", "--keep-area"});
  if (!parsed) return report(parsed.error());
  const Args& args = *parsed;
  if (args.positional.size() != 1) {
    return report(Error{ErrorCode::BadInput, "expected exactly one input (CONTOURS.json)"});
  }
  const std::filesystem::path input = args.positional[0];
  auto outOpt = args.get("-o");
  if (!outOpt) outOpt = args.get("--out");
  if (!outOpt) return report(Error{ErrorCode::BadInput, "missing -o SURFACE.{ply,stl,obj,vtk}"});
  const std::filesystem::path output = *outOpt;
  if (auto f = recon::meshFormatFromPath(output); !f) return report(f.error());
  const bool isDicom = input.extension() == ".dcm" || args.get("--roi").has_value();
  if (isDicom && !args.get("--roi")) {
    auto rois = recon::listRtStructRois(input);
    if (!rois) return report(rois.error());
    std::string names;
    for (const auto& r : *rois) names += (names.empty() ? "" : ", ") + ("'" + r.name + "'");
    return report(Error{ErrorCode::BadInput,
                        input.string() + ": name the structure with --roi (" + names + ")"});
  }
  recon::SurfaceOptions options;
  if (auto t = args.get("--tolerance-mm")) {
    auto v = parseNumber(*t, "--tolerance-mm", 1e-6, 100.0);
    if (!v) return report(v.error());
    options.toleranceMm = *v;
  }
  if (auto t = args.get("--max-edge-mm")) {
    auto v = parseNumber(*t, "--max-edge-mm", 0.0, 1000.0);
    if (!v) return report(v.error());
    options.maxEdgeMm = *v;
  }
  if (auto t = args.get("--staircase-gap")) {
    auto v = parseNumber(*t, "--staircase-gap", 0.0, 1000.0);
    if (!v) return report(v.error());
    options.staircaseGapPerSpacing = *v;
  }
  if (auto t = args.get("--staircase-deviation")) {
    auto v = parseNumber(*t, "--staircase-deviation", 0.0, 1000.0);
    if (!v) return report(v.error());
    options.staircaseDeviationPerSpacing = *v;
  }
  if (auto t = args.get("--continuation-reach")) {
    auto v = parseNumber(*t, "--continuation-reach", 0.0, 1000.0);
    if (!v) return report(v.error());
    options.continuationReachPerSpacing = *v;
  }
  options.keepContourArea = args.has("--keep-area");
  int repeat = 1;
  if (auto r = args.get("--repeat")) {
    auto v = parseNumber(*r, "--repeat", 1, 100000);
    if (!v) return report(v.error());
    repeat = static_cast<int>(*v);
  }
  const bool quiet = args.has("--quiet");

  std::vector<std::string> warnings;
  auto stack = isDicom ? recon::readRtStructRoi(input, *args.get("--roi"), &warnings)
                       : recon::readContourStack(input, &warnings);
  for (const auto& w : warnings) log::warn(w);
  if (!stack) return report(stack.error());
  // --merge-overlaps: each slice's overlapping contours (and those closer than the tolerance)
  // become the outline of their union before the surface is built; the re-slice error is
  // then measured against the merged contours.
  std::size_t mergedGroups = 0, mergedSlices = 0;
  if (args.has("--merge-overlaps")) {
    for (std::size_t k = 0; k < stack->slices.size(); ++k) {
      auto m = recon::mergeOverlappingContours(
          stack->slices[k], input.string() + ": slice " + std::to_string(k), options.toleranceMm);
      if (!m) return report(m.error());
      if (m->groups > 0) {
        ++mergedSlices;
        mergedGroups += m->groups;
        log::warn(input.string() + ": slice " + std::to_string(k) + ": " +
                  std::to_string(m->contoursIn) + " overlapping or touching contours merged into " +
                  std::to_string(m->contoursOut));
      }
      stack->slices[k] = std::move(m->slice);
    }
  }

  // Slices much further apart than the stack's spacing (slices missing, a target lost while
  // segmenting): the surface bridges them by interpolation alone; say where.
  for (const recon::SpacingGap& g : recon::spacingGaps(*stack)) {
    char text[256];
    std::snprintf(text, sizeof text,
                  ": slices %zu and %zu (z %.2f and %.2f mm) lie %.2f mm apart, %.1f times the "
                  "stack's spacing of %.2f mm: the surface bridges the gap by interpolation alone",
                  g.lower, g.lower + 1, stack->slices[g.lower].zMm, stack->slices[g.lower + 1].zMm,
                  g.gapMm, g.gapMm / g.typicalMm, g.typicalMm);
    log::warn(input.string() + text);
  }

  // The reconstruction alone, best of N (reading, checking and writing excluded).
  recon::StripMesh mesh;
  std::size_t staircaseSteps = 0;
  double bestMs = 1e300;
  for (int k = 0; k < repeat; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    recon::SurfaceOptions o = options;
    o.expectedSlices = stack->slices.size();
    recon::SurfaceBuilder builder(o);
    for (const auto& slice : stack->slices) {
      if (auto d = builder.addSlice(slice); !d)
        return report(d.error().withContext(input.string()));
    }
    const auto t1 = std::chrono::steady_clock::now();
    bestMs = std::min(bestMs, std::chrono::duration<double, std::milli>(t1 - t0).count());
    if (k + 1 == repeat) {
      mesh = recon::compact(builder.mesh());  // drops ranges cleared by re-tiled band steps
      staircaseSteps = builder.staircaseSteps();
      for (const auto& w : builder.warnings()) log::warn(input.string() + ": " + w);
    }
  }
  if (auto d = ensureParent(output); !d) return report(d.error());
  if (auto w = recon::writeMesh(mesh, output); !w) return report(w.error());

  const recon::MeshStats st = recon::computeMeshStats(mesh);
  const recon::ResliceError rs = recon::resliceError(mesh, *stack);
  const std::size_t crossings = recon::countSelfIntersections(mesh, 0, nullptr);
  std::size_t inputPoints = 0;
  for (const auto& s : stack->slices) {
    for (const auto& c : s.contours) inputPoints += c.points.size();
  }
  nlohmann::ordered_json j;
  j["input"] = input.string();
  j["output"] = output.string();
  j["slices"] = stack->slices.size();
  j["input_points"] = inputPoints;
  j["tolerance_mm"] = options.toleranceMm;
  j["max_edge_mm"] = options.maxEdgeMm;
  j["triangles"] = st.triangles;
  j["vertices"] = st.vertices;
  j["strips"] = st.strips;
  j["fans"] = st.fans;
  j["loose_triangles"] = st.looseTriangles;
  j["triangles_in_strips"] = st.trianglesInStrips;
  j["triangles_in_fans"] = st.trianglesInFans;
  j["strip_indices"] = st.stripIndexCount;
  j["fan_indices"] = st.fanIndexCount;
  j["indices_per_triangle"] = st.indicesPerTriangle;
  j["watertight"] = st.isWatertight;
  j["boundary_edges"] = st.boundaryEdges;
  j["nonmanifold_edges"] = st.nonManifoldEdges;
  j["consistently_oriented"] = st.isConsistentlyOriented;
  j["components"] = st.components;
  j["euler"] = st.euler;
  j["volume_ml"] = st.volumeMl;
  j["area_mm2"] = st.areaMm2;
  j["min_angle_deg_min"] = st.minAngleDegMin;
  j["min_angle_deg_p5"] = st.minAngleDegP5;
  j["min_angle_deg_p50"] = st.minAngleDegP50;
  j["reslice_error_mm_p95"] = rs.p95Mm;
  j["reslice_error_mm_max"] = rs.maxMm;
  j["self_intersections"] = crossings;
  j["staircase_steps"] = staircaseSteps;
  j["merged_groups"] = mergedGroups;
  j["merged_slices"] = mergedSlices;
  j["build_ms"] = bestMs;
  j["repeat"] = repeat;
  if (auto path = args.get("--stats-json")) {
    if (auto w = writeText(*path, j.dump(2) + "\n"); !w) return report(w.error());
  }
  if (!quiet) {
    std::printf("%s: %zu slices, %zu points -> %s\n", input.string().c_str(), stack->slices.size(),
                inputPoints, output.string().c_str());
    std::printf("  %zu triangles (%zu in %zu strips, %zu in %zu fans, %zu loose), %zu vertices\n",
                st.triangles, st.trianglesInStrips, st.strips, st.trianglesInFans, st.fans,
                st.looseTriangles, st.vertices);
    std::printf("  %.3f indices per triangle; min angle p5 %.1f deg\n", st.indicesPerTriangle,
                st.minAngleDegP5);
    std::printf("  %s, %zu boundary / %zu non-manifold edges, %zu component(s), Euler %lld\n",
                st.isWatertight ? "closed" : "NOT closed", st.boundaryEdges, st.nonManifoldEdges,
                st.components, static_cast<long long>(st.euler));
    std::printf("  volume %.3f mL, area %.1f mm^2; re-slice error p95 %.3f mm, max %.3f mm\n",
                st.volumeMl, st.areaMm2, rs.p95Mm, rs.maxMm);
    std::printf("  %zu intersecting triangle pairs; %zu band steps tiled as staircases\n",
                crossings, staircaseSteps);
    std::printf("  build %.3f ms (best of %d)\n", bestMs, repeat);
  }
  return 0;
}

}  // namespace contessa::app
