// A real label volume nobody here made (CGAL's liver segmentation, ../shared/data/meshes/
// liver.inr.gz: 438x353x165 voxels of 0.62 x 0.62 x 1.33 mm, the liver labelled 255, vessels
// 127 and 85) through the CT/MR path of the command line: written as a MetaImage, segmented
// with `contessa segment --mode threshold`, reconstructed with `contessa recon`.
#include <doctest/doctest.h>

#include <zlib.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "support/cli_run.hpp"
#include "support/paths.hpp"

using namespace contessa;
using test::runContessa;

namespace {

// The INRIMAGE-4 file's 256-byte header and its voxels (8-bit), inflated.
struct LabelVolume {
  int nx = 0, ny = 0, nz = 0;
  double vx = 0, vy = 0, vz = 0;
  std::vector<std::uint8_t> voxels;
};

LabelVolume readInrGz(const std::filesystem::path& path) {
  gzFile f = gzopen(path.string().c_str(), "rb");
  REQUIRE(f != nullptr);
  std::vector<std::uint8_t> bytes;
  std::vector<std::uint8_t> chunk(1 << 20);
  for (int n; (n = gzread(f, chunk.data(), static_cast<unsigned>(chunk.size()))) > 0;) {
    bytes.insert(bytes.end(), chunk.begin(), chunk.begin() + n);
  }
  gzclose(f);
  REQUIRE(bytes.size() > 256);
  const std::string header(bytes.begin(), bytes.begin() + 256);
  REQUIRE(header.rfind("#INRIMAGE-4#{", 0) == 0);
  auto value = [&](const std::string& key) {
    const auto at = header.find("\n" + key + "=");
    REQUIRE(at != std::string::npos);
    return std::stod(header.substr(at + key.size() + 2));
  };
  LabelVolume v;
  v.nx = static_cast<int>(value("XDIM"));
  v.ny = static_cast<int>(value("YDIM"));
  v.nz = static_cast<int>(value("ZDIM"));
  v.vx = value("VX");
  v.vy = value("VY");
  v.vz = value("VZ");
  REQUIRE(header.find("PIXSIZE=8 bits") != std::string::npos);
  REQUIRE(bytes.size() >= 256 + static_cast<std::size_t>(v.nx) * v.ny * v.nz);
  v.voxels.assign(bytes.begin() + 256,
                  bytes.begin() + 256 + static_cast<std::ptrdiff_t>(v.nx) * v.ny * v.nz);
  return v;
}

}  // namespace

TEST_SUITE("apps") {
  TEST_CASE("CGAL's liver label volume: threshold segmentation and recon give its voxel volume") {
    const LabelVolume liver = readInrGz(test::sharedDataDir() / "meshes" / "liver.inr.gz");
    CHECK(liver.nz == 165);
    const auto dir = test::scratchDir("cli-liver");
    const auto image = dir / "liver.mha";
    {
      // One frame per z plane; no per-frame fields (no poses): the slice spacing is given.
      std::ofstream out(image, std::ios::binary);
      out << "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
          << "DimSize = " << liver.nx << " " << liver.ny << " " << liver.nz << "\n"
          << "ElementSpacing = " << liver.vx << " " << liver.vy << " 1\n"
          << "ElementType = MET_UCHAR\nElementDataFile = LOCAL\n";
      out.write(reinterpret_cast<const char*>(liver.voxels.data()),
                static_cast<std::streamsize>(liver.voxels.size()));
    }
    // The liver (label 255), the liver with its vessels (127 and 85: islands and holes that
    // touch the liver's outline along pixel diagonals), the vessels alone (branching tubes).
    struct Window {
      const char* range;
      int lo;
      double volumeShare;  // how far below the voxels' volume the surface's may read
    };
    for (const Window w : {Window{"200,255", 200, 0.02}, Window{"100,255", 100, 0.02},
                           Window{"120,140", 120, 0.04}}) {
      CAPTURE(w.range);
      std::size_t inside = 0;
      for (const std::uint8_t v : liver.voxels)
        inside += v >= w.lo && v <= (w.lo == 120 ? 140 : 255) ? 1 : 0;
      const double voxelMl = static_cast<double>(inside) * liver.vx * liver.vy * liver.vz / 1000.0;
      if (w.lo == 200) CHECK(voxelMl == doctest::Approx(1605.2).epsilon(0.001));
      const auto contours = dir / "liver.json";
      const auto seg = runContessa("segment " + image.string() + " -o " + contours.string() +
                                   " --mode threshold --window " + w.range + " --spacing-mm " +
                                   std::to_string(liver.vz) + " --quiet");
      INFO(seg.err);
      REQUIRE(seg.exitCode == 0);
      // The contours the segmentation wrote are valid input: recon takes them as they are
      // (a traced diagonal of 0.002 mm steps once read as crossing itself).
      const auto stats = dir / "liver_stats.json";
      const auto rec =
          runContessa("recon " + contours.string() + " -o " + (dir / "liver.ply").string() +
                      " --stats-json " + stats.string() + " --quiet");
      INFO(rec.err);
      REQUIRE(rec.exitCode == 0);
      std::ifstream in(stats);
      const auto j = nlohmann::json::parse(in);
      // Closed everywhere: staircase terraces where the two slices' outlines run along one
      // pixel diagonal once left a crack (a sliver read outside both by a point test).
      CHECK(j["watertight"] == true);
      CHECK(j["consistently_oriented"] == true);
      CHECK(j["nonmanifold_edges"] == 0);
      CHECK(j["components"] == 1);
      CHECK(j["euler"] == 2);
      // Free of self-intersections: lids of ending holes once overlapped themselves (ear
      // clipping), and walls of outlines along one pixel diagonal in both slices touched.
      CHECK(j["self_intersections"] == 0);
      CHECK(j["reslice_error_mm_max"].get<double>() <= 0.3 + 1e-4);
      // Measured (liver alone) 1586.0 mL: 1.2% below the voxels', the chords of the 0.3 mm
      // tessellation; with the vessels 1742.3 against 1764.7 (−1.3%), the vessels alone 154.3
      // against 159.5 (−3.3%: thin tubes, whose chords cost more of each section).
      CHECK(j["volume_ml"].get<double>() > (1.0 - w.volumeShare) * voxelMl);
      CHECK(j["volume_ml"].get<double>() < voxelMl);
    }
  }
}
