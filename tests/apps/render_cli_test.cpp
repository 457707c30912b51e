// Tests for `contessa render`: every surface format issue 2 writes renders to a PNG on both
// backends; bad input exits 2, no OpenGL at all exits 3.
#include <doctest/doctest.h>

#include <sys/wait.h>
#include <filesystem>
#include <fstream>

#include "recon/segment_image.hpp"
#include "support/cli_run.hpp"
#include "support/paths.hpp"

using namespace contessa;
using test::runContessa;

namespace {

// One scratch folder per test process (scratchDir makes a new one per call).
const std::filesystem::path& dir() {
  static const std::filesystem::path d = test::scratchDir("render_cli");
  return d;
}

// A reconstructed surface of the bundled prostate-like stack in the given format.
std::string surface(const char* ext) {
  const auto path = dir() / (std::string("prostate.") + ext);
  if (!std::filesystem::exists(path)) {
    const auto r = runContessa("recon " + test::fixture("prostate_like_18.json") + " -o " +
                               path.string() + " --quiet");
    REQUIRE(r.exitCode == 0);
  }
  return path.string();
}

std::size_t nonWhite(const std::filesystem::path& png) {
  auto img = recon::readGrayImage(png);
  REQUIRE_MESSAGE(img.has_value(), (img ? "" : img.error().message));
  std::size_t n = 0;
  for (const auto p : img->pixels) n += p < 215 ? 1U : 0U;
  return n;
}

}  // namespace

TEST_SUITE("apps") {
  TEST_CASE("render draws every surface format issue 2 writes, on both backends") {
    for (const char* ext : {"ply", "stl", "obj", "vtk"}) {
      for (const char* backend : {"egl", "osmesa"}) {
        CAPTURE(ext);
        CAPTURE(backend);
        const auto out = dir() / (std::string("p_") + ext + "_" + backend + ".png");
        const auto r = runContessa("render " + surface(ext) + " -o " + out.string() +
                                   " --backend " + backend + " --size 320x240");
        REQUIRE(r.exitCode == 0);
        CHECK(r.err.find(backend[0] == 'e' ? "EGL: " : "OSMesa: ") != std::string::npos);
        auto img = recon::readGrayImage(out);
        REQUIRE(img.has_value());
        CHECK(img->width == 320);
        CHECK(img->height == 240);
        CHECK(nonWhite(out) > 320 * 240 / 10);
      }
    }
  }

  TEST_CASE("render takes views, wireframe and the contours as an overlay") {
    const auto base = dir() / "front.png";
    REQUIRE(
        runContessa("render " + surface("vtk") + " -o " + base.string() + " --view front --quiet")
            .exitCode == 0);
    const auto wired = dir() / "front_wire.png";
    REQUIRE(runContessa("render " + surface("vtk") + " -o " + wired.string() +
                        " --view front --wireframe --quiet")
                .exitCode == 0);
    const auto contours = dir() / "front_contours.png";
    REQUIRE(runContessa("render " + surface("vtk") + " -o " + contours.string() +
                        " --view front --contours " + test::fixture("prostate_like_18.json") +
                        " --quiet")
                .exitCode == 0);
    CHECK(test::slurp(base) != test::slurp(wired));
    CHECK(test::slurp(base) != test::slurp(contours));
    for (const char* view : {"side", "top", "iso"}) {
      const auto out = dir() / (std::string(view) + ".png");
      CHECK(runContessa("render " + surface("ply") + " -o " + out.string() + " --view " + view +
                        " --quiet")
                .exitCode == 0);
    }
  }

  TEST_CASE("render refuses bad input with exit 2 and says what") {
    const auto out = (dir() / "bad.png").string();
    SUBCASE("an empty file") {
      const auto empty = dir() / "empty.ply";
      std::ofstream(empty).close();
      const auto r = runContessa("render " + empty.string() + " -o " + out);
      CHECK(r.exitCode == 2);
      CHECK(r.err.find("empty.ply") != std::string::npos);
    }
    SUBCASE("a malformed file") {
      const auto bad = dir() / "bad.obj";
      std::ofstream(bad) << "v 0 0 0\nv 1 0 0\nf 1 2 9\n";
      const auto r = runContessa("render " + bad.string() + " -o " + out);
      CHECK(r.exitCode == 2);
      CHECK(r.err.find("bad.obj") != std::string::npos);
    }
    SUBCASE("a surface without triangles") {
      const auto none = dir() / "points.obj";
      std::ofstream(none) << "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
      const auto r = runContessa("render " + none.string() + " -o " + out);
      CHECK(r.exitCode == 2);
      CHECK(r.err.find("no triangles") != std::string::npos);
    }
    SUBCASE("options") {
      CHECK(runContessa("render " + surface("ply") + " -o " + out + " --size 0x10").exitCode == 2);
      CHECK(runContessa("render " + surface("ply") + " -o " + out + " --size big").exitCode == 2);
      CHECK(runContessa("render " + surface("ply") + " -o " + out + " --view under").exitCode == 2);
      CHECK(runContessa("render " + surface("ply") + " -o " + out + " --backend vulkan").exitCode ==
            2);
      CHECK(
          runContessa("render " + surface("ply") + " -o " + (dir() / "x.jpg").string()).exitCode ==
          2);
      CHECK(runContessa("render " + surface("ply")).exitCode == 2);
    }
    CHECK_FALSE(std::filesystem::exists(out));
  }

  TEST_CASE("render without EGL and without OSMesa exits 3 with a clear message") {
    const std::string env =
        "CONTESSA_EGL_LIBRARY=/nonexistent/libEGL.so.1 "
        "CONTESSA_OSMESA_LIBRARY=/nonexistent/libOSMesa.so.8 ";
    const std::string bin = (test::binaryDir() / "bin" / "contessa").string();
    const auto errFile = dir() / "none.err";
    const int status = std::system((env + bin + " render " + surface("ply") + " -o " +
                                    (dir() / "none2.png").string() + " 2>" + errFile.string())
                                       .c_str());
    CHECK(WEXITSTATUS(status) == 3);
    const std::string err = test::slurp(errFile);
    CHECK(err.find("no OpenGL context") != std::string::npos);
    CHECK(err.find("/nonexistent/libEGL.so.1") != std::string::npos);
    CHECK(err.find("/nonexistent/libOSMesa.so.8") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(dir() / "none2.png"));
    // A bad surface is still exit 2 on such a machine: inputs are checked first.
    const auto empty = dir() / "empty2.stl";
    std::ofstream(empty).close();
    const int status2 = std::system((env + bin + " render " + empty.string() + " -o " +
                                     (dir() / "none3.png").string() + " 2>/dev/null")
                                        .c_str());
    CHECK(WEXITSTATUS(status2) == 2);
  }

}  // TEST_SUITE
