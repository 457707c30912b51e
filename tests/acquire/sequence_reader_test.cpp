// Reading PLUS sequence files: the real recordings in ../shared/data, and cut or corrupted
// copies of them (errors name the file, frame and byte offset; frames before stay usable).
#include <doctest/doctest.h>

#include <fstream>
#include <string>

#include "acquire/replay_source.hpp"
#include "acquire/sequence_reader.hpp"
#include "support/error_text.hpp"
#include "support/paths.hpp"

using namespace contessa;
using namespace contessa::acquire;

namespace {

std::string dataFile(const char* rel) { return (test::sharedDataDir() / rel).string(); }
const char* kVideo = "plus-prostate10/Prostate10_video.igs.mhd";
const char* kTracker = "plus-prostate10/Prostate10_tracker.igs.mha";
const char* kStepper = "plus-vlcus-stepper/SegmentationTest_VLCUS_RandomStepperMotionData2.igs.mha";

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void spit(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

bool anyContains(const std::vector<std::string>& v, const std::string& needle) {
  for (const std::string& s : v) {
    if (s.find(needle) != std::string::npos) return true;
  }
  return false;
}

// Reads every frame; returns how many came before the end or the first error.
struct ReadAll {
  std::uint64_t frames = 0;
  std::optional<Error> error;
};
ReadAll readAll(SequenceReader& r) {
  ReadAll out;
  Frame f;
  for (;;) {
    auto got = r.next(f);
    if (!got) {
      out.error = got.error();
      return out;
    }
    if (!*got) return out;
    ++out.frames;
  }
}

}  // namespace

TEST_SUITE("acquire") {
  TEST_CASE("the Prostate10 video reads with its recorded quirks tolerated and reported") {
    auto r = SequenceReader::open(dataFile(kVideo));
    REQUIRE_MESSAGE(r.has_value(), test::errorText(r));
    CHECK(r->layout().width == 640);
    CHECK(r->layout().height == 480);
    CHECK(r->layout().frames == 10);
    CHECK(r->layout().spacingMm[0] == doctest::Approx(0.3));
    CHECK(anyContains(r->warnings(), "'Kinds' repeats"));
    CHECK(anyContains(r->warnings(), "frame 2 has no fields"));
    Frame f;
    std::uint64_t n = 0, withTime = 0;
    double mean0 = 0.0;
    for (auto got = r->next(f); got && *got; got = r->next(f), ++n) {
      CHECK(f.width == 640);
      CHECK(f.pixels.size() == 640u * 480u);
      withTime += f.hasTimestamp ? 1 : 0;
      if (n == 0) {
        for (std::uint8_t p : f.pixels) mean0 += p;
        mean0 /= static_cast<double>(f.pixels.size());
        CHECK(f.timestampNs == 1'000'000'000);
        REQUIRE(f.hasPose);  // identity ToolToTracker times the 0.3 mm pixel
        CHECK(f.pose.at(0, 0) == doctest::Approx(0.3));
        CHECK(f.pose.at(1, 1) == doctest::Approx(0.3));
      }
      if (n == 2) CHECK_FALSE(f.hasTimestamp);
    }
    CHECK(n == 10);
    CHECK(withTime == 9);
    CHECK(mean0 > 5.0);  // real image content, not zeros
  }

  TEST_CASE("the video joined with its tracker takes interpolated tracker poses") {
    auto src =
        ReplaySource::open(dataFile(kVideo), ReplayOptions{"", dataFile(kTracker), 0.0, 0.0});
    REQUIRE_MESSAGE(src.has_value(), test::errorText(src));
    Frame f;
    std::uint64_t posed = 0;
    while (true) {
      auto got = src->next(f);
      REQUIRE(got.has_value());
      if (!*got) break;
      if (!f.hasPose) continue;
      ++posed;
      if (f.index == 0) {
        // Tracker frame 0 at t = 1.0: rotation -0.208747 ... translation 229.828; times 0.3 mm.
        CHECK(f.pose.at(0, 3) == doctest::Approx(229.828));
        CHECK(f.pose.at(0, 0) == doctest::Approx(-0.208747 * 0.3).epsilon(1e-4));
      }
      if (f.index == 1) {  // t = 1.5: exactly tracker frame 1
        CHECK(f.pose.at(0, 3) == doctest::Approx(230.051));
      }
    }
    CHECK(posed == 9);  // frame 2 has no timestamp
    CHECK(anyContains(src->warnings(), "frame 2 has no timestamp"));
  }

  TEST_CASE("the bundled phantom sweep replays 16 parallel frames equally spaced along z") {
    auto src = ReplaySource::open(
        (test::sourceDir() / "fixtures" / "phantom_prostate_16.igs.mha").string());
    REQUIRE_MESSAGE(src.has_value(), test::errorText(src));
    Frame f;
    std::uint64_t n = 0;
    double zPrev = 0.0, spacing = 0.0;
    while (src->next(f).value_or(false)) {
      REQUIRE(f.hasPose);
      CHECK(f.pose.at(0, 0) == doctest::Approx(0.2));
      CHECK(f.pose.at(0, 1) == doctest::Approx(0.0));
      if (n == 1) spacing = f.pose.at(2, 3) - zPrev;
      if (n > 1) CHECK(f.pose.at(2, 3) - zPrev == doctest::Approx(spacing));
      zPrev = f.pose.at(2, 3);
      ++n;
    }
    CHECK(spacing == doctest::Approx(36.0 / 16.0).epsilon(0.01));  // the gland's 36 mm in 16 slabs
    CHECK(n == 16);
    CHECK(src->warnings().empty());
  }

  TEST_CASE("the compressed stepper recording inflates all 201 frames with stepper poses") {
    auto r = SequenceReader::open(dataFile(kStepper));
    REQUIRE_MESSAGE(r.has_value(), test::errorText(r));
    CHECK(r->layout().isCompressed);
    CHECK(r->layout().frames == 201);
    Frame f;
    std::uint64_t n = 0;
    double z0 = 0.0, zLast = 0.0;
    for (auto got = r->next(f); got && *got; got = r->next(f), ++n) {
      REQUIRE(f.hasPose);
      if (n == 0) {
        z0 = f.pose.at(2, 3);
        CHECK(z0 == doctest::Approx(-31.3277));
      }
      zLast = f.pose.at(2, 3);
    }
    CHECK(n == 201);
    CHECK(zLast != doctest::Approx(z0));
  }

  TEST_CASE(
      "a cut compressed recording yields every frame before the cut, then an error naming it") {
    const auto dir = test::scratchDir("cut_compressed");
    std::string bytes = slurp(dataFile(kStepper));
    REQUIRE(bytes.size() > 2'000'000);
    spit(dir / "cut.igs.mha", bytes.substr(0, bytes.size() / 2));
    auto r = SequenceReader::open((dir / "cut.igs.mha").string());
    REQUIRE_MESSAGE(r.has_value(), test::errorText(r));
    CHECK(anyContains(r->warnings(), "cut off"));
    const ReadAll all = readAll(*r);
    CHECK(all.frames > 50);
    CHECK(all.frames < 201);
    REQUIRE(all.error.has_value());
    CHECK(all.error->code == ErrorCode::BadInput);
    CHECK(all.error->message.find("frame " + std::to_string(all.frames)) != std::string::npos);
    CHECK(all.error->message.find("cut off at byte offset") != std::string::npos);
  }

  TEST_CASE(
      "a damaged zlib stream is an error, at the latest when its checksum is read after the last "
      "frame") {
    const auto dir = test::scratchDir("bad_zlib");
    std::string bytes = slurp(dataFile(kStepper));
    const std::size_t start = bytes.find("ElementDataFile = LOCAL\n") + 24;
    for (std::size_t i = bytes.size() / 3; i < bytes.size() / 3 + 64; ++i)
      bytes[i] = static_cast<char>(bytes[i] ^ 0x5A);
    REQUIRE(start < bytes.size() / 3);
    spit(dir / "bad.igs.mha", bytes);
    auto r = SequenceReader::open((dir / "bad.igs.mha").string());
    REQUIRE(r.has_value());
    const ReadAll all = readAll(*r);
    CHECK(all.frames > 10);
    REQUIRE(all.error.has_value());
    const bool named = all.error->message.find("does not inflate") != std::string::npos ||
                       all.error->message.find("damaged") != std::string::npos;
    CHECK_MESSAGE(named, all.error->message);
  }

  TEST_CASE("a cut raw data file yields the whole frames, then names the missing bytes") {
    const auto dir = test::scratchDir("cut_raw");
    spit(dir / "v.igs.mhd", slurp(dataFile(kVideo)));
    const std::string raw = slurp(dataFile("plus-prostate10/Prostate10_video.raw"));
    spit(dir / "Prostate10_video.raw", raw.substr(0, 640 * 480 * 4 + 1000));
    auto r = SequenceReader::open((dir / "v.igs.mhd").string());
    REQUIRE(r.has_value());
    const ReadAll all = readAll(*r);
    CHECK(all.frames == 4);
    REQUIRE(all.error.has_value());
    CHECK(all.error->message.find("frame 4 of 10 is cut off") != std::string::npos);
    CHECK(all.error->message.find("byte offset 1229800") != std::string::npos);
  }

  TEST_CASE("sizes that do not add up, unknown types and broken keys are errors naming the line") {
    const auto dir = test::scratchDir("bad_headers");
    const std::string header = slurp(dataFile(kVideo));
    const std::string raw = slurp(dataFile("plus-prostate10/Prostate10_video.raw"));
    spit(dir / "Prostate10_video.raw", raw);
    auto openWith = [&](const std::string& from, const std::string& to) {
      std::string h = header;
      const std::size_t at = h.find(from);
      REQUIRE(at != std::string::npos);
      h.replace(at, from.size(), to);
      spit(dir / "h.igs.mhd", h);
      return SequenceReader::open((dir / "h.igs.mhd").string());
    };
    SUBCASE("more data than the frame count") {
      auto r = openWith("DimSize = 640 480 10", "DimSize = 640 480 9 ");
      REQUIRE_FALSE(r.has_value());
      CHECK(r.error().message.find("frame count disagrees") != std::string::npos);
    }
    SUBCASE("unknown element type") {
      auto r = openWith("MET_UCHAR", "MET_QUAD");
      REQUIRE_FALSE(r.has_value());
      CHECK(r.error().message.find("unknown ElementType 'MET_QUAD'") != std::string::npos);
    }
    SUBCASE("volumes") {
      auto r = openWith("NDims = 3", "NDims = 4");
      REQUIRE_FALSE(r.has_value());
      CHECK(r.error().code == ErrorCode::Unsupported);
      CHECK(r.error().message.find(":2: NDims = 4") != std::string::npos);
    }
    SUBCASE("no DimSize") {
      auto r = openWith("DimSize", "DimSiz");
      REQUIRE_FALSE(r.has_value());
      CHECK(r.error().message.find("no DimSize") != std::string::npos);
    }
    SUBCASE("a non-numeric transform is an error at its frame, after the frames before it") {
      auto r = openWith("Seq_Frame0003_ToolToTrackerTransform = 1 0",
                        "Seq_Frame0003_ToolToTrackerTransform = x 0");
      REQUIRE(r.has_value());
      const ReadAll all = readAll(*r);
      CHECK(all.frames == 3);
      REQUIRE(all.error.has_value());
      CHECK(all.error->message.find("frame 3 ToolToTrackerTransform is not 16 numbers") !=
            std::string::npos);
    }
    SUBCASE("a data file that is missing") {
      auto r = openWith("Prostate10_video.raw", "nothere.raw");
      REQUIRE_FALSE(r.has_value());
      CHECK(r.error().code == ErrorCode::Io);
      CHECK(r.error().message.find("nothere.raw") != std::string::npos);
    }
    SUBCASE("not a metafile at all") {
      spit(dir / "h.igs.mhd", "P5\n640 480\n255\n");
      auto r = SequenceReader::open((dir / "h.igs.mhd").string());
      REQUIRE_FALSE(r.has_value());
      CHECK(r.error().message.find("not a sequence metafile") != std::string::npos);
    }
  }

  TEST_CASE("wider element types map to 8 bits by the first frame's range") {
    const auto dir = test::scratchDir("ushort");
    std::string h =
        "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
        "CompressedData = False\nDimSize = 2 2 2\nElementType = MET_USHORT\n"
        "Seq_Frame0000_Timestamp = 0.5\nSeq_Frame0001_Timestamp = 0.6\nElementDataFile = LOCAL\n";
    const std::uint16_t px[8] = {1000, 2000, 3000, 5000, 0, 6000, 3000, 1000};
    h.append(reinterpret_cast<const char*>(px), sizeof px);
    spit(dir / "u.mha", h);
    auto r = SequenceReader::open((dir / "u.mha").string());
    REQUIRE_MESSAGE(r.has_value(), test::errorText(r));
    Frame f;
    REQUIRE(r->next(f).value());
    CHECK(f.pixels[0] == 0);
    CHECK(f.pixels[3] == 255);
    CHECK(f.pixels[1] == 64);  // (2000-1000)/4000*255 = 63.75
    CHECK_FALSE(f.hasPose);
    REQUIRE(r->next(f).value());
    CHECK(f.pixels[0] == 0);    // below the window: clamped
    CHECK(f.pixels[1] == 255);  // above: clamped
    CHECK(f.timestampNs == 600'000'000);
    CHECK(anyContains(r->warnings(), "mapped linearly"));
  }
}
