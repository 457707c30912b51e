#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "recon/mesh_io_off.hpp"
#include "recon/metrics.hpp"
#include "support/paths.hpp"

using namespace contessa;
using namespace contessa::recon;

namespace {

void writeText(const std::filesystem::path& path, std::string_view text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// The message of a parse that must fail with `code`.
std::string failure(std::string_view text, ErrorCode code = ErrorCode::BadInput) {
  const Expected<StripMesh> m = parseOff(text, "t.off");
  REQUIRE_FALSE(m.has_value());
  CHECK(m.error().code == code);
  CHECK(m.error().message.starts_with("t.off: "));
  return m.error().message;
}

}  // namespace

TEST_SUITE("recon") {
  // The meshes are CGAL's sample data in ../shared/data/meshes (CI lays ../shared out beside
  // the repository the same way). Euler numbers: V - E + F of the closed surfaces.
  TEST_CASE("the shared OFF meshes read as closed, consistently oriented surfaces") {
    struct Case {
      const char* file;
      std::size_t vertices;
      std::size_t triangles;
      std::int64_t euler;
      std::size_t components;
    };
    // bunny: genus 0; femur: genus 2 (two holes through the bone); bones: 26 closed
    // genus-0 bones (Euler 2 each).
    for (const Case c :
         {Case{"bunny00.off", 37706, 75408, 2, 1}, Case{"femur.off", 3897, 7798, -2, 1},
          Case{"bones.off", 2154, 4204, 52, 26}}) {
      INFO(c.file);
      const Expected<StripMesh> mesh = readOff(test::sharedDataDir() / "meshes" / c.file);
      REQUIRE(mesh.has_value());
      CHECK(mesh->vertices.size() == c.vertices);
      const MeshStats st = computeMeshStats(*mesh);
      CHECK(st.triangles == c.triangles);
      CHECK(st.isWatertight);
      CHECK(st.isConsistentlyOriented);
      CHECK(st.euler == c.euler);
      CHECK(st.components == c.components);
    }
  }

  TEST_CASE("a truncated OFF file is an error naming the file and the line") {
    const auto path = test::scratchDir("mesh_io_off") / "cut.off";
    writeText(path, "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n");
    const Expected<StripMesh> m = readOff(path);
    REQUIRE_FALSE(m.has_value());
    CHECK(m.error().code == ErrorCode::BadInput);
    CHECK(m.error().message.starts_with(path.string() + ": line 8: "));
    CHECK(m.error().message.find("2 of 4 faces") != std::string::npos);
  }

  TEST_CASE("a missing OFF file is an I/O error") {
    const Expected<StripMesh> m = readOff(test::scratchDir("mesh_io_off") / "none.off");
    REQUIRE_FALSE(m.has_value());
    CHECK(m.error().code == ErrorCode::Io);
  }

  TEST_CASE("OFF comments, counts on the keyword line, colours and polygons are read") {
    const Expected<StripMesh> m = parseOff(
        "# a square and a triangle\nCOFF 5 2 0\n\n0 0 0 255 0 0 255\n1 0 0\n1 1 0 # corner\n"
        "0 1 0\n0 0 1\n4 0 1 2 3 0.5 0.5 0.5\n3 0 1 4\n",
        "t.off");
    REQUIRE(m.has_value());
    CHECK(m->vertices.size() == 5);
    CHECK(m->vertices[2] == Vec3f{1.0F, 1.0F, 0.0F});
    // The quad is fanned from its first vertex.
    CHECK(m->triangles == std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3, 0, 1, 4});
  }

  TEST_CASE("malformed OFF content gives errors, never a crash") {
    SUBCASE("empty") { CHECK(failure("").find("empty") != std::string::npos); }
    SUBCASE("no keyword") { CHECK(failure("PLY\n1 0 0\n").find("line 1") != std::string::npos); }
    SUBCASE("no counts") { failure("OFF\n"); }
    SUBCASE("negative count") { failure("OFF\n-1 0 0\n"); }
    SUBCASE("too many counts") { failure("OFF\n1 0 0 7\n0 0 0\n"); }
    SUBCASE("counts larger than the file") {
      CHECK(failure("OFF\n4000000000 1 0\n0 0 0\n").find("cannot fit") != std::string::npos);
    }
    SUBCASE("short vertex") {
      CHECK(failure("OFF\n1 0 0\n0 0\n").find("line 3") != std::string::npos);
    }
    SUBCASE("non-finite vertex") {
      CHECK(failure("OFF\n1 0\nnan 0 0\n").find("finite") != std::string::npos);
    }
    SUBCASE("bad number") { failure("OFF\n1 0\n0 x 0\n"); }
    SUBCASE("face with two vertices") { failure("OFF\n3 1\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n"); }
    SUBCASE("face with fewer indices than its count") {
      failure("OFF\n3 1\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n");
    }
    SUBCASE("index out of range") {
      CHECK(failure("OFF\n3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n").find("[0, 3)") !=
            std::string::npos);
    }
    SUBCASE("negative index") { failure("OFF\n3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n"); }
    SUBCASE("vertices missing") {
      CHECK(failure("OFF\n3 0\n0 0 0\n").find("1 of 3 vertices") != std::string::npos);
    }
    SUBCASE("binary") { failure("OFF BINARY\n", ErrorCode::Unsupported); }
    SUBCASE("four-dimensional") { failure("4OFF\n1 0 0\n0 0 0 0\n", ErrorCode::Unsupported); }
  }
}
