#include <doctest/doctest.h>

#include <sys/wait.h>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>

#include "recon/contour_stack_io.hpp"
#include "recon/mesh_io.hpp"
#include "recon/metrics.hpp"
#include "support/cli_run.hpp"
#include "support/paths.hpp"

using namespace contessa;

using test::fixture;
using test::runContessa;
using test::slurp;
using Run = test::CliRun;

TEST_SUITE("apps") {
  TEST_CASE("contessa recon writes the surface and every statistic the stats file promises") {
    const auto dir = test::scratchDir("cli-recon");
    const auto surface = dir / "bladder.vtk";
    const auto stats = dir / "stats.json";
    const Run r = runContessa("recon " + fixture("eclipse_bladder.json") + " -o " +
                              surface.string() + " --stats-json " + stats.string() + " --repeat 3");
    INFO(r.err);
    REQUIRE(r.exitCode == 0);
    CHECK(r.out.find("closed") != std::string::npos);
    const auto j = nlohmann::json::parse(slurp(stats));
    for (const char* key :
         {"triangles", "vertices", "strips", "fans", "triangles_in_strips", "indices_per_triangle",
          "watertight", "boundary_edges", "nonmanifold_edges", "components", "euler", "volume_ml",
          "area_mm2", "min_angle_deg_p5", "build_ms"}) {
      CHECK_MESSAGE(j.contains(key), key);
    }
    CHECK(j["watertight"] == true);
    CHECK(j["euler"] == 2);
    CHECK(j["components"] == 1);
    CHECK(j["boundary_edges"] == 0);
    CHECK(j["repeat"] == 3);
    CHECK(j["build_ms"].get<double>() > 0.0);
    CHECK(j["reslice_error_mm_max"].get<double>() <= 0.3 + 1e-4);
    CHECK(j["self_intersections"] == 0);
    CHECK(j["staircase_steps"] == 0);
    // The file on disk is the surface the statistics describe.
    auto mesh = recon::readMesh(surface);
    REQUIRE(mesh.has_value());
    const auto st = recon::computeMeshStats(*mesh);
    CHECK(st.triangles == j["triangles"].get<std::size_t>());
    CHECK(st.strips == j["strips"].get<std::size_t>());
    CHECK(st.volumeMl == doctest::Approx(j["volume_ml"].get<double>()).epsilon(1e-4));
  }

  TEST_CASE("every surface format the command writes reads back closed") {
    for (const char* ext : {"ply", "stl", "obj", "vtk"}) {
      CAPTURE(ext);
      const auto dir = test::scratchDir("cli-formats");
      const auto out = dir / (std::string("s.") + ext);
      const Run r = runContessa("recon " + fixture("eclipse_ptv.json") + " -o " + out.string() +
                                " --tolerance-mm 0.5 --quiet");
      REQUIRE(r.exitCode == 0);
      CHECK(r.out.empty());
      auto mesh = recon::readMesh(out);
      REQUIRE(mesh.has_value());
      CHECK(recon::computeMeshStats(*mesh).isWatertight);
    }
  }

  TEST_CASE("--max-edge-mm bounds the contour edges: more triangles, still closed") {
    const auto dir = test::scratchDir("cli-max-edge");
    auto run = [&](const std::string& extra, const char* name) {
      const Run r =
          runContessa("recon " + fixture("eclipse_bladder.json") + " -o " +
                      (dir / (std::string(name) + ".ply")).string() + " --stats-json " +
                      (dir / (std::string(name) + ".json")).string() + " --quiet" + extra);
      REQUIRE(r.exitCode == 0);
      return nlohmann::json::parse(slurp(dir / (std::string(name) + ".json")));
    };
    const auto plain = run("", "plain"), bounded = run(" --max-edge-mm 2", "bounded");
    CHECK(bounded["max_edge_mm"].get<double>() == 2.0);
    CHECK(plain["max_edge_mm"].get<double>() == 0.0);
    CHECK(bounded["watertight"] == true);
    CHECK(bounded["triangles"].get<std::size_t>() > 2 * plain["triangles"].get<std::size_t>());
    CHECK(bounded["reslice_error_mm_max"].get<double>() <= 0.3 + 1e-4);
    CHECK(bounded["volume_ml"].get<double>() ==
          doctest::Approx(plain["volume_ml"].get<double>()).epsilon(0.02));
  }

  TEST_CASE(
      "contessa recon reports the left lung free of self-intersections, with its staircases") {
    // dicompyler's left lung: band steps whose tilings crossed themselves, whose sections lie
    // more than four spacings apart, or where parts branch, start or end and the tiling
    // strayed from the staircase by more than 0.35 spacings are tiled as staircases (33; 32
    // with --continuation-reach 0); the statistics say so.
    const auto dir = test::scratchDir("cli-lung");
    const std::string rtss = (test::sharedDataDir() / "dicompyler-rtss" / "rtss.dcm").string();
    const Run r =
        runContessa("recon " + rtss + " --roi 'Lt Lung' -o " + (dir / "lung.ply").string() +
                    " --stats-json " + (dir / "s.json").string());
    INFO(r.err);
    REQUIRE(r.exitCode == 0);
    CHECK(r.out.find("0 intersecting triangle pairs; 33 band steps tiled as staircases") !=
          std::string::npos);
    const auto j = nlohmann::json::parse(slurp(dir / "s.json"));
    CHECK(j["self_intersections"] == 0);
    CHECK(j["staircase_steps"] == 33);
    CHECK(j["watertight"] == true);
    // --staircase-gap 0: the steps that crossed or strayed; with --staircase-deviation 0 too,
    // only those that crossed; --staircase-gap 3: more than by default.
    const Run crossing =
        runContessa("recon " + rtss + " --roi 'Lt Lung' --staircase-gap 0 -o " +
                    (dir / "crossing.ply").string() + " --stats-json " + (dir / "c.json").string());
    REQUIRE(crossing.exitCode == 0);
    const auto cj = nlohmann::json::parse(slurp(dir / "c.json"));
    CHECK(cj["staircase_steps"] == 26);
    CHECK(cj["self_intersections"] == 0);
    const Run crossingOnly = runContessa(
        "recon " + rtss + " --roi 'Lt Lung' --staircase-gap 0 --staircase-deviation 0 -o " +
        (dir / "crossing-only.ply").string() + " --stats-json " + (dir / "co.json").string());
    REQUIRE(crossingOnly.exitCode == 0);
    const auto coj = nlohmann::json::parse(slurp(dir / "co.json"));
    CHECK(coj["staircase_steps"] == 4);
    CHECK(coj["self_intersections"] == 0);
    const Run wide =
        runContessa("recon " + rtss + " --roi 'Lt Lung' --staircase-gap 3 -o " +
                    (dir / "wide.ply").string() + " --stats-json " + (dir / "w.json").string());
    REQUIRE(wide.exitCode == 0);
    const auto w = nlohmann::json::parse(slurp(dir / "w.json"));
    CHECK(w["staircase_steps"].get<int>() > 33);
    CHECK(w["self_intersections"] == 0);
    CHECK(w["watertight"] == true);
    CHECK(w["reslice_error_mm_max"].get<double>() <= 0.3 + 1e-4);
    const Run bad = runContessa("recon " + rtss + " --roi 'Lt Lung' --staircase-gap -1 -o " +
                                (dir / "bad.ply").string());
    CHECK(bad.exitCode == 2);
    CHECK(bad.err.find("--staircase-gap") != std::string::npos);
    const Run badDeviation =
        runContessa("recon " + rtss + " --roi 'Lt Lung' --staircase-deviation x -o " +
                    (dir / "bad.ply").string());
    CHECK(badDeviation.exitCode == 2);
    CHECK(badDeviation.err.find("--staircase-deviation") != std::string::npos);
    // --continuation-reach 0: no sideways links of lone sections, one staircase fewer.
    const Run noReach =
        runContessa("recon " + rtss + " --roi 'Lt Lung' --continuation-reach 0 -o " +
                    (dir / "noreach.ply").string() + " --stats-json " + (dir / "n.json").string());
    REQUIRE(noReach.exitCode == 0);
    CHECK(nlohmann::json::parse(slurp(dir / "n.json"))["staircase_steps"] == 32);
    // --keep-area: the lung's sections are large (each loses under 2% to the tessellation):
    // the same surface, still clean.
    const Run kept =
        runContessa("recon " + rtss + " --roi 'Lt Lung' --keep-area -o " +
                    (dir / "kept.ply").string() + " --stats-json " + (dir / "k.json").string());
    REQUIRE(kept.exitCode == 0);
    const auto kj = nlohmann::json::parse(slurp(dir / "k.json"));
    CHECK(kj["watertight"] == true);
    CHECK(kj["self_intersections"] == 0);
    const Run badReach =
        runContessa("recon " + rtss + " --roi 'Lt Lung' --continuation-reach -2 -o " +
                    (dir / "bad.ply").string());
    CHECK(badReach.exitCode == 2);
    CHECK(badReach.err.find("--continuation-reach") != std::string::npos);
  }

  TEST_CASE("contessa recon --keep-area gives a thin tube its volume back") {
    // A cylinder of radius 4 mm, 21 slices 1 mm apart: at the 0.3 mm tolerance the
    // tessellation keeps about 8 of each circle's 200 points, an inscribed polygon 8% short.
    const auto dir = test::scratchDir("cli-keep-area");
    recon::ContourStack stack;
    for (int k = 0; k <= 20; ++k) {
      recon::SliceContours s;
      s.zMm = static_cast<double>(k);
      recon::Polygon c;
      for (int i = 0; i < 200; ++i) {
        const double t = 2.0 * std::numbers::pi * i / 200.0;
        c.points.push_back({4.0 * std::cos(t), 4.0 * std::sin(t)});
      }
      s.contours.push_back(std::move(c));
      stack.slices.push_back(std::move(s));
    }
    REQUIRE(recon::writeContourStack(stack, dir / "tube.json").has_value());
    const double prismMl = std::numbers::pi * 16.0 * 21.0 / 1000.0;  // a slab per slice
    auto volumeOf = [&](const std::string& extra, const char* name) {
      const Run r = runContessa("recon " + (dir / "tube.json").string() + extra + " -o " +
                                (dir / (std::string(name) + ".ply")).string() + " --stats-json " +
                                (dir / (std::string(name) + ".json")).string());
      REQUIRE(r.exitCode == 0);
      return nlohmann::json::parse(slurp(dir / (std::string(name) + ".json")))["volume_ml"]
          .get<double>();
    };
    const double plain = volumeOf("", "plain"), kept = volumeOf(" --keep-area", "kept");
    // Measured: 0.962 mL plain (-8.9%), 1.0554 with --keep-area (-0.02%), 410 triangles both.
    CHECK(plain < 0.95 * prismMl);
    CHECK(kept == doctest::Approx(prismMl).epsilon(0.02));
  }

  TEST_CASE("contessa recon reads a structure from a DICOM RT structure set") {
    const auto dir = test::scratchDir("cli-dicom");
    const std::string rtss =
        (test::sharedDataDir() / "slicerrt-eclipse-prostate" / "RS.EclipseProstatePhantom.dcm")
            .string();
    const Run listed = runContessa("recon " + rtss + " -o " + (dir / "x.ply").string());
    CHECK(listed.exitCode == 2);
    CHECK(listed.err.find("'Bladder'") != std::string::npos);
    const Run r = runContessa("recon " + rtss + " --roi Bladder -o " + (dir / "b.ply").string() +
                              " --stats-json " + (dir / "s.json").string());
    INFO(r.err);
    REQUIRE(r.exitCode == 0);
    const auto j = nlohmann::json::parse(slurp(dir / "s.json"));
    CHECK(j["watertight"] == true);
    CHECK(j["volume_ml"].get<double>() ==
          doctest::Approx(116.8).epsilon(0.03));  // Eclipse's own volume
    const Run bad = runContessa("recon " + rtss + " --roi Kidney -o " + (dir / "k.ply").string());
    CHECK(bad.exitCode == 2);
    CHECK(bad.err.find("Kidney") != std::string::npos);
  }

  TEST_CASE("bad input exits with 2 and one message saying what and where") {
    const auto dir = test::scratchDir("cli-bad");
    auto write = [&](const char* name, const std::string& text) {
      std::ofstream(dir / name) << text;
      return (dir / name).string();
    };
    const std::string head = R"({"format":"contessa-contours","version":1,"units":"mm","slices":[)";
    struct Case {
      std::string args, expect;
    };
    const std::string out = " -o " + (dir / "x.ply").string();
    const std::vector<Case> cases{
        {"recon " + write("trunc.json", head + R"({"z":0,"contours":[{"points":[[0,0],[1,)") + out,
         "trunc.json: not valid JSON at byte"},
        {"recon " +
             write("cross.json",
                   head + R"({"z":0,"contours":[{"points":[[0,0],[2,2],[2,0],[0,2]]}]}]})") +
             out,
         "cross.json: slice 0, contour 0: contour crosses itself"},
        {"recon " +
             write(
                 "order.json",
                 head +
                     R"({"z":1,"contours":[{"points":[[0,0],[1,0],[0,1]]}]},{"z":0,"contours":[{"points":[[0,0],[1,0],[0,1]]}]}]})") +
             out,
         "slice 1 (z = 0) is not above slice 0"},
        {"recon " + write("empty.json", head + "]}") + out, "empty.json: the stack has no slices"},
        {"recon " +
             write(
                 "overlap.json",
                 head +
                     R"({"z":0,"contours":[{"points":[[0,0],[4,0],[4,4],[0,4]]},{"points":[[2,2],[6,2],[6,6],[2,6]]}]}]})") +
             out,
         "overlap.json: slice 0: contour 0"},
        {"recon " +
             write("ver.json",
                   R"({"format":"contessa-contours","version":7,"units":"mm","slices":[]})") +
             out,
         "ver.json: \"version\" must be 1"},
        {"recon /nonexistent.json" + out, "/nonexistent.json: cannot read"},
        {"recon " + fixture("eclipse_ptv.json") + " -o " + (dir / "x.xyz").string(), "xyz"},
        {"recon " + fixture("eclipse_ptv.json"), "missing -o"},
        {"recon " + fixture("eclipse_ptv.json") + out + " --tolerance-mm -1", "--tolerance-mm"},
        {"recon " + fixture("eclipse_ptv.json") + out + " --max-edge-mm x", "--max-edge-mm"},
        {"recon " + fixture("eclipse_ptv.json") + out + " --frobnicate",
         "unknown option --frobnicate"},
        {"frobnicate", "unknown command"},
    };
    for (const Case& c : cases) {
      CAPTURE(c.args);
      const Run r = runContessa(c.args);
      CHECK(r.exitCode == 2);
      CHECK_MESSAGE(r.err.find(c.expect) != std::string::npos, r.err);
    }
    CHECK_FALSE(std::filesystem::exists(dir / "x.ply"));
  }

  TEST_CASE("--merge-overlaps joins a slice's overlapping contours instead of refusing them") {
    // Two slices of two overlapping 4 mm squares (6 x 6 mm in all): refused as they are
    // (exit 2, the overlapping contours named), one 28 mm² part per slice with the option.
    const auto dir = test::scratchDir("cli-merge");
    const std::string slice =
        R"({"contours":[{"points":[[0,0],[4,0],[4,4],[0,4]]},{"points":[[6,6],[2,6],[2,2],[6,2]]}]})";
    const auto input = dir / "overlap.json";
    std::ofstream(input) << R"({"format":"contessa-contours","version":1,"units":"mm","slices":[)" +
                                slice.substr(0, 1) + R"("z":0,)" + slice.substr(1) + "," +
                                slice.substr(0, 1) + R"("z":2,)" + slice.substr(1) + "]}";
    const Run refused = runContessa("recon " + input.string() + " -o " + (dir / "x.ply").string());
    CHECK(refused.exitCode == 2);
    CHECK(refused.err.find("slice 0: contour 0 (edge") != std::string::npos);
    const Run r =
        runContessa("recon " + input.string() + " --merge-overlaps -o " + (dir / "m.ply").string() +
                    " --stats-json " + (dir / "m.json").string());
    INFO(r.err);
    REQUIRE(r.exitCode == 0);
    CHECK(r.err.find("slice 1: 2 overlapping or touching contours merged into 1") !=
          std::string::npos);
    const auto j = nlohmann::json::parse(slurp(dir / "m.json"));
    CHECK(j["merged_groups"] == 2);
    CHECK(j["merged_slices"] == 2);
    CHECK(j["watertight"] == true);
    CHECK(j["components"] == 1);
    CHECK(j["reslice_error_mm_max"].get<double>() <= 0.3 + 1e-4);
    // At least the prism of the union (16 + 16 - 4 mm²) over the 2 mm between the slices
    // (the caps beyond them add to it).
    CHECK(j["volume_ml"].get<double>() > 0.028 * 2.0);
  }
}
