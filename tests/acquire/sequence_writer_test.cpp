// Recording: files our reader (and PLUS's rules) accept, round trips, and recordings cut off
// by a crash (a child process that dies mid-recording) and by power loss (a cut data file).
#include <doctest/doctest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include "acquire/sequence_reader.hpp"
#include "acquire/sequence_writer.hpp"
#include "support/error_text.hpp"
#include "support/paths.hpp"

using namespace contessa;
using namespace contessa::acquire;

namespace {

Frame testFrame(std::uint64_t i, int w = 32, int h = 24) {
  Frame f;
  f.width = w;
  f.height = h;
  f.strideBytes = w;
  f.pixels.resize(static_cast<std::size_t>(w * h));
  for (std::size_t k = 0; k < f.pixels.size(); ++k)
    f.pixels[k] = static_cast<std::uint8_t>((k * 7 + i * 13) % 251);
  f.index = i;
  f.hasTimestamp = true;
  f.timestampNs = static_cast<std::int64_t>(i) * 100'000'000 + 5;
  f.hasPose = i % 3 != 2;  // every third frame without a pose
  f.pose = Mat4::translation(0, 0, 2.5 * static_cast<double>(i)) * Mat4::scale(0.2, 0.2, 1);
  f.isValid = i != 4;
  return f;
}

std::vector<Frame> readBack(const std::string& path) {
  auto r = SequenceReader::open(path);
  REQUIRE_MESSAGE(r.has_value(), test::errorText(r));
  std::vector<Frame> out;
  Frame f;
  for (auto got = r->next(f);; got = r->next(f)) {
    REQUIRE_MESSAGE(got.has_value(), test::errorText(got));
    if (!*got) break;
    out.push_back(f);
  }
  return out;
}

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void checkSame(const std::vector<Frame>& got, std::uint64_t n) {
  REQUIRE(got.size() == n);
  for (std::uint64_t i = 0; i < n; ++i) {
    const Frame want = testFrame(i);
    CHECK(got[i].pixels == want.pixels);
    CHECK(got[i].timestampNs == want.timestampNs);
    CHECK(got[i].hasPose == want.hasPose);
    CHECK(got[i].isValid == want.isValid);
    if (want.hasPose) {
      for (std::size_t k = 0; k < 16; ++k)
        CHECK(got[i].pose.m[k] == doctest::Approx(want.pose.m[k]));
    }
  }
}

}  // namespace

TEST_SUITE("acquire") {
  TEST_CASE("recordings round-trip through the reader, raw and compressed, .mhd and .mha") {
    const auto dir = test::scratchDir("writer_roundtrip");
    for (const bool compress : {false, true}) {
      for (const char* name : {"rec.igs.mhd", "rec.igs.mha"}) {
        CAPTURE(compress);
        CAPTURE(name);
        const std::string path = (dir / ((compress ? "z_" : "r_") + std::string(name))).string();
        {
          SequenceWriterOptions o;
          o.compress = compress;
          o.globalFields = {{"UltrasoundImageOrientation", "MF"}};
          auto w = SequenceWriter::open(path, 32, 24, o);
          REQUIRE_MESSAGE(w.has_value(), test::errorText(w));
          for (std::uint64_t i = 0; i < 7; ++i) {
            const SequenceField depth{"DepthMm", "45"};
            REQUIRE(w->append(testFrame(i), std::span(&depth, 1)).has_value());
          }
          CHECK(w->framesWritten() == 7);
          REQUIRE(w->close().has_value());
        }
        checkSame(readBack(path), 7);
        // PLUS's rules: ObjectType first, NDims second, ElementDataFile last, lines < 1000.
        const std::string text = slurp(path);
        CHECK(text.rfind("ObjectType = Image\nNDims = 3\n", 0) == 0);
        const std::size_t edf = text.find("ElementDataFile = ");
        REQUIRE(edf != std::string::npos);
        const std::string header = text.substr(0, text.find('\n', edf) + 1);
        CHECK(header.find("Seq_Frame0006_DepthMm = 45") != std::string::npos);
        CHECK(header.find("UltrasoundImageOrientation = MF") != std::string::npos);
        std::size_t start = 0, longest = 0;
        for (std::size_t nl = header.find('\n'); nl != std::string::npos;
             nl = header.find('\n', start = nl + 1)) {
          longest = std::max(longest, nl - start);
        }
        CHECK(longest < 1000);
        if (std::string(name).ends_with(".mha")) {
          CHECK(header.find("ElementDataFile = LOCAL") != std::string::npos);
          CHECK_FALSE(std::filesystem::exists(path + ".part.mhd"));
        }
      }
    }
  }

  TEST_CASE("a recording whose process dies keeps every whole frame and is recovered") {
    const auto dir = test::scratchDir("writer_crash");
    for (const bool compress : {false, true}) {
      CAPTURE(compress);
      const std::string path = (dir / (compress ? "z.igs.mhd" : "r.igs.mhd")).string();
      const pid_t child = fork();
      REQUIRE(child >= 0);
      if (child == 0) {
        SequenceWriterOptions o;
        o.compress = compress;
        auto w = SequenceWriter::open(path, 32, 24, o);
        if (!w) _exit(3);
        for (std::uint64_t i = 0; i < 6; ++i) {
          if (!w->append(testFrame(i))) _exit(4);
        }
        _exit(0);  // a crash: no close, no destructors
      }
      int status = 0;
      REQUIRE(waitpid(child, &status, 0) == child);
      REQUIRE(WIFEXITED(status));
      REQUIRE(WEXITSTATUS(status) == 0);
      // Unfinished: the reader says so and says how to recover.
      auto r = SequenceReader::open(path);
      REQUIRE_FALSE(r.has_value());
      CHECK(r.error().message.find("contessa recover") != std::string::npos);
      // Power loss on top: the last frame's pixels only half on disk.
      const auto data = dir / (compress ? "z.zraw" : "r.raw");
      const auto size = std::filesystem::file_size(data);
      std::filesystem::resize_file(data, compress ? size - 40 : size - 32 * 24 / 2);
      auto rep = recoverRecording(path);
      REQUIRE_MESSAGE(rep.has_value(), test::errorText(rep));
      CHECK(rep->frames == 5);
      checkSame(readBack(path), 5);
      // Recovering twice is refused: the file is whole now.
      CHECK_FALSE(recoverRecording(path).has_value());
    }
  }

  TEST_CASE("frames with padded rows are recorded without their padding") {
    const auto dir = test::scratchDir("writer_stride");
    for (const bool compress : {false, true}) {
      const std::string path = (dir / (compress ? "z.igs.mha" : "r.igs.mha")).string();
      SequenceWriterOptions o;
      o.compress = compress;
      auto w = SequenceWriter::open(path, 32, 24, o);
      REQUIRE(w.has_value());
      for (std::uint64_t i = 0; i < 3; ++i) {
        const Frame tight = testFrame(i);
        Frame padded = tight;
        padded.strideBytes = 40;
        padded.pixels.assign(40u * 24u, 0xEE);
        for (int row = 0; row < 24; ++row) {
          std::copy_n(tight.pixels.begin() + row * 32, 32, padded.pixels.begin() + row * 40);
        }
        REQUIRE(w->append(padded).has_value());
      }
      REQUIRE(w->close().has_value());
      checkSame(readBack(path), 3);
    }
  }

  TEST_CASE("the writer refuses bad sizes, bad fields and frames of another size") {
    const auto dir = test::scratchDir("writer_bad");
    CHECK_FALSE(SequenceWriter::open((dir / "a.igs.mha").string(), 0, 10, {}).has_value());
    CHECK_FALSE(SequenceWriter::open((dir / "a.png").string(), 10, 10, {}).has_value());
    SequenceWriterOptions o;
    o.globalFields = {{"Bad=Key", "x"}};
    CHECK_FALSE(SequenceWriter::open((dir / "a.igs.mha").string(), 10, 10, o).has_value());
    auto w = SequenceWriter::open((dir / "b.igs.mhd").string(), 10, 10, {});
    REQUIRE(w.has_value());
    auto bad = w->append(testFrame(0));  // 32x24 into 10x10
    REQUIRE_FALSE(bad.has_value());
    CHECK(bad.error().message.find("frame 0 is 32x24") != std::string::npos);
    const SequenceField multi{"Note", "two\nlines"};
    Frame ok = testFrame(0, 10, 10);
    CHECK_FALSE(w->append(ok, std::span(&multi, 1)).has_value());
    REQUIRE(w->append(ok).has_value());
    REQUIRE(w->close().has_value());
    CHECK(readBack((dir / "b.igs.mhd").string()).size() == 1);
  }
}
