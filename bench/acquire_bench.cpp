// contessa_bench_acquire: throughput of the input side, Release, one thread — reading PLUS
// sequence files (raw and zlib), recording (raw and compressed, per frame), phantom frames.
// Ratios against the frame rate a probe delivers are what matter (30 frames/s = 33 ms).
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include "acquire/sequence_reader.hpp"
#include "acquire/sequence_writer.hpp"
#include "phantom/phantom.hpp"

using namespace contessa;
using Clock = std::chrono::steady_clock;

namespace {

double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

void readBench(const std::string& path, int repeats) {
  double best = 1e300;
  std::uint64_t frames = 0, bytes = 0;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    auto reader = acquire::SequenceReader::open(path);
    if (!reader) {
      std::printf("  %s: %s\n", path.c_str(), reader.error().message.c_str());
      return;
    }
    acquire::Frame f;
    frames = 0;
    while (auto got = reader->next(f)) {
      if (!*got) break;
      ++frames;
      bytes = f.pixels.size();
    }
    best = std::min(best, msSince(t0));
  }
  std::printf("  read %-60s %4llu frames %4llu KiB each: %7.3f ms/frame (best of %d)\n",
              std::filesystem::path(path).filename().string().c_str(), static_cast<unsigned long long>(frames),
              static_cast<unsigned long long>(bytes / 1024), best / static_cast<double>(std::max<std::uint64_t>(frames, 1)),
              repeats);
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const int repeats = quick ? 2 : 5;
  const std::string data = std::string(CONTESSA_SOURCE_DIR) + "/../shared/data/";
  std::printf("sequence files (../shared/data):\n");
  readBench(data + "plus-prostate10/Prostate10_video.igs.mhd", repeats);
  readBench(data + "plus-vlcus-stepper/SegmentationTest_VLCUS_RandomStepperMotionData2.igs.mha", repeats);

  std::printf("phantom and recording (640x480 frames):\n");
  phantom::PhantomOptions o;
  o.width = 640;
  o.height = 480;
  o.pixelMm = 0.12;
  o.frames = quick ? 10 : 40;
  auto src = phantom::PhantomSource::open(o);
  if (!src) {
    std::printf("  phantom: %s\n", src.error().message.c_str());
    return 1;
  }
  std::vector<acquire::Frame> frames;
  const auto t0 = Clock::now();
  for (acquire::Frame f; src->next(f).value_or(false);) frames.push_back(f);
  std::printf("  phantom prostate frame: %7.3f ms/frame\n", msSince(t0) / static_cast<double>(frames.size()));
  const auto dir = std::filesystem::temp_directory_path() / "contessa_bench_acquire";
  std::filesystem::create_directories(dir);
  for (const bool compress : {false, true}) {
    acquire::SequenceWriterOptions wo;
    wo.compress = compress;
    const std::string path = (dir / (compress ? "z.igs.mha" : "r.igs.mha")).string();
    const auto t1 = Clock::now();
    auto w = acquire::SequenceWriter::open(path, o.width, o.height, wo);
    if (!w) return 1;
    const auto t2 = Clock::now();
    for (const acquire::Frame& f : frames) {
      if (!w->append(f)) return 1;
    }
    const double appendMs = msSince(t2) / static_cast<double>(frames.size());
    if (!w->close()) return 1;
    std::printf("  record %-10s append %7.3f ms/frame, whole file with close and join %7.1f ms, %6.2f MB\n",
                compress ? "compressed" : "raw", appendMs, msSince(t1),
                static_cast<double>(std::filesystem::file_size(path)) / 1e6);
    readBench(path, repeats);
  }
  std::filesystem::remove_all(dir);
  return 0;
}
