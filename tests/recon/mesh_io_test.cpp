#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "recon/mesh_io.hpp"
#include "support/paths.hpp"

using namespace contessa;
using namespace contessa::recon;

namespace {

// A closed octahedron made of every primitive kind: two strips (one with swaps: a repeated
// index in a non-adjacent and in an adjacent position), a fan and two loose triangles, plus one
// unreferenced vertex. Coordinates are not round in binary so text round trips are tested.
StripMesh octahedron() {
  const float r = 1.1F;
  const Vec3f o{10.3F, -2.7F, 5.01F};
  StripMesh m;
  m.vertices = {{o.x + r, o.y, o.z},       {o.x, o.y + r, o.z}, {o.x - r, o.y, o.z},
                {o.x, o.y - r, o.z},       {o.x, o.y, o.z + r}, {o.x, o.y, o.z - r},
                {123.456F, 0.1F, -7.0e-3F}};
  m.strips = {1, 5, 2, 5, 3, kRestart, 3, 5, 0, 0, 1, 5, kRestart};
  m.fans = {4, 0, 1, 2, kRestart};
  m.triangles = {2, 3, 4, 3, 0, 4};
  return m;
}

using Corners = std::array<Vec3f, 3>;

bool lessVec(const Vec3f& a, const Vec3f& b) {
  return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z);
}

// The triangles as position triples, each rotated to start at its smallest corner (rotation
// keeps the winding), sorted: equal sets mean the same oriented surface.
std::vector<Corners> triangleSet(const StripMesh& m) {
  std::vector<Corners> out;
  forEachTriangle(m, [&](Triangle t) {
    Corners c{m.vertices[t.a], m.vertices[t.b], m.vertices[t.c]};
    while (lessVec(c[1], c[0]) || lessVec(c[2], c[0]))
      std::rotate(c.begin(), c.begin() + 1, c.end());
    out.push_back(c);
  });
  std::sort(out.begin(), out.end(), [](const Corners& a, const Corners& b) {
    return std::lexicographical_compare(a.begin(), a.end(), b.begin(), b.end(), lessVec);
  });
  return out;
}

// Closed and consistently wound: every directed edge (by position) appears once and its
// reverse appears once.
bool isClosedAndOriented(const StripMesh& m) {
  std::map<std::pair<std::array<float, 3>, std::array<float, 3>>, int> edges;
  const auto key = [](Vec3f v) { return std::array<float, 3>{v.x, v.y, v.z}; };
  forEachTriangle(m, [&](Triangle t) {
    const std::uint32_t v[3] = {t.a, t.b, t.c};
    for (int i = 0; i < 3; ++i) ++edges[{key(m.vertices[v[i]]), key(m.vertices[v[(i + 1) % 3]])}];
  });
  for (const auto& [edge, n] : edges) {
    const auto reverse = edges.find({edge.second, edge.first});
    if (n != 1 || reverse == edges.end() || reverse->second != 1) return false;
  }
  return !edges.empty();
}

std::size_t stripCount(const StripMesh& m) {
  return static_cast<std::size_t>(std::count(m.strips.begin(), m.strips.end(), kRestart));
}

// What every successful read must give: indices inside the vertex array, finite vertices.
bool isValidMesh(const StripMesh& m) {
  const auto inRange = [&](std::uint32_t i) { return i == kRestart || i < m.vertices.size(); };
  for (const Vec3f& v : m.vertices) {
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) return false;
  }
  return std::all_of(m.strips.begin(), m.strips.end(), inRange) && m.fans.empty() &&
         m.triangles.size() % 3 == 0 &&
         std::all_of(m.triangles.begin(), m.triangles.end(),
                     [&](std::uint32_t i) { return i < m.vertices.size(); });
}

void writeBytes(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string readBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

template <class T>
void appendLe(std::string& s, T value) {
  char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));  // the test hosts are little-endian
  s.append(b, sizeof(T));
}

// Writes `bytes` to dir/name and reads it back; the read must succeed.
StripMesh readWritten(const std::filesystem::path& dir, const std::string& name,
                      const std::string& bytes) {
  writeBytes(dir / name, bytes);
  Expected<StripMesh> r = readMesh(dir / name);
  REQUIRE_MESSAGE(r.has_value(), (r ? "" : r.error().message));
  return *std::move(r);
}

// Writes `bytes` to dir/name, reads it back and checks the error names the file.
Error readError(const std::filesystem::path& dir, const std::string& name,
                const std::string& bytes) {
  const auto path = dir / name;
  writeBytes(path, bytes);
  const Expected<StripMesh> r = readMesh(path);
  REQUIRE_FALSE(r.has_value());
  INFO(r.error().message);
  CHECK(r.error().message.find(name) != std::string::npos);
  return r.error();
}

void checkBadInput(const std::filesystem::path& dir, const std::string& name,
                   const std::string& bytes, const std::string& expectedText) {
  const Error e = readError(dir, name, bytes);
  INFO(e.message);
  CHECK(e.code == ErrorCode::BadInput);
  CHECK(e.message.find(expectedText) != std::string::npos);
}

}  // namespace

TEST_SUITE("recon") {
  TEST_CASE("a mesh written and read back has the same oriented triangles in every format") {
    const auto dir = test::scratchDir("mesh_io");
    const StripMesh mesh = octahedron();
    REQUIRE(triangleCount(mesh) == 8);
    REQUIRE(isClosedAndOriented(mesh));
    const auto expected = triangleSet(mesh);

    for (const char* name : {"surface.ply", "surface.stl", "surface.obj", "surface.vtk"}) {
      SUBCASE(name) {
        const auto path = dir / name;
        REQUIRE(writeMesh(mesh, path).has_value());
        CHECK_FALSE(std::filesystem::exists(dir / (std::string(name) + ".tmp")));
        const Expected<StripMesh> back = readMesh(path);
        REQUIRE(back.has_value());
        CHECK(isValidMesh(*back));
        CHECK(triangleSet(*back) == expected);
        CHECK(isClosedAndOriented(*back));
        CHECK(triangleCount(*back) == triangleCount(mesh));
        if (path.extension() == ".vtk") {
          // Strips stay strips, index for index (swaps included); fans become polygons.
          CHECK(stripCount(*back) == stripCount(mesh));
          CHECK(back->strips == mesh.strips);
          CHECK(back->vertices == mesh.vertices);
        } else {
          CHECK(back->strips.empty());
          CHECK(back->triangles.size() == 3 * triangleCount(mesh));
        }
        if (path.extension() == ".stl") {
          CHECK(back->vertices.size() == 6);  // merged; the unreferenced vertex is not in STL
        } else {
          CHECK(back->vertices == mesh.vertices);  // exact float round trip
        }
      }
    }
  }

  TEST_CASE("a binary STL mesh file stores the unit outward normal of each triangle") {
    const auto path = test::scratchDir("mesh_io") / "n.stl";
    REQUIRE(writeStl(octahedron(), path).has_value());
    const std::string bytes = readBytes(path);
    REQUIRE(bytes.size() == 84 + 8 * 50);
    CHECK(bytes.compare(0, 5, "solid") != 0);
    const Vec3 centre{10.3, -2.7, 5.01};
    for (std::size_t t = 0; t < 8; ++t) {
      float f[12];
      std::memcpy(f, bytes.data() + 84 + t * 50, sizeof f);
      const Vec3 n{f[0], f[1], f[2]};
      const Vec3 a{f[3], f[4], f[5]};
      CHECK(length(n) == doctest::Approx(1.0).epsilon(1e-6));
      CHECK(dot(n, a - centre) > 0.0);  // outward
      for (const double component : {n.x, n.y, n.z}) {
        CHECK(std::abs(component) == doctest::Approx(1.0 / std::sqrt(3.0)).epsilon(1e-5));
      }
    }
  }

  TEST_CASE("a VTK mesh file declares section sizes as the legacy format defines them") {
    const auto path = test::scratchDir("mesh_io") / "s.vtk";
    REQUIRE(writeVtk(octahedron(), path).has_value());
    const std::string text = readBytes(path);
    CHECK(text.rfind("# vtk DataFile Version 3.0\n", 0) == 0);
    CHECK(text.find("DATASET POLYDATA\nPOINTS 7 float\n") != std::string::npos);
    CHECK(text.find("TRIANGLE_STRIPS 2 13\n5 1 5 2 5 3\n6 3 5 0 0 1 5\n") != std::string::npos);
    CHECK(text.find("POLYGONS 4 16\n3 4 0 1\n3 4 1 2\n3 2 3 4\n3 3 0 4\n") != std::string::npos);
  }

  TEST_CASE("the mesh file format comes from the extension, ignoring case") {
    CHECK(meshFormatFromPath("a/b.ply") == MeshFormat::Ply);
    CHECK(meshFormatFromPath("B.STL") == MeshFormat::Stl);
    CHECK(meshFormatFromPath("c.Obj") == MeshFormat::Obj);
    CHECK(meshFormatFromPath("d.vtk") == MeshFormat::Vtk);
    const auto unknown = meshFormatFromPath("mesh.xyz");
    REQUIRE_FALSE(unknown.has_value());
    CHECK(unknown.error().code == ErrorCode::BadInput);
    CHECK(unknown.error().message.find("mesh.xyz") != std::string::npos);
    CHECK(unknown.error().message.find("'.xyz'") != std::string::npos);
    CHECK(unknown.error().message.find(".ply, .stl, .obj, .vtk") != std::string::npos);
    CHECK_FALSE(meshFormatFromPath("noext").has_value());
    const auto dir = test::scratchDir("mesh_io");
    CHECK(writeMesh(octahedron(), dir / "m.xyz").error().code == ErrorCode::BadInput);
    CHECK_FALSE(std::filesystem::exists(dir / "m.xyz.tmp"));
    CHECK(readMesh(dir / "m.xyz").error().code == ErrorCode::BadInput);
  }

  TEST_CASE("reading a missing mesh file is an I/O error naming the file") {
    const auto dir = test::scratchDir("mesh_io");
    for (const char* name : {"missing.ply", "missing.stl", "missing.obj", "missing.vtk"}) {
      SUBCASE(name) {
        const Expected<StripMesh> r = readMesh(dir / name);
        REQUIRE_FALSE(r.has_value());
        CHECK(r.error().code == ErrorCode::Io);
        CHECK(r.error().message.find(name) != std::string::npos);
      }
    }
    CHECK(readPly(dir).error().code == ErrorCode::Io);  // a folder
  }

  TEST_CASE("a failed mesh write is an I/O error and leaves no file behind") {
    const auto dir = test::scratchDir("mesh_io");
    for (const char* name : {"s.ply", "s.stl", "s.obj", "s.vtk"}) {
      SUBCASE(name) {
        const auto path = dir / "no-such-folder" / name;
        const Expected<void> r = writeMesh(octahedron(), path);
        REQUIRE_FALSE(r.has_value());
        CHECK(r.error().code == ErrorCode::Io);
        CHECK(r.error().message.find(name) != std::string::npos);
      }
    }
  }

  TEST_CASE("an invalid mesh is not written and the previous file stays") {
    const auto dir = test::scratchDir("mesh_io");
    for (const char* name : {"v.ply", "v.stl", "v.obj", "v.vtk"}) {
      SUBCASE(name) {
        const auto path = dir / name;
        REQUIRE(writeMesh(octahedron(), path).has_value());
        const std::string before = readBytes(path);
        StripMesh bad = octahedron();
        bad.strips[1] = 99;
        CHECK(writeMesh(bad, path).error().code == ErrorCode::BadInput);
        bad = octahedron();
        bad.vertices[0].y = std::numeric_limits<float>::quiet_NaN();
        CHECK(writeMesh(bad, path).error().code == ErrorCode::BadInput);
        CHECK(readBytes(path) == before);
        CHECK_FALSE(std::filesystem::exists(dir / (std::string(name) + ".tmp")));
      }
    }
  }

  TEST_CASE("other dialects of each mesh format read as the same surface") {
    const auto dir = test::scratchDir("mesh_io");
    // A unit square split in two, counter-clockwise seen from +z.
    SUBCASE("ascii PLY with extra properties, a quad and uint indices") {
      const StripMesh m =
          readWritten(dir, "q.ply",
                      "ply\r\nformat ascii 1.0\r\ncomment hi\r\nelement vertex 4\r\n"
                      "property double x\r\nproperty float y\r\nproperty float z\r\n"
                      "property list uchar int extra\r\nproperty uchar red\r\n"
                      "element edge 1\r\nproperty int a\r\nproperty int b\r\n"
                      "element face 1\r\nproperty list uint8 uint32 vertex_index\r\n"
                      "end_header\r\n0 0 0 2 7 7 255\r\n1 0 0 0 1\r\n1 1 0 1 -3 2\r\n0 1 0 0 3\r\n"
                      "0 1\r\n4 0 1 2 3");
      CHECK(m.vertices.size() == 4);
      CHECK(m.vertices[2] == Vec3f{1, 1, 0});
      CHECK(m.triangles == std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3});
    }
    SUBCASE("big-endian binary PLY") {
      std::string s =
          "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\n"
          "property float y\nproperty float z\nelement face 1\n"
          "property list uchar int vertex_indices\nend_header\n";
      const auto appendBe = [&](std::uint32_t v) {
        for (int shift = 24; shift >= 0; shift -= 8) s += static_cast<char>((v >> shift) & 0xFFU);
      };
      for (const float f : {0.F, 0.F, 0.F, 1.F, 0.F, 0.F, 0.F, 1.F, 0.F}) {
        std::uint32_t u = 0;
        std::memcpy(&u, &f, 4);
        appendBe(u);
      }
      s += '\3';
      for (const std::uint32_t i : {0U, 1U, 2U}) appendBe(i);
      const StripMesh m = readWritten(dir, "be.ply", s);
      CHECK(m.vertices[1] == Vec3f{1, 0, 0});
      CHECK(m.triangles == std::vector<std::uint32_t>{0, 1, 2});
    }
    SUBCASE("ascii STL with shared corners") {
      const StripMesh m =
          readWritten(dir, "a.stl",
                      "solid square\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n"
                      "   vertex 1 0 0\n   vertex 1 1 0\n  endloop\n endfacet\n"
                      " facet normal nan nan nan\n  outer loop\n   vertex 0 0 0\n   vertex 1 1 0\n"
                      "   vertex 0 1 -0\n  endloop\n endfacet\nendsolid square\n");
      CHECK(m.vertices.size() == 4);
      CHECK(m.triangles == std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3});
    }
    SUBCASE("OBJ with texture and normal indices, negative indices and a quad") {
      const StripMesh m =
          readWritten(dir, "q.obj",
                      "# square\nmtllib x.mtl\no sq\nv 0 0 0\nv 1 0 0\nv +1 1 0 1.0\nv 0 1 0\n"
                      "vt 0 0\nvn 0 0 1\ns off\nf 1/1/1 2/1/1 -2//1 -1 # quad\n");
      CHECK(m.vertices.size() == 4);
      CHECK(m.triangles == std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3});
    }
    SUBCASE("VTK 5.1 offsets and connectivity with double points") {
      const StripMesh m = readWritten(
          dir, "q.vtk",
          "# vtk DataFile Version 5.1\nsquare\nASCII\nDATASET POLYDATA\n"
          "FIELD FieldData 1\nTIME 1 1 double\n0.5\n"
          "POINTS 4 double\n0 0 0 1 0 0\n1 1 0 0 1 0\nMETADATA\nINFORMATION 0\n\n"
          "TRIANGLE_STRIPS 2 4\nOFFSETS vtktypeint64\n0 4\n"
          "CONNECTIVITY vtktypeint64\n1 2 0 3\n"
          "POLYGONS 2 4\nOFFSETS vtktypeint64\n0 4\nCONNECTIVITY vtktypeint64\n0 1 2 3\n"
          "POINT_DATA 4\nNORMALS n float\n0 0 1 0 0 1 0 0 1 0 0 1\n");
      CHECK(m.vertices.size() == 4);
      CHECK(m.strips == std::vector<std::uint32_t>{1, 2, 0, 3, kRestart});
      CHECK(m.triangles == std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3});
      CHECK(triangleCount(m) == 4);
    }
  }

  TEST_CASE("corrupt PLY mesh files are rejected with the file name, place and reason") {
    const auto dir = test::scratchDir("mesh_io");
    const std::string header3 =
        "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
        "property float y\nproperty float z\n";
    SUBCASE("truncated binary") {
      REQUIRE(writePly(octahedron(), dir / "t.ply").has_value());
      const std::string full = readBytes(dir / "t.ply");
      checkBadInput(dir, "t.ply", full.substr(0, full.size() - 5), "truncated");
      checkBadInput(dir, "h.ply", full.substr(0, 60), "end_header");
    }
    SUBCASE("a face count the file cannot hold") {
      std::string s = header3 +
                      "element face 1000000000\nproperty list uchar int vertex_indices\n"
                      "end_header\n";
      for (int i = 0; i < 9; ++i) appendLe(s, 0.5F);
      checkBadInput(dir, "big.ply", s, "1000000000");
    }
    SUBCASE("NaN coordinate and out-of-range index") {
      std::string s =
          header3 + "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
      const std::size_t body = s.size();
      for (int i = 0; i < 9; ++i) appendLe(s, 0.5F);
      s += '\3';
      for (const std::int32_t i : {0, 1, 3}) appendLe(s, i);
      checkBadInput(dir, "index.ply", s, "out of range");
      std::string nan = s;
      const float q = std::numeric_limits<float>::quiet_NaN();
      std::memcpy(nan.data() + body + 16, &q, 4);
      checkBadInput(dir, "nan.ply", nan, "byte offset " + std::to_string(body + 16));
      checkBadInput(dir, "ascii.ply",
                    "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                    "property float y\nproperty float z\nend_header\n1 nan 2\n",
                    "line 8");
    }
    SUBCASE("malformed header and tokens") {
      checkBadInput(dir, "magic.ply", "plx\n", "not a PLY file");
      checkBadInput(dir, "type.ply",
                    "ply\nformat ascii 1.0\nelement vertex 1\nproperty flaot x\nend_header\n",
                    "line 4");
      checkBadInput(dir, "noxyz.ply",
                    "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n",
                    "'y'");
      checkBadInput(dir, "token.ply",
                    "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                    "property float y\nproperty float z\nend_header\n1 2 3x\n",
                    "'3x'");
    }
  }

  TEST_CASE("corrupt STL mesh files are rejected with the file name, place and reason") {
    const auto dir = test::scratchDir("mesh_io");
    std::string header(80, ' ');
    SUBCASE("a triangle count larger than the file") {
      std::string s = header;
      appendLe(s, std::uint32_t{1000});
      s.append(50, '\0');
      checkBadInput(dir, "count.stl", s, "triangle count 1000");
      checkBadInput(dir, "short.stl", header.substr(0, 40), "84-byte");
    }
    SUBCASE("NaN coordinate") {
      std::string s = header;
      appendLe(s, std::uint32_t{1});
      for (int i = 0; i < 12; ++i)
        appendLe(s, i == 7 ? std::numeric_limits<float>::infinity() : 1.0F);
      appendLe(s, std::uint16_t{0});
      checkBadInput(dir, "nan.stl", s, "byte offset " + std::to_string(84 + 28));
    }
    SUBCASE("truncated and malformed ascii") {
      const std::string facet =
          "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
          "endloop\nendfacet\n";
      checkBadInput(dir, "trunc.stl", facet, "endsolid");
      checkBadInput(dir, "cut.stl", facet.substr(0, facet.find("vertex 1")), "truncated");
      std::string bad = facet + "endsolid x\n";
      bad.replace(bad.find("vertex 1 0 0"), 12, "vertex 1 q 0");
      checkBadInput(dir, "tok.stl", bad, "line 5");
    }
  }

  TEST_CASE("corrupt OBJ mesh files are rejected with the file name, line and reason") {
    const auto dir = test::scratchDir("mesh_io");
    const std::string v = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    checkBadInput(dir, "zero.obj", v + "f 0 1 2\n", "line 4");
    checkBadInput(dir, "past.obj", v + "f 1 2 4\n", "face index 4 is out of range");
    checkBadInput(dir, "neg.obj", v + "f -1 -2 -4\n", "out of range");
    checkBadInput(dir, "nan.obj", "v 0 nan 0\n", "not finite");
    checkBadInput(dir, "huge.obj", "v 0 1e39 0\n", "out of range");
    checkBadInput(dir, "tok.obj", "v 0 0x1 0\n", "'0x1'");
    checkBadInput(dir, "short.obj", "v 0 0\n", "3 coordinates");
    checkBadInput(dir, "two.obj", v + "f 1 2\n", "at least 3");
    checkBadInput(dir, "item.obj", v + "f 1 a/2 3\n", "'a/2'");
  }

  TEST_CASE("corrupt VTK mesh files are rejected with the file name, line and reason") {
    const auto dir = test::scratchDir("mesh_io");
    const std::string head =
        "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n"
        "0 0 0\n1 0 0\n0 1 0\n";
    checkBadInput(dir, "past.vtk", head + "TRIANGLE_STRIPS 1 5\n4 0 1 2 3\n", "past the end");
    // Cut off: the declared size is more than the rest of the file can hold...
    checkBadInput(dir, "cut.vtk", head + "TRIANGLE_STRIPS 2 9\n4 0 1 2 1\n3 0", "TRIANGLE_STRIPS");
    // ...or, with room to spare, the data just ends.
    checkBadInput(dir, "cut2.vtk",
                  head + "TRIANGLE_STRIPS 2 9\n4 0 1 2 1\n3 0" + std::string(20, '\n'),
                  "truncated");
    checkBadInput(dir, "size.vtk", head + "TRIANGLE_STRIPS 1 4\n4 0 1 2 1\n", "declared size");
    checkBadInput(dir, "cells.vtk", head + "POLYGONS 100000000 400000000\n3 0 1 2\n", "too large");
    checkBadInput(dir, "points.vtk",
                  "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 1000000000 "
                  "float\n0 0 0\n",
                  "too large");
    checkBadInput(dir, "nan.vtk",
                  "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 1 double\n"
                  "0 -nan 0\n",
                  "line 6");
    checkBadInput(dir, "magic.vtk", "# vtk Data\n", "not a legacy VTK file");
    checkBadInput(dir, "kw.vtk", head + "TRIANGLES 1 4\n", "'TRIANGLES'");
    const Error binary =
        readError(dir, "bin.vtk", "# vtk DataFile Version 3.0\nt\nBINARY\nDATASET POLYDATA\n");
    CHECK(binary.code == ErrorCode::Unsupported);
  }

  TEST_CASE(
      "every truncation and many byte flips of a valid mesh file are read or rejected safely") {
    const auto dir = test::scratchDir("mesh_io");
    std::mt19937 rng(12345);
    for (const char* name : {"f.ply", "f.stl", "f.obj", "f.vtk"}) {
      SUBCASE(name) {
        const auto path = dir / name;
        REQUIRE(writeMesh(octahedron(), path).has_value());
        const std::string full = readBytes(path);
        const MeshFormat format = *meshFormatFromPath(path);
        const bool isBinary = format == MeshFormat::Ply || format == MeshFormat::Stl;
        for (std::size_t n = 0; n < full.size(); ++n) {
          const Expected<StripMesh> r = parseMesh(full.substr(0, n), format, name);
          if (isBinary) CHECK_FALSE(r.has_value());
          if (r) CHECK(isValidMesh(*r));
          if (!r) CHECK(r.error().message.rfind(name, 0) == 0);
        }
        for (int trial = 0; trial < 3000; ++trial) {
          std::string bytes = full;
          const int flips = 1 + static_cast<int>(rng() % 4);
          for (int k = 0; k < flips; ++k) {
            bytes[rng() % bytes.size()] = static_cast<char>(rng() & 0xFFU);
          }
          const Expected<StripMesh> r = parseMesh(bytes, format, name);
          if (r) CHECK(isValidMesh(*r));
        }
      }
    }
  }
}
