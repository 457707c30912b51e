// Fuzz targets of the parsers (STYLE.md), run as tests under the suite's sanitizers (see
// mutator.hpp for why not libFuzzer): each parser gets thousands of mutated copies of real
// seed files and must return a value or an error with a message — never crash, hang, read
// out of bounds (ASan) or hit undefined behaviour (UBSan). Values returned must hold what
// the parser promises (indices within the vertices, finite coordinates).
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "acquire/frame.hpp"
#include "acquire/sequence_header.hpp"
#include "acquire/sequence_reader.hpp"
#include "fuzz/mutator.hpp"
#include "recon/contour_stack_io.hpp"
#include "recon/merge_overlaps.hpp"
#include "recon/mesh_io.hpp"
#include "recon/mesh_io_off.hpp"
#include "recon/surface_builder.hpp"
#include "support/cli_run.hpp"
#include "support/paths.hpp"

using namespace contessa;

namespace {

constexpr int kRuns = 1500;  // per seed file; a few seconds under ASan

std::string head(const std::string& bytes, std::size_t n) {
  return bytes.substr(0, std::min(n, bytes.size()));
}

void checkMesh(const recon::StripMesh& m) {
  for (const auto& v : m.vertices)
    REQUIRE((std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z)));
  for (const auto i : m.triangles) REQUIRE(i < m.vertices.size());
  for (const auto i : m.strips) REQUIRE((i == recon::kRestart || i < m.vertices.size()));
  for (const auto i : m.fans) REQUIRE((i == recon::kRestart || i < m.vertices.size()));
}

}  // namespace

TEST_SUITE("fuzz") {
  TEST_CASE("the contour stack parser survives mutated stacks, and what it accepts reconstructs") {
    const std::string seed = test::slurp(test::fixture("prostate_like_18_3mm.json"));
    REQUIRE_FALSE(seed.empty());
    test::Mutator mutator(1);
    int accepted = 0;
    for (int i = 0; i < kRuns; ++i) {
      const std::string input = mutator.mutate(seed);
      std::vector<std::string> warnings;
      auto stack = recon::parseContourStack(input, "fuzz.json", &warnings);
      if (!stack) {
        CHECK_FALSE(stack.error().message.empty());
        continue;
      }
      ++accepted;
      // Accepted input is valid input: the surface builder takes it or says why.
      auto mesh = recon::reconstruct(*stack, {});
      if (mesh) checkMesh(*mesh);
      // So does the overlap merge (recon --merge-overlaps), and what it gives the builder.
      bool merged = true;
      for (auto& slice : stack->slices) {
        auto m = recon::mergeOverlappingContours(slice, "fuzz.json", 0.3);
        if (!m) {
          CHECK_FALSE(m.error().message.empty());
          merged = false;
          break;
        }
        slice = std::move(m->slice);
      }
      if (merged) {
        auto again = recon::reconstruct(*stack, {});
        if (again) checkMesh(*again);
      }
    }
    MESSAGE(accepted << " of " << kRuns << " mutated stacks accepted");
  }

  TEST_CASE("the surface parsers survive mutated PLY, STL, OBJ, VTK and OFF files") {
    const auto dir = test::scratchDir("fuzz_mesh");
    const auto r = test::runContessa("recon " + test::fixture("prostate_like_18_3mm.json") +
                                     " -o " + (dir / "s.ply").string() + " --quiet");
    REQUIRE(r.exitCode == 0);
    for (const char* ext : {"stl", "obj", "vtk"}) {
      REQUIRE(test::runContessa("recon " + test::fixture("prostate_like_18_3mm.json") + " -o " +
                                (dir / (std::string("s.") + ext)).string() + " --quiet")
                  .exitCode == 0);
    }
    struct Seed {
      const char* name;
      recon::MeshFormat format;
      std::string bytes;
    };
    std::vector<Seed> seeds = {
        {"s.ply", recon::MeshFormat::Ply, test::slurp(dir / "s.ply")},
        {"s.stl", recon::MeshFormat::Stl, test::slurp(dir / "s.stl")},
        {"s.obj", recon::MeshFormat::Obj, head(test::slurp(dir / "s.obj"), 12000)},
        {"s.vtk", recon::MeshFormat::Vtk, head(test::slurp(dir / "s.vtk"), 12000)},
    };
    std::uint32_t seedNo = 10;
    for (const Seed& s : seeds) {
      CAPTURE(s.name);
      REQUIRE_FALSE(s.bytes.empty());
      test::Mutator mutator(seedNo++);
      for (int i = 0; i < kRuns; ++i) {
        auto mesh = recon::parseMesh(mutator.mutate(s.bytes), s.format, s.name);
        if (mesh) {
          checkMesh(*mesh);
        } else {
          CHECK_FALSE(mesh.error().message.empty());
        }
      }
    }
    const std::string off =
        head(test::slurp(test::sharedDataDir() / "meshes" / "bunny00.off"), 20000);
    REQUIRE_FALSE(off.empty());
    test::Mutator mutator(20);
    for (int i = 0; i < kRuns; ++i) {
      auto mesh = recon::parseOff(mutator.mutate(off), "bunny00.off");
      if (mesh) checkMesh(*mesh);
    }
  }

  TEST_CASE("the sequence header parser survives mutated PLUS headers") {
    const std::string mhd =
        test::slurp(test::sharedDataDir() / "plus-prostate10" / "Prostate10_video.igs.mhd");
    const std::string mha =
        head(test::slurp(test::sharedDataDir() / "plus-prostate10" / "Prostate10_tracker.igs.mha"),
             30000);
    REQUIRE_FALSE(mhd.empty());
    REQUIRE_FALSE(mha.empty());
    std::uint32_t seedNo = 30;
    for (const std::string* seed : {&mhd, &mha}) {
      test::Mutator mutator(seedNo++);
      for (int i = 0; i < kRuns; ++i) {
        auto header = acquire::parseSequenceHeader(mutator.mutate(*seed), "fuzz.mhd");
        if (!header) {
          CHECK_FALSE(header.error().message.empty());
          continue;
        }
        auto layout = acquire::layoutOf(*header, "fuzz.mhd");
        if (!layout) CHECK_FALSE(layout.error().message.empty());
      }
    }
  }

  TEST_CASE("the sequence reader survives mutated recordings, header and zlib data alike") {
    // The bundled sweep: a zlib-compressed .igs.mha (header, then one deflate stream).
    const std::string seed = test::slurp(test::fixture("phantom_prostate_16.igs.mha"));
    REQUIRE(seed.size() > 100000);
    const auto dir = test::scratchDir("fuzz_seq");
    const auto path = (dir / "m.igs.mha").string();
    test::Mutator mutator(40);
    acquire::Frame frame;
    for (int i = 0; i < 60; ++i) {
      // Keep the size manageable: the header and the first frames' data.
      const std::string input = mutator.mutate(head(seed, 200000), 3);
      std::ofstream(path, std::ios::binary) << input;
      auto reader = acquire::SequenceReader::open(path);
      if (!reader) {
        CHECK_FALSE(reader.error().message.empty());
        continue;
      }
      for (int k = 0; k < 64; ++k) {
        auto got = reader->next(frame);
        if (!got) {
          CHECK_FALSE(got.error().message.empty());
          break;
        }
        if (!*got) break;
        REQUIRE(frame.pixels.size() >=
                static_cast<std::size_t>(frame.width) * static_cast<std::size_t>(frame.height));
      }
    }
  }

}  // TEST_SUITE
